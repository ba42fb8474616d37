"""Policy.evaluate (dener_policy_evaluate): the report and the per-episode rows against the C call
made directly and against a hand-written evaluation in Python; other worlds; the progress
callback, its stop and its exceptions; Ctrl-C; bad arguments."""
import ctypes as C
import math
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

import dener
from dener import _structs as S

WORLD = dict(n_pursuers=3, n_obstacles=2, episode_length=12, protocol="cr", d_cr=0.8, seed=2)
TINY = dict(hidden=16, batch_size=32, learning_starts=40, update_every=10, n_worlds=1, n_threads=1, seed=4)
COLUMNS = ("dist_min", "dist_mean", "dist_max", "captures", "mean_degree", "reach_share")


@pytest.fixture(scope="module", params=["mpe", "local"])
def policy(request, tmp_path_factory):
    t = dener.Trainer(dener.WorldConfig(**WORLD, obs_mode=request.param), **TINY)
    t.train(10)
    path = tmp_path_factory.mktemp("eval") / "policy.safetensors"
    t.export_policy(path)
    with dener.Policy(path) as p:
        yield p


def c_evaluate(raw, policy, episodes, seed):
    """dener_policy_evaluate called through ctypes alone: (report, rows)."""
    cfg = S.EvalConfig()
    raw.dener_eval_config_default(C.byref(cfg), C.sizeof(cfg))
    cfg.episodes, cfg.seed = episodes, seed
    report = S.sized(S.EvalReport)
    rows = (S.EvalEpisode * episodes)()
    raw.dener_policy_evaluate(policy.handle, None, C.byref(cfg), C.byref(report), C.addressof(rows), episodes,
                              C.cast(None, dener._lib.EVAL_CALLBACK), None)
    return report, rows


def hand_written(policy, episodes, seed):
    """The evaluation dener.h describes, from World and Policy calls: one row per episode."""
    world = dener.World(policy.world_config())
    rows = []
    for k in range(episodes):
        obs = world.reset(seed=seed + k)
        sums = dict.fromkeys(COLUMNS, 0.0)
        for _ in range(world.episode_length):
            obs, _ = world.step(policy.act_all(obs))
            m, n = world.metrics(), world.network_stats()
            for key, v in (("dist_min", m.dist_min), ("dist_mean", m.dist_mean), ("dist_max", m.dist_max),
                           ("captures", float(m.captures)), ("mean_degree", n.mean_degree),
                           ("reach_share", n.reach_share)):
                sums[key] += v
        inv_t = 1.0 / world.episode_length
        rows.append({k: v if k == "captures" else v * inv_t for k, v in sums.items()})
    return rows


def test_report_values_are_sane_and_rows_have_the_right_length(policy):
    r = policy.evaluate(episodes=7, seed=100, per_episode=True)
    assert isinstance(r, dener.EvalReport)
    assert (r.episodes, r.seed, r.steps_per_episode) == (7, 100, 12)
    for f in ("dist_min_mean", "dist_mean_mean", "dist_max_mean", "dist_min_std", "captures_mean",
              "mean_degree_mean", "reach_share_mean", "seconds"):
        assert math.isfinite(getattr(r, f)), f
    assert 0 < r.dist_min_mean <= r.dist_mean_mean <= r.dist_max_mean
    assert 0 <= r.capture_rate <= 1 and 0 <= r.reach_share_mean <= 1
    assert r.per_episode.dtype == dener.EPISODE_DTYPE and r.per_episode.shape == (7,)
    for c in COLUMNS:
        assert r.per_episode[c].shape == (7,) and np.all(np.isfinite(r.per_episode[c]))
    assert np.all(0 < r.per_episode["dist_min"]) and np.all(r.per_episode["dist_min"] <= r.per_episode["dist_mean"])
    assert np.all(r.per_episode["dist_mean"] <= r.per_episode["dist_max"])
    assert r.capture_rate == np.mean(r.per_episode["captures"] > 0)
    assert policy.evaluate(episodes=7, seed=100).per_episode is None


def test_equals_the_c_call(raw, policy):
    r = policy.evaluate(episodes=6, seed=31, per_episode=True)
    c_report, c_rows = c_evaluate(raw, policy, 6, 31)
    for f, _ in S.EvalReport._fields_:
        if f not in ("struct_size", "seconds"):
            assert getattr(r, f) == getattr(c_report, f), f
    for k in range(6):
        for c in COLUMNS:
            assert r.per_episode[c][k] == getattr(c_rows[k], c), (k, c)


