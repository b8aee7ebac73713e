#!/usr/bin/env python3
"""contactmg-mpi against contactmg on shipped parameter files, on several
rank counts: the same energy (to 1e-9 relative; the files' Dirichlet data are
the ranks' shares of the Dirichlet offset added) and iteration counts within
two of the serial run, for Signorini also the contact force (to 1e-7) and the
active nodes (mortar pairs too: two-body contact in 2D and 3D, several
pairs, a glued interface); `contactmg-mpi compare` with every solver
agreeing with the reference to 1e-8 in the energy norm; and bad input refused with exit status
2 and a message naming the key (also when only one rank finds it).

The solution files too: on some of the cases both runs write their
XDMF/HDF5 pair and compare_solution_files matches every field of the serial
file with the parallel one (nodes by their coordinates) to 1e-7 relative.

usage: run_against_serial.py CONTACTMG CONTACTMG_MPI MPIEXEC DATA_DIR COMPARE_SOLUTION_FILES
"""
import json
import os
import subprocess
import sys
import tempfile

contactmg, contactmg_mpi, mpiexec, data, compare_files = sys.argv[1:6]
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OPENBLAS_NUM_THREADS="1")
failures = []


def r_id(report):
    """The run id of a contactmg-mpi report."""
    return json.load(open(report))["run_id"]


cases = [("membrane_obstacle.toml", ["mesh.levels=4"]),
         ("cube.toml", ["mesh.levels=2"]),
         ("square.toml", ["mesh.levels=4"]),
         ("hertz_sphere.toml", ["mesh.levels=2"]),      # Signorini, plane obstacle (bounds on u_z)
         ("indentation.toml", ["mesh.levels=2"]),       # Signorini, sphere obstacle: rotated frames
         ("hertz_cylinder.toml", ["mesh.levels=3"]),    # Signorini in 2D (plane strain)
         ("hertz_cylinder.toml", ["mesh.levels=0"]),    # one level: the direct solve of the truncated system
         ("hertz_cylinder.toml", ["mesh.levels=0", "solver.type=pdas-mg"]),
         ("quarter_sphere.toml", ["mesh.levels=1"]),    # elasticity with symmetry planes
         # the solution files compared too ("files"): scalar obstacle, Signorini with plane and
         # sphere (rotated frames), 2D elasticity
         ("membrane_obstacle.toml", ["mesh.levels=3"], [], "files"),
         ("hertz_sphere.toml", ["mesh.levels=1"], [], "files"),
         ("indentation.toml", ["mesh.levels=1"], [], "files"),
         ("square.toml", ["mesh.levels=3"], [], "files"),
         # nested iteration over all levels (every level compared)
         ("membrane_obstacle.toml", ["mesh.levels=5", "solver.levels=all", "solver.nested=true"]),
         ("hertz_sphere.toml", ["mesh.levels=2", "solver.levels=all", "solver.nested=true"]),
         ("cube.toml", ["mesh.levels=2", "solver.levels=all", "solver.nested=true"]),
         # nested iteration stopped at discretization accuracy (the same rule and estimates)
         ("membrane_exact.toml", ["mesh.levels=5", "solver.levels=all", "solver.nested=true",
                                  "solver.tolerance=discretization"]),
         ("membrane_obstacle.toml", ["mesh.levels=4", "solver.levels=all", "solver.nested=true",
                                     "solver.tolerance=discretization", "solver.type=mmg"]),
         # PDAS against the serial PDAS (pdas-cholmod: MUMPS in parallel, CHOLMOD in serial)
         ("membrane_obstacle.toml", ["mesh.levels=4", "solver.type=pdas-cholmod"]),
         ("hertz_cylinder.toml", ["mesh.levels=3", "solver.type=pdas-cholmod"]),
         ("hertz_sphere.toml", ["mesh.levels=2", "solver.type=pdas-mg"]),
         ("indentation.toml", ["mesh.levels=2", "solver.type=pdas-mg"]),
         # Kornhuber's monotone multigrid (monotone restriction; rotated frames: conservative)
         ("membrane_obstacle.toml", ["mesh.levels=4", "solver.type=mmg"]),
         ("indentation.toml", ["mesh.levels=2", "solver.type=mmg"]),
         # mortar pairs on distributed rows (parallel/distributed_mortar.hh): contact pairs in 2D
         # and 3D, bodies from separate files, two pairs with their crosspoints removed, a glued
         # interface of hexahedra (changed on every level); nested, and with PDAS. The solution
         # files of the first (one grid per body) compared too.
         ("hertz_two_cylinders.toml", ["mesh.levels=3"], [], "files"),
         ("hertz_two_cylinders_files.toml", ["mesh.levels=2"]),
         ("hertz_sphere_on_block.toml", ["mesh.levels=1"]),
         ("hertz_sphere_on_block_files.toml", ["mesh.levels=1"]),
         ("leaf_spring.toml", [], [], "files"),
         ("glued_bending.toml", [], [], "files"),
         ("hertz_two_cylinders.toml", ["mesh.levels=3", "solver.levels=all", "solver.nested=true"]),
         ("hertz_two_cylinders.toml", ["mesh.levels=3", "solver.type=pdas-mg"]),
         ("glued_bending.toml", ["solver.type=pdas-mg"]),
         # PETSc's VI Newton methods in parallel against the serial TNNMG (energy only)
         ("membrane_obstacle.toml", ["mesh.levels=4"], ["solver.type=petsc-rsls"]),
         ("membrane_obstacle.toml", ["mesh.levels=4"], ["solver.type=petsc-ssls"]),
         ("hertz_sphere.toml", ["mesh.levels=1"], ["solver.type=petsc-rsls"])]
