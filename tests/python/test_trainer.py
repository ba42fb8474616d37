"""dener.Trainer and dener.Policy on tiny trainings: the per-episode callback and its stop,
exceptions and Ctrl-C (raised in the callback and a real SIGINT), checkpoints, policies."""
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

import dener

WORLD = dict(n_pursuers=2, n_obstacles=1, episode_length=10)
TINY = dict(hidden=16, batch_size=32, learning_starts=40, update_every=20, n_worlds=2, n_threads=1, seed=3)


def tiny(**overrides):
    return dener.Trainer(dener.WorldConfig(**WORLD), **{**TINY, **overrides})


def test_callback_sees_every_episode_in_order():
    t = tiny()
    seen = []
    assert t.train(6, callback=seen.append) == 6
    assert [m.episode for m in seen] == list(range(6))
    # Two worlds finish together: each pair has the same counters, 2 * 10 transitions per batch.
    assert [m.env_steps for m in seen] == [20, 20, 40, 40, 60, 60]
    p = t.progress()
    assert (p.episodes, p.env_steps) == (6, 60)
    assert p.update_rounds == seen[-1].update_rounds > 0
    m = seen[0]
    assert m.noise_std == pytest.approx(t.config.noise_start)  # decays from noise_start
    for m in seen:
        assert m.dist_min <= m.dist_mean <= m.dist_max
        assert m.pursuer_reward == pytest.approx(sum(m.pursuer_terms))
        assert m.evader_reward == pytest.approx(sum(m.evader_terms))
        assert len(m.pursuer_terms) == len(dener.TERM_NAMES)


def test_returning_true_stops_after_the_batch():
    t = tiny()
    seen = []
    n = t.train(100, callback=lambda m: seen.append(m.episode) or m.episode == 2)
    # Episode 2 asks to stop; episode 3 ended at the same step in the other world and is
    # reported too (dener.h); then training stops.
    assert seen == [0, 1, 2, 3] and n == 4 and t.progress().episodes == 4
    assert t.train(2) == 2  # without a callback; False / None go on
    assert t.train(4, callback=lambda m: False) == 4 and t.train(2, callback=lambda m: None) == 2


def test_an_exception_in_the_callback_stops_and_is_raised_after_the_c_call():
    t = tiny()
    seen = []

    def boom(m):
        seen.append(m.episode)
        if m.episode == 1:
            raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        t.train(100, callback=boom)
    assert seen == [0, 1]  # not called again once it has raised
    assert t.progress().episodes == 2
    assert t.train(2) == 2  # the trainer is intact


def test_keyboard_interrupt_in_the_callback_writes_the_checkpoint(tmp_path):
    t = tiny()
    ckpt = tmp_path / "ckpt.safetensors"

    def ctrl_c(m):
        if m.episode == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        t.train(1000, callback=ctrl_c, checkpoint=ckpt)
    assert t.progress().episodes == 4
    assert dener.Trainer.load(ckpt).progress() == t.progress()


SIGINT_CHILD = r"""
import sys, dener
t = dener.Trainer(dener.WorldConfig(n_pursuers=2, n_obstacles=1, episode_length=10),
                  hidden=8, batch_size=32, replay_capacity=2000, learning_starts=1000, n_worlds=2,
                  n_threads=1)
def cb(m):
    if m.episode == 0:
        print("training", flush=True)
t.train(10**12, callback=cb, checkpoint=sys.argv[1])
"""


