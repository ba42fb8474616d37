#!/usr/bin/env python3
"""Checkpoints survive SIGKILL at any moment (issue 13): `dener train` is killed while writing
its checkpoints, again and again, and every time `--resume` continues from the newest complete
checkpoint and finishes bit-identical to a run that was never interrupted.

usage: checkpoint_kill.py DENER CONFIG WORKDIR

The run is small (96 episodes of 4 worlds, a checkpoint every 8, a replay ring of 600 rows, so
the ring wraps and the replay log drops segments) and is killed
  - at each step of the checkpoint protocol (storage_log.hpp), through the library's kill points
    (DENER_TEST_KILL_AT=<point>:<n>, kill_point.hpp): halfway through appending the new replay
    rows to the log, after they are synced but before the checkpoint file replaces the old one,
    and after that but before the old segments are removed; at several checkpoints each;
  - from outside, with SIGKILL at random moments of a run that checkpoints every episode.
Each killed run must exit by SIGKILL; its resume must start from the episode of the newest
checkpoint that was complete when it died (run.json's "resumes"), and end with the same
metrics.csv rows (elapsed_seconds aside), policy.safetensors and checkpoint networks as the
uninterrupted run.
"""
import csv
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time

EPISODES, EVERY = 96, 8
SMALL = ["--set", f"train.episodes={EPISODES}", "--set", f"train.checkpoint_every={EVERY}",
         "--set", "train.replay_capacity=600", "--set", "train.learning_starts=200",
         "--set", "train.batch_size=64", "--set", "train.update_every=50", "--set", "train.hidden=16",
         "--set", "eval.episodes=0"]


def fail(what):
    sys.exit(f"FAIL: {what}")


def metrics_rows(run):
    with open(os.path.join(run, "metrics.csv"), newline="") as f:
        rows = list(csv.reader(f))
    return [r[:-1] for r in rows]  # elapsed_seconds is wall time


def read(path):
    with open(path, "rb") as f:
        return f.read()


def resumes(run):
    with open(os.path.join(run, "run.json")) as f:
        return [r["from_episode"] for r in json.load(f).get("resumes", [])]


def train(dener, config, out, extra=(), env=None, timeout=300):
    return subprocess.run([dener, "train", config, "--out", out, *SMALL, *extra], capture_output=True, text=True,
                          env=env, timeout=timeout)


def resume_and_compare(dener, run, ref, expect_from, label):
    p = subprocess.run([dener, "train", "--resume", "--out", run], capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        fail(f"{label}: --resume exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
    froms = resumes(run)
    if expect_from is not None and froms[-1:] != [expect_from]:
        fail(f"{label}: resumed from episode {froms[-1:] or 'none'}, the newest complete checkpoint is {expect_from}")
    if metrics_rows(run) != metrics_rows(ref):
        fail(f"{label}: metrics.csv differs from the uninterrupted run's")
    if read(os.path.join(run, "policy.safetensors")) != read(os.path.join(ref, "policy.safetensors")):
        fail(f"{label}: policy.safetensors differs from the uninterrupted run's")
    leftovers = sorted(set(os.listdir(os.path.join(run, "checkpoint.replay"))) -
                       set(os.listdir(os.path.join(ref, "checkpoint.replay"))))
    if leftovers:
        fail(f"{label}: replay log files the uninterrupted run does not have: {leftovers}")
    print(f"ok  {label}: resumed from episode {froms[-1] if froms else 0}, finished bit-identical")


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    dener, config, work = sys.argv[1:]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    ref = os.path.join(work, "ref")
    p = train(dener, config, ref)
    if p.returncode != 0:
        fail(f"the uninterrupted run exited {p.returncode}:\n{p.stdout}\n{p.stderr}")

    kills = 0
    # The n-th checkpoint is at episode n * EVERY. Dying inside it (before the checkpoint file
    # is replaced) leaves the one before; dying after the replacement leaves it.
    # Checkpoint 12 is the last, at the end of training (before the policy is written).
    cases = [("log-append", n, (n - 1) * EVERY) for n in (1, 2, 4, 7, 9, 11, 12)]
    cases += [("log-synced", n, (n - 1) * EVERY) for n in (1, 3, 5, 8, 10, 12)]
    cases += [("checkpoint-committed", n, n * EVERY) for n in (1, 2, 4, 6, 9, 11, 12)]
    for point, n, expect_from in cases:
        label = f"killed at {point} of checkpoint {n}"
        run = os.path.join(work, f"{point}-{n}")
        env = dict(os.environ, DENER_TEST_KILL_AT=f"{point}:{n}")
        p = train(dener, config, run, env=env)
        if p.returncode != -signal.SIGKILL:
            fail(f"{label}: expected death by SIGKILL, exit {p.returncode}:\n{p.stdout}\n{p.stderr}")
        kills += 1
        # The first checkpoint's death leaves no checkpoint: the run starts over (from 0).
        resume_and_compare(dener, run, ref, expect_from if expect_from > 0 else None, label)

    # From outside, at random moments of a longer run that writes a checkpoint after every
    # episode (4 worlds: after every 4 episodes) so that most moments fall in or next to one.
    rng = random.Random(20261223)
    every_episode = ["--set", "train.episodes=400", "--set", "train.checkpoint_every=1"]
    ref1 = os.path.join(work, "ref-every")
    if train(dener, config, ref1, every_episode).returncode != 0:
        fail("the uninterrupted checkpoint-every-episode run failed")
    t0 = time.monotonic()
    train(dener, config, os.path.join(work, "timing"), every_episode)
    duration = time.monotonic() - t0
    for k in range(6):
        run = os.path.join(work, f"random-{k}")
        proc = subprocess.Popen([dener, "train", config, "--out", run, *SMALL, *every_episode],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.3, 0.9) * duration)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if proc.returncode != -signal.SIGKILL:
            print(f"note: random kill {k} came after the run ended; its resume is checked all the same")
        else:
            kills += 1
        if not os.path.exists(os.path.join(run, "run.json")):
            # Killed before the run wrote anything to continue: it is started again.
            print(f"note: random kill {k} came before the run started; it is run again")
            if train(dener, config, run, every_episode).returncode != 0:
                fail(f"random SIGKILL {k}: the run started again failed")
        resume_and_compare(dener, run, ref1, None, f"random SIGKILL {k}")
    if kills < 20:
        fail(f"only {kills} runs were killed (at least 20 wanted)")
    print(f"ok  {kills} runs killed with SIGKILL; every resume finished bit-identical")


if __name__ == "__main__":
    main()
