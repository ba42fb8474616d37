// fuzz_run_json: the readers of a run directory's records. The input is run.json, optionally
// followed by the line "#metrics.csv" and a metrics.csv; the directory also holds a valid
// checkpoint (the tests' tiny world, trained 2 episodes, made once per process). Then
// dener_run_open with no run config (the run config comes from run.json: check_run_json,
// run_config_from_run_json) and with one (run.json still checked), the kept rows of metrics.csv
// (MetricsCsv::read_kept), and, when the run may go on, dener_run_train for one episode (which
// rewrites run.json from the fuzzed one: resumed_run_json) and dener_run_info_get.
// (Nothing in the C++ code reads eval.json back: dener_run_evaluate only writes it; the plot
// scripts in examples/plots read it.)
// Asserts: a refused open leaves *out NULL; an opened run's config is valid and its counters
// are consistent (metrics_rows <= start_episode, checkpoint_episode = start_episode).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz_common.hpp"

using namespace dener_fuzz;
namespace fs = std::filesystem;

namespace {

std::string g_checkpoint;  // the bytes of the valid checkpoint

constexpr std::string_view kSeparator = "\n#metrics.csv\n";

void check_run(dener_run* run, bool train) {
  dener_run_info info{};
  info.struct_size = sizeof info;
  must(dener_run_info_get(run, &info), "dener_run_info_get");
  if (info.metrics_rows < 0 || info.metrics_rows > info.start_episode)
    finding("dener_run_open kept more metrics.csv rows than the checkpoint's episodes");
  if (info.checkpoint_episode != info.start_episode) finding("dener_run_open: checkpoint_episode != start_episode");
  dener_run_config rc{};
  rc.struct_size = sizeof rc;
  must(dener_run_config_get(run, &rc), "dener_run_config_get");
  if (dener_run_config_validate(&rc) != DENER_OK) finding("an opened run's config is invalid", dener_last_error());
  if (train && rc.episodes > info.start_episode) {
    if (dener_run_train(run, info.start_episode + 1, nullptr, nullptr) != DENER_OK)
      finding("dener_run_train of one episode failed on an opened run", dener_last_error());
    must(dener_run_info_get(run, &info), "dener_run_info_get");
    if (info.episodes != info.start_episode + 1) finding("dener_run_train did not train the one episode");
  }
}

void write(const fs::path& p, std::string_view s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  if (!f) finding("could not write", p.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const dener_world_config w = tiny_world();
  const dener_trainer_config t = tiny_trainer();
  dener_trainer* tr = nullptr;
  must(dener_trainer_create(&w, &t, &tr), "dener_trainer_create");
  must(dener_trainer_train(tr, 2, nullptr, nullptr), "dener_trainer_train");
  const std::string p = (scratch_dir() / "run_seed_checkpoint.safetensors").string();
  must(dener_trainer_save(tr, p.c_str(), 1), "dener_trainer_save");
  dener_trainer_destroy(tr);
  std::ifstream f(p, std::ios::binary);
  g_checkpoint.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const size_t cut = all.find(kSeparator);
  const fs::path dir = scratch_dir() / "run";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  write(dir / "checkpoint.safetensors", g_checkpoint);
  write(dir / "run.json", all.substr(0, cut));
  if (cut != std::string_view::npos) write(dir / "metrics.csv", all.substr(cut + kSeparator.size()));

  // The run config from run.json.
  dener_run* run = nullptr;
  if (dener_run_open(dir.c_str(), nullptr, nullptr, &run) == DENER_OK) {
    check_run(run, false);
    dener_run_destroy(run);
  } else if (run != nullptr) {
    finding("dener_run_open failed but set *out");
  }
  // A run config from the caller; run.json is still checked, and training rewrites it.
  dener_run_config rc{};
  must(dener_run_config_default(&rc, sizeof rc), "dener_run_config_default");
  rc.episodes = 1000;
  rc.checkpoint_every = 0;
  rc.eval_episodes = 0;
  run = nullptr;
  if (dener_run_open(dir.c_str(), &rc, "{\"fuzz\": 1}", &run) == DENER_OK) {
    check_run(run, true);
    dener_run_destroy(run);
  } else if (run != nullptr) {
    finding("dener_run_open failed but set *out");
  }
  return 0;
}
