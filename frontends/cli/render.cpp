// `dener render RUN|POLICY`: one evaluation episode of a policy, drawn as a snapshot of its
// final state, a trajectory image or a video (libdener_render).
#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.hpp"
#include "errors.hpp"
#include "evaluate.hpp"
#include "policy_file.hpp"
#include "render_episode.hpp"

namespace dener_cli {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return ext;
}

}  // namespace

int run_render(const RenderOptions& opt) {
  const std::string policy_path = resolve_policy_path(opt.path);
  const fs::path run_dir = fs::path(policy_path).parent_path();

  // The seed: --seed, else the run's eval.seed (episode 0 of its evaluation), else the default.
  const uint64_t seed = opt.seed.value_or(run_eval_settings(opt.path).eval_seed);

  // What: --what, else from --out's extension, else a snapshot.
  std::string what = opt.what;
  if (what.empty()) {
    const std::string ext = opt.out.empty() ? "" : lower_extension(opt.out);
    what = (ext == ".mp4" || ext == ".avi") ? "video" : "snapshot";
  }
  std::string out = opt.out;
  if (out.empty()) {
    const std::string stem = "render-" + what + "-seed" + std::to_string(seed);
    out = (run_dir / (stem + (what == "video" ? ".mp4" : ".png"))).string();
  }
  const std::string ext = lower_extension(out);
  if (what == "video" && ext != ".mp4" && ext != ".avi")
    throw UsageError("--out '" + out + "': a video is written as .mp4 or .avi");
  if (what != "video" && ext != ".png") throw UsageError("--out '" + out + "': a " + what + " is written as .png");

  EpisodeDrawing drawing;
  drawing.size_px = opt.size_px;
  drawing.fps = opt.fps;
  if (what == "snapshot") drawing.snapshot_png = out;
  if (what == "trajectory") drawing.trajectory_png = out;
  if (what == "video") drawing.video_path = out;
  const EpisodeDrawn drawn = draw_episode(policy_path, seed, drawing);

  if (what == "video") {
    std::printf("wrote %s (%s%s), one frame per step of the episode from seed %llu\n", drawn.video_written.c_str(),
                drawn.video_format,
                drawn.video_written != out ? "; this OpenCV cannot write MP4, so Motion-JPEG AVI instead" : "",
                static_cast<unsigned long long>(seed));
  } else {
    std::printf("wrote %s (%s of the episode from seed %llu; mean pursuer-evader distance at its end %.3f m)\n",
                out.c_str(), what.c_str(), static_cast<unsigned long long>(seed), drawn.final_dist_mean);
  }
  return 0;
}

}  // namespace dener_cli
