// Policy files and checkpoints (core/learn/checkpoint.hpp, policy.hpp): an exported policy acts
// as the trainer's deterministic actors do; the file is a plain safetensors file (read here
// byte by byte, without dener's reader) with format "dener-policy-v1"; every kind of broken
// file is rejected with Errc::format (or io) and a message that says what is wrong; a checkpoint
// loads as a policy; and Policy::act allocates nothing.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "temp_dir.hpp"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/maddpg/maddpg_learner.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"

namespace {

namespace fs = std::filesystem;
using dener::core::Errc;
using dener::core::Error;
using dener::core::Protocol;
using dener::core::Rng;
using dener::core::World;
using dener::core::WorldConfig;
using namespace dener::core::learn;
using dener::core::learn::maddpg::MaddpgLearner;
using dener::core::learn::maddpg::Unit;
using nlohmann::json;

using dener::test::TempDir;

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

WorldConfig world(int32_t n_pursuers, int32_t n_obstacles) {
  WorldConfig w;
  w.n_pursuers = n_pursuers;
  w.n_evaders = 1;
  w.n_obstacles = n_obstacles;
  w.protocol = Protocol::knn;
  return w;
}

TrainerConfig trainer_cfg(bool share) {
  TrainerConfig c;
  c.hidden = 16;
  c.batch_size = 64;
  c.learning_starts = 256;
  c.update_every = 25;
  c.replay_capacity = 2000;
  c.n_worlds = 2;
  c.share_pursuers = share;
  c.seed = 99;
  return c;
}

// A trainer that has done some update rounds (biases no longer zero).
std::unique_ptr<Trainer> trained(bool share, int32_t n_pursuers = 3, int32_t n_obstacles = 2) {
  auto t = std::make_unique<Trainer>(world(n_pursuers, n_obstacles), trainer_cfg(share));
  t->train(30, nullptr);
  if (t->update_rounds() == 0) throw std::runtime_error("no update rounds");
  return t;
}

// Observations of real rollouts and random ones, [A][obs_stride] each.
std::vector<std::vector<double>> observations(const Trainer& t, int n_random) {
  std::vector<std::vector<double>> out;
  World w(t.world_config());
  const size_t len = static_cast<size_t>(w.n_agents() * w.obs_stride());
  Rng rng(4);
  for (int e = 0; e < 3; ++e) {
    w.reset_seeded(static_cast<uint64_t>(e));
    for (int s = 0; s < 25; ++s) {
      std::vector<double> obs(len), u(static_cast<size_t>(2 * w.n_agents()));
      w.observe(obs.data(), w.obs_stride());
      out.push_back(obs);
      for (double& x : u) x = rng.uniform(-1.0, 1.0);
      w.step(u.data());
    }
  }
  for (int k = 0; k < n_random; ++k) {
    std::vector<double> obs(len);
    for (double& x : obs) x = rng.uniform(-3.0, 3.0);
    out.push_back(obs);
  }
  return out;
}

// Largest |Policy::act - Trainer::act(explore = false)| over every agent and observation.
double max_policy_gap(Trainer& t, Policy& p, const std::vector<std::vector<double>>& all_obs) {
  const int32_t na = t.layout().n_agents, stride = t.layout().obs_stride;
  double gap = 0.0;
  std::vector<double> joint(static_cast<size_t>(2 * na));
  for (const auto& obs : all_obs) {
    t.act(obs.data(), joint.data(), false);
    for (int32_t i = 0; i < na; ++i) {
      double a[2];
      p.act(i, obs.data() + static_cast<size_t>(i) * stride, a);
      gap = std::max({gap, std::abs(a[0] - joint[2 * i]), std::abs(a[1] - joint[2 * i + 1])});
    }
  }
  return gap;
}

// ---------------------------------------------------------------------------------------------

// Tolerance: Policy::act is a matrix-vector product per layer for one sample, Trainer::act a
// batched matrix-matrix product; both are float32 and Eigen may sum in different orders (GEMV
// vs GEMM kernels, FMA), so the pre-tanh values can differ in the last bits (~1e-7 relative),
// never more. 1e-6 on the tanh output bounds that with margin.
TEST(PolicyFile, ActsLikeTheTrainersDeterministicActors) {
  TempDir dir;
  for (bool share : {false, true}) {
    SCOPED_TRACE(share ? "shared pursuers" : "one actor per agent");
    auto t = trained(share);
    export_policy(*t, dir.file("p.safetensors"));
    Policy p = Policy::load(dir.file("p.safetensors"));
    ASSERT_EQ(p.n_agents(), 4);
    World w(t->world_config());
    for (int32_t i = 0; i < 4; ++i) EXPECT_EQ(p.obs_dim(i), w.obs_dim(i));
    EXPECT_EQ(p.world_config().n_obstacles, 2);
    EXPECT_EQ(p.world_config().protocol, Protocol::knn);
    const auto obs = observations(*t, 200);
    const double gap = max_policy_gap(*t, p, obs);
    std::cout << "[ policy ] max |Policy::act - Trainer::act| = " << gap << (share ? " (shared)\n" : "\n");
    EXPECT_LE(gap, 1e-6);
  }
}

TEST(PolicyFile, IsAPlainSafetensorsFileWithTheActorsRowMajor) {
  TempDir dir;
  auto t = trained(false);
  const std::string path = dir.file("p.safetensors");
  export_policy(*t, path);
  const std::vector<char> bytes = read_bytes(path);
  ASSERT_GE(bytes.size(), 8u);
  uint64_t n = 0;
  for (int k = 7; k >= 0; --k) n = (n << 8) | static_cast<unsigned char>(bytes[static_cast<size_t>(k)]);  // LE
  ASSERT_LE(8 + n, bytes.size());
  EXPECT_EQ((8 + n) % 8, 0u) << "the byte buffer starts 8-byte aligned";
  const json header = json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<std::ptrdiff_t>(n));
  ASSERT_TRUE(header.contains("__metadata__"));
  const json& meta = header["__metadata__"];
  EXPECT_EQ(meta.at("format"), "dener-policy-v1");
  EXPECT_TRUE(meta.at("dener_version").is_string());
  const json wc = json::parse(meta.at("world_config").get<std::string>());
  EXPECT_EQ(wc.at("n_pursuers"), 3);
  EXPECT_EQ(wc.at("n_obstacles"), 2);
  const json units = json::parse(meta.at("units").get<std::string>());
  const auto& learner_units = dynamic_cast<const MaddpgLearner&>(t->learner()).maddpg().units();
  ASSERT_EQ(units.size(), learner_units.size());

