#!/usr/bin/env python3
"""Steps per second of the Python binding's layers, and of MPE2's simple_tag_v3 beside them when
mpe2 is importable, in the same process and minute (this machine is shared: compare the ratios).

    PYTHONPATH=bindings/python:../shared/thirdparty DENER_LIBRARY=build/ci/capi/libdener.so \\
        python3 tests/bench/bench_python.py [--agents 10+1+3] [--seconds 2] [--envs 64]

Rows: dener.World.step (raw, one C call per output), dener.ParallelEnv.step (PettingZoo dicts),
dener.simple_tag_v3 (ParallelEnv with MPE2's settings: float32, Discrete(5)), dener.VecParallelEnv
(per env step, batched in C), mpe2.simple_tag_v3.parallel_env. Random actions are drawn once
beforehand, so the timings are the environments'. Timings are printed, never asserted.
"""
import argparse
import sys
import time

import numpy as np


def rate(step, seconds):
    """Calls of step() per second over about `seconds` (after a short warm-up)."""
    for _ in range(50):
        step()
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(200):
            step()
        n += 200
        elapsed = time.perf_counter() - t0
        if elapsed >= seconds:
            return n / elapsed


def dict_stepper(env, actions):
    """step() of a PettingZoo parallel env over a fixed cycle of action dicts, resetting at the end."""
    state = {"k": 0}
    env.reset(seed=0)

    def step():
        if not env.agents:
            env.reset()
        env.step(actions[state["k"] % len(actions)])
        state["k"] += 1
    return step


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--agents", default="10+1+3", help="pursuers+evaders+obstacles (default 10+1+3)")
    p.add_argument("--seconds", type=float, default=2.0, help="seconds per row (default 2)")
    p.add_argument("--envs", type=int, default=64, help="envs of the VecParallelEnv row (default 64)")
    args = p.parse_args()
    n_p, n_e, n_o = (int(x) for x in args.agents.split("+"))
    import dener

    rng = np.random.default_rng(0)
    world_kw = dict(n_pursuers=n_p, n_evaders=n_e, n_obstacles=n_o, reward_mode="mpe", protocol="none")
    rows = []

    w = dener.World(**world_kw)
    u = rng.uniform(-1, 1, (16, w.n_agents, 2))
    k = [0]

    def world_step():
        w.step(u[k[0] & 15])
        k[0] += 1
    rows.append(("dener.World.step", rate(world_step, args.seconds)))

    env = dener.ParallelEnv(**world_kw)
    acts = [{a: u[i][j] for j, a in enumerate(env.possible_agents)} for i in range(16)]
    rows.append(("dener.ParallelEnv.step", rate(dict_stepper(env, acts), args.seconds)))

    tag = dener.simple_tag_v3.parallel_env(num_good=n_e, num_adversaries=n_p, num_obstacles=n_o)
    disc = [{a: np.int64(rng.integers(5)) for a in tag.possible_agents} for _ in range(16)]
    rows.append(("dener.simple_tag_v3 (discrete, float32)", rate(dict_stepper(tag, disc), args.seconds)))

    venv = dener.VecParallelEnv(num_envs=args.envs, **world_kw)
    venv.reset(seed=0)
    vu = rng.uniform(-1, 1, (4, args.envs, w.n_agents, 2))
    vk = [0]

    def vec_step():
        venv.step(vu[vk[0] & 3])
        vk[0] += 1
    rows.append(("dener.VecParallelEnv.step x %d envs (per env)" % args.envs,
                 rate(vec_step, args.seconds) * args.envs))

    try:
        from mpe2 import simple_tag_v3 as mpe2_tag
    except ImportError as e:
        print("mpe2 is not importable (%s): its row is left out" % e, file=sys.stderr)
        mpe2_tag = None
    if mpe2_tag is not None:
        m = mpe2_tag.parallel_env(num_good=n_e, num_adversaries=n_p, num_obstacles=n_o, max_cycles=25)
        m.reset(seed=0)
        mdisc = [{a: np.int64(rng.integers(5)) for a in m.possible_agents} for _ in range(16)]
        rows.append(("mpe2.simple_tag_v3.parallel_env (discrete)", rate(dict_stepper(m, mdisc), args.seconds)))

    raw = rows[0][1]
    ref = rows[-1][1] if mpe2_tag is not None else None
    print("%d pursuers + %d evaders + %d obstacles, %.1f s per row" % (n_p, n_e, n_o, args.seconds))
    print("| layer | steps/s | vs World.step | vs MPE2 |")
    print("|---|---|---|---|")
    for name, r in rows:
        print("| %s | %s | %.2f | %s |" % (name, "{:,.0f}".format(r), r / raw, "%.0fx" % (r / ref) if ref else "-"))


if __name__ == "__main__":
    main()
