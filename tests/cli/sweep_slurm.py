#!/usr/bin/env python3
"""`dener sweep --executor slurm` on a real Slurm (issue 14): a 2 protocols x 2 seeds sweep as
one array job, and a task requeued mid-run (as preemption does) that resumes its run.

usage: sweep_slurm.py DENER CONFIG SLURM_LOCAL_SH WORKDIR

Uses the cluster of $SLURM_CONF when set (CI starts one with scripts/slurm-local.sh); otherwise
starts its own with that script in WORKDIR and stops it at the end. Without slurm-wlm
installed it skips (exit 77), except under CI=true, where that is a failure.
"""
import json
import os
import shutil
import subprocess
import sys
import time

SKIP = 77
SMALL = {"train.episodes": 200, "train.checkpoint_every": 50, "train.learning_starts": 400, "train.batch_size": 64,
         "train.update_every": 50, "train.hidden": 16, "train.replay_capacity": 5000, "eval.episodes": 5}


def fail(what):
    sys.exit(f"FAIL: {what}")


def expect(cond, what):
    if not cond:
        fail(what)


def run(cmd, rc=0, timeout=600, env=None):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    print(f"$ {' '.join(cmd)} -> {p.returncode}")
    if rc is not None and p.returncode != rc:
        print("--- stdout\n" + p.stdout + "--- stderr\n" + p.stderr)
        fail(f"exit status {p.returncode}, expected {rc}")
    return p


