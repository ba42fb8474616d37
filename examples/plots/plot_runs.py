#!/usr/bin/env python3
"""Plots of dener runs, like the paper's Figs. 4/5 (learning curves) and Fig. 7 (distance vs arena).

usage: plot_runs.py RUN_DIR [RUN_DIR ...] [--out DIR] [--smooth N] [--skip-first N]

Reads each run folder's metrics.csv (one row per training episode), eval.json (the evaluation
after training, or `dener eval`) and config (run.json, else eval.json's world). Writes:
  DIR/learning_curves.png    one column per protocol (none, CR-DeNeR, kNN-DeNeR): the pursuers'
                             episode reward (top) and the distance of the pursuers to the evader,
                             min / avg / max over pursuers (bottom), vs episode; a moving
                             average of --smooth episodes; --skip-first drops the first episodes
                             (the paper truncates its curves' first 2k)
  DIR/distance_vs_arena.png  for every arena size, the evaluation's average distance per
                             protocol as bars, min..max over pursuers as whiskers (Fig. 7)
Needs only Debian's python3-matplotlib (no display: the Agg backend).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # offscreen: no display needed
import matplotlib.pyplot as plt  # noqa: E402

PROTOCOLS = [("none", "no network"), ("cr", "CR-DeNeR"), ("knn", "kNN-DeNeR")]
COLOURS = {"none": "#7f7f7f", "cr": "#1f77b4", "knn": "#d62728"}


def fail(msg):
    sys.exit(f"plot_runs.py: error: {msg}")


def read_metrics(run):
    path = os.path.join(run, "metrics.csv")
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    need = ("episode", "pursuer_reward", "dist_min", "dist_mean", "dist_max")
    if rows and any(k not in rows[0] for k in need):
        fail(f"{path}: not a dener metrics.csv (columns {list(rows[0])})")
    return {k: [float(r[k]) for r in rows] for k in need}


def read_world(run):
    for name, key in (("run.json", ("config", "world")), ("eval.json", ("world",))):
        path = os.path.join(run, name)
        if os.path.exists(path):
            with open(path) as f:
                j = json.load(f)
            for k in key:
                j = j[k]
            return j
    fail(f"{run}: neither run.json nor eval.json: is it a dener run folder?")


def read_eval(run):
    path = os.path.join(run, "eval.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def moving_average(v, n):
    if n <= 1 or len(v) < 2:
        return v
    out, acc = [], 0.0
    for i, x in enumerate(v):
        acc += x
        if i >= n:
            acc -= v[i - n]
        out.append(acc / min(i + 1, n))
    return out


def label_of(world):
    p = world["protocol"]
    name = dict(PROTOCOLS).get(p, p)
    if p == "cr":
        return f"{name} (d_cr = {world['d_cr']:g} m)"
    if p == "knn":
        return f"{name} (k = {world['knn_k']})"
    return name


def arena_of(world):
    return 2.0 * world["arena_half_size"]


def plot_learning(runs, out, smooth, skip):
    present = [p for p, _ in PROTOCOLS if any(r["world"]["protocol"] == p and r["metrics"] for r in runs)]
    if not present:
        print("no metrics.csv in the runs: no learning curves")
        return None
    fig, axes = plt.subplots(2, len(present), figsize=(max(5.0, 4.2 * len(present)), 6.4), squeeze=False,
                             sharex="col")
    for c, p in enumerate(present):
        top, bottom = axes[0][c], axes[1][c]
        for r in (r for r in runs if r["world"]["protocol"] == p and r["metrics"]):
            m = r["metrics"]
            keep = [i for i, e in enumerate(m["episode"]) if e >= skip]
            ep = [m["episode"][i] for i in keep]
            tag = f"{arena_of(r['world']):g} m arena" if len(runs) > 1 else ""
            top.plot(ep, moving_average([m["pursuer_reward"][i] for i in keep], smooth), lw=1.2, label=tag or None)
            for key, style in (("dist_min", ":"), ("dist_mean", "-"), ("dist_max", "--")):
                bottom.plot(ep, moving_average([m[key][i] for i in keep], smooth), style, lw=1.2,
                            color=COLOURS[p], label=f"{key[5:]}{' ' + tag if tag else ''}")
        title = label_of(next(r["world"] for r in runs if r["world"]["protocol"] == p))
        top.set_title(title)
        top.set_ylabel("pursuer episode reward")
        bottom.set_ylabel("distance to the evader (m)")
        bottom.set_xlabel("episode")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
        bottom.legend(fontsize=7)
        if top.get_legend_handles_labels()[0]:
            top.legend(fontsize=7)
    fig.suptitle(f"Learning curves (moving average of {smooth} episodes)")
    fig.tight_layout()
    path = os.path.join(out, "learning_curves.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_arena(runs, out):
    with_eval = [r for r in runs if r["eval"]]
    if not with_eval:
        print("no eval.json in the runs: no distance-vs-arena chart")
        return None
    arenas = sorted({arena_of(r["world"]) for r in with_eval})
    protos = [p for p, _ in PROTOCOLS if any(r["world"]["protocol"] == p for r in with_eval)]
    width = 0.8 / len(protos)
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(arenas) * max(1, len(protos)) / 2, 4.2))
    for k, p in enumerate(protos):
        xs, ave, lo, hi = [], [], [], []
        for a_i, a in enumerate(arenas):
            rs = [r for r in with_eval if r["world"]["protocol"] == p and arena_of(r["world"]) == a]
            if not rs:
                continue
            d = rs[-1]["eval"]["distance"]  # the last run folder given wins for a (protocol, arena)
            xs.append(a_i + (k - (len(protos) - 1) / 2) * width)
            ave.append(d["ave"]["mean"])
            lo.append(d["ave"]["mean"] - d["min"]["mean"])
            hi.append(d["max"]["mean"] - d["ave"]["mean"])
        ax.bar(xs, ave, width * 0.95, yerr=[lo, hi], capsize=3, color=COLOURS[p], label=dict(PROTOCOLS)[p],
               error_kw={"elinewidth": 1})
    ax.set_xticks(range(len(arenas)))
    ax.set_xticklabels([f"{a:g} m x {a:g} m" for a in arenas])
    ax.set_ylabel("distance to the evader (m)")
    ax.set_title("Evaluation distance: bars average, whiskers min .. max over pursuers", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = os.path.join(out, "distance_vs_arena.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR", help="dener run folders (dener train --out DIR)")
    ap.add_argument("--out", default=".", help="where the PNGs go (default: the current directory)")
    ap.add_argument("--smooth", type=int, default=100, help="moving average over this many episodes (default 100)")
    ap.add_argument("--skip-first", type=int, default=0, help="leave out the first N episodes (default 0)")
    a = ap.parse_args(argv)
    if a.smooth < 1:
        fail("--smooth must be >= 1")
    runs = []
    for d in a.runs:
        if not os.path.isdir(d):
            fail(f"'{d}' is not a directory")
        runs.append({"dir": d, "world": read_world(d), "metrics": read_metrics(d), "eval": read_eval(d)})
    os.makedirs(a.out, exist_ok=True)
    for path in (plot_learning(runs, a.out, a.smooth, a.skip_first), plot_arena(runs, a.out)):
        if path:
            print(f"wrote {path}")


if __name__ == "__main__":
    main()
