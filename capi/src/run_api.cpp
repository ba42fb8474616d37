// The C ABI of run directories (dener::core::run): every argument is checked here, then one call
// into core; outputs are written only on success.
#include <string>

#include "convert.hpp"
#include "dener/core/eval/evaluate.hpp"
#include "dener/core/version.hpp"
#include "guard.hpp"
#include "handles.hpp"
#include "records.hpp"

using dener::capi::guard;
using dener::capi::require_not_null;
namespace core = dener::core;
namespace run = dener::core::run;

static_assert(DENER_ABI_VERSION == core::kAbiVersion, "run.json and eval.json write core's ABI version");

namespace {

run::Run& run_of(dener_run* r) {
  require_not_null(r, "run");
  return *r->run;
}
const run::Run& run_of(const dener_run* r) {
  require_not_null(r, "run");
  return *r->run;
}

std::string dir_arg(const char* dir) {
  require_not_null(dir, "dir");
  if (dir[0] == '\0') core::invalid("dir is empty");
  return dir;
}

std::string note_arg(const char* note) { return note ? std::string(note) : std::string(); }

dener_run_info to_c(const run::Run& r) {
  const run::Info i = r.info();
  dener_run_info c{};
  c.dir = r.dir().c_str();
  c.episodes = i.episodes;
  c.start_episode = i.start_episode;
  c.metrics_rows = i.metrics_rows;
  c.checkpoint_episode = i.checkpoint_episode;
  c.checkpoint_replay = i.checkpoint_replay;
  c.stopped = i.stopped ? 1 : 0;
  c.elapsed_seconds = i.elapsed_seconds;
  c.checkpoint_seconds = i.checkpoint_seconds;
  c.time_act_seconds = i.time.act;
  c.time_env_seconds = i.time.env;
  c.time_store_seconds = i.time.store;
  c.time_update_seconds = i.time.update;
  c.time_episode_seconds = i.time.episode;
  c.time_checkpoint_seconds = i.time.checkpoint;
  c.time_logging_seconds = i.time.logging;
  return c;
}

// The episodes and seed of an evaluation: cfg's, or the run config's eval_* fields.
core::eval::Options eval_options(const run::Run& r, const dener_eval_config* cfg) {
  if (cfg) return dener::capi::eval_from_c(cfg);
  const run::RunConfig& rc = r.config();
  if (rc.eval_episodes == 0)
    core::fail(core::Errc::state, "cfg is NULL and the run config's eval_episodes = 0 (no evaluation): pass a cfg");
  core::eval::Options o;
  o.episodes = rc.eval_episodes;
  o.seed = rc.eval_seed;
  return o;
}

}  // namespace

extern "C" {

DENER_API dener_status dener_run_config_default(dener_run_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    dener::capi::write_default(cfg, struct_size, dener::capi::kRunConfigV1Size, dener::capi::to_c(run::RunConfig{}));
  });
}

DENER_API dener_status dener_run_config_validate(const dener_run_config* cfg) {
  return guard(__func__, [&] { (void)dener::capi::from_c(cfg); });
}

DENER_API dener_status dener_run_create(const char* dir, const dener_world_config* world_cfg,
                                        const dener_trainer_config* trainer_cfg, const dener_run_config* cfg,
                                        const char* note_json, dener_run** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    const std::string d = dir_arg(dir);
    const core::WorldConfig wc = dener::capi::from_c(world_cfg);
    const core::learn::TrainerConfig tc = dener::capi::from_c(trainer_cfg);
    const run::RunConfig rc = dener::capi::from_c(cfg);
    *out = new dener_run(run::Run::create(d, wc, tc, rc, note_arg(note_json)));
  });
}

DENER_API dener_status dener_run_open(const char* dir, const dener_run_config* cfg, const char* note_json,
                                      dener_run** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    const std::string d = dir_arg(dir);
    run::RunConfig rc;
    if (cfg) rc = dener::capi::from_c(cfg);
    *out = new dener_run(run::Run::open(d, cfg ? &rc : nullptr, note_arg(note_json)));
  });
}

DENER_API void dener_run_destroy(dener_run* run) { delete run; }

DENER_API dener_status dener_run_train(dener_run* run, int64_t until, dener_episode_callback callback, void* user) {
  return guard(__func__, [&] {
    run::Run& r = run_of(run);
    core::learn::EpisodeCallback cb;
    if (callback) {
      cb = [&](const core::learn::EpisodeMetrics& m) {
        const dener_episode_metrics c = dener::capi::to_c(m);
        return callback(&c, user) != 0;
      };
    }
    r.train(until, cb);
  });
}

DENER_API dener_status dener_run_evaluate(dener_run* run, const dener_eval_config* cfg, dener_eval_report* report,
                                          dener_eval_callback callback, void* user) {
  return guard(__func__, [&] {
    run::Run& r = run_of(run);
    const core::eval::Options opt = eval_options(r, cfg);
    const size_t report_size = report ? dener::capi::output_size(report, dener::capi::kEvalReportV1Size, "report") : 0;
    core::eval::StopRequest stop;
    if (callback) stop = [&](int64_t done, int64_t total) { return callback(done, total, user) != 0; };
    const core::eval::Report rep = r.evaluate(opt, stop);
    if (report) dener::capi::write_sized(report, dener::capi::to_c(rep), report_size);
  });
}

DENER_API dener_status dener_run_info_get(const dener_run* run, dener_run_info* info) {
  return guard(__func__, [&] {
    const run::Run& r = run_of(run);
    const size_t size = dener::capi::output_size(info, dener::capi::kRunInfoV1Size, "info");
    dener::capi::write_sized(info, to_c(r), size);
  });
}

DENER_API dener_status dener_run_config_get(const dener_run* run, dener_run_config* cfg) {
  return guard(__func__, [&] {
    const run::Run& r = run_of(run);
    const size_t size = dener::capi::output_size(cfg, dener::capi::kRunConfigV1Size, "cfg");
    dener::capi::write_sized(cfg, dener::capi::to_c(r.config()), size);
  });
}

DENER_API dener_status dener_run_trainer_get(dener_run* run, dener_trainer** trainer) {
  return guard(__func__, [&] {
    require_not_null(run, "run");
    require_not_null(trainer, "trainer");
    *trainer = &run->trainer;
  });
}

}  // extern "C"
