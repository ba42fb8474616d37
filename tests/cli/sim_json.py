#!/usr/bin/env python3
"""`dener sim --json`: the fields are there, the values are sane, runs are reproducible.

usage: sim_json.py DENER CONFIG WORKDIR
"""
import json
import math
import os
import subprocess
import sys

TERMS = ["bound", "collision", "capture", "distance", "network"]


def sim(dener, args, out=None):
    cmd = [dener, "sim"] + args + (["--json", out] if out else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    print("$", " ".join(cmd), "->", p.returncode)
    if p.returncode != 0:
        print(p.stdout, p.stderr)
        sys.exit(f"FAIL: exit status {p.returncode}")
    return p


def load(path):
    with open(path) as f:
        return json.load(f)


def expect(cond, what):
    if not cond:
        sys.exit(f"FAIL: {what}")


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def check_stats(s, where, n_pursuers):
    d = s["distance"]
    for k in ("min", "mean", "max"):
        expect(isinstance(d[k], float) and math.isfinite(d[k]) and d[k] >= 0.0, f"{where}: distance.{k} = {d[k]}")
    expect(d["min"] <= d["mean"] + 1e-12 and d["mean"] <= d["max"] + 1e-12, f"{where}: min <= mean <= max: {d}")
    n = s["network"]
    expect(n["mean_degree"] >= 0.0, f"{where}: mean_degree {n['mean_degree']}")
    expect(0.0 <= n["reach_share"] <= 1.0, f"{where}: reach_share {n['reach_share']}")
    for role in ("pursuer", "evader"):
        r = s["reward"][role]
        expect(set(r) == set(TERMS + ["total"]), f"{where}: reward.{role} keys {sorted(r)}")
        expect(all(math.isfinite(r[t]) for t in r), f"{where}: reward.{role} not finite")
        expect(close(sum(r[t] for t in TERMS), r["total"], 1e-9), f"{where}: reward.{role} terms do not sum to total")
        expect(r["bound"] <= 0.0 and r["collision"] <= 0.0 and r["distance"] <= 0.0, f"{where}: {role} signs {r}")
    expect(s["reward"]["evader"]["network"] == 0.0, f"{where}: the evader has no network reward")
    expect(s["reward"]["evader"]["distance"] == 0.0, f"{where}: the evader has no distance term")
    expect(s["reward"]["pursuer"]["capture"] >= 0.0 >= s["reward"]["evader"]["capture"], f"{where}: capture signs")


def main():
    dener, config, workdir = sys.argv[1:4]
    os.makedirs(workdir, exist_ok=True)
    out = os.path.join(workdir, "out.json")

    p = sim(dener, [config, "--episodes", "2"], out)
    expect("distance of the pursuers to the evader" in p.stdout, "summary table on stdout")
    j = load(out)
    for k in ("command", "dener_version", "abi_version", "config_file", "overrides", "policy", "seed", "episodes",
              "config", "per_episode", "mean"):
        expect(k in j, f"field {k}")
    expect(j["command"] == "sim" and j["policy"] == "chase" and j["episodes"] == 2, "header fields")
    expect(isinstance(j["abi_version"], int) and j["abi_version"] >= 1, "abi_version")
    w = j["config"]["world"]
    expect(w["n_pursuers"] == 10 and w["n_evaders"] == 1 and w["n_obstacles"] == 3, f"population {w}")
    expect(w["protocol"] == "knn" and w["knn_k"] == 2 and w["arena_half_size"] == 1.0, "paper_2m_knn settings")
    expect(w["np_weights"] == [1.0, 0.7, 0.4], "np_weights")
    expect(w["integration"] == "openai", "integration: openai's order by default")
    expect(len(j["per_episode"]) == 2, "two episodes")
    for i, e in enumerate(j["per_episode"]):
        expect(e["episode"] == i and e["steps"] == w["episode_length"] == 25, f"episode {i} steps")
        expect(isinstance(e["contacts"], int) and e["contacts"] >= 0, f"episode {i} contacts")
        expect(e["captured"] == (e["contacts"] > 0), f"episode {i} captured")
        fc = e["first_contact_step"]
        expect((fc is None) == (e["contacts"] == 0) and (fc is None or 1 <= fc <= 25), f"episode {i} first contact")
        check_stats(e, f"episode {i}", 10)
        # kNN with k = 2 among 11 agents: every agent has exactly 2 neighbours.
        expect(close(e["network"]["mean_degree"], 2.0), f"episode {i}: kNN k=2 mean degree {e['network']}")
    m = j["mean"]
    check_stats(m, "mean", 10)
    expect(0.0 <= m["capture_rate"] <= 1.0, "capture_rate")
    pe = j["per_episode"]
    expect(close(m["distance"]["mean"], sum(e["distance"]["mean"] for e in pe) / 2), "mean of the episodes")
    expect(close(m["contacts"], sum(e["contacts"] for e in pe) / 2), "mean contacts")

    # Same seed, same numbers; another seed, other numbers.
    sim(dener, [config, "--episodes", "2"], os.path.join(workdir, "again.json"))
    expect(load(os.path.join(workdir, "again.json"))["per_episode"] == pe, "same seed gives the same episodes")
    sim(dener, [config, "--episodes", "2", "--seed", "7"], os.path.join(workdir, "seed7.json"))
    j7 = load(os.path.join(workdir, "seed7.json"))
    expect(j7["seed"] == 7 and j7["config"]["world"]["seed"] == 7, "--seed sets world.seed")
    expect(j7["per_episode"] != pe, "another seed gives other episodes")

    # --set goes through the same parser and wins over the file.
    sim(dener, [config, "--episodes", "1", "--set", "world.n_pursuers=4", "--set", "world.protocol=none",
                "--set", "world.np_weights=[1, 0.5, 0.25]", "--set", "world.arena_half_size=2"],
        os.path.join(workdir, "set.json"))
    js = load(os.path.join(workdir, "set.json"))
    ws = js["config"]["world"]
    expect(ws["n_pursuers"] == 4 and ws["protocol"] == "none" and ws["np_weights"] == [1.0, 0.5, 0.25]
           and ws["arena_half_size"] == 2.0, f"--set overrides: {ws}")
    expect(js["mean"]["network"]["mean_degree"] == 0.0, "protocol none has no edges")
    expect(js["mean"]["reward"]["pursuer"]["network"] == 0.0, "protocol none has no network reward")

    # The integration order, from --set and from a config file: the same seed gives other
    # episodes under MPE2's order (the chase policy's actions follow the other positions).
    sim(dener, [config, "--episodes", "2", "--set", "world.integration=mpe2"], os.path.join(workdir, "mpe2.json"))
    jm = load(os.path.join(workdir, "mpe2.json"))
    expect(jm["config"]["world"]["integration"] == "mpe2", "--set world.integration=mpe2")
    expect(jm["per_episode"] != pe, "integration mpe2 gives other episodes than openai")
    toml = os.path.join(workdir, "mpe2.toml")
    with open(config) as f, open(toml, "w") as out:
        out.write(f.read().replace("[world]\n", "[world]\nintegration = \"mpe2\"\n", 1))
    sim(dener, [toml, "--episodes", "2"], os.path.join(workdir, "mpe2_file.json"))
    jf = load(os.path.join(workdir, "mpe2_file.json"))
    expect(jf["config"]["world"]["integration"] == "mpe2", "world.integration = \"mpe2\" in a config file")
    expect(jf["per_episode"] == jm["per_episode"], "the file and --set give the same episodes")

    # --json - puts the JSON alone on stdout (the table goes to stderr).
    p = sim(dener, [config, "--episodes", "1", "--policy", "random"], "-")
    jr = json.loads(p.stdout)
    expect(jr["policy"] == "random" and "distance of the pursuers" in p.stderr, "--json - layout")
    print("ok")


if __name__ == "__main__":
    main()
