#!/usr/bin/env python3
"""`dener sweep` with the local executor (issue 14), driven as a user would.

usage: sweep_cli.py DENER CONFIG WORKDIR PHASE

PHASE is one of:
  spec      bad specs are usage errors (exit 2) that name the file, the key or the point
  run       a 2 protocols x 2 seeds sweep: the manifest, every point's run folder, status and
            config; each point's policy is bit-identical to `dener train` with the same
            overrides; running it again runs nothing; another spec on the same folder is refused
  retry     a point that fails is reported with its log and retried by the next invocation
  interrupt SIGINT stops the sweep (exit 130), the runs keep their checkpoints, the next
            invocation resumes them and they finish bit-identical to uninterrupted runs
"""
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time

SMALL = {"train.episodes": 120, "train.checkpoint_every": 40, "train.learning_starts": 400,
         "train.batch_size": 64, "train.update_every": 50, "train.hidden": 16, "train.replay_capacity": 5000,
         "eval.episodes": 5}


def fail(what):
    sys.exit(f"FAIL: {what}")


def expect(cond, what):
    if not cond:
        fail(what)


def run(cmd, rc=0, timeout=600):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    print(f"$ {' '.join(cmd)} -> {p.returncode}")
    if rc is not None and p.returncode != rc:
        print("--- stdout\n" + p.stdout + "--- stderr\n" + p.stderr)
        fail(f"exit status {p.returncode}, expected {rc}")
    return p


