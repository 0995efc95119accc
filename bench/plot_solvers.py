#!/usr/bin/env python3
"""Stress against time for the runs of bench_solvers.

    plot_solvers.py SOLVERS.csv OUT.png

Reads the CSV (columns problem, solver, iteration, seconds, stress) and draws, for
each problem, the stress excess over the best stress any run of that problem reached,
(E - E_best) / E_best on a log scale, against seconds; one line per solver. Points at
the best itself (excess 0) are drawn at 1e-16. Matplotlib with the Agg backend: no
display needed.
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)


def load(path):
    runs = defaultdict(lambda: defaultdict(list))  # problem -> solver -> [(t, E)]
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            runs[row["problem"]][row["solver"]].append(
                (float(row["seconds"]), float(row["stress"])))
    return runs


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    runs = load(argv[1])
    if not runs:
        print(f"{argv[1]}: no rows", file=sys.stderr)
        return 1
    problems = list(runs)
    cols = min(3, len(problems))
    rows = math.ceil(len(problems) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.6 * rows), squeeze=False)
    for ax, name in zip(axes.flat, problems):
        best = min(e for curve in runs[name].values() for _, e in curve)
        for solver, curve in sorted(runs[name].items()):
            t = [p[0] for p in curve]
            excess = [max((p[1] - best) / best, 1e-16) for p in curve]
            ax.semilogy(t, excess, label=solver, linewidth=1.2)
        ax.axhline(1e-3, color="grey", linewidth=0.6, linestyle=":")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("seconds")
        ax.set_ylabel("(E - E_best) / E_best")
        ax.grid(True, which="major", linewidth=0.3)
        ax.legend(fontsize=8)
    for ax in list(axes.flat)[len(problems):]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