  const uint64_t data_len = bytes.size() - 8 - n;
  uint64_t covered = 0;
  size_t n_tensors = 0;
  for (size_t u = 0; u < units.size(); ++u) {
    const Unit& unit = learner_units[u];
    EXPECT_EQ(units[u].at("agents").get<std::vector<int32_t>>(), unit.agents);
    EXPECT_EQ(units[u].at("obs_dim"), unit.obs_dim);
    for (int32_t l = 0; l < unit.actor.n_layers(); ++l) {
      for (int kind = 0; kind < 2; ++kind) {
        const std::string name = "actor." + std::to_string(u) + (kind == 0 ? ".w" : ".b") + std::to_string(l);
        ASSERT_TRUE(header.contains(name)) << name;
        const json& e = header[name];
        EXPECT_EQ(e.at("dtype"), "F32");
        const auto shape = e.at("shape").get<std::vector<int64_t>>();
        const auto off = e.at("data_offsets").get<std::vector<uint64_t>>();
        ASSERT_EQ(off.size(), 2u);
        ASSERT_LE(off[1], data_len);
        covered += off[1] - off[0];
        ++n_tensors;
        const char* base = bytes.data() + 8 + n + off[0];
        if (kind == 0) {
          const Mat& w = unit.actor.w[static_cast<size_t>(l)];
          ASSERT_EQ(shape, (std::vector<int64_t>{w.rows(), w.cols()})) << name << " is [out, in] like torch Linear";
          ASSERT_EQ(off[1] - off[0], sizeof(float) * static_cast<size_t>(w.size()));
          for (Eigen::Index i = 0; i < w.rows(); ++i)
            for (Eigen::Index j = 0; j < w.cols(); ++j) {
              float v;
              std::memcpy(&v, base + sizeof(float) * static_cast<size_t>(i * w.cols() + j), sizeof v);
              ASSERT_EQ(v, w(i, j)) << name << "[" << i << ", " << j << "]";
            }
        } else {
          const Vec& b = unit.actor.b[static_cast<size_t>(l)];
          ASSERT_EQ(shape, std::vector<int64_t>{b.size()});
          for (Eigen::Index i = 0; i < b.size(); ++i) {
            float v;
            std::memcpy(&v, base + sizeof(float) * static_cast<size_t>(i), sizeof v);
            ASSERT_EQ(v, b[i]) << name;
          }
        }
      }
    }
  }
  EXPECT_EQ(header.size(), n_tensors + 1) << "only the actors (and __metadata__)";
  EXPECT_EQ(covered, data_len) << "the tensors fill the byte buffer";
}

// ---------------------------------------------------------------------------------------------
// Rejections.

void expect_rejected(const std::function<void()>& load, Errc code, const std::vector<std::string>& phrases,
                     const std::string& what) {
  try {
    load();
    ADD_FAILURE() << what << ": accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << what << ": " << e.what();
    const std::string msg = e.what();
    for (const std::string& p : phrases)
      EXPECT_NE(msg.find(p), std::string::npos) << what << ": message lacks '" << p << "': " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not a dener::core::Error: " << e.what();
  }
}

void expect_policy_rejected(const std::string& path, Errc code, const std::vector<std::string>& phrases,
                            const std::string& what) {
  expect_rejected([&] { (void)Policy::load(path); }, code, phrases, what);
}

// A safetensors file as editable parts.
struct Parts {
  struct Tensor {
    Dtype dtype;
    std::vector<int64_t> shape;
    std::vector<std::byte> data;
  };
  std::map<std::string, Tensor> tensors;
  std::map<std::string, std::string> meta;

