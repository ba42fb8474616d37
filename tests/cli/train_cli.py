#!/usr/bin/env python3
"""`dener train` and `dener eval`, driven as a user would.

usage: train_cli.py DENER CONFIG WORKDIR PHASE
  run      a tiny run: exit 0, metrics.csv (40 rows, the columns), run.json, config.toml,
           checkpoint.safetensors, policy.safetensors, eval.json; progress lines on a pipe;
           the "where the time went" block (also after SIGINT, in phase signal)
  resume   --resume to 60 episodes: rows 0..59, and the rows equal an uninterrupted 60-episode
           run's (bit-identical resume; elapsed_seconds aside)
  eval     `dener eval` on the run, on its policy and on its checkpoint: sane, identical numbers
  corrupt  a truncated and a garbage policy file: exit 1 and a message naming the file
  signal   SIGINT after ~2 s: exit 130, a checkpoint at the last logged episode, no eval.json;
           then --resume continues the rows; SIGTERM: exit 143
  eval_signal  SIGINT during the evaluation after training: exit 130 within seconds, the
           message to evaluate the run later, no eval.json
  long_stop  SIGTERM during an episode that takes tens of seconds (big batch and networks, an
           update round per transition): exit 143 within 5 s, the partial episode not saved, the
           checkpoint before it kept; --resume continues from that checkpoint (and stops as fast)
  second_signal  a second SIGINT while the final checkpoint (a few hundred MB of new replay
           rows) is being written: the program dies at once, the previous checkpoint stays whole
           and loads (the interrupted append's bytes past its committed length are ignored), and
           the next session removes any temp file
  restart  a directory interrupted before its first checkpoint (run.json, config.toml, rows, a
           dead writer's temp file, no checkpoint): --resume and a new `dener train --out` both
           start it over, to the rows of a fresh run
  tty      on a terminal the progress is one redrawn bar line
  learns   2,000 episodes of the config (a few seconds): the evaluation distance is clearly
           below the untrained policy's on the same seeds
Phases run, resume and eval share WORKDIR/run (ctest fixtures order them).
"""
import csv
import json
import math
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import time

TERMS = ["bound", "collision", "capture", "distance", "network"]
COLUMNS = (["episode", "env_steps", "update_rounds", "pursuer_reward", "evader_reward"]
           + ["pursuer_" + t for t in TERMS] + ["evader_" + t for t in TERMS]
           + ["dist_min", "dist_mean", "dist_max", "captures", "mean_degree", "reach_share",
              "critic_loss", "actor_loss", "noise_std", "elapsed_seconds"])

# A tiny, fast variant of the config: updates start after 8 episodes.
TINY = ["--set", "train.learning_starts=200", "--set", "train.batch_size=64", "--set", "train.update_every=50",
        "--set", "train.checkpoint_every=16", "--set", "eval.episodes=5"]


def expect(cond, what):
    if not cond:
        sys.exit(f"FAIL: {what}")


def run(dener, args, rc=0, **kw):
    cmd = [dener] + args
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, **kw)
    print(f"$ {' '.join(cmd)} -> {p.returncode} ({time.monotonic() - t0:.2f} s)")
    if p.returncode != rc:
        print("--- stdout\n" + p.stdout + "--- stderr\n" + p.stderr)
        sys.exit(f"FAIL: exit status {p.returncode}, expected {rc}")
    return p


def rows_of(path):
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    expect(r and r[0] == COLUMNS, f"{path}: header {r[0] if r else None}")
    for i, row in enumerate(r[1:]):
        expect(len(row) == len(COLUMNS), f"{path}: row {i} has {len(row)} columns")
        expect(all(math.isfinite(float(v)) for v in row), f"{path}: row {i} has a non-finite value")
    return [dict(zip(COLUMNS, row)) for row in r[1:]]


