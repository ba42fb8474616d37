// MappoLearner's checkpoint and policy tensors (their names: mappo_learner.hpp).
#include <cmath>
#include <string>

#include "dener/core/error.hpp"
#include "dener/core/learn/mappo/mappo_learner.hpp"

namespace dener::core::learn::mappo {
namespace {

int64_t read_adam_step(const TensorReader& r, const std::string& name) {
  const int64_t t = r.read<int64_t>(name, {})[0];
  if (t < 0 || t > (int64_t{1} << 53))
    fail(Errc::format, r.source() + ": tensor '" + name + "' = " + std::to_string(t) + " is outside [0, 2^53]");
  return t;
}

std::vector<float> to_vector(const Vec& v) { return std::vector<float>(v.data(), v.data() + v.size()); }

void read_vec(const TensorReader& r, const std::string& name, Vec& v) {
  r.read_into<float>(name, {v.size()}, std::span<float>(v.data(), static_cast<size_t>(v.size())));
}

// The first n columns of a column-major matrix: row-major [n, rows] in a file.
std::span<const float> first_cols(const Mat& m, Eigen::Index n) {
  return {m.data(), static_cast<size_t>(m.rows() * n)};
}
std::span<float> first_cols(Mat& m, Eigen::Index n) { return {m.data(), static_cast<size_t>(m.rows() * n)}; }
std::span<const float> first(const Eigen::RowVectorXf& v, Eigen::Index n) { return {v.data(), static_cast<size_t>(n)}; }
std::span<float> first(Eigen::RowVectorXf& v, Eigen::Index n) { return {v.data(), static_cast<size_t>(n)}; }

std::vector<int32_t> layer_sizes(const MlpParams& p) {
  std::vector<int32_t> s{p.in_dim()};
  for (const Mat& w : p.w) s.push_back(static_cast<int32_t>(w.rows()));
  return s;
}

}  // namespace

std::vector<TensorSpec> MappoLearner::tensors(const AgentLayout& layout, const TrainerConfig& cfg) {
  std::vector<TensorSpec> out;
  const auto mlp = [&out](const std::string& prefix, const std::vector<int32_t>& sizes) {
    add_mlp_specs(out, prefix, sizes);
  };
  const std::vector<UnitShape> units = unit_shapes(layout, cfg);
  for (size_t u = 0; u < units.size(); ++u) {
    const std::string n = std::to_string(u);
    for (const char* net : {"actor", "critic"}) {
      const std::vector<int32_t>& s = std::string(net) == "actor" ? units[u].actor : units[u].critic;
      mlp(std::string(net) + "." + n, s);
      mlp("adam." + std::string(net) + "." + n + ".m", s);
      mlp("adam." + std::string(net) + "." + n + ".v", s);
      out.push_back({"adam." + std::string(net) + "." + n + ".t", Dtype::I64, {}});
    }
    out.push_back({"log_std." + n, Dtype::F32, {2}});
    out.push_back({"adam.log_std." + n + ".m", Dtype::F32, {2}});
    out.push_back({"adam.log_std." + n + ".v", Dtype::F32, {2}});
    out.push_back({"value_norm." + n, Dtype::F64, {3}});
  }
  return out;
}

void MappoLearner::save(TensorWriter& w, bool include_storage) const {
  for (size_t i = 0; i < units_.size(); ++i) {
    const Unit& u = units_[i];
    const std::string n = std::to_string(i);
    w.add_mlp("actor." + n, u.actor);
    w.add_mlp("adam.actor." + n + ".m", u.actor_opt.m);
    w.add_mlp("adam.actor." + n + ".v", u.actor_opt.v);
    w.add<int64_t>("adam.actor." + n + ".t", {}, {u.actor_opt.t});
    w.add_mlp("critic." + n, u.critic);
    w.add_mlp("adam.critic." + n + ".m", u.critic_opt.m);
    w.add_mlp("adam.critic." + n + ".v", u.critic_opt.v);
    w.add<int64_t>("adam.critic." + n + ".t", {}, {u.critic_opt.t});
    w.add<float>("log_std." + n, {2}, to_vector(u.log_std));
    w.add<float>("adam.log_std." + n + ".m", {2}, to_vector(u.log_std_opt.m));
    w.add<float>("adam.log_std." + n + ".v", {2}, to_vector(u.log_std_opt.v));
    w.add<double>("value_norm." + n, {3}, {u.value_norm.mean_acc, u.value_norm.sq_acc, u.value_norm.debias});
  }
  if (!include_storage) return;
  const int64_t W = cfg_.n_worlds, rows = int64_t{t_} * W;
  w.add<int64_t>("rollout.cursor", {2}, {t_, epoch_});
  w.add<uint8_t>("rollout.terminated", {rows}, std::vector<uint8_t>(terminated_.begin(), terminated_.begin() + rows));
  w.add<uint8_t>("rollout.ended", {rows}, std::vector<uint8_t>(ended_.begin(), ended_.begin() + rows));
  for (size_t i = 0; i < units_.size(); ++i) {
    const Rollout& r = units_[i].roll;
    const std::string p = "rollout." + std::to_string(i) + ".";
    const int64_t n = rows * static_cast<int64_t>(units_[i].agents.size());
    // Views into the rollout: the writer is used before the learner changes.
    w.add_view<float>(p + "obs", {n, r.obs.rows()}, first_cols(r.obs, n));
    w.add_view<float>(p + "critic_in", {n, r.critic_in.rows()}, first_cols(r.critic_in, n));
    w.add_view<float>(p + "z", {n, 2}, first_cols(r.z, n));
    w.add_view<float>(p + "logp", {n}, first(r.logp, n));
    w.add_view<float>(p + "value", {n}, first(r.value, n));
    w.add_view<float>(p + "next_value", {n}, first(r.next_value, n));
    w.add_view<float>(p + "reward", {n}, first(r.reward, n));
    if (epoch_ > 0) {
      w.add_view<float>(p + "adv", {n}, first(r.adv, n));
      w.add_view<float>(p + "target", {n}, first(r.target, n));
      w.add_view<float>(p + "value_old", {n}, first(r.value_old, n));
    }
  }
}

void MappoLearner::load(const TensorReader& r) {
  for (size_t i = 0; i < units_.size(); ++i) {
    Unit& u = units_[i];
    const std::string n = std::to_string(i);
    r.read_mlp("actor." + n, u.actor);
    r.read_mlp("adam.actor." + n + ".m", u.actor_opt.m);
    r.read_mlp("adam.actor." + n + ".v", u.actor_opt.v);
    u.actor_opt.t = read_adam_step(r, "adam.actor." + n + ".t");
    r.read_mlp("critic." + n, u.critic);
    r.read_mlp("adam.critic." + n + ".m", u.critic_opt.m);
    r.read_mlp("adam.critic." + n + ".v", u.critic_opt.v);
    u.critic_opt.t = read_adam_step(r, "adam.critic." + n + ".t");
    read_vec(r, "log_std." + n, u.log_std);
    read_vec(r, "adam.log_std." + n + ".m", u.log_std_opt.m);
    read_vec(r, "adam.log_std." + n + ".v", u.log_std_opt.v);
    const auto vn = r.read<double>("value_norm." + n, {3});
    if (!std::isfinite(vn[0]) || !std::isfinite(vn[1]) || !(vn[2] >= 0.0 && vn[2] <= 1.0))
      fail(Errc::format, r.source() + ": tensor 'value_norm." + n + "' is not a running mean (finite, debias in [0, 1])");
    u.value_norm = ValueNorm{vn[0], vn[1], vn[2]};
  }
  t_ = epoch_ = 0;
  rollout_loaded_ = r.has("rollout.cursor");
  if (rollout_loaded_) load_rollout(r);
}

void MappoLearner::load_rollout(const TensorReader& r) {
  const auto cursor = r.read<int64_t>("rollout.cursor", {2});
  const int64_t T = cfg_.ppo_rollout_length, W = cfg_.n_worlds;
  // Between epochs (epoch > 0) only a full rollout: the first epoch's GAE needs all its rows.
  if (cursor[0] < 0 || cursor[0] > T || cursor[1] < 0 || cursor[1] >= cfg_.ppo_epochs || (cursor[1] > 0 && cursor[0] != T))
    fail(Errc::format, r.source() + ": tensor 'rollout.cursor' = [" + std::to_string(cursor[0]) + ", " +
                           std::to_string(cursor[1]) + "] is no rollout of " + std::to_string(T) + " steps and " +
                           std::to_string(cfg_.ppo_epochs) + " epochs");
  const int64_t rows = cursor[0] * W;
  const auto flags = [&](const char* name, std::vector<uint8_t>& dst) {
    r.read_into<uint8_t>(name, {rows}, std::span<uint8_t>(dst.data(), static_cast<size_t>(rows)));
  };
  flags("rollout.terminated", terminated_);
  flags("rollout.ended", ended_);
  for (size_t i = 0; i < units_.size(); ++i) {
    Rollout& ro = units_[i].roll;
    const std::string p = "rollout." + std::to_string(i) + ".";
    const int64_t n = rows * static_cast<int64_t>(units_[i].agents.size());
    r.read_into<float>(p + "obs", {n, ro.obs.rows()}, first_cols(ro.obs, n));
    r.read_into<float>(p + "critic_in", {n, ro.critic_in.rows()}, first_cols(ro.critic_in, n));
    r.read_into<float>(p + "z", {n, 2}, first_cols(ro.z, n));
    r.read_into<float>(p + "logp", {n}, first(ro.logp, n));
    r.read_into<float>(p + "value", {n}, first(ro.value, n));
    r.read_into<float>(p + "next_value", {n}, first(ro.next_value, n));
    r.read_into<float>(p + "reward", {n}, first(ro.reward, n));
    if (cursor[1] > 0) {
      r.read_into<float>(p + "adv", {n}, first(ro.adv, n));
      r.read_into<float>(p + "target", {n}, first(ro.target, n));
      r.read_into<float>(p + "value_old", {n}, first(ro.value_old, n));
    }
  }
  t_ = static_cast<int32_t>(cursor[0]);
  epoch_ = static_cast<int32_t>(cursor[1]);
}

void MappoLearner::save_actors(TensorWriter& w) const {
  for (size_t u = 0; u < units_.size(); ++u) w.add_mlp("actor." + std::to_string(u), units_[u].actor);
}

std::vector<ActorUnit> MappoLearner::actor_units() const {
  std::vector<ActorUnit> out;
  for (const Unit& u : units_) out.push_back(ActorUnit{u.agents, u.obs_dim, layer_sizes(u.actor)});
  return out;
}

}  // namespace dener::core::learn::mappo
