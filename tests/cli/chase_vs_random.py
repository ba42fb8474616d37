#!/usr/bin/env python3
"""A sanity check of the simulation loop: pursuers that head for the evader end up clearly
closer to it than pursuers that move at random, over the same seeded episodes.

usage: chase_vs_random.py DENER CONFIG WORKDIR
"""
import json
import os
import subprocess
import sys


def mean_distance(dener, config, policy, out):
    cmd = [dener, "sim", config, "--episodes", "20", "--seed", "1", "--policy", policy, "--json", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} -> {p.returncode}\n{p.stdout}{p.stderr}")
    with open(out) as f:
        j = json.load(f)
    return j["mean"]["distance"]["mean"], j["mean"]["capture_rate"]


def main():
    dener, config, workdir = sys.argv[1:4]
    os.makedirs(workdir, exist_ok=True)
    chase, chase_cap = mean_distance(dener, config, "chase", os.path.join(workdir, "chase.json"))
    rand, rand_cap = mean_distance(dener, config, "random", os.path.join(workdir, "random.json"))
    print(f"mean distance to the evader over 20 episodes: chase {chase:.4f} m (capture rate {chase_cap:.2f}), "
          f"random {rand:.4f} m (capture rate {rand_cap:.2f})")
    if not chase < 0.8 * rand:
        sys.exit(f"FAIL: chase ({chase:.4f}) is not clearly below random ({rand:.4f})")
    print("ok")


if __name__ == "__main__":
    main()
