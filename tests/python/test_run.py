"""dener.Run: a run directory from Python (dener_run_*): the files it writes, a run stopped by
its callback and continued with Run.open equal to one trained in one go, the callback's
exceptions and Ctrl-C, evaluation and eval.json, and the errors the library reports."""
import csv
import dataclasses
import json
import os
import shutil
import signal

import pytest

import dener

WORLD = dict(n_pursuers=2, n_obstacles=1, episode_length=10, seed=5)
TRAINER = dict(hidden=16, batch_size=32, learning_starts=40, replay_capacity=1000, update_every=10, n_worlds=2,
               n_threads=1, seed=9)
RUN = dict(episodes=12, checkpoint_every=4, eval_episodes=3, eval_seed=5)


def new_run(path, **run):
    return dener.Run.create(path, dener.WorldConfig(**WORLD), TRAINER, {**RUN, **run}, note={"by": "pytest"})


def rows(path):
    with open(os.path.join(path, "metrics.csv"), newline="") as f:
        r = list(csv.reader(f))
    return r[0], [row[:-1] for row in r[1:]]  # elapsed_seconds aside


def read(path, name):
    with open(os.path.join(path, name), "rb") as f:
        return f.read()


def test_the_run_config_comes_from_the_reflection():
    c = dener.RunConfig()
    assert (c.episodes, c.checkpoint_every, c.eval_episodes, c.eval_seed) == (60000, 1000, 100, 12345)
    assert [f["name"] for f in dener.RunConfig.describe()] == ["episodes", "checkpoint_every", "eval_episodes",
                                                               "eval_seed"]
    with pytest.raises(dener.InvalidArgument, match="episodes = 0"):
        dener.RunConfig(episodes=0).validate()


def test_create_train_evaluate(tmp_path):
    d = str(tmp_path / "run")
    with new_run(d) as run:
        assert run.info().checkpoint_episode == -1 and run.info().dir == d
        seen = []
        info = run.train(callback=seen.append)
        assert [m.episode for m in seen] == list(range(12))
        assert info.episodes == 12 and info.checkpoint_episode == 12 and not info.stopped
        # Where the time went: the mirrored fields reach Python (structural facts only).
        times = [getattr(info, f) for f in dener.RunInfo._fields if f.startswith("time_")]
        assert len(times) == 7 and min(times) >= 0 and info.time_update_seconds > 0
        assert sum(times) <= info.elapsed_seconds + 1e-9
        with open(os.path.join(d, "metrics.csv")) as f:
            last = list(csv.reader(f))[-1]
        assert seen[-1].elapsed_seconds == pytest.approx(float(last[-1]), rel=1e-6)  # the run's time
        w, t = run.get_config()
        assert w.n_pursuers == 2 and t.batch_size == 32 and run.config.episodes == 12
        assert run.progress().episodes == 12
        report = run.evaluate()
        assert report.episodes == 3 and report.seed == 5
    for f in ("config.toml", "run.json", "metrics.csv", "checkpoint.safetensors", "policy.safetensors", "eval.json"):
        assert os.path.isfile(os.path.join(d, f)), f
    r = json.loads(read(d, "run.json"))
    assert r["by"] == "pytest" and r["config"]["eval"] == {"episodes": 3, "seed": 5} and r["resumes"] == []
    # eval.json is the report of the same evaluation of the policy (timings aside).
    e = json.loads(read(d, "eval.json"))
    direct = dener.Policy(os.path.join(d, "policy.safetensors")).evaluate(episodes=3, seed=5, per_episode=True)
    assert e["distance"]["ave"]["mean"] == direct.dist_mean_mean
    assert e["per_episode"]["dist_mean"] == list(direct.per_episode["dist_mean"])
    text = dener.report_json(e["policy"], e["world"], dataclasses.replace(direct, seconds=e["seconds"]),
                             direct.per_episode)
    assert text == read(d, "eval.json").decode()


def test_a_stopped_and_continued_run_equals_a_straight_one(tmp_path):
    straight, stopped = str(tmp_path / "straight"), str(tmp_path / "stopped")
    with new_run(straight) as run:
        run.train()
    with new_run(stopped) as run:
        info = run.train(callback=lambda m: m.episode == 5)
        assert info.stopped and info.episodes == 6 and info.checkpoint_episode == 6
    with dener.Run.open(stopped, note={"session": 2}) as run:  # the run config run.json records
        assert run.info().start_episode == 6 and run.config.episodes == 12
        run.train()
    for f in ("checkpoint.safetensors", "policy.safetensors"):
        assert read(stopped, f) == read(straight, f), f
    assert rows(stopped) == rows(straight)
    assert json.loads(read(stopped, "run.json"))["resumes"][0]["session"] == 2


def interrupted_before_first_checkpoint(d):
    """What a kill -9 or a full disk during the first checkpoint leaves: run.json, config.toml,
    metrics.csv rows and the dead writer's temp file (pid 2147483647 is past any pid_max)."""
    shutil.rmtree(d, ignore_errors=True)
    with new_run(d) as run:
        run.train(callback=lambda m: m.episode == 3)
    for f in ("checkpoint.safetensors", "policy.safetensors"):
        os.remove(os.path.join(d, f))
    with open(os.path.join(d, "checkpoint.safetensors.tmp.2147483647.0"), "wb") as f:
        f.write(b"torn")


