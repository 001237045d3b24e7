#!/usr/bin/env python3
"""Draws bench/stability's CSV as a chart: failure rate against scale, one panel per failure
mode that sweeps a scale, the naive methods in colour and Tessera in black.

    plot_stability.py STABILITY.csv OUT.png

Needs matplotlib (Debian: python3-matplotlib); nothing else in the build or the tests does.
"""
import csv
import math
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")  # no display: a file only
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_stability.py STABILITY.csv OUT.png")
    modes = OrderedDict()  # mode -> (parameter, OrderedDict(method -> [(x, rate)]))
    with open(sys.argv[1], newline="") as f:
        for row in csv.DictReader(f):
            parameter, methods = modes.setdefault(row["mode"], (row["parameter"], OrderedDict()))
            methods.setdefault(row["method"], []).append((float(row["x"]), float(row["rate"])))
    # Only the sweeps have a curve to draw; the single counts are in the table.
    sweeps = [(m, p, ms) for m, (p, ms) in modes.items()
              if any(len(points) > 1 for points in ms.values())]
    columns = 3
    rows = (len(sweeps) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(5.2 * columns, 3.6 * rows), squeeze=False)
    for ax in axes.flat[len(sweeps):]:
        ax.axis("off")
    for ax, (mode, parameter, methods) in zip(axes.flat, sweeps):
        every_x = [x for points in methods.values() for x, _ in points]
        # Beyond some 1e100 matplotlib's log axis overflows: draw the exponent instead.
        exponent = max(every_x) > 1e100 or min(every_x) < 1e-100
        for method, points in methods.items():
            xs, ys = zip(*sorted(points))
            if exponent:
                xs = [math.log10(x) for x in xs]
            ours = method.startswith("Tessera")
            ax.plot(xs, ys, marker="o", markersize=3, label=method,
                    color="black" if ours else None, linewidth=2.5 if ours else 1.2,
                    zorder=3 if ours else 2)
        if not exponent:
            ax.set_xscale("log")
        # Symmetric log: zero (Tessera's answer) stays on the chart, small rates stay visible.
        ax.set_yscale("symlog", linthresh=1e-4)
        ax.set_ylim(0, 1.05)
        ax.set_title(mode, fontsize=10)
        ax.set_xlabel("log10 " + parameter if exponent else parameter)
        ax.set_ylabel("failure rate")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("Failure rate against scale: the textbook methods and Tessera's", fontsize=12)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