  static Parts read(const std::string& path) {
    const SafetensorsFile f = load_safetensors(path);
    Parts p;
    p.meta = f.metadata();
    for (const std::string& n : f.names()) {
      const auto b = f.bytes(n);
      p.tensors[n] = Tensor{f.info(n).dtype, f.info(n).shape, std::vector<std::byte>(b.begin(), b.end())};
    }
    return p;
  }
  void write(const std::string& path) const {
    std::vector<TensorView> views;
    for (const auto& [n, t] : tensors) views.push_back(TensorView{n, t.dtype, t.shape, t.data.data(), t.data.size()});
    save_safetensors(path, views, meta);
  }
};

class PolicyReject : public ::testing::Test {
 protected:
  void SetUp() override {
    trainer_ = trained(false);
    good_ = dir_.file("good.safetensors");
    export_policy(*trainer_, good_);
    bytes_ = read_bytes(good_);
    for (int k = 7; k >= 0; --k) header_len_ = (header_len_ << 8) | static_cast<unsigned char>(bytes_[static_cast<size_t>(k)]);
  }
  std::string edited(const std::string& name, const std::function<void(Parts&)>& edit) {
    Parts p = Parts::read(good_);
    edit(p);
    const std::string path = dir_.file(name);
    p.write(path);
    return path;
  }

  TempDir dir_;
  std::unique_ptr<Trainer> trainer_;
  std::string good_;
  std::vector<char> bytes_;
  uint64_t header_len_ = 0;
};

TEST_F(PolicyReject, TruncatedFiles) {
  const size_t h = 8 + static_cast<size_t>(header_len_);
  ASSERT_LT(h, bytes_.size());
  struct Cut {
    size_t at;
    std::string phrase;
  };
  const std::vector<Cut> cuts = {{0, "shorter than the 8-byte"},
                                 {5, "shorter than the 8-byte"},
                                 {8, "header length"},
                                 {8 + h / 3, "header length"},
                                 {h - 1, "header length"},
                                 {h, "truncated"},
                                 {h + 7, "truncated"},
                                 {(h + bytes_.size()) / 2, "truncated"},
                                 {bytes_.size() - 1, "truncated"}};
  for (const Cut& c : cuts) {
    const std::string path = dir_.file("cut" + std::to_string(c.at));
    write_bytes(path, std::vector<char>(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(c.at)));
    expect_policy_rejected(path, Errc::format, {path, c.phrase}, "cut at " + std::to_string(c.at));
    // load_checkpoint rejects it just as clearly.
    expect_rejected([&] { (void)load_checkpoint(path); }, Errc::format, {path}, "checkpoint cut " + std::to_string(c.at));
  }
}

TEST_F(PolicyReject, CorruptHeader) {
  {
    std::vector<char> b = bytes_;
    b[8] = '#';  // the header's opening brace
    const std::string path = dir_.file("brace");
    write_bytes(path, b);
    expect_policy_rejected(path, Errc::format, {path, "not valid JSON"}, "corrupt brace");
  }
  {
    std::vector<char> b = bytes_;
    b[8 + header_len_ / 2] = '\x01';  // a control byte inside the header
    const std::string path = dir_.file("ctl");
    write_bytes(path, b);
    expect_policy_rejected(path, Errc::format, {path, "JSON"}, "control byte");
  }
  {
    std::vector<char> b = bytes_;
    b[7] = '\x7f';  // the header length's top byte: far beyond the file
    const std::string path = dir_.file("len");
    write_bytes(path, b);
    expect_policy_rejected(path, Errc::format, {path, "header length"}, "huge header length");
  }
  {
    // The "units" metadata is not JSON.
    const std::string path = edited("units", [](Parts& p) { p.meta["units"] = "[{\"agents\": [0"; });
    expect_policy_rejected(path, Errc::format, {path, "units"}, "units not JSON");
  }
  {
    const std::string path = edited("wcjson", [](Parts& p) { p.meta["world_config"] = "{not json"; });
    expect_policy_rejected(path, Errc::format, {path, "not valid JSON"}, "world_config not JSON");
  }
}

TEST_F(PolicyReject, WrongFormatString) {
  const std::string v999 = edited("v999", [](Parts& p) { p.meta["format"] = "dener-policy-v999"; });
  expect_policy_rejected(v999, Errc::format, {v999, "'dener-policy-v999'", "dener-policy-v1"}, "format v999");
  const std::string none = edited("noformat", [](Parts& p) { p.meta.erase("format"); });
  expect_policy_rejected(none, Errc::format, {none, "format"}, "no format");
  // A policy file is not a checkpoint.
  expect_rejected([&] { (void)load_checkpoint(good_); }, Errc::format, {good_, "dener-checkpoint-v1"},
                  "policy as checkpoint");
}