def write_spec(path, base, axes, extra_set=None):
    s = dict(SMALL, **(extra_set or {}))
    lines = [f'base = "{base}"', "[axes]"] + [f'"{k}" = {json.dumps(v)}' for k, v in axes.items()]
    lines += ["[set]"] + [f'"{k}" = {json.dumps(v)}' for k, v in s.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def manifest(out):
    with open(os.path.join(out, "sweep.json")) as f:
        return json.load(f)


def status(out, pt):
    with open(os.path.join(out, "status", os.path.basename(pt["dir"]).split("-")[0] + ".json")) as f:
        return json.load(f)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def dump_logs(out):
    for d in ("logs",):
        p = os.path.join(out, d)
        for name in sorted(os.listdir(p)) if os.path.isdir(p) else []:
            print(f"--- {name}\n" + open(os.path.join(p, name)).read()[-3000:])


def the_sweep(dener, config, work):
    spec, out = os.path.join(work, "grid.toml"), os.path.join(work, "grid")
    write_spec(spec, config, {"world.protocol": ["none", "knn"], "train.seed": [0, 1]})
    p = run([dener, "sweep", spec, "--out", out, "--executor", "slurm", "--dry-run", "--time", "00:10:00",
             "--sbatch=--comment=dener-test"])
    expect("#SBATCH --array=0-3" in p.stdout and "#SBATCH --time=00:10:00" in p.stdout and
           "#SBATCH --comment=dener-test" in p.stdout and "sweep run-one" in p.stdout, p.stdout)
    p = run([dener, "sweep", spec, "--out", out, "--executor", "slurm", "--cpus-per-task", "1", "--wait"], rc=None,
            timeout=900)
    if p.returncode != 0:
        print(p.stdout + p.stderr)
        dump_logs(out)
        fail(f"the slurm sweep exited {p.returncode}")
    expect("4 done, 0 running, 0 failed, 0 interrupted, 0 pending" in p.stdout, p.stdout)
    m = manifest(out)
    jobs = open(os.path.join(out, "slurm", "jobs")).read().split()
    for pt in m["points"]:
        st = status(out, pt)
        expect(st["state"] == "done" and st["slurm_job"].startswith(jobs[0] + "_"), st)
        run_dir = os.path.join(out, pt["dir"])
        with open(os.path.join(run_dir, "metrics.csv")) as f:
            expect(sum(1 for _ in f) == 1 + SMALL["train.episodes"], f"{run_dir}: metrics.csv rows")
        expect(os.path.exists(os.path.join(run_dir, "eval.json")), f"{run_dir}: no eval.json")
    p = run([dener, "sweep", "status", out])
    expect("4 done" in p.stdout and "squeue" in p.stdout, p.stdout)
    p = run([dener, "report", out, "--skip-first", "50", "--no-figures"])
    with open(os.path.join(out, "table.csv")) as f:
        rows = f.read().splitlines()
    expect(len(rows) == 3 and rows[1].startswith("none,2,2,") and rows[2].startswith("knn,2,2,"),
           "table.csv: " + "\n".join(rows))
    p = run([dener, "sweep", spec, "--out", out, "--executor", "slurm"])
    expect("nothing to run" in p.stdout, p.stdout)
    print("ok  a 4-point sweep as one Slurm array job: every run finished")


def requeued(dener, config, work):
    spec, out = os.path.join(work, "requeue.toml"), os.path.join(work, "requeue")
    write_spec(spec, config, {"train.seed": [5]}, {"train.episodes": 1200, "train.checkpoint_every": 20})
    run([dener, "sweep", spec, "--out", out, "--executor", "slurm", "--cpus-per-task", "1"])
    job = open(os.path.join(out, "slurm", "jobs")).read().split()[0]
    # While its job is in the queue, the sweep is not submitted again.
    p = run([dener, "sweep", spec, "--out", out, "--executor", "slurm"], rc=None)
    expect(p.returncode == 0 and "nothing to run" in p.stdout or
           p.returncode == 2 and "still in the queue" in p.stderr, p.stdout + p.stderr)
    pt = manifest(out)["points"][0]
    run_dir = os.path.join(out, pt["dir"])
    deadline = time.monotonic() + 300
    while not os.path.exists(os.path.join(run_dir, "checkpoint.safetensors")):
        if time.monotonic() > deadline:
            dump_logs(out)
            fail("the task wrote no checkpoint in 300 s")
        time.sleep(0.1)
    run(["scontrol", "requeue", f"{job}_0"])  # what preemption with requeue does
    # Slurm holds a requeued job for a while (its begin time moves ahead): once it is pending
    # again, the test lets it go at once.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        state = subprocess.run(["squeue", "-h", "-j", job, "-o", "%T"], capture_output=True, text=True).stdout.strip()
        if state.startswith("PENDING"):
            run(["scontrol", "update", f"JobId={job}_0", "StartTime=now"], rc=None)
            break
        time.sleep(0.1)
    deadline = time.monotonic() + 600
    while status(out, pt)["state"] != "done" or subprocess.run(
            ["squeue", "-h", "-j", job], capture_output=True, text=True).stdout.strip():
        if time.monotonic() > deadline:
            dump_logs(out)
            fail(f"the requeued task did not finish in 600 s: {status(out, pt)}")
        time.sleep(0.5)
    st = status(out, pt)
    expect(st["attempts"] >= 2, f"the task ran once: {st}")
    log = open(os.path.join(out, "logs", os.path.basename(pt["dir"]).split("-")[0] + ".log")).read()
    expect("resuming" in log, "the requeued task did not resume its run:\n" + log[-3000:])
    ref = os.path.join(work, "direct")
    cmd = [dener, "train", config, "--out", ref]
    for o in pt["overrides"]:
        cmd += ["--set", o]
    run(cmd)
    expect(read(os.path.join(ref, "policy.safetensors")) == read(os.path.join(run_dir, "policy.safetensors")),
           "the requeued run's policy differs from an uninterrupted run's")
    print(f"ok  a task requeued mid-run resumed its checkpoint ({st['attempts']} attempts) and finished bit-identical")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    dener, config, slurm_local, work = sys.argv[1:]
    config = os.path.abspath(config)
    if not shutil.which("sbatch") or not shutil.which("slurmctld"):
        msg = "slurm-wlm is not installed (scripts/install-deps.sh installs it)"
        if os.environ.get("CI") == "true":
            fail(msg + ": the Slurm test must run in CI")
        print(f"SKIP: {msg}")
        sys.exit(SKIP)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    own = None
    if not os.environ.get("SLURM_CONF"):
        own = os.path.join(work, "cluster")
        # Its own ports, away from a cluster the developer may run with the script's defaults.
        p = run(["bash", slurm_local, "start", own], timeout=120,
                env=dict(os.environ, DENER_SLURM_PORT=os.environ.get("DENER_SLURM_PORT", "16917")))
        os.environ["SLURM_CONF"] = os.path.join(own, "slurm.conf")
    try:
        run(["sinfo"])
        the_sweep(dener, config, work)
        requeued(dener, config, work)
    finally:
        if own:
            run(["bash", slurm_local, "stop", own], rc=None, timeout=120)


if __name__ == "__main__":
    main()