def check_rows(rows, n, where):
    expect(len(rows) == n, f"{where}: {len(rows)} rows, expected {n}")
    expect([int(r["episode"]) for r in rows] == list(range(n)), f"{where}: episodes are not 0..{n - 1}")
    steps = [int(r["env_steps"]) for r in rows]
    expect(steps == sorted(steps) and steps[0] > 0, f"{where}: env_steps not increasing")
    for r in rows:
        d = (float(r["dist_min"]), float(r["dist_mean"]), float(r["dist_max"]))
        expect(0 <= d[0] <= d[1] + 1e-9 <= d[2] + 2e-9, f"{where}: episode {r['episode']}: min <= mean <= max: {d}")
        expect(0 <= float(r["reach_share"]) <= 1, f"{where}: reach_share {r['reach_share']}")
    expect(int(rows[-1]["update_rounds"]) > 0, f"{where}: no update round ran")


def checkpoint_counters(path):
    """trainer.counters of a checkpoint: (episodes, env_steps, since_update, update_rounds)."""
    with open(path, "rb") as f:
        b = f.read()
    n = struct.unpack("<Q", b[:8])[0]
    h = json.loads(b[8:8 + n])
    t = h["trainer.counters"]
    expect(t["dtype"] == "I64" and t["shape"] == [4], f"{path}: trainer.counters is {t}")
    s, e = t["data_offsets"]
    return struct.unpack("<4q", b[8 + n + s:8 + n + e])


def load_json(path):
    with open(path) as f:
        return json.load(f)


PHASES = ["acting", "environment", "storing", "update rounds", "episode bookkeeping", "metrics logging",
          "checkpoints", "other"]