TEST_F(PolicyReject, WrongShapes) {
  // A world config with more obstacles: the actors' observation size no longer matches.
  const std::string obst = edited("obst", [](Parts& p) {
    json wc = json::parse(p.meta["world_config"]);
    wc["n_obstacles"] = 4;
    p.meta["world_config"] = wc.dump();
  });
  expect_policy_rejected(obst, Errc::format, {obst, "observations of size"}, "n_obstacles tampered");
  // One weight rewritten with another shape (and the matching number of bytes).
  const std::string w0 = edited("w0", [](Parts& p) {
    Parts::Tensor& t = p.tensors.at("actor.0.w0");
    t.shape[1] += 1;
    t.data.resize(t.data.size() + sizeof(float) * static_cast<size_t>(t.shape[0]));
  });
  expect_policy_rejected(w0, Errc::format, {w0, "'actor.0.w0'", "has shape", "expected"}, "w0 reshaped");
  // The right shape in the wrong dtype.
  const std::string f64 = edited("f64", [](Parts& p) {
    Parts::Tensor& t = p.tensors.at("actor.1.b0");
    t.dtype = Dtype::F64;
    t.data.resize(t.data.size() * 2);
  });
  expect_policy_rejected(f64, Errc::format, {f64, "'actor.1.b0'", "dtype F64", "expected F32"}, "b0 as F64");
  // Units whose layer sizes do not map observations to 2 actions.
  const std::string sizes = edited("sizes", [](Parts& p) {
    json u = json::parse(p.meta["units"]);
    u[0]["sizes"].back() = 3;
    p.meta["units"] = u.dump();
  });
  expect_policy_rejected(sizes, Errc::format, {sizes, "unit 0"}, "sizes tampered");
  // A unit for an agent that does not exist; an agent without an actor.
  const std::string agent = edited("agent", [](Parts& p) {
    json u = json::parse(p.meta["units"]);
    u[0]["agents"] = {7};
    p.meta["units"] = u.dump();
  });
  expect_policy_rejected(agent, Errc::format, {agent, "agent 7"}, "agent out of range");
  const std::string orphan = edited("orphan", [](Parts& p) {
    json u = json::parse(p.meta["units"]);
    u.erase(u.size() - 1);
    p.meta["units"] = u.dump();
  });
  expect_policy_rejected(orphan, Errc::format, {orphan, "no actor for agent 3"}, "evader without actor");
}

TEST_F(PolicyReject, MissingTensorAndMissingFile) {
  const std::string missing = edited("missing", [](Parts& p) { p.tensors.erase("actor.2.b1"); });
  expect_policy_rejected(missing, Errc::format, {missing, "no tensor 'actor.2.b1'"}, "missing tensor");
  const std::string nowhere = dir_.file("does-not-exist.safetensors");
  expect_policy_rejected(nowhere, Errc::io, {nowhere, "cannot open"}, "missing file");
  expect_rejected([&] { (void)load_checkpoint(nowhere); }, Errc::io, {nowhere}, "missing checkpoint");
  expect_policy_rejected(dir_.path().string(), Errc::io, {"not a regular file"}, "a directory");
}

// A policy with one NaN or Inf parameter used to load and make dener_policy_act return a NaN
// action with DENER_OK (issue 12): it is refused at load, naming the file, the tensor and the element.
TEST_F(PolicyReject, NonFiniteParameters) {
  auto poison = [](Parts::Tensor& t, size_t element, float v) {
    ASSERT_LE(sizeof(float) * (element + 1), t.data.size());
    std::memcpy(t.data.data() + sizeof(float) * element, &v, sizeof v);
  };
  const std::string nan_w = edited("nan_w", [&](Parts& p) { poison(p.tensors.at("actor.0.w1"), 3, std::nanf("")); });
  expect_policy_rejected(nan_w, Errc::format, {nan_w, "'actor.0.w1'", "element 3 is NaN", "finite"}, "NaN weight");
  const std::string inf_b = edited("inf_b", [&](Parts& p) {
    poison(p.tensors.at("actor.2.b0"), 0, -std::numeric_limits<float>::infinity());
  });
  expect_policy_rejected(inf_b, Errc::format, {inf_b, "'actor.2.b0'", "element 0 is infinite"}, "-Inf bias");
  // The largest finite float still loads: only NaN and Inf are refused.
  const std::string big = edited("big", [&](Parts& p) {
    poison(p.tensors.at("actor.1.w0"), 0, std::numeric_limits<float>::max());
  });
  EXPECT_NO_THROW((void)Policy::load(big));
}

// A checkpoint's networks and Adam moments go through the same check on resume.
TEST(CheckpointFile, RejectsNonFiniteParameters) {
  TempDir dir;
  auto t = trained(false);
  const std::string ckpt = dir.file("c.safetensors");
  save_checkpoint(*t, ckpt, true);
  for (const std::string name : {"actor.0.w0", "critic_target.1.0.b1", "adam.critic.0.0.v.w1"}) {
    Parts p = Parts::read(ckpt);
    const float nan = std::nanf("");
    std::memcpy(p.tensors.at(name).data.data(), &nan, sizeof nan);
    const std::string path = dir.file("nan_" + name);
    p.write(path);
    expect_rejected([&] { (void)load_checkpoint(path); }, Errc::format, {path, "'" + name + "'", "NaN"}, name);
  }
}