def test_sigint_during_train_stops_cleanly_and_keeps_the_checkpoint(tmp_path):
    ckpt = tmp_path / "interrupted.safetensors"
    child = subprocess.Popen([sys.executable, "-c", SIGINT_CHILD, str(ckpt)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        line = child.stdout.readline()
        if line.strip() != "training":
            child.kill()
            pytest.fail("the child did not start training: %r %s" % (line, child.communicate()[1]))
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    finally:
        child.kill()
    # An uncaught KeyboardInterrupt ends Python by SIGINT itself (so shells see "interrupted").
    assert child.returncode == -signal.SIGINT and "KeyboardInterrupt" in err, err
    assert "Exception ignored" not in err  # nothing escaped into the ctypes callback
    p = dener.Trainer.load(ckpt).progress()
    assert p.episodes > 0 and p.episodes % 2 == 0  # stopped at a batch boundary
    assert p.env_steps == p.episodes * 10


# Episodes 0..3 (4 worlds of 25 steps) store the 100 transitions learning needs; then every
# transition is an update round of 4096 rows through 2 x 256 units (100 rounds per episode):
# episodes 4..7 take about 30 s on 2 cores, so a KeyboardInterrupt within 5 s of SIGINT shows
# that the library polled for it inside the episode.
LONG_CHILD = r"""
import sys, dener
t = dener.Trainer(dener.WorldConfig(n_pursuers=2, n_obstacles=1, episode_length=25),
                  hidden=256, batch_size=4096, replay_capacity=5000, learning_starts=100, update_every=1,
                  n_worlds=4, n_threads=1)
t.train(4, checkpoint=sys.argv[1])
print("training", flush=True)
try:
    t.train(10**12, checkpoint=sys.argv[1])
except KeyboardInterrupt:
    print("interrupted", t.progress().episodes, t.progress().env_steps, flush=True)
    raise
"""


def test_sigint_during_a_long_episode_stops_within_seconds_and_keeps_the_previous_checkpoint(tmp_path):
    import time
    ckpt = tmp_path / "long.safetensors"
    child = subprocess.Popen([sys.executable, "-c", LONG_CHILD, str(ckpt)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        line = child.stdout.readline()
        if line.strip() != "training":
            child.kill()
            pytest.fail("the child did not start training: %r %s" % (line, child.communicate()[1]))
        time.sleep(1.5)  # inside episode 4's batch, which takes far longer than the 5 s below
        t0 = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
        took = time.monotonic() - t0
    finally:
        child.kill()
    assert child.returncode == -signal.SIGINT and "KeyboardInterrupt" in err, err
    assert "Exception ignored" not in err
    assert took < 5, "KeyboardInterrupt %.1f s after SIGINT: the stop waited for the episode's end" % took
    _, episodes, env_steps = [ln for ln in out.splitlines() if ln.startswith("interrupted")][0].split()
    assert episodes == "4" and int(env_steps) < 200, out  # stopped inside episodes 4..7
    # Mid-episode no checkpoint can be written: the one of episode 4 stays.
    assert dener.Trainer.load(ckpt).progress().episodes == 4


def test_resume_from_a_checkpoint_is_bit_identical(tmp_path):
    a = tiny()
    a.train(4)
    a.save(tmp_path / "a.safetensors")
    b = dener.Trainer.load(tmp_path / "a.safetensors")
    assert b.progress() == a.progress()
    assert b.get_config() == a.get_config()
    ma, mb = [], []
    a.train(6, callback=ma.append)
    b.train(6, callback=mb.append)
    strip = lambda ms: [m._replace(elapsed_seconds=0.0) for m in ms]  # noqa: E731
    assert strip(ma) == strip(mb)


def test_act_policy_and_configs(tmp_path):
    t = tiny(noise_start=0.5)
    t.train(4)
    w_cfg, t_cfg = t.get_config()
    assert (w_cfg.n_pursuers, w_cfg.n_obstacles, w_cfg.episode_length) == (2, 1, 10)
    assert (t_cfg.hidden, t_cfg.batch_size, t_cfg.n_worlds, t_cfg.noise_start) == (16, 32, 2, 0.5)
    world = dener.World(w_cfg)
    obs = world.reset(seed=8)
    det = t.act(obs).copy()
    assert det.shape == (3, 2) and np.all(np.abs(det) <= 1.0)
    np.testing.assert_array_equal(t.act(obs), det)  # deterministic
    assert not np.array_equal(t.act(obs, explore=True), det)  # with exploration noise
    t.export_policy(tmp_path / "policy.safetensors")
    policy = dener.Policy(tmp_path / "policy.safetensors")
    assert policy.world_config() == w_cfg
    # Each agent's actor on its own observation gives what the trainer gives for the world.
    for i in range(3):
        np.testing.assert_allclose(policy.act(i, world.observation(i)), det[i], rtol=0, atol=1e-6)
    np.testing.assert_allclose(policy.act_all(obs), det, rtol=0, atol=1e-6)
    with pytest.raises(dener.InvalidArgument, match="agent = 3"):
        policy.act(3, obs[0])
    with pytest.raises(dener.BufferTooSmall, match="obs holds 5"):
        policy.act(0, obs[0, :5])
    with pytest.raises(dener.InvalidArgument, match=r"observations has shape \(2, 12\)"):
        t.act(obs[:2])


def test_mappo_trains_resumes_and_exports_like_maddpg(tmp_path):
    # algorithm and the ppo_* fields come from the library's reflection, like every other field.
    mappo = dict(algorithm="mappo", hidden=16, n_worlds=2, n_threads=1, seed=3, ppo_rollout_length=15,
                 ppo_epochs=2, ppo_minibatches=2)
    a = dener.Trainer(dener.WorldConfig(**WORLD), **mappo)
    a.train(4)  # 20 steps: a rollout's 2 update rounds and 5 rows of the next
    assert a.progress().update_rounds == 2
    a.save(tmp_path / "a.safetensors")
    b = dener.Trainer.load(tmp_path / "a.safetensors")
    assert b.get_config()[1].algorithm == "mappo"
    ma, mb = [], []
    a.train(6, callback=ma.append)
    b.train(6, callback=mb.append)
    strip = lambda ms: [m._replace(elapsed_seconds=0.0) for m in ms]  # noqa: E731
    assert strip(ma) == strip(mb)
    world = dener.World(dener.WorldConfig(**WORLD))
    obs = world.reset(seed=8)
    a.export_policy(tmp_path / "policy.safetensors")
    policy = dener.Policy(tmp_path / "policy.safetensors")
    np.testing.assert_allclose(policy.act_all(obs), a.act(obs), rtol=0, atol=1e-6)


def test_errors_name_the_problem(tmp_path):
    with pytest.raises(dener.InvalidArgument, match="trainer config: batch_size = 0"):
        tiny(batch_size=0)
    with pytest.raises(dener.InvalidArgument, match="critic_input = 'global' is not one of 'state', 'obs'"):
        dener.TrainerConfig(critic_input="global")
    t = tiny()
    with pytest.raises(dener.InvalidArgument, match="episodes = 0"):
        t.train(0)
    missing = tmp_path / "no_such_dir" / "c.safetensors"
    with pytest.raises(dener.IoError, match="no_such_dir"):
        t.save(missing)
    with pytest.raises(dener.IoError, match="c.safetensors"):
        dener.Trainer.load(missing)
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"\x10\x00\x00\x00\x00\x00\x00\x00{not json at all}")
    with pytest.raises(dener.FormatError, match="junk.safetensors"):
        dener.Policy(junk)
    # A checkpoint cut short is refused as a format error too.
    t.save(tmp_path / "whole.safetensors")
    data = (tmp_path / "whole.safetensors").read_bytes()
    (tmp_path / "cut.safetensors").write_bytes(data[:len(data) // 2])
    with pytest.raises(dener.FormatError):
        dener.Trainer.load(tmp_path / "cut.safetensors")
    # A failed checkpoint write after training is reported (and training's progress kept).
    with pytest.raises(dener.IoError):
        t.train(2, checkpoint=missing)
    assert t.progress().episodes == 2
