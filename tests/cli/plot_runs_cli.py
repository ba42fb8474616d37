#!/usr/bin/env python3
"""examples/plots/plot_runs.py on real run folders: two protocols in one arena, one protocol in
another, so both charts have something to draw.

usage: plot_runs_cli.py PYTHON DENER CONFIG PLOT_SCRIPT WORKDIR
"""
import os
import shutil
import struct
import subprocess
import sys


def expect(cond, what):
    if not cond:
        sys.exit(f"FAIL: {what}")


def run(cmd, rc=0):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    print(f"$ {' '.join(cmd)} -> {p.returncode}")
    if p.returncode != rc:
        print("--- stdout\n" + p.stdout + "--- stderr\n" + p.stderr)
        sys.exit(f"FAIL: exit status {p.returncode}, expected {rc}")
    return p


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    expect(head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG")
    return struct.unpack(">II", head[16:24])


def main():
    python, dener, config, script, work = sys.argv[1:6]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    tiny = ["--set", "train.episodes=30", "--set", "eval.episodes=2"]
    runs = []
    for name, sets in (("knn2", []), ("none2", ["--set", "world.protocol=none"]),
                       ("knn4", ["--set", "world.arena_half_size=2"])):
        d = os.path.join(work, name)
        run([dener, "train", config, "--out", d] + tiny + sets)
        runs.append(d)
    out = os.path.join(work, "plots")
    p = run([python, script] + runs + ["--out", out, "--smooth", "5"])
    curves, bars = os.path.join(out, "learning_curves.png"), os.path.join(out, "distance_vs_arena.png")
    expect(f"wrote {curves}" in p.stdout and f"wrote {bars}" in p.stdout, p.stdout)
    # figsize x dpi: two protocol columns of 4.2 x 6.4 inches at 110 dpi.
    expect(png_size(curves) == (924, 704), f"learning_curves.png is {png_size(curves)}")
    w, h = png_size(bars)
    expect(w > 300 and h == 462, f"distance_vs_arena.png is {w}x{h}")

    # A folder that is not a run, and a bad option: errors with a message, no traceback.
    p = run([python, script, work, "--out", out], rc=1)
    expect("is it a dener run folder?" in p.stderr and "Traceback" not in p.stderr, p.stderr)
    p = run([python, script, runs[0], "--smooth", "0"], rc=1)
    expect("--smooth must be >= 1" in p.stderr, p.stderr)
    print("PASS")


if __name__ == "__main__":
    main()