// fuzz_checkpoint_load's finding: a checkpoint whose parameters are finite but huge (target
// networks and Adam moments near 1e37, as in tests/fuzz/regressions/fuzz_checkpoint_load/)
// loads, and its first update rounds overflow into NaN. Saving or exporting that trainer must
// then be refused (Errc::state, nothing written), not write a file that load refuses.
TEST(CheckpointFile, ATrainerWhoseTrainingDivergedIsNotSaved) {
  TempDir dir;
  auto t = trained(false);
  const std::string ckpt = dir.file("c.safetensors");
  save_checkpoint(*t, ckpt, true);
  Parts p = Parts::read(ckpt);
  for (auto& [name, tensor] : p.tensors) {
    if (tensor.dtype != Dtype::F32 || !(name.starts_with("adam.") || name.find("_target.") != std::string::npos)) continue;
    const float huge = 1e37f;
    for (size_t i = 0; i + sizeof huge <= tensor.data.size(); i += sizeof huge) std::memcpy(&tensor.data[i], &huge, sizeof huge);
  }
  const std::string huge_path = dir.file("huge.safetensors");
  p.write(huge_path);
  auto loaded = load_checkpoint(huge_path);  // finite: it loads
  // The diverged actors' NaN actions stop training as the trainer's state; it keeps its NaN
  // parameters.
  try {
    loaded->train(4, nullptr);
    ADD_FAILURE() << "training on from 1e37 moments did not diverge: the test input no longer tests anything";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::state) << e.what();
    EXPECT_NE(std::string(e.what()).find("training diverged"), std::string::npos) << e.what();
  }
  for (const std::string& out : {dir.file("again.safetensors"), dir.file("policy.safetensors")}) {
    const bool is_policy = out == dir.file("policy.safetensors");
    try {
      if (is_policy)
        export_policy(*loaded, out);
      else
        save_checkpoint(*loaded, out, true);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::state) << e.what();
      EXPECT_NE(std::string(e.what()).find("no longer finite"), std::string::npos) << e.what();
      EXPECT_FALSE(fs::exists(out)) << out;
      continue;
    }
    // Written: then it loads.
    if (is_policy)
      EXPECT_NO_THROW((void)Policy::load(out));
    else
      EXPECT_NO_THROW((void)load_checkpoint(out));
  }
}

// ---------------------------------------------------------------------------------------------
// Checkpoints.

TEST(CheckpointFile, LoadsAsAPolicyAndRoundTripsExactly) {
  TempDir dir;
  for (bool share : {false, true}) {
    SCOPED_TRACE(share ? "shared" : "separate");
    auto t = trained(share);
    const std::string ckpt = dir.file("c.safetensors"), pol = dir.file("p.safetensors");
    save_checkpoint(*t, ckpt, true);
    export_policy(*t, pol);
    EXPECT_EQ(load_safetensors(ckpt).metadata_value("format"), "dener-checkpoint-v1");
    Policy from_ckpt = Policy::load(ckpt);
    Policy from_pol = Policy::load(pol);
    const auto obs = observations(*t, 50);
    const int32_t stride = t->layout().obs_stride;
    for (const auto& o : obs)
      for (int32_t i = 0; i < from_pol.n_agents(); ++i) {
        double a[2], b[2];
        from_ckpt.act(i, o.data() + static_cast<size_t>(i) * stride, a);
        from_pol.act(i, o.data() + static_cast<size_t>(i) * stride, b);
        ASSERT_EQ(a[0], b[0]);  // the same weights through the same code: bit-identical
        ASSERT_EQ(a[1], b[1]);
      }
    EXPECT_LE(max_policy_gap(*t, from_ckpt, obs), 1e-6);
    // load + save reproduces every tensor.
    const auto loaded = load_checkpoint(ckpt);
    save_checkpoint(*loaded, dir.file("again.safetensors"), true);
    const SafetensorsFile a = load_safetensors(ckpt), b = load_safetensors(dir.file("again.safetensors"));
    ASSERT_EQ(a.names(), b.names());
    for (const std::string& n : a.names()) {
      const auto x = a.bytes(n), y = b.bytes(n);
      ASSERT_EQ(x.size(), y.size()) << n;
      EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size()), 0) << n;
    }
    EXPECT_EQ(a.metadata(), b.metadata());
  }
}

TEST(CheckpointFile, RejectsTamperedCheckpoints) {
  TempDir dir;
  auto t = trained(false);
  const std::string ckpt = dir.file("c.safetensors");
  save_checkpoint(*t, ckpt, true);
  auto tamper = [&](const std::string& name, const std::function<void(Parts&)>& edit) {
    Parts p = Parts::read(ckpt);
    edit(p);
    const std::string path = dir.file(name);
    p.write(path);
    return path;
  };
  const std::string hidden = tamper("hidden", [](Parts& p) {
    json c = json::parse(p.meta["trainer_config"]);
    c["hidden"] = 32;
    p.meta["trainer_config"] = c.dump();
  });
  expect_rejected([&] { (void)load_checkpoint(hidden); }, Errc::format, {hidden, "wrong-shape"}, "hidden tampered");
  const std::string moment = tamper("moment", [](Parts& p) { p.tensors.erase("adam.critic.1.0.v.w1"); });
  expect_rejected([&] { (void)load_checkpoint(moment); }, Errc::format, {moment, "no tensor 'adam.critic.1.0.v.w1'"},
                  "missing Adam moment");
  // A key this library does not know: a file from a newer dener, refused naming the key and both
  // versions. (A missing key is the opposite case, a file from an older dener: it loads with the
  // default; see MissingConfigKeysTakeTheirDefaults.)
  const std::string key = tamper("key", [](Parts& p) {
    json c = json::parse(p.meta["trainer_config"]);
    c["gamma_schedule"] = "cosine";
    p.meta["trainer_config"] = c.dump();
    p.meta["dener_version"] = "9.9.0";
  });
  expect_rejected([&] { (void)load_checkpoint(key); }, Errc::format,
                  {key, "'gamma_schedule'", "not known to dener", "written by dener 9.9.0"}, "unknown config key");
  const std::string cursor = tamper("cursor", [](Parts& p) {
    auto& c = p.tensors.at("replay.cursor");
    int64_t v[2];
    std::memcpy(v, c.data.data(), sizeof v);
    v[1] = v[0] + 5;  // next beyond size on a buffer that is not full
    std::memcpy(c.data.data(), v, sizeof v);
  });
  expect_rejected([&] { (void)load_checkpoint(cursor); }, Errc::format, {"replay cursor"}, "bad replay cursor");
  const std::string rows = tamper("rows", [](Parts& p) {
    auto& o = p.tensors.at("replay.obs");
    o.shape[0] -= 1;
    o.data.resize(o.data.size() - sizeof(float) * static_cast<size_t>(o.shape[1]));
  });
  expect_rejected([&] { (void)load_checkpoint(rows); }, Errc::format, {rows, "'replay.obs'", "has shape"},
                  "replay rows short");
  const std::string nan_world = tamper("nan", [](Parts& p) {
    auto& w = p.tensors.at("worlds.pos");
    const double nan = std::nan("");
    std::memcpy(w.data.data(), &nan, sizeof nan);
  });
  expect_rejected([&] { (void)load_checkpoint(nan_world); }, Errc::format, {nan_world, "world 0"}, "NaN position");
}

