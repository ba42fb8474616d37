#!/usr/bin/env python3
"""Figures of a dener sweep, from the report.json `dener report` writes (called by it).

usage: plot_sweep.py REPORT_JSON [--out DIR] [--smooth N] [--skip-first N]

Writes, in DIR:
  learning_curves_<side>m.png  per arena size, one column per protocol: the pursuers' episode
                               reward and the average distance to the evader vs episode, the mean
                               over the group's seeds as a line and +-1 std as a band (a moving
                               average of --smooth episodes), like the paper's Figs. 4 and 5
  distance_vs_arena.png        the evaluation's average distance vs the arena's side, per
                               protocol, mean over seeds with +-1 std error bars, and the
                               training average (the paper's measure) dashed (Fig. 7); only when
                               the sweep has more than one arena size
Prints "wrote PATH" per figure. Needs Debian's python3-matplotlib (the Agg backend: no display);
exits 3 without it.
"""
import argparse
import csv
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed (Debian: python3-matplotlib)")
    sys.exit(3)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_runs import COLOURS, PROTOCOLS, moving_average  # noqa: E402  (the same names and colours)


def read_curve(run, column):
    with open(os.path.join(run, "metrics.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    return [float(r["episode"]) for r in rows], [float(r[column]) for r in rows]


def band(runs, column, smooth, skip):
    """Mean and std over runs of the smoothed column, on the episodes all runs have."""
    curves = []
    for r in runs:
        ep, v = read_curve(r, column)
        sm = moving_average(v, min(smooth, max(1, len(v) // 20)))  # short runs: a shorter window
        curves.append([(e, y) for e, y in zip(ep, sm) if e >= skip])
    n = min(len(c) for c in curves)
    ep = [curves[0][i][0] for i in range(n)]
    mean, sd = [], []
    for i in range(n):
        ys = [c[i][1] for c in curves]
        m = sum(ys) / len(ys)
        mean.append(m)
        sd.append(math.sqrt(sum((y - m) ** 2 for y in ys) / (len(ys) - 1)) if len(ys) > 1 else 0.0)
    return ep, mean, sd


def learning_curves(groups, out, smooth, skip):
    paths = []
    sides = sorted({g["arena_side"] for g in groups if g["runs"] and g["arena_side"] is not None})
    for side in sides:
        present = [(p, name) for p, name in PROTOCOLS
                   if any(g["protocol"] == p and g["arena_side"] == side and g["runs"] for g in groups)]
        if not present:
            continue
        fig, axes = plt.subplots(2, len(present), figsize=(4.2 * len(present), 6.0), squeeze=False, sharex="col")
        for c, (p, name) in enumerate(present):
            for g in (g for g in groups if g["protocol"] == p and g["arena_side"] == side and g["runs"]):
                for row, column, label in ((0, "pursuer_reward", "pursuer episode reward"),
                                           (1, "dist_mean", "average distance to the evader (m)")):
                    ax = axes[row][c]
                    ep, mean, sd = band(g["runs"], column, smooth, skip)
                    ax.plot(ep, mean, color=COLOURS.get(p), lw=1.2, label=f"{g['name']} (n = {len(g['runs'])})")
                    ax.fill_between(ep, [m - s for m, s in zip(mean, sd)], [m + s for m, s in zip(mean, sd)],
                                    color=COLOURS.get(p), alpha=0.2, lw=0)
                    ax.set_ylabel(label)
                    ax.grid(alpha=0.3)
            axes[0][c].set_title(name)
            axes[1][c].set_xlabel("episode")
            axes[1][c].legend(fontsize=7)
        fig.suptitle(f"{side:g} m x {side:g} m: mean over seeds, band +-1 std (moving average of {smooth} episodes)",
                     fontsize=10)
        fig.tight_layout()
        path = os.path.join(out, f"learning_curves_{side:g}m.png")
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def distance_vs_arena(groups, out):
    sides = sorted({g["arena_side"] for g in groups if g["runs"] and g["arena_side"] is not None})
    if len(sides) < 2:
        return []
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for p, name in PROTOCOLS:
        pts = sorted((g["arena_side"], g["stats"]) for g in groups
                     if g["protocol"] == p and g["runs"] and g["arena_side"] is not None)
        if not pts:
            continue
        xs = [s for s, _ in pts]
        ev = [st["eval_ave"]["mean"] for _, st in pts]
        err = [st["eval_ave"]["std"] or 0.0 for _, st in pts]
        tr = [st["train_ave"]["mean"] for _, st in pts]
        ax.errorbar(xs, ev, yerr=err, color=COLOURS[p], marker="o", capsize=3, label=f"{name}: evaluation")
        ax.plot(xs, tr, color=COLOURS[p], ls="--", lw=1, label=f"{name}: training average")
    ax.set_xlabel("arena side (m)")
    ax.set_ylabel("average distance to the evader (m)")
    ax.set_title("Distance vs arena size: mean over seeds, +-1 std", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(out, "distance_vs_arena.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return [path]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("report", help="report.json of dener report")
    ap.add_argument("--out", default=".")
    ap.add_argument("--smooth", type=int, default=500)
    ap.add_argument("--skip-first", type=int, default=0)
    a = ap.parse_args(argv)
    with open(a.report) as f:
        groups = json.load(f)["groups"]
    os.makedirs(a.out, exist_ok=True)
    for path in learning_curves(groups, a.out, max(1, a.smooth), 0) + distance_vs_arena(groups, a.out):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
