#include "dener/core/learn/config_json.hpp"

#include <nlohmann/json.hpp>

#include "dener/core/error.hpp"

namespace dener::core::learn {
namespace {

using nlohmann::json;

const char* const kObs[] = {"mpe", "local"};
const char* const kReward[] = {"mpe", "dener"};
const char* const kProtocol[] = {"none", "cr", "knn"};
const char* const kSemantics[] = {"walks", "shortest"};
const char* const kBound[] = {"exp", "mpe_scaled"};
const char* const kCapture[] = {"shared", "individual"};
const char* const kCritic[] = {"state", "obs"};

template <class E, size_t N>
std::string name(E e, const char* const (&names)[N]) {
  const auto i = static_cast<size_t>(e);
  return i < N ? names[i] : std::to_string(i);
}

// Reads j[key] with the field's type; missing keys and wrong types name the key.
class Reader {
 public:
  Reader(const std::string& text, const std::string& source) : source_(source) {
    try {
      j_ = json::parse(text);
    } catch (const json::exception& e) {
      fail(Errc::format, source_ + ": config is not valid JSON: " + e.what());
    }
    if (!j_.is_object()) fail(Errc::format, source_ + ": config is not a JSON object");
  }
  template <class T>
  void get(const char* key, T& out) const {
    const auto it = j_.find(key);
    if (it == j_.end()) fail(Errc::format, source_ + ": config has no key '" + key + "'");
    try {
      out = it->get<T>();
    } catch (const json::exception&) {
      fail(Errc::format, source_ + ": config key '" + key + "' has the wrong type");
    }
  }
  template <class E, size_t N>
  void get_enum(const char* key, E& out, const char* const (&names)[N]) const {
    std::string s;
    get(key, s);
    for (size_t i = 0; i < N; ++i)
      if (s == names[i]) {
        out = static_cast<E>(i);
        return;
      }
    fail(Errc::format, source_ + ": config key '" + key + "' has unknown value '" + s + "'");
  }