// Restored counters are checked against the rest of the file and the config before training
// sees them (fuzzing found since_update = 2^60 and negative step counts spinning forever in
// train(), and a negative episode count overflowing its target).
class CheckpointCounters : public ::testing::Test {
 protected:
  void SetUp() override {
    trainer_ = trained(false);
    ckpt_ = dir_.file("c.safetensors");
    save_checkpoint(*trainer_, ckpt_, true);
  }
  // The checkpoint with element `index` of int64 tensor `name` set to v.
  std::string patched(const std::string& name, size_t index, int64_t v) {
    Parts p = Parts::read(ckpt_);
    auto& t = p.tensors.at(name);
    std::memcpy(t.data.data() + index * sizeof v, &v, sizeof v);
    const std::string path = dir_.file(name + "." + std::to_string(index) + "." + std::to_string(v));
    p.write(path);
    return path;
  }
  void expect_refused(const std::string& name, size_t index, int64_t v, const std::vector<std::string>& phrases) {
    const std::string path = patched(name, index, v);
    std::vector<std::string> all{path, "'" + name + "'", std::to_string(v)};
    all.insert(all.end(), phrases.begin(), phrases.end());
    expect_rejected([&] { (void)load_checkpoint(path); }, Errc::format, all, name + "[" + std::to_string(index) + "]");
  }

  TempDir dir_;
  std::unique_ptr<Trainer> trainer_;
  std::string ckpt_;
};

TEST_F(CheckpointCounters, TheSavedOnesLoadAndAreConsistent) {
  const auto loaded = load_checkpoint(ckpt_);
  EXPECT_EQ(loaded->episodes(), trainer_->episodes());
  EXPECT_EQ(loaded->env_steps(), trainer_->episodes() * trainer_->world_config().episode_length);
  // Unchanged values written back load too (the patching itself breaks nothing).
  EXPECT_NO_THROW((void)load_checkpoint(patched("trainer.counters", 0, trainer_->episodes())));
}

TEST_F(CheckpointCounters, TrainerCountersOutOfRangeAreRefused) {
  const int64_t episodes = trainer_->episodes(), env_steps = trainer_->env_steps();
  expect_refused("trainer.counters", 0, -2, {"episodes", "negative"});
  expect_refused("trainer.counters", 0, episodes + 1, {"episodes", "n_worlds"});
  expect_refused("trainer.counters", 0, episodes + 2, {"episodes sum"});  // the worlds ran fewer
  expect_refused("trainer.counters", 1, -1, {"env_steps"});
  expect_refused("trainer.counters", 1, env_steps + 2, {"env_steps", "episode_length"});
  expect_refused("trainer.counters", 2, int64_t{1} << 60, {"since_update"});
  expect_refused("trainer.counters", 2, -1, {"since_update"});
  expect_refused("trainer.counters", 2, 25, {"since_update", "update_every = 25"});  // MADDPG's own rule
  expect_refused("trainer.counters", 3, -1, {"update_rounds"});
  expect_refused("trainer.counters", 3, env_steps + 1, {"update_rounds"});
}

TEST_F(CheckpointCounters, WorldCountersOutOfRangeAreRefused) {
  // worlds.counters is [n_worlds][steps, episode]; this fixture has 2 worlds of 25 steps.
  expect_refused("worlds.counters", 0, -1, {"world 0 steps"});
  expect_refused("worlds.counters", 2, std::numeric_limits<int64_t>::min(), {"world 1 steps"});
  expect_refused("worlds.counters", 2, 25, {"world 1 steps", "episode_length = 25"});
  expect_refused("worlds.counters", 2, 3, {"world 1 steps", "world 0"});
  expect_refused("worlds.counters", 1, -1, {"world 0 episode"});
  expect_refused("worlds.counters", 3, trainer_->episodes() + 1, {"world 1 episode"});
  expect_refused("worlds.counters", 3, 0, {"episodes sum"});
}

