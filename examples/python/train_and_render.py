#!/usr/bin/env python3
"""Train a tiny swarm with dener from Python, evaluate it, save a snapshot PNG.

    PYTHONPATH=bindings/python DENER_LIBRARY=build/default/capi/libdener.so.2 \
    /usr/bin/python3 examples/python/train_and_render.py out/

(libdener_render is found in the build tree's frontends/render/ from DENER_LIBRARY; with an
installed dener, no variable is needed: see the README, "Using it from Python".) It trains for
a few seconds only: the point is the calls, not a good policy; see examples/configs for runs
that learn.
"""
import os
import sys

import numpy as np

import dener


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    world_cfg = dener.WorldConfig(n_pursuers=3, n_obstacles=2, protocol="knn", knn_k=2)
    trainer = dener.Trainer(world_cfg, n_worlds=2, n_threads=1, hidden=32, batch_size=256,
                            learning_starts=1000, update_every=50, seed=1)

    def report(m):
        if (m.episode + 1) % 50 == 0:
            print("episode %4d  pursuer reward %8.2f  mean distance %.3f m  updates %d"
                  % (m.episode + 1, m.pursuer_reward, m.dist_mean, m.update_rounds))

    # Ctrl-C stops after the current episode and still writes the checkpoint.
    trainer.train(200, callback=report, checkpoint=os.path.join(out_dir, "checkpoint.safetensors"))
    policy_path = os.path.join(out_dir, "policy.safetensors")
    trainer.export_policy(policy_path)

    # The paper's Table II evaluation, by the library: episode k from seed 12345 + k,
    # deterministic actors, each agent on its own observation.
    policy = dener.Policy(policy_path)
    r = policy.evaluate(episodes=10, seed=12345, per_episode=True)
    print("evaluation, %d episodes: distance of the pursuers to the evader min %.3f / ave %.3f +- %.3f / max %.3f m, "
          "capture rate %.0f %%" % (r.episodes, r.dist_min_mean, r.dist_mean_mean, r.dist_mean_std, r.dist_max_mean,
                                    100 * r.capture_rate))
    print("  per episode, ave:", np.array2string(r.per_episode["dist_mean"], precision=3))

    # A snapshot ten steps into evaluation episode 0, with a view that holds every agent.
    world = dener.World(policy.world_config())
    obs = world.reset(seed=12345)
    for _ in range(10):
        obs, _ = world.step(policy.act_all(obs))
    half = max(1.1 * world.config.arena_half_size, 1.1 * np.abs(world.get_state().agent_pos).max())
    image = dener.render_snapshot(world, view_half_size=half)  # (800, 800, 3) uint8, RGB
    print("snapshot: %s pixels, %.1f %% of them not background"
          % (image.shape, 100.0 * np.mean(np.any(image != 255, axis=2))))
    png = os.path.join(out_dir, "snapshot.png")
    dener.render_snapshot_png(world, png, view_half_size=half, title="dener: pursuers (red), evader (green)")
    print("wrote %s" % png)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