 private:
  std::string source_;
  json j_;
};

}  // namespace

std::string to_json(const WorldConfig& c) {
  json j;
  j["n_pursuers"] = c.n_pursuers;
  j["n_evaders"] = c.n_evaders;
  j["n_obstacles"] = c.n_obstacles;
  j["arena_half_size"] = c.arena_half_size;
  j["pursuer_radius"] = c.pursuer_radius;
  j["pursuer_accel"] = c.pursuer_accel;
  j["pursuer_max_speed"] = c.pursuer_max_speed;
  j["evader_radius"] = c.evader_radius;
  j["evader_accel"] = c.evader_accel;
  j["evader_max_speed"] = c.evader_max_speed;
  j["obstacle_radius"] = c.obstacle_radius;
  j["dt"] = c.dt;
  j["damping"] = c.damping;
  j["mass"] = c.mass;
  j["contact_force"] = c.contact_force;
  j["contact_margin"] = c.contact_margin;
  j["episode_length"] = c.episode_length;
  j["obs_mode"] = name(c.obs_mode, kObs);
  j["local_k_obstacles"] = c.local_k_obstacles;
  j["local_k_agents"] = c.local_k_agents;
  j["sensing_range"] = c.sensing_range;
  j["seed"] = std::to_string(c.seed);  // as text: JSON numbers lose 64-bit integers
  j["reward_mode"] = name(c.reward_mode, kReward);
  j["protocol"] = name(c.protocol, kProtocol);
  j["d_cr"] = c.d_cr;
  j["knn_k"] = c.knn_k;
  j["hops"] = c.hops;
  j["np_semantics"] = name(c.np_semantics, kSemantics);
  j["np_weights"] = c.np_weights;
  j["bound_form"] = name(c.bound_form, kBound);
  j["bound_cap"] = c.bound_cap;
  j["w_collision"] = c.w_collision;
  j["w_capture"] = c.w_capture;
  j["capture_mode"] = name(c.capture_mode, kCapture);
  j["w_distance"] = c.w_distance;
  return j.dump();
}

std::string to_json(const TrainerConfig& c) {
  json j;
  j["hidden"] = c.hidden;
  j["layers"] = c.layers;
  j["actor_lr"] = c.actor_lr;
  j["critic_lr"] = c.critic_lr;
  j["gamma"] = c.gamma;
  j["tau"] = c.tau;
  j["batch_size"] = c.batch_size;
  j["update_every"] = c.update_every;
  j["learning_starts"] = c.learning_starts;
  j["replay_capacity"] = c.replay_capacity;
  j["grad_clip"] = c.grad_clip;
  j["actor_reg"] = c.actor_reg;
  j["noise_start"] = c.noise_start;
  j["noise_end"] = c.noise_end;
  j["noise_decay_episodes"] = c.noise_decay_episodes;
  j["critic_input"] = name(c.critic_input, kCritic);
  j["share_pursuers"] = c.share_pursuers;
  j["twin_critics"] = c.twin_critics;
  j["target_noise"] = c.target_noise;
  j["target_noise_clip"] = c.target_noise_clip;
  j["policy_delay"] = c.policy_delay;
  j["n_worlds"] = c.n_worlds;
  j["n_threads"] = c.n_threads;
  j["seed"] = std::to_string(c.seed);
  return j.dump();
}

namespace {
uint64_t parse_seed(const Reader& r, const std::string& source) {
  std::string s;
  r.get("seed", s);
  try {
    size_t used = 0;
    const unsigned long long v = std::stoull(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    fail(Errc::format, source + ": config key 'seed' is not an unsigned integer: '" + s + "'");
  }
}
}  // namespace

WorldConfig world_config_from_json(const std::string& text, const std::string& source) {
  const Reader r(text, source);
  WorldConfig c;
  r.get("n_pursuers", c.n_pursuers);
  r.get("n_evaders", c.n_evaders);
  r.get("n_obstacles", c.n_obstacles);
  r.get("arena_half_size", c.arena_half_size);
  r.get("pursuer_radius", c.pursuer_radius);
  r.get("pursuer_accel", c.pursuer_accel);
  r.get("pursuer_max_speed", c.pursuer_max_speed);
  r.get("evader_radius", c.evader_radius);
  r.get("evader_accel", c.evader_accel);
  r.get("evader_max_speed", c.evader_max_speed);
  r.get("obstacle_radius", c.obstacle_radius);
  r.get("dt", c.dt);
  r.get("damping", c.damping);
  r.get("mass", c.mass);
  r.get("contact_force", c.contact_force);
  r.get("contact_margin", c.contact_margin);
  r.get("episode_length", c.episode_length);
  r.get_enum("obs_mode", c.obs_mode, kObs);
  r.get("local_k_obstacles", c.local_k_obstacles);
  r.get("local_k_agents", c.local_k_agents);
  r.get("sensing_range", c.sensing_range);
  c.seed = parse_seed(r, source);
  r.get_enum("reward_mode", c.reward_mode, kReward);
  r.get_enum("protocol", c.protocol, kProtocol);
  r.get("d_cr", c.d_cr);
  r.get("knn_k", c.knn_k);
  r.get("hops", c.hops);
  r.get_enum("np_semantics", c.np_semantics, kSemantics);
  r.get("np_weights", c.np_weights);
  r.get_enum("bound_form", c.bound_form, kBound);
  r.get("bound_cap", c.bound_cap);
  r.get("w_collision", c.w_collision);
  r.get("w_capture", c.w_capture);
  r.get_enum("capture_mode", c.capture_mode, kCapture);
  r.get("w_distance", c.w_distance);
  try {
    validate(c);
  } catch (const Error& e) {
    fail(Errc::format, source + ": " + e.what());
  }
  return c;
}

TrainerConfig trainer_config_from_json(const std::string& text, const std::string& source) {
  const Reader r(text, source);
  TrainerConfig c;
  r.get("hidden", c.hidden);
  r.get("layers", c.layers);
  r.get("actor_lr", c.actor_lr);
  r.get("critic_lr", c.critic_lr);
  r.get("gamma", c.gamma);
  r.get("tau", c.tau);
  r.get("batch_size", c.batch_size);
  r.get("update_every", c.update_every);
  r.get("learning_starts", c.learning_starts);
  r.get("replay_capacity", c.replay_capacity);
  r.get("grad_clip", c.grad_clip);
  r.get("actor_reg", c.actor_reg);
  r.get("noise_start", c.noise_start);
  r.get("noise_end", c.noise_end);
  r.get("noise_decay_episodes", c.noise_decay_episodes);
  r.get_enum("critic_input", c.critic_input, kCritic);
  r.get("share_pursuers", c.share_pursuers);
  r.get("twin_critics", c.twin_critics);
  r.get("target_noise", c.target_noise);
  r.get("target_noise_clip", c.target_noise_clip);
  r.get("policy_delay", c.policy_delay);
  r.get("n_worlds", c.n_worlds);
  r.get("n_threads", c.n_threads);
  c.seed = parse_seed(r, source);
  try {
    validate(c);
  } catch (const Error& e) {
    fail(Errc::format, source + ": " + e.what());
  }
  return c;
}

}  // namespace dener::core::learn