def write_spec(path, base, axes, extra_set=None, extra=""):
    s = dict(SMALL, **(extra_set or {}))
    lines = [f'base = "{base}"', extra, "[axes]"]
    lines += [f'"{k}" = {json.dumps(v)}' for k, v in axes.items()]
    lines += ["[set]"] + [f'"{k}" = {json.dumps(v)}' for k, v in s.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def read(path):
    with open(path, "rb") as f:
        return f.read()


def manifest(out):
    with open(os.path.join(out, "sweep.json")) as f:
        return json.load(f)


def status(out, point):
    number = os.path.basename(point["dir"]).split("-")[0]
    with open(os.path.join(out, "status", number + ".json")) as f:
        return json.load(f)


def direct_train(dener, config, out, overrides):
    cmd = [dener, "train", config, "--out", out]
    for o in overrides:
        cmd += ["--set", o]
    run(cmd)


def mean_std(v):
    m = sum(v) / len(v)
    return m, (math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0)


def check_report(dener, out, skip, groups):
    """dener report: table.csv's groups (all axes but the seed) hold the mean and std over their
    points of what the run folders say, computed here from metrics.csv and eval.json."""
    p = run([dener, "report", out, "--skip-first", str(skip), "--compare", "paper"])
    with open(os.path.join(out, "table.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    expect(len(rows) == len(groups), f"table.csv has {len(rows)} groups, expected {len(groups)}")
    m = manifest(out)
    for row in rows:
        proto = row["world.protocol"]
        expect(int(row["done"]) == groups[proto], row)
        dirs = [os.path.join(out, pt["dir"]) for pt in m["points"] if pt["values"][0].strip('"') == proto]
        evals, trains = [], []
        for d in dirs:
            with open(os.path.join(d, "eval.json")) as f:
                evals.append(json.load(f)["distance"]["ave"]["mean"])
            with open(os.path.join(d, "metrics.csv"), newline="") as f:
                kept = [float(r["dist_mean"]) for r in csv.DictReader(f) if int(r["episode"]) >= skip]
            trains.append(sum(kept) / len(kept))
        for name, values in (("eval_ave", evals), ("train_ave", trains)):
            mean, sd = mean_std(values)
            expect(abs(float(row[name + "_mean"]) - mean) < 1e-5 and abs(float(row[name + "_std"]) - sd) < 1e-5,
                   f"{proto}: {name} {row[name + '_mean']} ± {row[name + '_std']}, expected {mean} ± {sd}")
        expect(row["paper_ave"] == "", f"quick_knn's 3 pursuers must not be matched to the paper's table: {row}")
    with open(os.path.join(out, "report.md")) as f:
        md = f.read()
    expect("| protocol=none | " in md and "| protocol=knn | " in md, md)
    try:
        import matplotlib  # noqa: F401
        have_mpl = True
    except ImportError:
        have_mpl = os.path.exists("/usr/bin/python3") and subprocess.run(
            ["/usr/bin/python3", "-c", "import matplotlib"], capture_output=True).returncode == 0
    if have_mpl:
        png = os.path.join(out, "learning_curves_2m.png")
        expect(os.path.exists(png) and read(png)[:8] == b"\x89PNG\r\n\x1a\n", f"no figure {png}:\n{p.stdout}{p.stderr}")
        expect("learning_curves_2m.png" in md, "report.md does not show the figure")
    print("ok  dener report: the groups' means and stds are the run folders'")


def phase_spec(dener, config, work):
    spec = os.path.join(work, "bad.toml")
    cases = [
        ("", {"world.protocol": ["none"]}, None, r"no 'base'"),
        (config, {"world.protocl": ["none", "knn"]}, None, "unknown key 'world.protocl'"),
        (config, {"world.protocol": ["none", "knm"]}, None, "point 1 \\(protocol=knm\\)"),
        (config, {"train.episodes": [10, 20]}, None, "'train.episodes' is both an axis and in \\[set\\]"),
        (config, {"world.protocol": []}, None, "must be a non-empty array"),
        (config, {"world.protocol": ["knn", "knn"]}, None, "lists \"knn\" twice"),
        (config + ".missing", {"world.protocol": ["none"]}, None, "is not a file"),
    ]
    import re
    for base, axes, extra, pattern in cases:
        write_spec(spec, base, axes, extra)
        if not base:
            with open(spec) as f:
                text = f.read().replace('base = ""\n', "")
            with open(spec, "w") as f:
                f.write(text)
        p = run([dener, "sweep", spec, "--out", os.path.join(work, "never"), "--dry-run"], rc=2)
        expect(re.search(pattern, p.stderr), f"the message {p.stderr!r} does not match {pattern!r}")
        expect(not os.path.exists(os.path.join(work, "never")), "a bad spec made the sweep folder")
    # Grouped axes: tables of keys set together; not mixed with plain values, names unique.
    for body, pattern in [
        ('arena = [{ name = "a", "world.arena_half_size" = 1.0 }, 2.0]', "mixes tables and values"),
        ('arena = [{ name = "a", "world.arena_half_size" = 1.0 }, { name = "a", "world.arena_half_size" = 2.0 }]',
         "lists the name 'a' twice"),
        ('arena = [{ name = "a" }]', "sets no key"),
        ('arena = [{ "world.arena_half_size" = 1.0 }]\n"world.arena_half_size" = [2.0]', "set by two axes"),
        ('arena = [{ "world.arena_half_size" = -1.0 }]', "point 0 \\(arena=0\\)"),
    ]:
        with open(spec, "w") as f:
            f.write(f'base = "{config}"\n[axes]\n{body}\n')
        p = run([dener, "sweep", spec, "--out", os.path.join(work, "never"), "--dry-run"], rc=2)
        expect(re.search(pattern, p.stderr), f"the message {p.stderr!r} does not match {pattern!r}")
    with open(spec, "w") as f:
        f.write(f'base = "{config}"\n[axes]\narena = [{{ name = "small", "world.arena_half_size" = 1.0, '
                f'"world.episode_length" = 25 }}, {{ name = "big", "world.arena_half_size" = 2.0, '
                f'"world.episode_length" = 50 }}]\n"train.seed" = [0, 1]\n')
    p = run([dener, "sweep", spec, "--out", os.path.join(work, "never"), "--dry-run"])
    expect("4 points" in p.stdout and "arena=big seed=1" in p.stdout and "points/003-arena-big_seed-1" in p.stdout
           and "--set world.arena_half_size=2.0 --set world.episode_length=50 --set train.seed=1" in p.stdout, p.stdout)
    with open(spec, "w") as f:
        f.write(f'base = "{config}"\ncolour = "red"\n')
    p = run([dener, "sweep", spec, "--out", os.path.join(work, "never")], rc=2)
    expect("unknown key 'colour'" in p.stderr and "bad.toml" in p.stderr, p.stderr)
    p = run([dener, "sweep", "--out", os.path.join(work, "never")], rc=2)
    expect("a spec is required" in p.stderr, p.stderr)
    print("ok  bad specs are usage errors naming the key or point")


def phase_run(dener, config, work):
    spec, out = os.path.join(work, "grid.toml"), os.path.join(work, "grid")
    # Dotted keys and quoted ones alike; the file's order is the axes'.
    write_spec(spec, config, {"world.protocol": ["none", "knn"], "train.seed": [0, 1]})
    with open(spec) as f:
        text = f.read().replace('"world.protocol" =', "world.protocol =")
    with open(spec, "w") as f:
        f.write(text)
    p = run([dener, "sweep", spec, "--out", out, "--dry-run"])
    expect("4 points" in p.stdout and "protocol=knn seed=1" in p.stdout, p.stdout)
    expect(not os.path.exists(out), "--dry-run made the folder")
    p = run([dener, "sweep", spec, "--out", out, "-j", "2"])
    expect("4 done, 0 running, 0 failed, 0 interrupted, 0 pending" in p.stdout, p.stdout)
    m = manifest(out)
    expect(m["format"] == "dener-sweep" and m["version"] == 1, m)
    expect([a["key"] for a in m["axes"]] == ["world.protocol", "train.seed"], m["axes"])
    names = [pt["name"] for pt in m["points"]]
    expect(names == ["protocol=none seed=0", "protocol=none seed=1", "protocol=knn seed=0", "protocol=knn seed=1"], names)
    for pt in m["points"]:
        run_dir = os.path.join(out, pt["dir"])
        st = status(out, pt)
        expect(st["state"] == "done" and st["exit_code"] == 0 and st["attempts"] == 1, st)
        with open(os.path.join(run_dir, "metrics.csv")) as f:
            expect(sum(1 for _ in f) == 1 + SMALL["train.episodes"], f"{run_dir}: metrics.csv rows")
        expect(os.path.exists(os.path.join(run_dir, "eval.json")), f"{run_dir}: no eval.json")
        with open(os.path.join(run_dir, "config.toml")) as f:
            cfg = f.read()
        proto = pt["values"][0].strip('"')
        expect(f'protocol = "{proto}"' in cfg, f"{run_dir}/config.toml lacks protocol {proto}")
        expect(os.path.getsize(os.path.join(out, "logs", os.path.basename(pt["dir"]).split("-")[0] + ".log")) > 0,
               "empty log")
    # The same training as `dener train` with the same overrides, to the bit.
    ref = os.path.join(work, "direct-knn-1")
    direct_train(dener, config, ref, m["points"][3]["overrides"])
    expect(read(os.path.join(ref, "policy.safetensors")) ==
           read(os.path.join(out, m["points"][3]["dir"], "policy.safetensors")),
           "point 3's policy differs from dener train's with the same --set")
    check_report(dener, out, skip=20, groups={"none": 2, "knn": 2})
    p = run([dener, "sweep", spec, "--out", out])
    expect("nothing to run" in p.stdout and "4 done" in p.stdout, p.stdout)
    p = run([dener, "sweep", "status", out])
    expect(p.stdout.count(" done ") >= 4 and "protocol=knn seed=1" in p.stdout, p.stdout)
    other = os.path.join(work, "other.toml")
    write_spec(other, config, {"world.protocol": ["none", "cr"], "train.seed": [0, 1]})
    p = run([dener, "sweep", other, "--out", out], rc=2)
    expect("holds another sweep" in p.stderr, p.stderr)
    print("ok  a 4-point sweep: manifest, runs, status, bit-identical to dener train, re-run runs nothing")


def phase_retry(dener, config, work):
    spec, out = os.path.join(work, "retry.toml"), os.path.join(work, "retry")
    write_spec(spec, config, {"train.seed": [0, 1, 2]})
    run([dener, "sweep", spec, "--out", out, "--dry-run"])
    # Point 1's run folder cannot be made: a file is in its place.
    m_points = subprocess.run([dener, "sweep", spec, "--out", out, "--dry-run"], capture_output=True, text=True).stdout
    folder = [w.strip("()") for w in m_points.split() if w.startswith("(points/001")][0]
    os.makedirs(os.path.join(out, "points"))
    blocker = os.path.join(out, folder)
    with open(blocker, "w") as f:
        f.write("in the way\n")
    p = run([dener, "sweep", spec, "--out", out, "-j", "1"], rc=1)
    expect("1 point failed" in p.stdout and "logs/001.log" in p.stdout and "not a directory" in p.stdout, p.stdout)
    pt = manifest(out)["points"][1]
    st = status(out, pt)
    expect(st["state"] == "failed" and st["exit_code"] != 0, st)
    p = run([dener, "sweep", "status", out])
    expect("failed" in p.stdout and "logs/001.log" in p.stdout, p.stdout)
    os.remove(blocker)
    p = run([dener, "sweep", spec, "--out", out])
    expect("1 of 3 points to run" in p.stdout and "3 done" in p.stdout, p.stdout)
    st = status(out, pt)
    expect(st["state"] == "done" and st["attempts"] == 2, st)
    print("ok  a failed point is reported with its log and retried")


def phase_interrupt(dener, config, work):
    spec, out = os.path.join(work, "stop.toml"), os.path.join(work, "stop")
    longer = {"train.episodes": 1200, "train.checkpoint_every": 20}
    # Three points, two at a time: the third has not started when the signal comes.
    write_spec(spec, config, {"train.seed": [3, 4, 5]}, longer)
    proc = subprocess.Popen([dener, "sweep", spec, "--out", out, "-j", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    # Wait until both runs have a checkpoint, then interrupt the sweep.
    deadline = time.monotonic() + 120
    runs = []
    while time.monotonic() < deadline:
        if os.path.exists(os.path.join(out, "sweep.json")):
            runs = [os.path.join(out, pt["dir"]) for pt in manifest(out)["points"][:2]]
            if all(os.path.exists(os.path.join(r, "checkpoint.safetensors")) for r in runs):
                break
        time.sleep(0.05)
    else:
        proc.kill()
        fail("the runs wrote no checkpoint in 120 s")
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    print(stdout + stderr)
    if proc.returncode != 130:
        for name in sorted(os.listdir(os.path.join(out, "logs"))):
            print(f"--- {name}\n" + open(os.path.join(out, "logs", name)).read()[-2000:])
    expect(proc.returncode == 130, f"exit {proc.returncode} after SIGINT, expected 130")
    expect("stopping 2 runs" in stderr and "0 done, 0 running, 0 failed, 2 interrupted, 1 pending" in stdout,
           stdout + stderr)
    for pt in manifest(out)["points"][:2]:
        st = status(out, pt)
        expect(st["state"] == "interrupted", f"point {pt['index']}: {st}")
    p = run([dener, "sweep", spec, "--out", out])
    expect("3 of 3 points to run" in p.stdout and "3 done" in p.stdout, p.stdout)
    for pt in manifest(out)["points"][:2]:
        log = open(os.path.join(out, "logs", os.path.basename(pt["dir"]).split("-")[0] + ".log")).read()
        expect("resuming" in log, f"point {pt['index']} did not resume:\n{log[-2000:]}")
        ref = os.path.join(work, f"direct-{pt['index']}")
        direct_train(dener, config, ref, pt["overrides"])
        expect(read(os.path.join(ref, "policy.safetensors")) == read(os.path.join(out, pt["dir"], "policy.safetensors")),
               f"point {pt['index']}: resumed policy differs from an uninterrupted run's")
        expect(status(out, pt)["attempts"] == 2, status(out, pt))
    print("ok  SIGINT stops the sweep; the next invocation resumes its runs to the same bits")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    dener, config, work, phase = sys.argv[1:]
    work = os.path.join(work, phase)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    {"spec": phase_spec, "run": phase_run, "retry": phase_retry, "interrupt": phase_interrupt}[phase](
        dener, os.path.abspath(config), work)


if __name__ == "__main__":
    main()
