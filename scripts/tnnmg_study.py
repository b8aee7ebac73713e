#!/usr/bin/env python3
"""TNNMG's inner cycle and sweep counts by time to the same accuracy.

Runs one problem on one level (from zero, finest level only) with every
combination of the linear cycle V(nu,nu) inside TNNMG, the projected sweeps
before the truncated correction, and the linear correction (cycles or
CG preconditioned by the cycle), against a reference solution (TNNMG to
1e-13), and reports for each the iterations and the solve time until the
energy-norm error to the reference first falls below --error (read off the
error history: the solve time up to that iteration, assuming equal cost per
iteration), in seconds and in finest-level matvecs.

  scripts/tnnmg_study.py data/hertz_sphere_uniform.toml --set mesh.size=0.5 --level 3
  scripts/tnnmg_study.py data/membrane_obstacle.toml --level 7

Needs a built contactmg (--contactmg, default build/apps/contactmg).
"""
import argparse
import itertools
import json
import os
import subprocess
import sys
import tempfile


def run(exe, params, sets, json_out, extra=()):
    cmd = [exe, "run", params, "--quiet", "--json", json_out, "--set", "output.write=false"]
    for s in sets:
        cmd += ["--set", s]
    cmd += list(extra)
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(json_out) as f:
        return json.load(f)


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("parameters")
    ap.add_argument("--level", type=int, required=True, help="mesh.levels (the finest level is solved)")
    ap.add_argument("--set", action="append", default=[], help="extra section.key=value")
    ap.add_argument("--error", type=float, default=1e-8, help="relative energy-norm error to reach")
    ap.add_argument("--contactmg", default=os.path.join(root, "build", "apps", "contactmg"))
    a = ap.parse_args()
    base = a.set + [f"mesh.levels={a.level}", "solver.levels=finest", "solver.nested=false",
                    "solver.type=tnnmg", "solver.max_iterations=300"]
    tmp = tempfile.mkdtemp(prefix="tnnmg_study_")
    ref = os.path.join(tmp, "reference.bin")
    run(a.contactmg, a.parameters, base + ["solver.tolerance=1e-13"], os.path.join(tmp, "ref.json"),
        ["--solutions-out", ref])
    rows = []
    for (nu, sweeps, corr) in itertools.product((1, 2, 3), (1, 2, 3), ("cycle", "pcg1", "pcg2")):
        sets = base + [f"solver.pre_smoothing={nu}", f"solver.post_smoothing={nu}",
                       f"solver.nonlinear_pre_smoothing={sweeps}", "solver.tolerance=1e-12"]
        if corr == "cycle":
            sets += ["solver.linear_correction=cycle", "solver.linear_steps=1"]
        else:
            sets += ["solver.linear_correction=pcg", "solver.smoother=symmetric", f"solver.linear_steps={corr[-1]}"]
        r = run(a.contactmg, a.parameters, sets, os.path.join(tmp, "v.json"), ["--reference", ref])
        l = r["levels"][-1]
        errs = l.get("error_history", [])
        its = next((k + 1 for k, e in enumerate(errs) if e <= a.error), None)
        mv = l["time"]["matvec"]
        t = l["time"]["solve"] * its / max(1, l["iterations"]) if its else float("inf")
        rows.append((t, f"V({nu},{nu})", sweeps, corr, its, l.get("rate", float("nan")), t, t / mv))
        print(f"V({nu},{nu}) sweeps {sweeps} {corr:5s}: {its} iterations to {a.error:g}, "
              f"rate {l.get('rate', float('nan')):.3f}, {t:.3f} s = {t / mv:.0f} matvecs", flush=True)
    rows.sort()
    print(f"\n{l['dofs']} dofs, level {a.level}: fastest first")
    print("| cycle | projected sweeps | correction | iterations | rate | solve [s] | matvecs |")
    print("|---|---|---|---|---|---|---|")
    for _, cyc, sw, corr, its, rate, t, m in rows:
        print(f"| {cyc} | {sw} | {corr} | {its} | {rate:.3f} | {t:.3f} | {m:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
