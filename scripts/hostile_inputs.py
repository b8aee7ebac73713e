#!/usr/bin/env python3
"""The hostile-input catalogue of the reliability issue: bad inputs a new user
could give `contactmg`, each run in a scratch folder and judged.

Verdicts:
  GOOD       the expected exit status, the message names what it must
             (file, key, entity), no output written (for failures)
  SILENT     exit 0 for input that must be refused (a wrong or meaningless result)
  UNHELPFUL  the expected status, but the message lacks what it must name
  WRONG_CODE another non-zero status than the contract's (2 for bad input)
  PARTIAL    refused, but output files were left behind
  CRASH      killed by a signal
  MEMORY     ran out of memory (bad_alloc, or killed at the memory cap)
  HANG       did not end within the time limit

Usage: scripts/hostile_inputs.py [--contactmg build/apps/contactmg] [--only SUBSTRING] [--list]
Prints one line per case and the verdict counts; exit 1 if any verdict is not GOOD.
"""
import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "data")

SQUARE = "square.toml"          # 2D elasticity, mg
MEMBRANE = "membrane_obstacle.toml"  # scalar obstacle, tnnmg
CYLINDER = "hertz_cylinder.toml"     # 2D Signorini against a plane
TWO = "hertz_two_cylinders.toml"     # two bodies, one mortar pair
LSHAPE = "lshape.toml"
CUBE = "cube.toml"
COMPRESSION = "compression_neo_hooke.toml"  # large deformation, moving plane
PLATEN = "compression_neo_hooke_stl.toml"   # the same against a triangulated platen


class Case:
    def __init__(self, name, base=None, sets=(), args=(), text=None, expect=2, tokens=(), files=None,
                 command="run", timeout=60):
        self.name = name
        self.base = base          # data file the run starts from
        self.sets = list(sets)    # --set overrides
        self.args = list(args)    # extra command-line arguments
        self.text = text          # (pattern, replacement) applied to the base file, or a full text
        self.expect = expect      # expected exit status
        self.tokens = list(tokens)  # the message must contain each (case-insensitive)
        self.files = files or {}  # extra files written into the scratch folder {name: text or bytes}
        self.command = command
        self.timeout = timeout


def small(base):
    """Overrides that keep a data file's run small."""
    return {"square.toml": ["mesh.levels=1"], "membrane_obstacle.toml": ["mesh.levels=1"],
            "hertz_cylinder.toml": ["mesh.levels=0"], "hertz_two_cylinders.toml": ["mesh.levels=0"],
            "lshape.toml": ["mesh.levels=1"], "cube.toml": ["mesh.levels=0"],
            "compression_neo_hooke.toml": ["mesh.levels=0", "load.steps=2"],
            "compression_neo_hooke_stl.toml": ["mesh.levels=0", "load.steps=2",
                                               'obstacle.file="{data}/obstacles/platen.stl"']}.get(base, [])