def test_a_run_interrupted_before_its_first_checkpoint_restarts_by_open_or_create(tmp_path):
    straight, d = str(tmp_path / "straight"), str(tmp_path / "run")
    with new_run(straight) as run:
        run.train()
    interrupted_before_first_checkpoint(d)
    with dener.Run.open(d) as run:  # from episode 0, with the configs run.json records
        assert run.info().start_episode == 0 and run.info().checkpoint_episode == -1
        run.train()
    for f in ("checkpoint.safetensors", "policy.safetensors"):
        assert read(d, f) == read(straight, f), f
    assert rows(d) == rows(straight)
    assert not any(".tmp." in f for f in os.listdir(d))
    assert [r["from_episode"] for r in json.loads(read(d, "run.json"))["resumes"]] == [0]
    interrupted_before_first_checkpoint(d)
    with new_run(d) as run:  # a new run there
        run.train()
    assert rows(d) == rows(straight)
    assert json.loads(read(d, "run.json"))["restarted_from"]["by"] == "pytest"


# Episodes 0..3 (4 worlds of 25 steps) fill the 100 transitions learning needs; then every
# transition is an update round of 4096 rows through 2 x 256 units: episodes 4..7 take about
# 30 s on 2 cores, so KeyboardInterrupt within 5 s of SIGINT means the stop came mid-episode.
LONG_RUN_CHILD = r"""
import sys, dener
run = dener.Run.create(sys.argv[1], dener.WorldConfig(n_pursuers=2, n_obstacles=1, episode_length=25),
                       dict(hidden=256, batch_size=4096, replay_capacity=5000, learning_starts=100, update_every=1,
                            n_worlds=4, n_threads=1), dict(episodes=40, checkpoint_every=4, eval_episodes=0))
def cb(m):
    if m.episode == 3:
        print("training", flush=True)
try:
    run.train(callback=cb)
except KeyboardInterrupt:
    i = run.info()
    print("interrupted", i.episodes, i.checkpoint_episode, int(i.stopped), flush=True)
    raise
"""


def test_ctrl_c_during_a_long_episode_stops_within_seconds_and_open_continues(tmp_path):
    import subprocess
    import sys
    import time
    d = str(tmp_path / "long")
    child = subprocess.Popen([sys.executable, "-c", LONG_RUN_CHILD, d], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        line = child.stdout.readline()
        if line.strip() != "training":
            child.kill()
            pytest.fail("the child did not start training: %r %s" % (line, child.communicate()[1]))
        time.sleep(1.5)
        t0 = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
        took = time.monotonic() - t0
    finally:
        child.kill()
    assert child.returncode == -signal.SIGINT and "KeyboardInterrupt" in err, err
    assert took < 5, "KeyboardInterrupt %.1f s after SIGINT" % took
    assert [ln for ln in out.splitlines() if ln.startswith("interrupted")] == ["interrupted 4 4 1"], out
    assert not os.path.exists(os.path.join(d, "policy.safetensors"))  # nothing of the partial episode
    with dener.Run.open(d) as run:
        assert run.info().start_episode == 4


def test_open_with_more_episodes_and_a_torn_row(tmp_path):
    d = str(tmp_path / "run")
    with new_run(d, episodes=8) as run:
        run.train()
    with open(os.path.join(d, "metrics.csv"), "a") as f:
        f.write("8,1000,3,0.5")
    with dener.Run.open(d, episodes=12) as run:
        assert run.info().metrics_rows == 8
        run.train()
        assert run.info().episodes == 12
    header, body = rows(d)
    assert [int(r[0]) for r in body] == list(range(12))


def test_callback_exceptions_and_ctrl_c_stop_and_keep_the_checkpoint(tmp_path):
    d = str(tmp_path / "run")
    with new_run(d, episodes=1000, checkpoint_every=0) as run:
        def boom(m):
            if m.episode == 3:
                raise ValueError("stop here")
        with pytest.raises(ValueError, match="stop here"):
            run.train(callback=boom)
        assert run.info().checkpoint_episode == 4 and run.info().metrics_rows == 4

        def ctrl_c(m):
            if m.episode == 7:
                os.kill(os.getpid(), signal.SIGINT)
        with pytest.raises(KeyboardInterrupt):
            run.train(callback=ctrl_c)
        # The signal is seen at the next episode at the latest: the step after it ends the run.
        info = run.info()
        assert info.stopped and 8 <= info.episodes <= 10
        assert info.checkpoint_episode == info.episodes == info.metrics_rows
        assert os.path.isfile(os.path.join(d, "policy.safetensors"))


def test_errors_name_the_argument(tmp_path):
    d = str(tmp_path / "run")
    with pytest.raises(dener.InvalidArgument, match="n_pursuers"):
        dener.Run.create(d, dict(n_pursuers=0), TRAINER, RUN)
    assert not os.path.exists(d)
    with pytest.raises(dener.InvalidArgument, match="note_json: key 'config'"):
        dener.Run.create(d, WORLD, TRAINER, RUN, note={"config": 1})
    with pytest.raises(dener.IoError, match="no run to continue"):
        dener.Run.open(d)
    with new_run(d) as run:
        with pytest.raises(dener.StateError, match="policy.safetensors"):
            run.evaluate()
        with pytest.raises(dener.InvalidArgument, match="until"):
            run.train(until=13)
        run.train(until=4)
    with pytest.raises(dener.StateError, match="already holds a run"):
        new_run(d)
    with pytest.raises(TypeError):
        dener.Run()
    run = dener.Run.open(d)
    run.close()
    with pytest.raises(dener.StateError, match="closed"):
        run.info()
    with pytest.raises(dener.StateError, match="closed"):
        run.get_config()
