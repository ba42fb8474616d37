// fuzz_checkpoint_load: the checkpoint reader (dener_trainer_load: safetensors header JSON, the
// world and trainer configs, the learner's tensors, the replay buffer, the restored counters)
// and what a loaded trainer does next: act, train, save and load again.
// The whole input is the file. Training runs only when the checkpoint's configs make it cheap
// (a few agents, short episodes, small networks and batches): a fuzzer must stay bounded in
// time and memory, and the load itself is O(file size).
// Asserts: a refused load leaves *out NULL; a loaded trainer's configs are valid; its actions
// with DENER_OK are finite; a trainer that trained saves (or, if its training diverged into
// NaN, refuses with DENER_ERR_STATE and writes nothing), and what it saved loads again.
#include <filesystem>
#include <vector>

#include "fuzz_common.hpp"

using namespace dener_fuzz;

namespace {

bool cheap(const dener_world_config& w, const dener_trainer_config& t) {
  return w.n_pursuers + w.n_evaders <= 8 && w.n_obstacles <= 8 && w.episode_length <= 40 && t.hidden <= 64 &&
         t.batch_size <= 64 && t.replay_capacity <= 100000 && t.n_worlds <= 4 && t.n_threads >= 1 && t.n_threads <= 2;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = write_file("checkpoint.safetensors", data, size);
  dener_trainer* tr = nullptr;
  if (dener_trainer_load(path.c_str(), &tr) != DENER_OK) {
    if (tr != nullptr) finding("dener_trainer_load failed but set *out");
    return 0;
  }
  dener_world_config w{};
  w.struct_size = sizeof w;
  dener_trainer_config t{};
  t.struct_size = sizeof t;
  must(dener_trainer_config_get(tr, &w, &t), "dener_trainer_config_get");
  if (dener_world_config_validate(&w) != DENER_OK) finding("a loaded checkpoint's world config is invalid", dener_last_error());
  if (dener_trainer_config_validate(&t) != DENER_OK)
    finding("a loaded checkpoint's trainer config is invalid", dener_last_error());
  int64_t episodes = 0, steps = 0, rounds = 0;
  must(dener_trainer_progress_get(tr, &episodes, &steps, &rounds), "dener_trainer_progress_get");
  if (episodes < 0 || steps < 0 || rounds < 0) finding("a loaded checkpoint reports negative progress");

  if (cheap(w, t)) {
    dener_world* world = nullptr;
    must(dener_world_create(&w, &world), "dener_world_create (a loaded checkpoint's world)");
    dener_world_info info{};
    info.struct_size = sizeof info;
    must(dener_world_info_get(world, &info), "dener_world_info_get");
    std::vector<double> obs(static_cast<size_t>(info.n_agents) * static_cast<size_t>(info.obs_stride));
    std::vector<double> u(2 * static_cast<size_t>(info.n_agents));
    must(dener_world_observe(world, obs.data(), obs.size()), "dener_world_observe");
    dener_world_destroy(world);
    for (int32_t explore : {0, 1})
      if (dener_trainer_act(tr, obs.data(), obs.size(), u.data(), u.size(), explore) == DENER_OK)
        for (double v : u) require_finite(v, "dener_trainer_act gave DENER_OK and a non-finite action");
    if (dener_trainer_train(tr, 2, nullptr, nullptr) != DENER_OK) {
      // Training may refuse (a state its arithmetic cannot continue from); it must say so.
      if (dener_last_error()[0] == '\0') finding("dener_trainer_train failed without a message");
    }
    const std::string out = (scratch_dir() / "resaved.safetensors").string();
    std::filesystem::remove(out);
    const dener_status saved = dener_trainer_save(tr, out.c_str(), 1);
    if (saved == DENER_OK) {
      dener_trainer* again = nullptr;
      if (dener_trainer_load(out.c_str(), &again) != DENER_OK)
        finding("a checkpoint a loaded trainer saved does not load", dener_last_error());
      dener_trainer_destroy(again);
    } else if (saved != DENER_ERR_STATE) {  // STATE: training diverged into NaN, nothing written
      finding("a loaded trainer could not save", dener_last_error());
    } else if (std::filesystem::exists(out)) {
      finding("dener_trainer_save refused but wrote the file");
    }
  }
  dener_trainer_destroy(tr);
  return 0;
}