TEST_F(CheckpointCounters, AdamStepCountsOutOfRangeAreRefused) {
  expect_refused("adam.actor.0.t", 0, -1, {"outside"});
  expect_refused("adam.critic.1.0.t", 0, std::numeric_limits<int64_t>::max(), {"outside"});
}

// Loading costs O(file size): the shapes a file declares (policy 'units', a checkpoint's configs)
// are checked against the tensors it holds before anything is allocated. Each file here is a
// few KB and declares gigabytes: a regression allocates them (ASan's allocator or the test's
// memory gives out) instead of refusing.
TEST_F(PolicyReject, DeclaredLayersLargerThanTheFileAreRefusedBeforeAllocating) {
  const std::string wide = edited("wide", [](Parts& p) {
    json u = json::parse(p.meta["units"]);
    const int32_t obs = u[0]["obs_dim"].get<int32_t>();
    u[0]["sizes"] = {obs, 65536, 65536, 65536, 2};  // 3 x 16 GiB of weights, 4 KB of tensors
    p.meta["units"] = u.dump();
  });
  ASSERT_LT(fs::file_size(wide), 64u * 1024);
  expect_policy_rejected(wide, Errc::format, {wide, "'actor.0.w0'", "has shape", "expected [65536, "}, "wide layers");
  const std::string empty = edited("empty", [](Parts& p) {
    json u = json::parse(p.meta["units"]);
    u.push_back({{"agents", json::array()}, {"obs_dim", 4}, {"sizes", {4, 2}}});
    p.meta["units"] = u.dump();
  });
  expect_policy_rejected(empty, Errc::format, {empty, "unit 4 names no agent"}, "unit without agents");
}

TEST(CheckpointFile, DeclaredSizesLargerThanTheFileAreRefusedBeforeAllocating) {
  TempDir dir;
  auto t = trained(false);
  const std::string ckpt = dir.file("c.safetensors");
  save_checkpoint(*t, ckpt, false);
  auto with_trainer_config = [&](const std::string& name, const std::function<void(json&)>& edit) {
    Parts p = Parts::read(ckpt);
    json c = json::parse(p.meta["trainer_config"]);
    edit(c);
    p.meta["trainer_config"] = c.dump();
    const std::string path = dir.file(name);
    p.write(path);
    return path;
  };
  // 65536 worlds of 4 agents: the trainer's buffers alone would be gigabytes.
  const std::string worlds = with_trainer_config("worlds", [](json& c) { c["n_worlds"] = 65536; });
  ASSERT_LT(fs::file_size(worlds), 1024u * 1024);
  expect_rejected([&] { (void)load_checkpoint(worlds); }, Errc::format,
                  {worlds, "'worlds.pos'", "expected [65536, 4, 2]", "wrong-shape"}, "n_worlds tampered");
  // 4 hidden layers of 4096: 4 x 5 copies of 64 MB per network, for 4 units and their critics.
  const std::string wide = with_trainer_config("wide", [](json& c) {
    c["hidden"] = 4096;
    c["layers"] = 4;
  });
  expect_rejected([&] { (void)load_checkpoint(wide); }, Errc::format,
                  {wide, "'actor.0.w0'", "expected [4096, ", "wrong-shape"}, "hidden tampered");
}

// learner_tensors, which the loader checks a file against before making the learner, is exactly
// what the learner's save writes.
TEST(CheckpointFile, LearnerTensorsAreWhatSaveWrites) {
  for (bool share : {false, true})
    for (bool twin : {false, true}) {
      SCOPED_TRACE(std::string(share ? "shared" : "separate") + (twin ? ", twin critics" : ""));
      TrainerConfig cfg = trainer_cfg(share);
      cfg.twin_critics = twin;
      const AgentLayout layout = Trainer::layout_for(world(3, 2), cfg);
      const auto learner = make_learner(layout, cfg);
      TensorWriter w;
      learner->save(w, false);
      std::map<std::string, std::pair<Dtype, TensorShape>> saved, planned;
      for (const TensorView& v : w.views()) saved[v.name] = {v.dtype, v.shape};
      for (const TensorSpec& s : learner_tensors(layout, cfg)) planned[s.name] = {s.dtype, s.shape};
      EXPECT_EQ(planned, saved);
      EXPECT_EQ(learner_tensors(layout, cfg).size(), w.views().size()) << "no duplicates";
    }
}

TEST(CheckpointFile, MappoLearnerTensorsAreWhatSaveWrites) {
  for (bool share : {false, true})
    for (CriticInput input : {CriticInput::state, CriticInput::obs}) {
      SCOPED_TRACE(std::string(share ? "shared" : "separate") + (input == CriticInput::obs ? ", obs critic" : ""));
      TrainerConfig cfg = trainer_cfg(false);
      cfg.algorithm = Algorithm::mappo;
      cfg.ppo_share = share;
      cfg.critic_input = input;
      const AgentLayout layout = Trainer::layout_for(world(3, 2), cfg);
      const auto learner = make_learner(layout, cfg);
      TensorWriter w;
      learner->save(w, false);
      std::map<std::string, std::pair<Dtype, TensorShape>> saved, planned;
      for (const TensorView& v : w.views()) saved[v.name] = {v.dtype, v.shape};
      for (const TensorSpec& s : learner_tensors(layout, cfg)) planned[s.name] = {s.dtype, s.shape};
      EXPECT_EQ(planned, saved);
      EXPECT_EQ(learner_tensors(layout, cfg).size(), w.views().size()) << "no duplicates";
    }
}

