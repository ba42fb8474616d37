#include "render_episode.hpp"

#include <dener/render.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "errors.hpp"
#include "policy_file.hpp"

namespace dener_cli {
namespace fs = std::filesystem;

namespace {

const char* protocol_name(int32_t p) {
  switch (p) {
    case DENER_PROTOCOL_CR: return "CR-DeNeR";
    case DENER_PROTOCOL_KNN: return "kNN-DeNeR";
    default: return "no network";
  }
}

std::string title_of(const dener_world_config& w, uint64_t seed, const char* what) {
  char buf[256];
  if (w.protocol == DENER_PROTOCOL_CR)
    std::snprintf(buf, sizeof buf, "%s (d_cr = %.2g m), seed %llu: %s", protocol_name(w.protocol), w.d_cr,
                  static_cast<unsigned long long>(seed), what);
  else if (w.protocol == DENER_PROTOCOL_KNN)
    std::snprintf(buf, sizeof buf, "%s (k = %d), seed %llu: %s", protocol_name(w.protocol), w.knn_k,
                  static_cast<unsigned long long>(seed), what);
  else
    std::snprintf(buf, sizeof buf, "%s, seed %llu: %s", protocol_name(w.protocol),
                  static_cast<unsigned long long>(seed), what);
  return buf;
}

// One episode of a policy in `world` (made from the policy's world config), for drawing: reset
// with dener_world_reset_seeded(seed), then every agent acts with dener_policy_act on its own
// observation for episode_length steps, as dener_policy_evaluate plays them. after_step(t) runs
// after the reset (t = 0) and after every step (t = 1 .. episode_length), so the frames can be
// taken; evaluation itself is the library's (dener_policy_evaluate).
void play_episode(dener::Policy& policy, dener::World& world, uint64_t seed,
                  const std::function<void(int32_t)>& after_step) {
  const dener_world_info info = world.info();
  const size_t na = static_cast<size_t>(info.n_agents), stride = static_cast<size_t>(info.obs_stride);
  std::vector<size_t> dims(na);
  for (size_t a = 0; a < na; ++a) dims[a] = static_cast<size_t>(world.obs_dim(static_cast<int32_t>(a)));
  std::vector<double> obs(na * stride), act(na * 2);
  const std::span<const double> all_obs(obs);
  const std::span<double> all_act(act);
  world.reset(seed);
  after_step(0);
  for (int32_t t = 0; t < info.episode_length; ++t) {
    world.observe(obs);
    for (size_t a = 0; a < na; ++a)
      policy.act(static_cast<int32_t>(a), all_obs.subspan(a * stride, dims[a]), all_act.subspan(2 * a, 2));
    world.step(act);
    after_step(t + 1);
  }
}

// The view that holds the arena and every agent all the episode long (a trained evader can
// leave the arena; MPE does not wall it in): a first pass over the episode in `world` (made
// from w), watching where the agents go.
void fit_view(dener::Policy& policy, dener::World& world, const dener_world_config& w, uint64_t seed,
              dener::render::Options& opts) {
  double lo[2] = {-w.arena_half_size, -w.arena_half_size}, hi[2] = {w.arena_half_size, w.arena_half_size};
  std::vector<double> pos(static_cast<size_t>(world.info().n_agents) * 2);
  play_episode(policy, world, seed, [&](int32_t) {
    world.get_state(pos);
    for (size_t i = 0; i < pos.size(); ++i) {
      lo[i % 2] = std::min(lo[i % 2], pos[i]);
      hi[i % 2] = std::max(hi[i % 2], pos[i]);
    }
  });
  opts->view_center[0] = 0.5 * (lo[0] + hi[0]);
  opts->view_center[1] = 0.5 * (lo[1] + hi[1]);
  const double body = std::max(w.pursuer_radius, w.evader_radius);
  opts->view_half_size = 0.5 * std::max(hi[0] - lo[0], hi[1] - lo[1]) + 2.0 * body;
}

// The video file written: what was asked for, or its MJPG ".avi" sibling when this OpenCV
// cannot write MP4.
void write_video(const dener::render::Recorder& rec, const EpisodeDrawing& what, EpisodeDrawn& out) {
  const dener_video_format format = with_context("cannot write the video '" + what.video_path + "'",
                                                 [&] { return rec.video(what.video_path, what.fps); });
  out.video_format = format == DENER_VIDEO_MP4 ? "MP4" : "MJPG AVI";
  out.video_written = what.video_path;
  if (format == DENER_VIDEO_AVI_MJPG) out.video_written = fs::path(what.video_path).replace_extension(".avi").string();
}

}  // namespace

EpisodeDrawn draw_episode(const std::string& policy_path, uint64_t seed, const EpisodeDrawing& what) {
  dener::Policy policy = load_policy(policy_path);
  const dener::WorldConfig wcfg = policy.world_config();
  dener::World world(wcfg);

  dener::render::Options opts;
  opts->width = opts->height = what.size_px;
  fit_view(policy, world, wcfg.c(), seed, opts);
  opts.title(title_of(wcfg.c(), seed, "trajectories"));

  // Second pass, the same episode: recorded.
  std::optional<dener::render::Recorder> rec;
  play_episode(policy, world, seed, [&](int32_t t) {
    if (t == 0) rec.emplace(world, opts);
    rec->capture(world);
  });

  EpisodeDrawn out;
  out.final_dist_mean = world.metrics().dist_mean;
  if (!what.trajectory_png.empty())
    with_context("cannot write the trajectory image '" + what.trajectory_png + "'",
                 [&] { rec->trajectory_png(what.trajectory_png); });
  if (!what.snapshot_png.empty()) {
    opts.title(title_of(wcfg.c(), seed, "final state"));
    with_context("cannot write the snapshot '" + what.snapshot_png + "'",
                 [&] { dener::render::snapshot_png(world, what.snapshot_png, opts); });
  }
  if (!what.video_path.empty()) write_video(*rec, what, out);
  return out;
}

void leave_episode_images(const std::string& policy_path, uint64_t seed, const std::string& dir,
                          std::FILE* messages) {
  EpisodeDrawing what;
  what.snapshot_png = (fs::path(dir) / "snapshot.png").string();
  what.trajectory_png = (fs::path(dir) / "trajectory.png").string();
  try {
    draw_episode(policy_path, seed, what);
    std::fprintf(messages, "wrote %s and %s (evaluation episode 0, seed %llu)\n", what.snapshot_png.c_str(),
                 what.trajectory_png.c_str(), static_cast<unsigned long long>(seed));
  } catch (const dener::Error& e) {
    std::fprintf(stderr, "dener: warning: no images of the evaluation episode: %s\n", e.what());
  }
  std::fflush(messages);
}

}  // namespace dener_cli
