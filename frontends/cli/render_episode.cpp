#include "render_episode.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "capi.hpp"
#include "evaluate.hpp"

namespace dener_cli {
namespace fs = std::filesystem;

namespace {

// render.h reports its own errors (dener_render_last_error), not dener_last_error.
void check_render(dener_status status, const char* what) {
  if (status == DENER_OK) return;
  std::string msg = dener_render_last_error();
  if (msg.empty()) msg = dener_status_name(status);
  throw RuntimeError(std::string(what) + ": " + msg);
}

struct RecorderDeleter {
  void operator()(dener_render_recorder* r) const { dener_render_recorder_destroy(r); }
};
using RecorderPtr = std::unique_ptr<dener_render_recorder, RecorderDeleter>;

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
void play_episode(dener_policy* policy, dener_world* world, uint64_t seed,
                  const std::function<void(int32_t)>& after_step) {
  const dener_world_info info = world_info(world);
  const int32_t na = info.n_agents, stride = info.obs_stride;
  std::vector<int32_t> dims(static_cast<size_t>(na));
  for (int32_t a = 0; a < na; ++a) check(dener_world_obs_dim_get(world, a, &dims[static_cast<size_t>(a)]), "dener_world_obs_dim_get");
  std::vector<double> obs(static_cast<size_t>(na) * static_cast<size_t>(stride)), act(static_cast<size_t>(na) * 2);
  check(dener_world_reset_seeded(world, seed), "dener_world_reset_seeded");
  after_step(0);
  for (int32_t t = 0; t < info.episode_length; ++t) {
    check(dener_world_observe(world, obs.data(), obs.size()), "dener_world_observe");
    for (int32_t a = 0; a < na; ++a) {
      const size_t ua = static_cast<size_t>(a);
      check(dener_policy_act(policy, a, obs.data() + ua * static_cast<size_t>(stride), static_cast<size_t>(dims[ua]),
                             act.data() + 2 * ua, 2),
            "dener_policy_act");
    }
    check(dener_world_step(world, act.data(), act.size()), "dener_world_step");
    after_step(t + 1);
  }
}

}  // namespace

EpisodeDrawn draw_episode(const std::string& policy_path, uint64_t seed, const EpisodeDrawing& what) {
  dener_policy* raw = nullptr;
  check(dener_policy_load(policy_path.c_str(), &raw), ("cannot load the policy '" + policy_path + "'").c_str());
  const PolicyPtr policy(raw);
  dener_world_config wcfg{};
  wcfg.struct_size = sizeof wcfg;
  check(dener_policy_world_config_get(policy.get(), &wcfg), "dener_policy_world_config_get");
  const WorldPtr world = make_world(wcfg);
  const dener_world_info info = world_info(world.get());

  // First pass: where the agents go, so that the view holds the arena and every agent all the
  // episode long (a trained evader can leave the arena; MPE does not wall it in).
  double lo[2] = {-wcfg.arena_half_size, -wcfg.arena_half_size}, hi[2] = {wcfg.arena_half_size, wcfg.arena_half_size};
  std::vector<double> pos(static_cast<size_t>(info.n_agents) * 2);
  play_episode(policy.get(), world.get(), seed, [&](int32_t) {
    check(dener_world_state_get(world.get(), pos.data(), pos.size(), nullptr, 0, nullptr, 0), "dener_world_state_get");
    for (size_t i = 0; i < pos.size(); ++i) {
      lo[i % 2] = std::min(lo[i % 2], pos[i]);
      hi[i % 2] = std::max(hi[i % 2], pos[i]);
    }
  });

  dener_render_options opts{};
  check_render(dener_render_options_default(&opts, sizeof opts), "dener_render_options_default");
  opts.width = opts.height = what.size_px;
  opts.view_center[0] = 0.5 * (lo[0] + hi[0]);
  opts.view_center[1] = 0.5 * (lo[1] + hi[1]);
  const double body = std::max(wcfg.pursuer_radius, wcfg.evader_radius);
  opts.view_half_size = 0.5 * std::max(hi[0] - lo[0], hi[1] - lo[1]) + 2.0 * body;
  const std::string trajectory_title = title_of(wcfg, seed, "trajectories");
  opts.title = trajectory_title.c_str();

  // Second pass, the same episode: recorded.
  dener_render_recorder* rec_raw = nullptr;
  RecorderPtr rec;
  dener_step_metrics m{};
  m.struct_size = sizeof m;
  play_episode(policy.get(), world.get(), seed, [&](int32_t t) {
    if (t == 0) {
      check_render(dener_render_recorder_create(world.get(), &opts, &rec_raw), "dener_render_recorder_create");
      rec.reset(rec_raw);
    }
    check_render(dener_render_recorder_capture(rec.get(), world.get()), "dener_render_recorder_capture");
  });
  check(dener_world_metrics_get(world.get(), &m), "dener_world_metrics_get");

  EpisodeDrawn out;
  out.final_dist_mean = m.dist_mean;
  if (!what.trajectory_png.empty())
    check_render(dener_render_recorder_trajectory_png(rec.get(), what.trajectory_png.c_str()),
                 ("cannot write the trajectory image '" + what.trajectory_png + "'").c_str());
  if (!what.snapshot_png.empty()) {
    const std::string snapshot_title = title_of(wcfg, seed, "final state");
    opts.title = snapshot_title.c_str();
    check_render(dener_render_snapshot_png(world.get(), &opts, what.snapshot_png.c_str()),
                 ("cannot write the snapshot '" + what.snapshot_png + "'").c_str());
  }
  if (!what.video_path.empty()) {
    int32_t format = 0;
    check_render(dener_render_recorder_video(rec.get(), what.video_path.c_str(), what.fps, &format),
                 ("cannot write the video '" + what.video_path + "'").c_str());
    out.video_format = format == DENER_VIDEO_MP4 ? "MP4" : "MJPG AVI";
    out.video_written = what.video_path;
    if (format == DENER_VIDEO_AVI_MJPG) out.video_written = fs::path(what.video_path).replace_extension(".avi").string();
  }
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
  } catch (const RuntimeError& e) {
    std::fprintf(stderr, "dener: warning: no images of the evaluation episode: %s\n", e.what());
  }
  std::fflush(messages);
}

}  // namespace dener_cli
