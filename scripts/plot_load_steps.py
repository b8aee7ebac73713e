#!/usr/bin/env python3
"""The force-displacement curve of a large-deformation run: the contact
force components (those that are not negligible) against the obstacle's
displacement along its translation, or against the load parameter t when
the obstacle does not translate.

Usage: plot_load_steps.py NAME_load_steps.csv OUTPUT.png
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    load = [float(r["load"]) for r in rows]
    moved = [[float(r[k]) for k in ("obstacle_dx", "obstacle_dy", "obstacle_dz")] for r in rows]
    force = {c: [float(r["force_" + c]) for r in rows] for c in "xyz"}
    final = max((math.hypot(*m) for m in moved), default=0.0)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    if final > 0:
        x = [math.hypot(*m) for m in moved]
        ax.set_xlabel("obstacle displacement |t T|")
    else:
        x = load
        ax.set_xlabel("load parameter t")
    largest = max((abs(v) for c in "xyz" for v in force[c]), default=0.0)
    for c in "xyz":
        if largest > 0 and max(abs(v) for v in force[c]) > 1e-2 * largest:
            ax.plot([0.0] + x, [0.0] + force[c], marker="o", ms=3, label=f"F_{c}")
    ax.set_ylabel("contact force on the body")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    ax.set_title(os.path.basename(sys.argv[1]).replace("_load_steps.csv", "") + ": force per load step")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