def cases():
    c = []
    add = c.append
    # ---- 1: search distances
    for v in ["-0.3", "0", "nan", "inf", "\"far\""]:
        add(Case(f"contact.search_distance={v}", CYLINDER, [f"contact.search_distance={v}"], tokens=["search_distance"]))
    for v in ["-0.2", "nan"]:
        add(Case(f"pair search_distance={v}", TWO, [f"contact.pair.0.search_distance={v}"], tokens=["search_distance"]))
    # ---- 2: integer ranges (no 32-bit truncation)
    for key, vals in {"mesh.levels": ["4294967297", "-1", "2.5", "\"two\"", "13"],
                      "solver.pre_smoothing": ["4294967298", "-1", "100000000"],
                      "solver.post_smoothing": ["-3", "1e3"],
                      "solver.max_iterations": ["0", "-5", "10000000", "4294967296"],
                      "solver.linear_steps": ["0", "1000"],
                      "solver.first_level": ["-1", "99"]}.items():
        for v in vals:
            base = MEMBRANE if key.startswith("solver.linear") else SQUARE
            add(Case(f"{key}={v}", base, [f"{key}={v}"], tokens=[key.split(".")[-1]]))
    # ---- large deformation: what the loop cannot take
    add(Case("material model unknown", COMPRESSION, ["materials.body.model=\"mooney\""], tokens=["model", "neo-hooke"]))
    add(Case("moving obstacle, linear material", COMPRESSION, ["materials.body.model=\"linear\""],
             tokens=["translation", "large-deformation"]))
    add(Case("load steps 0", COMPRESSION, ["load.steps=0"], tokens=["steps"]))
    add(Case("mortar pair at large deformation", TWO, ["materials.default.model=\"neo-hooke\""],
             tokens=["not supported yet"]))
    add(Case("large deformation, discretization stop", COMPRESSION, ["solver.tolerance=\"discretization\"",
             "solver.nested=true"], tokens=["discretization"]))
    add(Case("neo-Hooke poisson 0.5", COMPRESSION, ["materials.body.poisson=0.5"], tokens=["poisson"]))
    add(Case("neo-Hooke poisson < 0", COMPRESSION, ["materials.body.poisson=-0.2"],
             tokens=["materials.body", "must be >= 0 for neo-Hooke"]))
    # ---- large deformation: obstacles, restarts
    add(Case("gmsh surface open", PLATEN, ['obstacle.type="surface"', 'obstacle.file="{data}/bad/open_platen.geo"'],
             tokens=["open_platen.geo", "open surface", "facet"]))
    add(Case("gmsh surface of quadrangles", PLATEN,
             ['obstacle.type="surface"', 'obstacle.file="{data}/bad/quad_platen.geo"'],
             tokens=["quad_platen.geo", "Quadrilateral", "triangles"]))
    add(Case("gmsh surface missing", PLATEN, ['obstacle.type="surface"', 'obstacle.file="{data}/bad/none.msh"'],
             tokens=["none.msh", "does not exist"]))
    add(Case("stl open surface", PLATEN, ['obstacle.file="{data}/bad/open_platen.stl"'],
             tokens=["open_platen.stl", "open surface", "facet"]))
    add(Case("stl missing", PLATEN, ['obstacle.file="{scratch}/none.stl"'], tokens=["none.stl"]))
    add(Case("stl garbage", PLATEN, ['obstacle.file="{scratch}/g.stl"'], files={"g.stl": bytes(range(256)) * 3},
             tokens=["g.stl"]))
    add(Case("stl empty", PLATEN, ['obstacle.file="{scratch}/e.stl"'], files={"e.stl": ""}, tokens=["e.stl"]))
    add(Case("stl zero facets", PLATEN, ['obstacle.file="{scratch}/z.stl"'], files={"z.stl": "solid z\nendsolid z\n"},
             tokens=["z.stl"]))
    add(Case("level-set file malformed", PLATEN, ['obstacle.type="level-set"', 'obstacle.file="{scratch}/l.txt"'],
             files={"l.txt": "contactmg-level-set 1\nlower 0 0 0\nupper 1 1 1\ncells 1 1 1\n0 1\n"},
             tokens=["l.txt"]))
    add(Case("level-set grid without corners", PLATEN, ["obstacle.grid_cells=[4,4,4]"], tokens=["grid_lower"]))
    add(Case("level-set grid inverted corners", PLATEN, ["obstacle.grid_cells=[4,4,4]", "obstacle.grid_lower=[1,1,1]",
             "obstacle.grid_upper=[0,0,0]"], tokens=["obstacle"]))
    add(Case("body starts inside the obstacle", COMPRESSION, ["obstacle.point=[0,0,0.9]"],
             tokens=["penetrates the body", "deepest by"]))
    add(Case("obstacle path of 6 numbers", COMPRESSION, ["obstacle.translation=[0,0,0]", "obstacle.path=[0.5,0,0,-0.2,1,0]"],
             tokens=["obstacle.path", "6 numbers", "four"]))
    add(Case("obstacle path with loads not increasing", COMPRESSION,
             ["obstacle.translation=[0,0,0]", "obstacle.path=[0.5,0,0,-0.2,0.5,0,0,-0.3]"],
             tokens=["obstacle.path", "knot 2", "increase"]))
    add(Case("obstacle path not ending at load 1", COMPRESSION,
             ["obstacle.translation=[0,0,0]", "obstacle.path=[0.5,0,0,-0.2]"], tokens=["obstacle.path", "load 1"]))
    add(Case("obstacle path and translation", COMPRESSION, ["obstacle.path=[1,0,0,-0.2]"],
             tokens=["obstacle.path", "not both"]))
    add(Case("rotation about a zero axis", COMPRESSION, ["obstacle.rotation_angle=10", "obstacle.rotation_axis=[0,0,0]"],
             tokens=["rotation_axis"]))
    add(Case("newton outer loop on a linear run", CYLINDER, ['solver.outer="newton"'], tokens=["outer", "linear"]))
    add(Case("restart from a missing directory", COMPRESSION, args=["--restart", "{scratch}/nothing"],
             tokens=["--restart", "nothing"]))
    add(Case("restart from an empty directory", COMPRESSION, args=["--restart", "{scratch}/ck"], files={"ck/": ""},
             tokens=["checkpoint"]))
    add(Case("restart from a damaged checkpoint", COMPRESSION, args=["--restart", "{scratch}/ck"],
             files={"ck/": "", "ck/level0.checkpoint": "contactmg-checkpoint 1\nlevel 0\ndofs x\n"},
             tokens=["level0.checkpoint:3"]))
    add(Case("checkpoint on a linear run", CYLINDER, args=["--checkpoint", "{scratch}/ck"], tokens=["large-deformation"]))
    # ---- 3: pairs that cannot work
    add(Case("pair slave = master", TWO, ["contact.pair.0.master=\"upper_contact\""], tokens=["same boundary"]))
    add(Case("pair slave under Dirichlet", TWO, ["contact.pair.0.slave=\"upper_top\""], tokens=["pair"]))
    add(Case("pair master under slave nodes", TWO, ["contact.pair.0.master=\"upper_top\""], tokens=["pair"]))
    add(Case("pair never meets", TWO, ["contact.pair.0.master=\"lower_bottom\""], tokens=["never come within"]))
    add(Case("pair unknown slave", TWO, ["contact.pair.0.slave=\"nope\""], tokens=["nope"]))
    add(Case("pair type unknown", TWO, ["contact.pair.0.type=\"sticky\""], tokens=["type"]))
    add(Case("pair basis standard for contact", TWO, ["contact.pair.0.basis=\"standard\""], tokens=["basis"]))
    # ---- 4: repeated / conflicting boundary entries
    add(Case("second dirichlet entry", SQUARE, text=("\\[load\\]", "[[boundary]]\nname = \"bottom\"\ntype = \"dirichlet\"\nx = 1.0\n\n[load]"),
             tokens=["second dirichlet entry"]))
    add(Case("second neumann entry", SQUARE, text=("\\[load\\]", "[[boundary]]\nname = \"top\"\ntype = \"neumann\"\ntraction = [0.0, 1.0]\n\n[load]"),
             tokens=["second neumann entry"]))
    add(Case("neumann on a dirichlet boundary", SQUARE, text=("\\[load\\]", "[[boundary]]\nname = \"bottom\"\ntype = \"neumann\"\ntraction = [0.0, 1.0]\n\n[load]"),
             tokens=["would be ignored"]))
    add(Case("flux on a dirichlet boundary", MEMBRANE, text=("\\[load\\]", "[[boundary]]\nname = \"top\"\ntype = \"neumann\"\nflux = 1.0\n\n[load]"),
             tokens=["would be ignored"]))
    add(Case("boundary type unknown", SQUARE, ["boundary.0.type=\"robin\""], tokens=["type"]))
    add(Case("boundary name unknown", SQUARE, ["boundary.0.name=\"bottm\""], tokens=["bottm"]))
    add(Case("boundary without components", SQUARE, text=("x = 0.0\ny = 0.0", ""), tokens=["at least one of x, y, z"]))
    add(Case("traction too long", SQUARE, ["boundary.1.traction=[1,2,3,4]"], tokens=["traction"]))
    add(Case("z component in 2D", SQUARE, ["boundary.0.z=0.5"], tokens=["component z"]))
    add(Case("boundary index too large", SQUARE, ["boundary.7.x=0"], tokens=["boundary"]))
    add(Case("boundary not indexed", SQUARE, ["boundary.x=0"], tokens=["boundary"]))
    # ---- 5/6: output paths
    add(Case("--output is a file", SQUARE, args=["--output", "{scratch}/afile"], files={"afile": "x"}, tokens=["--output"]))
    add(Case("--json is a directory", SQUARE, args=["--json", "{scratch}/adir"], files={"adir/": ""}, tokens=["--json"]))
    add(Case("--json in a missing folder (created, as --output)", SQUARE, args=["--json", "{scratch}/no/such/r.json"],
             expect=0))
    add(Case("--json under /proc", SQUARE, args=["--json", "/proc/contactmg/r.json"], tokens=["--json"]))
    add(Case("--solutions-out is a directory", SQUARE, args=["--solutions-out", "{scratch}/adir"], files={"adir/": ""},
             tokens=["--solutions-out"]))
    add(Case("compare --output is a file", SQUARE, command="compare", args=["--levels", "0:1", "--output", "{scratch}/afile"],
             files={"afile": "x"}, tokens=["--output"]))
    add(Case("bench --output is a directory", None, command="bench", args=["--quick", "--output", "{scratch}/adir"],
             files={"adir/": ""}, tokens=["--output"]))
    # ---- 7: NaN / inf data
    for key, v in [("load.body_force", "[0.0, \"1/0\"]"), ("load.body_force", "[\"sqrt(-1)\", 0]"),
                   ("boundary.0.x", "\"log(-1)\""), ("boundary.1.traction", "[\"1/0\", 0]")]:
        add(Case(f"{key}={v}", SQUARE, [f"{key}={v}"], tokens=["the expression", v.split('"')[1]]))
    add(Case("source 1/0", MEMBRANE, ["load.source=\"1/0\""], tokens=["source", "1/0"]))
    add(Case("obstacle lower nan", MEMBRANE, ["obstacle.lower=\"0/0\""], tokens=["obstacle"]))
    # ---- 8: constraints the data violate
    add(Case("lower obstacle above the Dirichlet data", MEMBRANE, ["obstacle.lower=0.5"], tokens=["obstacle"]))
    add(Case("upper below lower", MEMBRANE, ["obstacle.upper=-1.0"], tokens=["obstacle"]))
    # ---- 9: mesh settings
    add(Case("undeclared .geo parameter", CYLINDER, ["mesh.parameters.hx=0.1"], tokens=["hx"]))
    add(Case(".geo parameter nan", CYLINDER, ["mesh.parameters.h=nan"], tokens=["h"]))
    add(Case(".geo parameter string", CYLINDER, ["mesh.parameters.h=\"big\""], tokens=["h"]))
    for v in ["nan", "inf", "-0.1", "\"fine\""]:
        add(Case(f"mesh.size={v}", SQUARE, [f"mesh.size={v}"], tokens=["size"]))
    add(Case("mesh file missing", SQUARE, ["mesh.file=\"nosuch.geo\""], tokens=["nosuch.geo"]))
    add(Case("mesh file is a directory", SQUARE, ["mesh.file=\"{scratch}/adir\""], files={"adir/": ""}, tokens=["adir"]))
    add(Case("mesh file not a mesh", SQUARE, ["mesh.file=\"{scratch}/x.txt\""], files={"x.txt": "hello"}, tokens=["x.txt"]))
    add(Case("geo syntax error", SQUARE, ["mesh.file=\"{scratch}/bad.geo\""], files={"bad.geo": "Point(1) = {0,0,0"},
             tokens=["bad.geo"]))
    add(Case("geo without 2D cells", SQUARE, ["mesh.file=\"{scratch}/line.geo\""],
             files={"line.geo": "Point(1)={0,0,0,0.1};Point(2)={1,0,0,0.1};Line(1)={1,2};Physical Curve(\"bottom\")={1};"},
             tokens=["line.geo"]))
    # ---- 10: values that must be finite / positive
    for key, v in [("materials.body.young", "inf"), ("materials.body.young", "0"), ("materials.body.young", "-1"),
                   ("materials.body.young", "nan"), ("materials.body.poisson", "0.5"), ("materials.body.poisson", "-1.2"),
                   ("materials.body.poisson", "0.7"), ("materials.body.young", "\"stiff\"")]:
        add(Case(f"{key}={v}", SQUARE, [f"{key}={v}"], tokens=[key.split(".")[-1]]))
    add(Case("conductivity 0", MEMBRANE, ["materials.body.conductivity=0"], tokens=["conductivity"]))
    add(Case("conductivity -1", MEMBRANE, ["materials.body.conductivity=-1"], tokens=["conductivity"]))
    add(Case("unknown material name", SQUARE, text=("\\[materials.body\\]", "[materials.bdy]"), tokens=["bdy"]))
    for v in ["-1", "0", "nan", "inf", "\"tight\""]:
        add(Case(f"solver.tolerance={v}", SQUARE, [f"solver.tolerance={v}"], tokens=["tolerance"]))
    # ---- 12: compare arguments
    for args, tok in [(["--solvers", "foo"], "foo"), (["--solvers", "mg"], "mg"), (["--levels", "1:2:9"], "--levels"),
                      (["--levels", "3:1"], "--levels"), (["--levels", "a:b"], "--levels"), (["--levels", "-1:2"], "--levels"),
                      (["--solvers", "../x"], "../x"), (["--solvers", "--levels"], "--levels"), (["--solvers", ""], "solver")]:
        add(Case(f"compare {' '.join(args)}", MEMBRANE, command="compare", args=args + ["--output", "{scratch}/cmp"], tokens=[tok]))
    # ---- 13: output names
    add(Case("output.name empty (the parameter file's name)", SQUARE, ["output.name=\"\""], expect=0))
    for v in ["\"../../x\"", "\"a/b\"", "\"/tmp/x\"", "\"..\""]:
        add(Case(f"output.name={v}", SQUARE, [f"output.name={v}"], tokens=["output.name"]))
    add(Case("output.write string", SQUARE, ["output.write=\"yes\""], tokens=["output.write"]))
    # ---- 14: .msh defects
    msh_head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"
    add(Case("msh with a slit (duplicate node)", SQUARE, ["mesh.file=\"{scratch}/slit.msh\""], files={"slit.msh": "SLIT"},
             tokens=["slit.msh"]))
    add(Case("msh with a NaN coordinate", SQUARE, ["mesh.file=\"{scratch}/nan.msh\""], files={"nan.msh": "NAN"},
             tokens=["nan.msh"]))
    add(Case("msh truncated", SQUARE, ["mesh.file=\"{scratch}/cut.msh\""], files={"cut.msh": msh_head + "$Nodes\n1 4 1 4\n"},
             tokens=["cut.msh"]))
    add(Case("msh on which gmsh's parser corrupts its heap", SQUARE, ["mesh.file=\"{data}/bad/gmsh_crash_nodes_header.msh\""],
             tokens=["line 8: malformed section tag"]))
    add(Case("msh empty file", SQUARE, ["mesh.file=\"{scratch}/empty.msh\""], files={"empty.msh": ""}, tokens=["empty.msh"]))
    # ---- 15: references
    add(Case("--reference missing", SQUARE, args=["--reference", "{scratch}/none.bin"], tokens=["--reference"]))
    add(Case("--reference garbage", SQUARE, args=["--reference", "{scratch}/g.bin"], files={"g.bin": b"\x00\x01garbage" * 10},
             tokens=["reference"]))
    add(Case("--reference huge header", SQUARE, args=["--reference", "{scratch}/h.bin"], files={"h.bin": "HUGE"},
             tokens=["reference"]))
    add(Case("--reference wrong size (linear)", SQUARE, args=["--reference", "{scratch}/w.bin"], files={"w.bin": "WRONGSIZE"},
             tokens=["reference"]))
    # ---- 16: usage errors
    for args, tok in [(["frobnicate"], "frobnicate"), (["run"], "parameters"), (["run", "a.toml", "--bogus"], "--bogus"),
                      (["run", "a.toml", "--set"], "--set"), (["compare"], "parameters"), (["help", "solver.nope"], "solver.nope"),
                      (["run", "{data}/square.toml", "--max-memory", "lots"], "--max-memory"),
                      (["run", "{data}/square.toml", "--set", "noequals"], "noequals"),
                      (["run", "{data}/square.toml", "--set", "=3"], "=3"),
                      (["run", "{data}/square.toml", "--set", "solver.=3"], "solver."),
                      (["run", "{data}/square.toml", "--levels", "3"], "--levels")]:
        add(Case(f"usage: {' '.join(args)}", None, command="", args=args, tokens=[tok]))
    # ---- 17: messages
    add(Case("expression syntax error names the line", SQUARE, text=("-0.1\\*\\(1\\+x\\)", "-0.1*(1+x"), tokens=[".toml:", "body_force"]))
    add(Case("expression unknown variable", SQUARE, ["load.body_force=[0, \"q*x\"]"], tokens=["body_force"]))
    add(Case("run a directory", None, command="", args=["run", "{data}"], tokens=["directory"]))
    add(Case("run /dev/null", None, command="", args=["run", "/dev/null"], tokens=["/dev/null"]))
    add(Case("run an empty file", None, command="", args=["run", "{scratch}/e.toml"], files={"e.toml": ""}, tokens=["e.toml"]))
    add(Case("run a binary file", None, command="", args=["run", "{scratch}/b.toml"], files={"b.toml": bytes(range(256))},
             tokens=["b.toml"]))
    add(Case("toml syntax error", None, command="", args=["run", "{scratch}/s.toml"], files={"s.toml": "[problem\ntype = 1\n"},
             tokens=["s.toml"]))
    add(Case("toml duplicate key", None, command="", args=["run", "{scratch}/d.toml"],
             files={"d.toml": "[problem]\ntype = \"laplace\"\ntype = \"laplace\"\n"}, tokens=["d.toml"]))
    add(Case("unknown key suggests", SQUARE, ["solver.tolerence=1e-8"], tokens=["did you mean 'tolerance'"]))
    add(Case("unknown section", SQUARE, ["solvr.type=\"mg\""], tokens=["solvr"]))
    add(Case("problem type unknown", SQUARE, ["problem.type=\"plasticity\""], tokens=["plasticity"]))
    add(Case("problem type missing (documented default: elasticity)", SQUARE, text=("type = \"elasticity\"", ""), expect=0))
    add(Case("problem type missing on a constrained file", CYLINDER, text=("type = \"signorini\"", ""), tokens=["problem.type", "the default"]))
    add(Case("solver type unknown", SQUARE, ["solver.type=\"amg\""], tokens=["amg"]))
    add(Case("constrained solver on linear problem", SQUARE, ["solver.type=\"tnnmg\""], tokens=["tnnmg"]))
    add(Case("linear solver on constrained problem", MEMBRANE, ["solver.type=\"mg\""], tokens=["mg"]))
    add(Case("solver.levels unknown", SQUARE, ["solver.levels=\"some\""], tokens=["levels"]))
    add(Case("obstacle type unknown", CYLINDER, ["obstacle.type=\"cone\""], tokens=["cone"]))
    add(Case("obstacle normal zero", CYLINDER, ["obstacle.normal=[0.0, 0.0]"], tokens=["normal"]))
    add(Case("obstacle point nan", CYLINDER, ["obstacle.point=[nan, 0.0]"], tokens=["point"]))
    add(Case("contact boundary unknown", CYLINDER, ["contact.boundaries=[\"nope\"]"], tokens=["nope"]))
    add(Case("contact boundaries empty", CYLINDER, ["contact.boundaries=[]"], tokens=["boundaries"]))
    add(Case("floating body (no Dirichlet)", SQUARE, ["boundary.0.type=\"neumann\"", "boundary.0.traction=[0,1]"],
             text=("x = 0.0\ny = 0.0", ""), tokens=["fix"]))
    add(Case("hertz radius negative", CYLINDER, ["verification.hertz.radius=-1"], tokens=["radius"]))
    add(Case("exact solution wrong length", SQUARE, ["verification.exact=[\"x\",\"y\",\"z\",\"x\"]"], tokens=["exact"]))
    # ---- 11: runaway sizes
    add(Case("mesh.levels=12 on the square", SQUARE, ["mesh.levels=12"], tokens=["memory limit"], timeout=60))
    add(Case("mesh.size=1e-4 on the square", SQUARE, ["mesh.size=1e-4"], tokens=["mesh size"], timeout=60))
    add(Case("3D levels=9", CUBE, ["mesh.levels=9"], tokens=["memory limit"], timeout=60))
    add(Case("--max-memory 1M", SQUARE, args=["--max-memory", "1M"], sets=["mesh.levels=4"], tokens=["memory limit"]))
    # ---- valid inputs that must work (class 18 and 19: judged by exit 0)
    add(Case("coarse level without free dofs (class 19)", MEMBRANE,
             ["mesh.file=\"square_quad.geo\"", "mesh.parameters.N=1", "mesh.levels=4", "solver.levels=\"all\""], expect=0))
    add(Case("linear, coarse level without free dofs", SQUARE,
             ["mesh.file=\"square_quad.geo\"", "mesh.parameters.N=1", "mesh.levels=4", "solver.levels=\"all\"",
              "boundary.1.type=\"dirichlet\"", "boundary.1.x=0", "boundary.1.y=0"],
             text=("traction = \\[1.0, -0.5\\]", ""), expect=0))
    return c