def test_equals_a_hand_written_evaluation(policy):
    r = policy.evaluate(episodes=5, seed=9, per_episode=True)
    want = hand_written(policy, 5, 9)
    for k, row in enumerate(want):
        for c in COLUMNS:
            assert r.per_episode[c][k] == row[c], (k, c)  # the same sums and products: exact
    for c in COLUMNS:
        values = np.array([row[c] for row in want])
        assert getattr(r, c + "_mean") == pytest.approx(values.mean(), rel=1e-14, abs=1e-15)
        assert getattr(r, c + "_std") == pytest.approx(values.std(), rel=1e-12, abs=1e-15)  # population form
    # Episode k is the episode from seed + k.
    one = policy.evaluate(episodes=1, seed=9 + 3, per_episode=True)
    assert one.per_episode[0] == r.per_episode[3] and one.dist_mean_std == 0.0


def test_another_world_with_the_same_layout(policy):
    other = policy.world_config().copy(arena_half_size=1.5, protocol="knn", knn_k=1, episode_length=5)
    for world in (other, other.as_dict(), dener.World(other)):
        r = policy.evaluate(episodes=3, seed=1, world=world)
        assert r.steps_per_episode == 5 and r.dist_mean_mean > 0
    with pytest.raises(dener.InvalidArgument, match="world_cfg"):
        policy.evaluate(episodes=3, world=policy.world_config().copy(n_pursuers=4))
    with pytest.raises(dener.InvalidArgument, match="n_obstacles"):
        policy.evaluate(episodes=3, world=policy.world_config().copy(n_obstacles=3, obs_mode="mpe")
                        if policy.world_config().obs_mode == "mpe"
                        else policy.world_config().copy(local_k_obstacles=1))


def test_progress_is_called_before_every_episode_and_can_stop(policy):
    calls = []
    policy.evaluate(episodes=3, seed=1, progress=lambda k, n: calls.append((k, n)))
    assert calls == [(0, 3), (1, 3), (2, 3)]
    calls.clear()
    with pytest.raises(dener.StateError, match="callback"):
        policy.evaluate(episodes=5, progress=lambda k, n: calls.append(k) or k == 2)
    assert calls == [0, 1, 2]

    def boom(k, n):
        if k == 1:
            raise ZeroDivisionError("from progress")

    with pytest.raises(ZeroDivisionError, match="from progress"):
        policy.evaluate(episodes=5, progress=boom)
    assert policy.evaluate(episodes=2).episodes == 2  # still usable


def test_bad_arguments(policy):
    with pytest.raises(dener.InvalidArgument, match="episodes"):
        policy.evaluate(episodes=0)
    with pytest.raises(dener.InvalidArgument, match="episodes"):
        policy.evaluate(episodes=10**8 + 1, per_episode=True)
    with pytest.raises(dener.InvalidArgument, match="episodes"):
        policy.evaluate(episodes=2**70)
    with pytest.raises(dener.InvalidArgument, match="episodes"):
        policy.evaluate(episodes=True)
    with pytest.raises(dener.InvalidArgument, match="seed"):
        policy.evaluate(seed=-1)
    with pytest.raises(dener.InvalidArgument, match="seed"):
        policy.evaluate(seed=2**64)
    assert policy.evaluate(episodes=1, seed=2**64 - 1).seed == 2**64 - 1


def test_a_closed_policy_is_refused(tmp_path):
    t = dener.Trainer(dener.WorldConfig(**WORLD), **TINY)
    t.export_policy(tmp_path / "p.safetensors")
    p = dener.Policy(tmp_path / "p.safetensors")
    p.close()
    with pytest.raises(dener.StateError, match="closed"):
        p.evaluate(episodes=1)


SIGINT_CHILD = r"""
import sys
import dener
t = dener.Trainer(dener.WorldConfig(n_pursuers=2, n_obstacles=1), hidden=8, n_threads=1)
t.export_policy(sys.argv[1])
p = dener.Policy(sys.argv[1])

def progress(k, n):
    if k == 1:
        print("evaluating", flush=True)

p.evaluate(episodes=10**7, progress=progress)
"""


def test_sigint_during_evaluate_raises_keyboard_interrupt(tmp_path):
    child = subprocess.Popen([sys.executable, "-c", SIGINT_CHILD, str(tmp_path / "p.safetensors")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        line = child.stdout.readline()
        if line.strip() != "evaluating":
            child.kill()
            pytest.fail("the child did not start evaluating: %r %s" % (line, child.communicate()[1]))
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    finally:
        child.kill()
    assert child.returncode == -signal.SIGINT and "KeyboardInterrupt" in err, err
    assert "Exception ignored" not in err  # nothing escaped into the ctypes callback