// MAPPO's rollout is sized once: collecting (act in rollout mode, then store) allocates nothing.
TEST(MappoRollout, ActAndStoreAllocateNothing) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  TrainerConfig cfg = trainer_cfg(false);
  cfg.algorithm = Algorithm::mappo;
  cfg.n_worlds = 3;
  cfg.ppo_rollout_length = 12;
  const AgentLayout l = Trainer::layout_for(world(3, 2), cfg);
  const auto learner = make_learner(l, cfg);
  const size_t W = 3, A = static_cast<size_t>(l.n_agents);
  std::vector<double> obs(W * A * l.obs_stride), next(obs.size()), act(W * A * 2), rew(W * A),
      st(W * l.state_len), nst(st.size());
  std::vector<uint8_t> term(W, 0), trunc(W, 0);
  dener::core::Rng data(1), rng(2);
  const auto step = [&](int32_t t) {
    for (auto* v : {&obs, &next, &rew, &st, &nst})
      for (double& x : *v) x = data.uniform(-1.0, 1.0);
    trunc[1] = t % 5 == 4;
    learner->act(obs.data(), 3, ActMode::rollout, 0, rng, act.data());
    learner->store(VecTransition{3, obs.data(), act.data(), rew.data(), next.data(), st.data(), nst.data(), term.data(),
                                 trunc.data()});
  };
  step(0);  // warm-up: the networks' caches see the batch
  const int64_t allocations = dener_test::allocations_during([&] {
    for (int32_t t = 1; t < cfg.ppo_rollout_length; ++t) step(t);
  });
  EXPECT_EQ(allocations, 0) << "MAPPO's act/store allocated (" << dener_test::alloc_counter_kind() << ")";
  EXPECT_TRUE(learner->update_ready());
}

// ---------------------------------------------------------------------------------------------
// Policy::act allocates nothing (the C ABI's dener_policy_act wraps it; libdener.so is not part
// of this binary, so the core call is what is measured here). Counting is at the malloc level
// (alloc_counter.hpp), so Eigen temporaries and operator new are both caught.

// A file written before a field existed loads with that field at its default.
TEST(CheckpointFile, MissingConfigKeysTakeTheirDefaults) {
  TempDir dir;
  auto t = trained(false);
  const std::string ckpt = dir.file("c.safetensors");
  save_checkpoint(*t, ckpt, true);
  auto rewritten = [&](const std::string& name, const std::function<void(json& world, json& trainer)>& edit) {
    Parts p = Parts::read(ckpt);
    json wc = json::parse(p.meta["world_config"]), tc = json::parse(p.meta["trainer_config"]);
    edit(wc, tc);
    p.meta["world_config"] = wc.dump();
    p.meta["trainer_config"] = tc.dump();
    const std::string path = dir.file(name);
    p.write(path);
    return path;
  };
  ASSERT_NE(t->config().update_every, 100) << "the fixture must not use the default, or this proves nothing";
  const std::string old = rewritten("old.safetensors", [](json& wc, json& tc) {
    tc.erase("update_every");
    tc.erase("algorithm");
    wc.erase("w_distance");
  });
  const auto loaded = load_checkpoint(old);
  EXPECT_EQ(loaded->config().update_every, 100);
  EXPECT_EQ(loaded->config().algorithm, Algorithm::maddpg);
  EXPECT_EQ(loaded->world_config().w_distance, 0.1);
  EXPECT_EQ(loaded->config().hidden, t->config().hidden);  // the keys it has are read
  EXPECT_EQ(Policy::load(old).world_config().w_distance, 0.1);
  // The control: the same key present is read, not defaulted.
  const std::string present = rewritten("present.safetensors", [](json& wc, json&) { wc["w_distance"] = 0.25; });
  EXPECT_EQ(load_checkpoint(present)->world_config().w_distance, 0.25);
}

TEST(PolicyAct, AllocatesNothing) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  TempDir dir;
  auto t = trained(true);
  export_policy(*t, dir.file("p.safetensors"));
  Policy p = Policy::load(dir.file("p.safetensors"));
  const auto obs = observations(*t, 10);
  const int32_t stride = t->layout().obs_stride;
  double a[2];
  p.act(0, obs[0].data(), a);  // not needed (load sizes everything), but harmless

  double checksum = 0.0;
  const int64_t allocations = dener_test::allocations_during([&] {
    for (int rep = 0; rep < 20; ++rep)
      for (const auto& o : obs)
        for (int32_t i = 0; i < p.n_agents(); ++i) {
          p.act(i, o.data() + static_cast<size_t>(i) * stride, a);
          checksum += a[0] + a[1];
        }
  });
  EXPECT_EQ(allocations, 0) << "Policy::act allocated (" << dener_test::alloc_counter_kind() << ")";
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