with tempfile.TemporaryDirectory() as tmp:
    for name, sets, *rest in cases:
        mpi_only = rest[0] if rest else []
        files = len(rest) > 1 and rest[1] == "files"
        stem = name[:-len(".toml")]
        args = sum((["--set", s] for s in sets + ([] if files else ["output.write=false"])), [])
        mpi_args = args + sum((["--set", s] for s in mpi_only), [])
        serial_json = os.path.join(tmp, "serial.json")
        subprocess.run([contactmg, "run", os.path.join(data, name), "-q", "--json", serial_json,
                        "--output", os.path.join(tmp, "serial_out")] + args,
                       check=True, env=env, stdout=subprocess.DEVNULL)
        serial_levels = json.load(open(serial_json))["levels"]
        level = serial_levels[-1]
        for ranks in (1, 2, 4):
            mpi_json = os.path.join(tmp, "mpi.json")
            mpi_out = os.path.join(tmp, f"mpi_out_{ranks}")
            subprocess.run([mpiexec, "-n", str(ranks), contactmg_mpi, "run", os.path.join(data, name), "-q",
                            "--json", mpi_json, "--output", mpi_out] + mpi_args,
                           check=True, env=env, stdout=subprocess.DEVNULL)
            if files:
                c = subprocess.run([compare_files, os.path.join(tmp, "serial_out", stem + ".h5"),
                                    os.path.join(mpi_out, stem + ".h5"), "1e-7"], env=env, capture_output=True,
                                   text=True)
                print(f"{name} on {ranks} ranks, solution files:\n  " + c.stdout.strip().replace("\n", "\n  "))
                xdmf = os.path.join(mpi_out, stem + ".xdmf")
                if c.returncode != 0 or not os.path.exists(xdmf) or r_id(mpi_json) not in open(xdmf).read():
                    failures.append(f"{name} on {ranks} ranks: solution files differ or are incomplete "
                                    f"({c.stdout.strip()} {c.stderr.strip()})")
            r = json.load(open(mpi_json))
            e_s, e_p = level["energy"], r["energy"]
            line = (f"{name} on {ranks} ranks: energy {e_p:.12e} (serial {e_s:.12e}), "
                    f"{r['iterations']} iterations (serial {level['iterations']})")
            line += f" {' '.join(mpi_only)}"
            # The discretization stop promises an algebraic error of at most
            # 0.1 times the discretization error estimate eta (by its own
            # estimate), and on more ranks the iterate is another one within
            # that distance: the energies of the two then differ by at most
            # about the square of it, not by round-off. A loose bound
            # (measured 4.5e-8 against (0.1 eta)^2 = 1.3e-4 for mmg on the
            # membrane's level 2): the sharp checks here are the iteration
            # counts and the stop taken on every nested level.
            discretization = "solver.tolerance=discretization" in sets

            def energy_tol(report_level, energy):
                reason = report_level.get("stop_reason", "")
                if discretization and "discretization error estimate" in reason:
                    return (0.1 * float(reason.rsplit(" ", 1)[1])) ** 2
                return 1e-9 * abs(energy)

            bad = abs(e_p - e_s) > energy_tol(r["levels"][-1], e_s) or not r["converged"]
            # The bound for every solver: the parallel sweeps run in
            # the rank-coloured order (exact Gauss-Seidel), so more ranks do
            # not weaken them (with the l1 sweeps mmg took 27 and 33
            # iterations on 2 and 4 ranks for indentation level 2, serial 23).
            allowed = (lambda n: n + 2)
            bad = bad or (not mpi_only and r["iterations"] > allowed(level["iterations"]))
            if len(serial_levels) > 1:  # every level of a level study
                if len(r["levels"]) != len(serial_levels):
                    bad = True
                for ls, lp in zip(serial_levels, r["levels"]):
                    line += f"; level {lp['level']}: {lp['iterations']} (serial {ls['iterations']}) iterations"
                    bad = bad or ls["level"] != lp["level"] or lp["iterations"] > allowed(ls["iterations"])
                    bad = bad or abs(lp["energy"] - ls["energy"]) > energy_tol(lp, ls["energy"])
                    if discretization and lp is not r["levels"][0]:  # the stop taken, not the iteration limit
                        bad = bad or not lp["stop_reason"].startswith("algebraic error estimate")
            # The per-rank figures: one row per rank, adding up to the level's dofs and bytes sent.
            rows = r["levels"][-1]["per_rank"]
            bad = bad or len(rows) != ranks or sum(row["dofs"] for row in rows) != r["dofs"]
            bad = bad or abs(sum(row["bytes_sent"] for row in rows) -
                             r["levels"][-1]["communication"]["bytes_sent"]) > 0.5
            # The rank colouring: one colour on one rank (no interface), at least two otherwise.
            colours = r["levels"][-1]["rank_colours"]
            bad = bad or not (colours == 1 if ranks == 1 else 2 <= colours <= ranks)
            bad = bad or any(not 0 <= row["colour"] < colours for row in rows)
            bad = bad or (ranks == 1 and rows[0]["interface_nodes"] != 0)
            if "contact_force" in r:  # the force on the body and the touching nodes, as contactmg reports them
                c = json.load(open(serial_json))["result"]["contact"]
                f_s, f_p = c["total_force"], r["contact_force"]
                scale = max(abs(v) for v in f_s)
                line += f", force {f_p} (serial {f_s}), {r['active_nodes']} active nodes (serial {c['active_nodes']})"
                bad = bad or max(abs(a - b) for a, b in zip(f_p, f_s)) > 1e-7 * scale
                bad = bad or r["active_nodes"] != c["active_nodes"]
            print(line)
            if bad:
                failures.append(line)

    # compare: every solver against the reference on 2 ranks.
    for name, sets, solvers in [("membrane_obstacle.toml", ["mesh.levels=4"], []),
                                ("indentation.toml", ["mesh.levels=1"], ["--solvers", "tnnmg,mmg,pdas-mg,pdas-cholmod,petsc-rsls"]),
                                ("hertz_two_cylinders.toml", ["mesh.levels=3"],  # a mortar pair
                                 ["--solvers", "tnnmg,mmg,pdas-mg,pdas-cholmod,petsc-rsls"])]:
        out = os.path.join(tmp, "compare.json")
        args = sum((["--set", s] for s in sets + ["output.write=false"]), [])
        subprocess.run([mpiexec, "-n", "2", contactmg_mpi, "compare", os.path.join(data, name), "--json", out] + args +
                       solvers, check=True, env=env, stdout=subprocess.DEVNULL, timeout=600)
        rows = json.load(open(out))["solvers"]
        line = f"compare {name} on 2 ranks: " + ", ".join(
            f"{r['solver']} {r['iterations']} iterations, difference {r['energy_norm_difference']:.1e}" for r in rows)
        print(line)
        if len(rows) != (len(solvers[1].split(",")) if solvers else 6) or \
                any(not r["converged"] or r["energy_norm_difference"] > 1e-8 for r in rows):
            failures.append(line)

    # contactmg-mpi bench --quick on 2 ranks: every case converged, on 2 ranks, the
    # membrane study stopped at discretization accuracy.
    out = os.path.join(tmp, "bench.json")
    p = subprocess.run([mpiexec, "-n", "2", contactmg_mpi, "bench", "--quick", "--output", out, "--data", data],
                       env=env, capture_output=True, text=True, timeout=300)
    cases = json.load(open(out))["cases"] if p.returncode == 0 else []
    line = f"bench --quick on 2 ranks: exit {p.returncode}, " + ", ".join(
        f"{c['name']} {c['status']}" for c in cases)
    print(line)
    if p.returncode != 0 or len(cases) != 12 or any(c["status"] != 0 or c["report"]["ranks"] != 2 for c in cases) or \
            not cases[0]["report"]["levels"][-1]["stop_reason"].startswith("algebraic error estimate"):
        failures.append(line + " " + p.stderr[-400:])

    # Bad input: refused features, a pair whose surfaces never meet or that misses nodes, and bounds that cross on
    # some ranks' nodes. (Changed copies of shipped files, their mesh by its absolute path.)
    def changed(name, old, new, tag=""):
        text = open(os.path.join(data, name)).read()
        assert old in text, (name, old)
        text = text.replace(old, new)
        mesh = text.split('file = "', 1)[1].split('"', 1)[0]
        text = text.replace(f'file = "{mesh}"', f'file = "{os.path.join(data, mesh)}"', 1)
        path = os.path.join(tmp, f"changed{tag}_" + name)
        open(path, "w").write(text)
        return path
    standard = changed("glued_bending.toml", 'crosspoints = "remove"', 'crosspoints = "remove"\nbasis = "standard"')
    apart = changed("hertz_two_cylinders.toml", 'master = "lower_contact"', 'master = "lower_bottom"')  # faces away
    # A search distance shorter than the approach: the nodes beyond it must not pass through silently.
    short = changed("hertz_two_cylinders.toml", "search_distance = 0.2", "search_distance = 0.005", "_short")
    # The same against a rigid obstacle: the hemisphere pushed by 0.3, its contact nodes searched within 0.05.
    deep = changed("hertz_sphere.toml", "z = -0.02", "z = -0.3", "_deep")
    for name, sets, expect in [
            (standard, [], 'basis = "standard"'),
            (apart, [], "never come within the search distance"),
            (short, [], "have passed through the master surface"),
            (deep, ["mesh.levels=1", "contact.search_distance=0.05"], "lie inside the obstacle"),
            ("membrane_obstacle.toml", ["obstacle.upper=-1"], "is not ≤ obstacle.upper"),
            ("membrane_obstacle.toml", ["output.write=true", "output.per_level=true"], "output.per_level"),
            ("membrane_obstacle.toml", ["solver.type=pgs"], "solver 'pgs'")]:
        args = sum((["--set", s] for s in sets + (["output.write=false"] if "output.write=true" not in sets else [])), [])
        p = subprocess.run([mpiexec, "-n", "2", contactmg_mpi, "run", os.path.join(data, name)] + args, env=env,
                           capture_output=True, text=True, timeout=120)
        line = f"{name} {sets}: exit {p.returncode}, {p.stderr.strip().splitlines()[:1]}"
        print(line)
        if p.returncode != 2 or expect not in p.stderr:
            failures.append(line)

    # A mesh file that only rank 1 cannot read (as on a file system some
    # nodes do not see): rank 1 names itself, every rank ends with status 2.
    membrane = os.path.join(data, "membrane_obstacle.toml")
    p = subprocess.run([mpiexec, "-n", "1", contactmg_mpi, "run", membrane, "--set", "output.write=false", ":",
                        "-n", "1", contactmg_mpi, "run", membrane, "--set", "output.write=false",
                        "--set", "mesh.file=missing.geo"], env=env, capture_output=True, text=True, timeout=120)
    line = f"mesh missing on rank 1 only: exit {p.returncode}, {p.stderr.strip().splitlines()[:1]}"
    print(line)
    if p.returncode != 2 or "rank 1 of 2" not in p.stderr or "missing.geo" not in p.stderr:
        failures.append(line)

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
