// Rolling out one evaluation episode of a policy and drawing it with libdener_render (through
// render.hpp): shared by `dener render` and the images `dener train` / `dener eval` leave in a
// run folder.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace dener_cli {

// What to draw; empty paths are skipped.
struct EpisodeDrawing {
  std::string snapshot_png;    // the episode's final state (network edges, CR circles)
  std::string trajectory_png;  // every agent's path over the episode
  std::string video_path;      // ".mp4" (MJPG ".avi" when FFmpeg cannot) or ".avi"
  double fps = 10.0;           // video frames per second (one frame per step, plus the start)
  int32_t size_px = 800;       // square images of this many pixels
};

struct EpisodeDrawn {
  std::string video_written;  // the video file actually written ("" when none)
  const char* video_format = "";  // "MP4" or "MJPG AVI"
  double final_dist_mean = 0.0;   // mean pursuer-evader distance at the last step
};

// Loads the policy at policy_path (a policy or a checkpoint file), makes its world, resets it
// with dener_world_reset_seeded(seed) (episode k of an evaluation from seed S is seed S + k),
// lets every agent act on its own observation for one episode and draws what `what` asks.
// Throws dener::Error with the library's message on failure (after "cannot load the policy
// '...'" or "cannot write the snapshot '...'" where the message alone would not say so).
EpisodeDrawn draw_episode(const std::string& policy_path, uint64_t seed, const EpisodeDrawing& what);

// The images a run folder gets (snapshot.png, trajectory.png) for evaluation episode 0 from
// `seed`. A failure to draw is reported as a warning on stderr, not an error: the run's data
// (checkpoint, policy, eval.json) matters more than its pictures. The "wrote" line goes to
// `messages` (stderr when stdout carries JSON).
void leave_episode_images(const std::string& policy_path, uint64_t seed, const std::string& dir,
                          std::FILE* messages = stdout);

}  // namespace dener_cli
