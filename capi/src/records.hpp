// Conversions of the records the C ABI passes out (episode metrics, evaluation reports and
// rows) and of the evaluation config, shared by the trainer, evaluation and run entry points.
#pragma once

#include <cstddef>

#include "dener/core/eval/evaluate.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/dener.h"

namespace dener::capi {

inline constexpr size_t kEvalConfigV1Size = sizeof(dener_eval_config);
inline constexpr size_t kEvalReportV1Size = sizeof(dener_eval_report);

dener_episode_metrics to_c(const core::learn::EpisodeMetrics& m);
dener_eval_report to_c(const core::eval::Report& r);
dener_eval_episode to_c(const core::eval::EpisodeResult& e);
dener_eval_config to_c(const core::eval::Options& o);

// The caller's eval config (struct_size checked), validated; throws on error.
core::eval::Options eval_from_c(const dener_eval_config* cfg);

// A report and its rows back in core's form (for dener_eval_report_json); rows[0 .. episodes).
core::eval::Report report_from_c(const dener_eval_report& c, const dener_eval_episode* rows);

}  // namespace dener::capi