def write_special(path, kind):
    """Generated .msh / reference files for the cases that need one."""
    square_nodes = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)]
    if kind in ("SLIT", "NAN"):
        # Unit square of 4 triangles around a centre node; SLIT: the right half uses a copy of the centre.
        nodes = square_nodes + ([(0.5, 0.5)] if kind == "SLIT" else [])
        if kind == "NAN":
            nodes[4] = (float("nan"), 0.5)
        centre_right = 6 if kind == "SLIT" else 5
        tris = [(1, 2, centre_right), (2, 3, centre_right), (3, 4, 5), (4, 1, 5)]
        lines = [(1, 2)]
        out = ["$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$PhysicalNames", "2", "1 1 \"bottom\"", "2 2 \"body\"",
               "$EndPhysicalNames", "$Entities", "0 1 1 0",
               "1 0 0 0 1 0 0 1 1 0", "1 0 0 0 1 1 0 1 2 0 0", "$EndEntities",
               "$Nodes", f"1 {len(nodes)} 1 {len(nodes)}", f"2 1 0 {len(nodes)}"]
        out += [str(i + 1) for i in range(len(nodes))]
        out += [f"{x} {y} 0" for x, y in nodes]
        out += ["$EndNodes", "$Elements", f"2 {len(tris) + len(lines)} 1 {len(tris) + len(lines)}",
                f"1 1 1 {len(lines)}"]
        out += [f"{i + 1} {a} {b}" for i, (a, b) in enumerate(lines)]
        out += [f"2 1 2 {len(tris)}"]
        out += [f"{len(lines) + i + 1} {a} {b} {c}" for i, (a, b, c) in enumerate(tris)]
        out += ["$EndElements"]
        open(path, "w").write("\n".join(out) + "\n")
    elif kind == "HUGE":  # one level whose header claims 2^33 values
        open(path, "wb").write(b"CMGSOL2\x00" + (1).to_bytes(8, "little") + (1).to_bytes(8, "little") +
                               (2 ** 33).to_bytes(8, "little") + (0).to_bytes(8, "little") + b"\x00" * 64)
    elif kind == "WRONGSIZE":  # level 1 with 3 values
        open(path, "wb").write(b"CMGSOL2\x00" + (1).to_bytes(8, "little") + (1).to_bytes(8, "little") +
                               (3).to_bytes(8, "little") + (0).to_bytes(8, "little") + b"\x00" * 24)