def check_time_block(out, where):
    """The "where the time went" block after training: a line per phase (and "other"), seconds and
    percent of the session's training time, which add up to it (up to the rounding of each line)."""
    lines = out.splitlines()
    head = [i for i, line in enumerate(lines) if line.startswith("where the time went (")]
    expect(len(head) == 1, f"{where}: no (single) 'where the time went' block in:\n{out}")
    total = float(lines[head[0]].split("(")[1].split()[0])
    rows = {}
    for line in lines[head[0] + 1:head[0] + 1 + len(PHASES)]:
        m = re.match(r"^  (\S.*?) +(\d+\.\d+) s +(\d+\.\d)%$", line)
        expect(m, f"{where}: time line {line!r}")
        rows[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    expect(sorted(rows) == sorted(PHASES), f"{where}: phases {list(rows)}, expected {PHASES}")
    expect(all(sec >= 0 and pct >= 0 for sec, pct in rows.values()), f"{where}: a negative time {rows}")
    expect(abs(sum(sec for sec, _ in rows.values()) - total) <= 0.05 * len(rows) + 0.05,
           f"{where}: the phases do not add up to {total} s: {rows}")
    expect(abs(sum(pct for _, pct in rows.values()) - 100) <= 0.05 * len(rows) + 0.05,
           f"{where}: the percentages do not add up to 100: {rows}")


def check_eval(j, episodes, where):
    expect(j["episodes"] == episodes, f"{where}: episodes {j['episodes']}")
    d = j["distance"]
    mn, av, mx = d["min"]["mean"], d["ave"]["mean"], d["max"]["mean"]
    expect(all(math.isfinite(x) and x >= 0 for x in (mn, av, mx)), f"{where}: distances {d}")
    expect(mn <= av + 1e-12 <= mx + 2e-12, f"{where}: min <= ave <= max: {mn} {av} {mx}")
    expect(0 <= j["capture_rate"] <= 1, f"{where}: capture_rate {j['capture_rate']}")
    for k in ("dist_min", "dist_mean", "dist_max", "captures", "mean_degree", "reach_share"):
        expect(len(j["per_episode"][k]) == episodes, f"{where}: per_episode.{k} has {len(j['per_episode'][k])} values")
    caps = j["per_episode"]["captures"]
    expect(abs(j["capture_rate"] - sum(c > 0 for c in caps) / episodes) < 1e-12, f"{where}: capture_rate vs per-episode")


def phase_run(dener, config, work):
    d = os.path.join(work, "run")
    shutil.rmtree(d, ignore_errors=True)
    p = run(dener, ["train", config] + TINY + ["--set", "train.episodes=40", "--out", d])
    for f in ("config.toml", "run.json", "metrics.csv", "checkpoint.safetensors", "policy.safetensors", "eval.json"):
        expect(os.path.isfile(os.path.join(d, f)), f"{d}/{f} missing")
    check_rows(rows_of(os.path.join(d, "metrics.csv")), 40, "metrics.csv")
    expect("train: episode 40/40" in p.stderr, "no plain progress line on a pipe")
    check_time_block(p.stdout, "train")
    expect("Min" in p.stdout and "Ave" in p.stdout and "Max" in p.stdout and "capture rate" in p.stdout,
           "no evaluation table on stdout")
    r = load_json(os.path.join(d, "run.json"))
    expect(r["config"]["train"]["episodes"] == 40 and r["config"]["train"]["batch_size"] == 64,
           f"run.json train config {r['config']['train']}")
    expect(r["config"]["world"]["protocol"] == "knn", "run.json world config")
    expect(r["config"]["eval"] == {"episodes": 5, "seed": 12345}, f"run.json eval {r['config']['eval']}")
    expect(r["dener_version"] and isinstance(r["abi_version"], int), "run.json versions")
    for k in ("hostname", "nproc"):
        expect(k in r["machine"], f"run.json machine.{k}")
    expect(r["seed"]["train"] == 0 and "start_time" in r, "run.json seed, start_time")
    expect(checkpoint_counters(os.path.join(d, "checkpoint.safetensors"))[0] == 40, "checkpoint episodes")
    check_eval(load_json(os.path.join(d, "eval.json")), 5, "eval.json")
    # config.toml is the effective config: it has the --set values and runs as it is.
    with open(os.path.join(d, "config.toml")) as f:
        text = f.read()
    expect("batch_size = 64" in text and "episodes = 40" in text, "config.toml lacks the --set values")
    run(dener, ["sim", os.path.join(d, "config.toml"), "--episodes", "1"])
    # A second run into the same directory is refused.
    p = run(dener, ["train", config, "--out", d], rc=2)
    expect("already holds a run" in p.stderr, "no message for an existing run directory")


def phase_resume(dener, config, work):
    d = os.path.join(work, "run")
    expect(os.path.isfile(os.path.join(d, "checkpoint.safetensors")), "the run phase did not leave a run")
    # A world or trainer key cannot change on resume; the message names it.
    p = run(dener, ["train", "--resume", "--out", d, "--set", "train.batch_size=32"], rc=2)
    expect("train.batch_size = 32" in p.stderr, f"resume with a changed key: {p.stderr}")
    # Rows past the checkpoint (as after a crash between checkpoints) and a torn last row are cut.
    with open(os.path.join(d, "metrics.csv"), "a") as f:
        f.write(",".join(["40"] + ["0"] * (len(COLUMNS) - 1)) + "\n")
        f.write("41,1000,3,0.5")
    run(dener, ["train", "--resume", "--out", d, "--episodes", "60"])
    rows = rows_of(os.path.join(d, "metrics.csv"))
    check_rows(rows, 60, "metrics.csv after resume")
    expect(checkpoint_counters(os.path.join(d, "checkpoint.safetensors"))[0] == 60, "checkpoint episodes after resume")
    r = load_json(os.path.join(d, "run.json"))
    expect(len(r["resumes"]) == 1 and r["resumes"][0]["from_episode"] == 40, f"run.json resumes {r.get('resumes')}")
    expect(r["config"]["train"]["episodes"] == 60, "run.json episodes after resume")
    # The same 60 episodes in one go: identical rows (the checkpoint holds the replay buffer).
    d2 = os.path.join(work, "straight")
    shutil.rmtree(d2, ignore_errors=True)
    run(dener, ["train", config] + TINY + ["--set", "train.episodes=60", "--set", "eval.episodes=0", "--out", d2])
    straight = rows_of(os.path.join(d2, "metrics.csv"))
    for a, b in zip(rows, straight):
        a = {k: v for k, v in a.items() if k != "elapsed_seconds"}
        b = {k: v for k, v in b.items() if k != "elapsed_seconds"}
        expect(a == b, f"resumed and uninterrupted runs differ at episode {a['episode']}:\n{a}\n{b}")
    expect(not os.path.exists(os.path.join(d2, "eval.json")), "eval.episodes = 0 still evaluated")
    # Resuming a finished run trains nothing and succeeds.
    p = run(dener, ["train", "--resume", "--out", d, "--set", "eval.episodes=1"])
    expect("nothing to train" in p.stderr, "no note for a finished run")
    expect("where the time went" not in p.stdout, "a time profile of a session that trained nothing")
    check_rows(rows_of(os.path.join(d, "metrics.csv")), 60, "metrics.csv after a no-op resume")


def phase_eval(dener, config, work):
    d = os.path.join(work, "run")
    outs = {}
    for target in (d, os.path.join(d, "policy.safetensors"), os.path.join(d, "checkpoint.safetensors")):
        out = os.path.join(work, f"eval_{len(outs)}.json")
        p = run(dener, ["eval", target, "--episodes", "5", "--seed", "7", "--json", out])
        expect("Min" in p.stdout and "Ave" in p.stdout and "Max" in p.stdout and "capture rate" in p.stdout,
               "no table")
        j = load_json(out)
        check_eval(j, 5, out)
        expect(j["seed"] == 7, f"{out}: seed {j['seed']}")
        outs[target] = j
    a, b, c = outs.values()
    expect(a["distance"] == b["distance"] == c["distance"], "policy and checkpoint evaluate differently")
    # Defaults come from the run's [eval] table (episodes 5 after the resume phase's --set: 1).
    p = run(dener, ["eval", d, "--json", "-"])
    j = json.loads(p.stdout)
    expect(j["seed"] == 12345, f"default seed {j['seed']}")
    # Another seed gives other episodes; the same seed the same ones.
    p1 = json.loads(run(dener, ["eval", d, "--episodes", "3", "--seed", "8", "--json", "-"]).stdout)
    p2 = json.loads(run(dener, ["eval", d, "--episodes", "3", "--seed", "8", "--json", "-"]).stdout)
    expect(p1["per_episode"] == p2["per_episode"], "the same seed gave different episodes")
    expect(p1["per_episode"]["dist_mean"][0] == a["per_episode"]["dist_mean"][1], "episode k is not seed + k")
    run(dener, ["eval", d, "--episodes", "0"], rc=2)


def phase_corrupt(dener, config, work):
    d = os.path.join(work, "corrupt")
    shutil.rmtree(d, ignore_errors=True)
    run(dener, ["train", config] + TINY + ["--set", "train.episodes=8", "--set", "eval.episodes=0", "--out", d])
    pol = os.path.join(d, "policy.safetensors")
    size = os.path.getsize(pol)
    with open(pol, "r+b") as f:
        f.truncate(size // 2)
    p = run(dener, ["eval", d, "--episodes", "2"], rc=1)
    expect("cannot load the policy" in p.stderr and "policy.safetensors" in p.stderr, f"message: {p.stderr}")
    expect(p.stderr.count("\n") <= 2, "a clear one-line message expected")
    garbage = os.path.join(d, "garbage.safetensors")
    with open(garbage, "wb") as f:
        f.write(b"\xff" * 64)
    p = run(dener, ["eval", garbage], rc=1)
    expect("cannot load the policy" in p.stderr and "garbage.safetensors" in p.stderr, f"message: {p.stderr}")
    p = run(dener, ["eval", os.path.join(d, "no_such.safetensors")], rc=1)
    expect("no_such.safetensors" in p.stderr, f"message: {p.stderr}")
    # A truncated checkpoint cannot be resumed either.
    ck = os.path.join(d, "checkpoint.safetensors")
    with open(ck, "r+b") as f:
        f.truncate(os.path.getsize(ck) - 10)
    p = run(dener, ["train", "--resume", "--out", d], rc=1)
    expect("cannot resume" in p.stderr, f"message: {p.stderr}")


def interrupt(dener, config, d, sig):
    shutil.rmtree(d, ignore_errors=True)
    cmd = [dener, "train", config] + TINY + ["--set", "train.episodes=1000000", "--set", "train.checkpoint_every=100000",
                                            "--out", d]
    print("$", " ".join(cmd), "&")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until training is under way (rows past learning_starts), but at least ~2 s.
    t0 = time.monotonic()
    csv_path = os.path.join(d, "metrics.csv")
    while time.monotonic() - t0 < 30:
        time.sleep(0.2)
        if proc.poll() is not None:
            break
        if time.monotonic() - t0 >= 2 and os.path.exists(csv_path) and os.path.getsize(csv_path) > 20000:
            break
    if proc.poll() is not None:
        sys.exit(f"FAIL: training ended before the signal: {proc.communicate()}")
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    print(f"  {signal.Signals(sig).name} after {time.monotonic() - t0:.1f} s -> {proc.returncode}\n{err[-600:]}")
    return proc.returncode, out, err


def phase_signal(dener, config, work):
    d = os.path.join(work, "sigint")
    rc, out, err = interrupt(dener, config, d, signal.SIGINT)
    expect(rc == 130, f"exit status {rc} after SIGINT, expected 130")
    expect("interrupted by SIGINT" in err and "--resume" in err, "no message on how to continue")
    check_time_block(out, "train after SIGINT")
    expect(os.path.isfile(os.path.join(d, "policy.safetensors")), "no policy after SIGINT")
    expect(not os.path.exists(os.path.join(d, "eval.json")), "evaluated after SIGINT")
    rows = rows_of(os.path.join(d, "metrics.csv"))
    n = len(rows)
    expect(n > 8, f"only {n} episodes before SIGINT")
    check_rows(rows, n, "metrics.csv after SIGINT")
    ep = checkpoint_counters(os.path.join(d, "checkpoint.safetensors"))[0]
    expect(ep == n, f"the checkpoint is at episode {ep}, metrics.csv has {n} rows")
    run(dener, ["train", "--resume", "--out", d, "--episodes", str(n + 12)])
    check_rows(rows_of(os.path.join(d, "metrics.csv")), n + 12, "metrics.csv after resuming the interrupted run")
    expect(os.path.isfile(os.path.join(d, "eval.json")), "no eval.json after the resumed run finished")

    rc, out, err = interrupt(dener, config, os.path.join(work, "sigterm"), signal.SIGTERM)
    expect(rc == 143, f"exit status {rc} after SIGTERM, expected 143")
    n = len(rows_of(os.path.join(work, "sigterm", "metrics.csv")))
    ep = checkpoint_counters(os.path.join(work, "sigterm", "checkpoint.safetensors"))[0]
    expect(ep == n, f"the checkpoint is at episode {ep}, metrics.csv has {n} rows")


def phase_eval_signal(dener, config, work):
    # SIGINT during the evaluation after training (the library's dener_policy_evaluate, whose
    # callback polls the CLI's interrupt flag): exit 130, the run complete, no eval.json.
    d = os.path.join(work, "eval_sigint")
    shutil.rmtree(d, ignore_errors=True)
    cmd = [dener, "train", config] + TINY + ["--set", "train.episodes=8", "--set", "eval.episodes=2000000",
                                            "--out", d]
    print("$", " ".join(cmd), "&")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()  # "dener train: ...", printed once training is done
    expect(line.startswith("dener train:"), f"unexpected first line {line!r}")
    time.sleep(0.5)
    expect(proc.poll() is None, "2,000,000 evaluation episodes ended within 0.5 s")
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    print(f"  SIGINT during the evaluation -> {proc.returncode} after {time.monotonic() - t0:.2f} s\n{err[-400:]}")
    expect(proc.returncode == 130, f"exit status {proc.returncode}, expected 130")
    expect("evaluation interrupted; the run is complete, evaluate it with: dener eval" in err, "no message")
    expect(time.monotonic() - t0 < 5, "the evaluation did not stop at the next episode")
    expect(os.path.isfile(os.path.join(d, "policy.safetensors")), "no policy")
    expect(not os.path.exists(os.path.join(d, "eval.json")), "eval.json after an interrupted evaluation")


# Episodes 0..3 (4 worlds of 60 steps) store the 240 transitions learning needs and take about
# 1.5 s; from then on every transition is an update round of 4096 rows through 2 x 128 units for
# 4 agents (0.1 - 0.2 s each, 240 rounds per episode): episodes 4..7 took 37 s on this
# machine's 2 cores, so an exit within 5 s of the signal shows that the stop landed inside the
# episode, between update rounds, not at its end; the 5 s leave room for a loaded machine.
LONG = ["--set", "world.episode_length=60", "--set", "train.n_worlds=4", "--set", "train.learning_starts=240",
        "--set", "train.update_every=1", "--set", "train.batch_size=4096", "--set", "train.hidden=128",
        "--set", "train.checkpoint_every=4", "--set", "train.replay_capacity=5000", "--set", "train.episodes=40",
        "--set", "eval.episodes=0"]


def signal_long_episode(dener, cmd, d, wait_for):
    """Starts cmd, waits until wait_for() and 1.5 s more (inside the long episode), sends SIGTERM;
    returns (rc, stderr, seconds from the signal to the exit)."""
    print("$", " ".join(cmd), "&")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not wait_for() and time.monotonic() - t0 < 60 and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(1.5)
    if proc.poll() is not None:
        sys.exit(f"FAIL: training ended before the signal: {proc.communicate()}")
    t1 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        sys.exit("FAIL: no exit within 120 s of SIGTERM")
    took = time.monotonic() - t1
    print(f"  SIGTERM -> {proc.returncode} after {took:.2f} s\n{err[-800:]}")
    return proc.returncode, err, took


def phase_long_stop(dener, config, work):
    d = os.path.join(work, "long_stop")
    shutil.rmtree(d, ignore_errors=True)
    ckpt = os.path.join(d, "checkpoint.safetensors")
    rc, err, took = signal_long_episode(dener, [dener, "train", config] + LONG + ["--out", d],
                                        d, lambda: os.path.exists(ckpt))
    expect(rc == 143, f"exit status {rc} after SIGTERM, expected 143")
    expect(took < 5, f"exit {took:.1f} s after SIGTERM: the stop waited for the episode's end")
    expect("during episode 4: the partial episode is not saved" in err and "--resume" in err,
           "no message on the stop mid-episode")
    expect(checkpoint_counters(ckpt)[0] == 4, "the checkpoint before the long episode is not the one kept")
    check_rows(rows_of(os.path.join(d, "metrics.csv")), 4, "metrics.csv after SIGTERM mid-episode")
    expect(not os.path.exists(os.path.join(d, "policy.safetensors")), "a policy of the partial episode")
    # --resume continues from episode 4: into the same long episode, which stops as fast.
    header = os.path.join(d, "run.json")
    before = os.path.getmtime(header)
    rc, err, took = signal_long_episode(dener, [dener, "train", "--resume", "--out", d], d,
                                        lambda: os.path.getmtime(header) != before)
    expect("episodes 4 -> 40" in err, "the resumed run does not start from the checkpoint's episode 4")
    expect(rc == 143 and took < 5, f"resumed run: exit {rc} {took:.1f} s after SIGTERM")
    r = load_json(header)
    expect([s["from_episode"] for s in r["resumes"]] == [4], f"run.json resumes {r['resumes']}")
    expect(checkpoint_counters(ckpt)[0] == 4, "the checkpoint changed")


def phase_second_signal(dener, config, work):
    d = os.path.join(work, "second_signal")
    shutil.rmtree(d, ignore_errors=True)
    ckpt = os.path.join(d, "checkpoint.safetensors")
    # 256 worlds, no update round: 6,400 transitions per 256 episodes, whose end is always near
    # (tens of ms), so the stop is at an episode's end and writes the final checkpoint. A first
    # session leaves the checkpoint of episode 4096; the second writes no checkpoint until the
    # final one (checkpoint_every = 0), which begins by appending the second's transitions
    # (hundreds of MB after a second) to the replay log's newest segment, then replaces
    # checkpoint.safetensors through a temp file. The second signal is sent once either is seen
    # (two signals sent while the process sits in an fsync would merge into one).
    big = ["--set", "train.n_worlds=256", "--set", "train.learning_starts=2000000",
           "--set", "train.replay_capacity=2000000", "--set", "eval.episodes=0"]
    run(dener, ["train", config] + big + ["--set", "train.episodes=4096", "--set", "train.checkpoint_every=0",
                                          "--out", d])
    log_dir = os.path.join(d, "checkpoint.replay")

    def segment_sizes():
        return {f: os.path.getsize(os.path.join(log_dir, f)) for f in os.listdir(log_dir)}

    committed = segment_sizes()
    expect(committed, "the first session's checkpoint has no replay log")
    cmd = [dener, "train", "--resume", "--out", d, "--episodes", "1000000"]
    print("$", " ".join(cmd), "&")
    run_json = os.path.join(d, "run.json")
    before = os.path.getmtime(run_json)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Training has begun once the session rewrote run.json (loading the checkpoint comes before,
    # and a signal then ends the program at once: nothing is written yet).
    t0 = time.monotonic()
    while os.path.getmtime(run_json) == before and proc.poll() is None and time.monotonic() - t0 < 60:
        time.sleep(0.01)
    time.sleep(1.0)
    expect(proc.poll() is None, "training ended before the signal")
    expect(not any(f.startswith("checkpoint.safetensors.tmp.") for f in os.listdir(d)), "a checkpoint before the stop")
    expect(segment_sizes() == committed, "the replay log was written before the stop")
    proc.send_signal(signal.SIGINT)
    seen = None
    t1 = time.monotonic()
    while seen is None and proc.poll() is None and time.monotonic() - t1 < 60:
        temp = next((f for f in os.listdir(d) if f.startswith("checkpoint.safetensors.tmp.")), None)
        grown = [f for f, n in segment_sizes().items() if n > committed.get(f, 0)]
        seen = (f"temp file {temp}" if temp else None) or (f"replay segment {grown[0]} growing" if grown else None)
        time.sleep(0.002)
    if seen is None:
        _, err = proc.communicate(timeout=60)
        sys.exit(f"FAIL: no final checkpoint write was seen (exit {proc.returncode}): {err[-400:]}")
    t2 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    took = time.monotonic() - t2
    print(f"  second SIGINT during the final save ({seen}) -> {proc.returncode} after {took:.2f} s")
    expect(proc.returncode == -signal.SIGINT, f"exit {proc.returncode}: not ended by the second SIGINT")
    expect(took < 2, f"{took:.1f} s after the second SIGINT")
    expect(checkpoint_counters(ckpt)[0] == 4096, "the previous checkpoint was replaced")
    # The previous checkpoint loads, and the next session removes the dead writer's temp file.
    p = run(dener, ["train", "--resume", "--out", d, "--episodes", "4096"])
    expect("nothing to train" in p.stderr, "the run is not at the previous checkpoint's episode 4096")
    expect(not any(".tmp." in f for f in os.listdir(d)), f"a temp file stays: {os.listdir(d)}")
    shutil.rmtree(d, ignore_errors=True)


def dead_pid():
    for pid in range(4194000, 300000, -1):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return pid
        except PermissionError:
            pass
    sys.exit("FAIL: no free pid")


def interrupted_before_first_checkpoint(dener, config, d):
    """What a kill -9 or a full disk during the first checkpoint leaves."""
    shutil.rmtree(d, ignore_errors=True)
    run(dener, ["train", config] + TINY + ["--set", "train.episodes=12", "--set", "eval.episodes=0", "--out", d])
    for f in ("checkpoint.safetensors", "policy.safetensors"):
        os.remove(os.path.join(d, f))
    with open(os.path.join(d, f"checkpoint.safetensors.tmp.{dead_pid()}.0"), "wb") as f:
        f.write(b"torn")
    expect(len(rows_of(os.path.join(d, "metrics.csv"))) == 12, "rows of the interrupted run")


def rows_without_time(path):
    return [{k: v for k, v in r.items() if k != "elapsed_seconds"} for r in rows_of(path)]


def phase_restart(dener, config, work):
    ref = os.path.join(work, "restart_ref")
    shutil.rmtree(ref, ignore_errors=True)
    args = TINY + ["--set", "train.episodes=24", "--set", "eval.episodes=0"]
    run(dener, ["train", config] + args + ["--out", ref])
    fresh = rows_without_time(os.path.join(ref, "metrics.csv"))
    d = os.path.join(work, "restart")
    # --resume: from episode 0 with the recorded config (run.json, config.toml).
    interrupted_before_first_checkpoint(dener, config, d)
    p = run(dener, ["train", "--resume", "--out", d, "--episodes", "24"])
    expect("has no checkpoint" in p.stderr and "starting it over from episode 0" in p.stderr, "no message on stderr")
    expect(rows_without_time(os.path.join(d, "metrics.csv")) == fresh, "the restarted run differs from a fresh one")
    expect(checkpoint_counters(os.path.join(d, "checkpoint.safetensors"))[0] == 24, "checkpoint episodes")
    expect(not any(".tmp." in f for f in os.listdir(d)), f"a temp file stays: {os.listdir(d)}")
    r = load_json(os.path.join(d, "run.json"))
    expect([s["from_episode"] for s in r["resumes"]] == [0], f"run.json resumes {r['resumes']}")
    # A new run into it: accepted, the old run.json kept inside the new one.
    interrupted_before_first_checkpoint(dener, config, d)
    p = run(dener, ["train", config] + args + ["--out", d])
    expect("stopped before its first checkpoint" in p.stderr, "no message on stderr")
    expect(rows_without_time(os.path.join(d, "metrics.csv")) == fresh, "the new run differs from a fresh one")
    r = load_json(os.path.join(d, "run.json"))
    expect(r["resumes"] == [] and r["restarted_from"]["config"]["train"]["episodes"] == 12,
           "run.json does not keep the restarted run's record")
    # With its checkpoint, the directory is a run again: a new run is refused.
    p = run(dener, ["train", config, "--out", d], rc=2)
    expect("already holds a run" in p.stderr, "a run with a checkpoint was replaced")


def phase_tty(dener, config, work):
    import pty
    d = os.path.join(work, "tty")
    shutil.rmtree(d, ignore_errors=True)
    master, slave = pty.openpty()
    cmd = [dener, "train", config] + TINY + ["--set", "train.episodes=200", "--set", "eval.episodes=1", "--out", d]
    print("$", " ".join(cmd), "2>pty")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    data = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    os.close(master)
    rc = proc.wait(timeout=60)
    text = data.decode(errors="replace")
    print(text[-400:].replace("\r", "\\r"))
    expect(rc == 0, f"exit status {rc}")
    expect("\r[####################] 200/200 ep" in text, "no full progress bar")
    expect("ep/s" in text and "ETA" in text and "R_p" in text and "dist" in text, "progress bar fields")
    expect("train: episode" not in text, "plain lines on a terminal")


def phase_learns(dener, config, work):
    means = {}
    for name, episodes in (("untrained", 4), ("trained", 2000)):
        d = os.path.join(work, "learns_" + name)
        shutil.rmtree(d, ignore_errors=True)
        run(dener, ["train", config, "--set", f"train.episodes={episodes}", "--set", "train.noise_decay_episodes=2000",
                    "--set", "train.checkpoint_every=0", "--set", "eval.episodes=50", "--out", d])
        j = load_json(os.path.join(d, "eval.json"))
        check_eval(j, 50, name)
        means[name] = j["distance"]["ave"]["mean"]
        if name == "untrained":
            rounds = int(rows_of(os.path.join(d, "metrics.csv"))[-1]["update_rounds"])
            expect(rounds == 0, f"the untrained run made {rounds} update rounds")
    print(f"  mean distance to the evader: untrained {means['untrained']:.4f} m, trained {means['trained']:.4f} m")
    expect(means["trained"] < 0.8 * means["untrained"],
           f"no learning: trained {means['trained']:.4f} m vs untrained {means['untrained']:.4f} m")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    dener, config, work, phase = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    {"run": phase_run, "resume": phase_resume, "eval": phase_eval, "corrupt": phase_corrupt,
     "signal": phase_signal, "eval_signal": phase_eval_signal, "tty": phase_tty,
     "long_stop": phase_long_stop, "restart": phase_restart, "second_signal": phase_second_signal,
     "learns": phase_learns}[phase](dener, config, work)
    print("OK")


if __name__ == "__main__":
    main()