def run_case(exe, case, scratch):
    os.makedirs(scratch, exist_ok=True)
    for name, content in case.files.items():
        p = os.path.join(scratch, name)
        if name.endswith("/"):
            os.makedirs(p, exist_ok=True)
        elif content in ("SLIT", "NAN", "HUGE", "WRONGSIZE"):
            write_special(p, content)
        else:
            with open(p, "wb") as f:
                f.write(content if isinstance(content, bytes) else content.encode())
    sub = lambda s: s.replace("{scratch}", scratch).replace("{data}", DATA)
    out_dir = os.path.join(scratch, "out")
    cmd = [exe]
    params = None
    if case.base:
        params = os.path.join(scratch, "params.toml")
        text = open(os.path.join(DATA, case.base)).read()
        text = re.sub(r'file = "([^"/]+\.geo)"', lambda m: f'file = "{DATA}/{m.group(1)}"', text)
        if case.text:
            pattern, repl = case.text
            text, n = re.subn(pattern, repl, text, count=1)
            if n == 0:
                return "SCRIPT", f"pattern {pattern!r} not in {case.base}", 0
        open(params, "w").write(text)
    if case.command == "run":
        cmd += ["run", params, "--output", out_dir, "--quiet"]
        for s in small(case.base) + case.sets:
            cmd += ["--set", sub(s).replace('mesh.file="square_quad.geo"', f'mesh.file="{DATA}/square_quad.geo"')]
    elif case.command == "compare":
        cmd += ["compare", params]
        for s in small(case.base) + case.sets:
            cmd += ["--set", sub(s)]
    elif case.command == "bench":
        cmd += ["bench"]
    cmd += [sub(a) for a in case.args]
    before = set()
    for root, dirs, files in os.walk(scratch):
        before |= {os.path.join(root, f) for f in files}
    try:
        p = subprocess.run(["bash", "-c", 'ulimit -v 8000000; exec "$@"', "bash"] + cmd, cwd=scratch,
                           capture_output=True, timeout=case.timeout)
    except subprocess.TimeoutExpired:
        return "HANG", f"no end within {case.timeout} s", None
    rc = p.returncode
    msg = (p.stderr.decode(errors="replace") + p.stdout.decode(errors="replace")).strip()
    err_lines = [l for l in msg.splitlines() if "error" in l.lower()] or msg.splitlines()[-3:] or [""]
    shown = err_lines[0][:300]
    after = set()
    for root, dirs, files in os.walk(scratch):
        after |= {os.path.join(root, f) for f in files}
    written = sorted(after - before)
    if rc < 0 or rc >= 128:
        if "bad_alloc" in msg or "out of memory" in msg.lower() or rc == -9:
            return "MEMORY", shown, rc
        return "CRASH", f"signal {-rc if rc < 0 else rc - 128}: {shown}", rc
    if "bad_alloc" in msg or "out of memory" in msg.lower():
        return "MEMORY", shown, rc
    if case.expect != 0 and rc == 0:
        return "SILENT", "exit 0", rc
    if rc != case.expect:
        return "WRONG_CODE", f"exit {rc} (expected {case.expect}): {shown}", rc
    if case.expect != 0:
        missing = [t for t in case.tokens if sub(t).lower() not in msg.lower()]
        if missing:
            return "UNHELPFUL", f"lacks {missing}: {shown}", rc
        if written:
            return "PARTIAL", f"left {', '.join(os.path.relpath(w, scratch) for w in written)}", rc
    return "GOOD", shown, rc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--contactmg", default=os.path.join(ROOT, "build", "apps", "contactmg"))
    ap.add_argument("--only", default="")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    all_cases = [k for k in cases() if a.only in k.name]
    if a.list:
        for k in all_cases:
            print(k.name)
        print(len(all_cases), "cases")
        return 0
    counts = collections.Counter()
    base = tempfile.mkdtemp(prefix="contactmg_hostile_")
    try:
        for i, k in enumerate(all_cases):
            verdict, detail, rc = run_case(os.path.abspath(a.contactmg), k, os.path.join(base, str(i)))
            counts[verdict] += 1
            print(f"{verdict:10s} {k.name}: {detail}", flush=True)
    finally:
        shutil.rmtree(base, ignore_errors=True)
    print()
    print(f"{len(all_cases)} inputs: " + ", ".join(f"{v} {n}" for v, n in counts.most_common()))
    return 0 if set(counts) <= {"GOOD"} else 1


if __name__ == "__main__":
    sys.exit(main())
