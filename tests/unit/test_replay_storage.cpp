// The replay buffer's storage (core/learn/maddpg/replay.hpp): each observation stored once,
// next observations recovered from the same world's next row, kept of their own only at
// episode ends and for the newest rows. Checked against a plain ring that stores every
// transition's obs and next_obs in full (what the buffer did before), slot by slot, through ring
// wraps, episode ends, early terminations (more than `finals` expected: it grows) and several
// worlds; and the two ways it is saved (records for the checkpoint log, columns for the single
// file), each restored and then continued.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/maddpg/replay.hpp"
#include "dener/core/rng.hpp"

namespace {

using dener::core::Errc;
using dener::core::Error;
using dener::core::Rng;
using namespace dener::core::learn::maddpg;

// The plain ring: every field of every transition in full, slot = row mod capacity.
struct PlainRing {
  int64_t capacity;
  ReplayShape s;
  std::vector<std::vector<float>> obs, next_obs, act, rew, state, next_state;
  std::vector<float> done;
  int64_t added = 0;

  PlainRing(int64_t cap, const ReplayShape& shape)
      : capacity(cap), s(shape), obs(cap), next_obs(cap), act(cap), rew(cap), state(cap), next_state(cap), done(cap) {}
  static std::vector<float> f(const double* x, int32_t n) {
    std::vector<float> v(static_cast<size_t>(n));
    for (int32_t k = 0; k < n; ++k) v[k] = static_cast<float>(x[k]);
    return v;
  }
  void add(const double* o, const double* a, const double* r, const double* no, const double* st, const double* nst,
           bool d) {
    const size_t i = static_cast<size_t>(added++ % capacity);
    obs[i] = f(o, s.obs_len), next_obs[i] = f(no, s.obs_len), act[i] = f(a, s.act_len), rew[i] = f(r, s.rew_len);
    state[i] = f(st, s.state_len), next_state[i] = f(nst, s.state_len);
    done[i] = d ? 1.0f : 0.0f;
  }
  int64_t size() const { return std::min(added, capacity); }
};

// W worlds stepping together as the trainer drives them: an episode of `length` steps, or
// shorter when a world terminates (probability p_term per step); a reset starts a world from a
// fresh observation, otherwise the next step starts from the step's next observation.
class Feeder {
 public:
  Feeder(const ReplayShape& s, int32_t length, double p_term, uint64_t seed)
      : s_(s), length_(length), p_term_(p_term), rng_(seed), obs_(draw(s.n_worlds * s.obs_len)),
        state_(draw(s.n_worlds * s.state_len)), steps_(static_cast<size_t>(s.n_worlds), 0) {}

  void step(ReplayBuffer& buf, PlainRing& plain) {
    const int32_t w = s_.n_worlds;
    const auto act = draw(w * s_.act_len), rew = draw(w * s_.rew_len);
    auto next_obs = draw(w * s_.obs_len), next_state = draw(w * s_.state_len);
    std::vector<uint8_t> done(static_cast<size_t>(w)), ended(static_cast<size_t>(w));
    for (int32_t b = 0; b < w; ++b) {
      done[b] = rng_.uniform(0.0, 1.0) < p_term_;
      ended[b] = done[b] || ++steps_[b] == length_;
    }
    buf.add_step(obs_.data(), act.data(), rew.data(), next_obs.data(), s_.state_len ? state_.data() : nullptr,
                 s_.state_len ? next_state.data() : nullptr, done.data(), ended.data());
    for (int32_t b = 0; b < w; ++b)
      plain.add(obs_.data() + b * s_.obs_len, act.data() + b * s_.act_len, rew.data() + b * s_.rew_len,
                next_obs.data() + b * s_.obs_len, state_.data() + b * s_.state_len,
                next_state.data() + b * s_.state_len, done[b]);
    obs_ = next_obs;
    state_ = next_state;
    for (int32_t b = 0; b < w; ++b)
      if (ended[b]) {  // reset: a new start
        steps_[b] = 0;
        for (int32_t k = 0; k < s_.obs_len; ++k) obs_[b * s_.obs_len + k] = rng_.uniform(-5.0, 5.0);
        for (int32_t k = 0; k < s_.state_len; ++k) state_[b * s_.state_len + k] = rng_.uniform(-5.0, 5.0);
      }
  }

 private:
  std::vector<double> draw(int32_t n) {
    std::vector<double> v(static_cast<size_t>(n));
    for (double& x : v) x = rng_.uniform(-1.0, 1.0);
    return v;
  }
  ReplayShape s_;
  int32_t length_;
  double p_term_;
  Rng rng_;
  std::vector<double> obs_, state_;
  std::vector<int32_t> steps_;
};

// Every slot, every field, bit for bit; returns the number of differing fields.
int compare(const ReplayBuffer& buf, const PlainRing& plain, const std::string& when) {
  EXPECT_EQ(buf.size(), plain.size()) << when;
  const ReplayShape& s = buf.shape();
  int bad = 0;
  const auto same = [&](const float* x, const std::vector<float>& y, int32_t n, const char* what, int64_t i) {
    if (n == 0 || std::memcmp(x, y.data(), sizeof(float) * static_cast<size_t>(n)) == 0) return;
    if (++bad <= 5) ADD_FAILURE() << when << ": " << what << " of slot " << i << " differs";
  };
  for (int64_t i = 0; i < plain.size(); ++i) {
    const size_t k = static_cast<size_t>(i);
    same(buf.obs(i), plain.obs[k], s.obs_len, "obs", i);
    same(buf.next_obs(i), plain.next_obs[k], s.obs_len, "next_obs", i);
    same(buf.act(i), plain.act[k], s.act_len, "act", i);
    same(buf.rew(i), plain.rew[k], s.rew_len, "rew", i);
    same(buf.state(i), plain.state[k], s.state_len, "state", i);
    same(buf.next_state(i), plain.next_state[k], s.state_len, "next_state", i);
    if (buf.done(i) != plain.done[k] && ++bad <= 5) ADD_FAILURE() << when << ": done of slot " << i;
  }
  return bad;
}

// The original and the restored buffer take the same 40 more steps; the restored one must still
// read as the plain ring (its pending successors and row numbers must be right for that).
void expect_goes_on_as_the_original(ReplayBuffer& buf, ReplayBuffer& back, PlainRing& plain, Feeder& feed) {
  PlainRing plain2 = plain;
  Feeder feed2 = feed;
  for (int step = 0; step < 40; ++step) {
    feed.step(buf, plain);
    feed2.step(back, plain2);
  }
  EXPECT_EQ(compare(back, plain, "restored and continued"), 0);
}

struct Case {
  const char* name;
  int32_t worlds, state_len, length;
  double p_term;
};

class ReplayStorage : public ::testing::TestWithParam<Case> {
 protected:
  ReplayShape shape() const {
    ReplayShape s;
    s.obs_len = 7;
    s.act_len = 4;
    s.rew_len = 2;
    s.state_len = GetParam().state_len;
    s.n_worlds = GetParam().worlds;
    s.episode_hint = GetParam().length;
    return s;
  }
  static constexpr int64_t kCapacity = 211;  // prime: not a multiple of W or of the episode
};

TEST_P(ReplayStorage, EveryRowReadsAsThePlainRingsThroughWrapsAndEpisodeEnds) {
  const ReplayShape s = shape();
  ReplayBuffer buf(kCapacity, s);
  PlainRing plain(kCapacity, s);
  Feeder feed(s, GetParam().length, GetParam().p_term, 7);
  for (int step = 0; step < 700; ++step) {
    feed.step(buf, plain);
    // Checked while filling, right after a wrap, and at the end (5 laps of the ring).
    if (step == 10 || step == 211 / s.n_worlds + 1 || step == 699) {
      ASSERT_EQ(compare(buf, plain, "after step " + std::to_string(step)), 0);
    }
  }
  EXPECT_EQ(buf.rows_added(), 700 * s.n_worlds);
  EXPECT_EQ(buf.oldest_row(), 700 * s.n_worlds - kCapacity);
}

TEST_P(ReplayStorage, RecordsRestoreTheRowsAndTheBufferGoesOnAsTheOriginal) {
  const ReplayShape s = shape();
  ReplayBuffer buf(kCapacity, s);
  PlainRing plain(kCapacity, s);
  Feeder feed(s, GetParam().length, GetParam().p_term, 8);
  for (int step = 0; step < 300; ++step) feed.step(buf, plain);
  // As a log holds them: the kept rows in two appends (a checkpoint, then the next).
  const int64_t mid = buf.oldest_row() + 50;
  std::vector<float> first, second;
  int64_t n = buf.oldest_row();
  buf.write_records(buf.oldest_row(), [&](std::span<const float> r) {
    std::vector<float>& part = n++ < mid ? first : second;
    part.insert(part.end(), r.begin(), r.end());
  });
  ReplayBuffer back(kCapacity, s);
  EXPECT_EQ(back.read_records(first, buf.oldest_row(), "test"), mid - buf.oldest_row());
  EXPECT_EQ(back.read_records(second, 0, "test"), buf.rows_added() - mid);
  back.restore_pending(buf.pending_obs(), buf.pending_state());
  EXPECT_EQ(back.rows_added(), buf.rows_added());
  ASSERT_EQ(compare(back, plain, "restored"), 0);
  expect_goes_on_as_the_original(buf, back, plain, feed);
}

TEST_P(ReplayStorage, ColumnsRestoreTheRowsAndTheBufferGoesOnAsTheOriginal) {
  const ReplayShape s = shape();
  ReplayBuffer buf(kCapacity, s);
  PlainRing plain(kCapacity, s);
  Feeder feed(s, GetParam().length, GetParam().p_term, 9);
  for (int step = 0; step < 260; ++step) feed.step(buf, plain);
  const ReplayBuffer::Columns c = buf.columns();
  ReplayBuffer back(kCapacity, s);
  back.restore_columns(c, buf.size(), buf.rows_added() % kCapacity);
  ASSERT_EQ(compare(back, plain, "restored"), 0);
  expect_goes_on_as_the_original(buf, back, plain, feed);
}

INSTANTIATE_TEST_SUITE_P(Shapes, ReplayStorage,
                         ::testing::Values(Case{"one_world_obs_critic", 1, 0, 25, 0.0},
                                           Case{"four_worlds_state", 4, 5, 25, 0.0},
                                           Case{"three_worlds_terminations", 3, 5, 25, 0.2},
                                           Case{"every_step_terminal", 2, 3, 25, 1.0},
                                           Case{"episodes_longer_than_the_ring", 3, 5, 500, 0.0}),
                         [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

TEST(ReplayStorageRecords, MalformedRecordsAreRefusedNamingTheSource) {
  ReplayShape s;
  s.obs_len = 3;
  s.act_len = 2;
  s.rew_len = 1;
  ReplayBuffer buf(10, s);
  const auto refused = [&](std::vector<float> r, const char* what) {
    ReplayBuffer b(10, s);
    try {
      b.read_records(r, 0, "seg-x");
      ADD_FAILURE() << what << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::format) << what;
      EXPECT_NE(std::string(e.what()).find("seg-x"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  // [done, ended, obs 3, act 2, rew 1] (+ next obs 3 when ended)
  refused({0, 0, 1, 2, 3, 4, 5}, "cut short");
  refused({0, 1, 1, 2, 3, 4, 5, 6, 7, 8}, "cut short");
  refused({0.5f, 0, 1, 2, 3, 4, 5, 6}, "not 0 or 1");
  ReplayBuffer ok(10, s);
  EXPECT_EQ(ok.read_records(std::vector<float>{0, 1, 1, 2, 3, 4, 5, 6, 7, 8, 9}, 0, "seg-x"), 1);
  EXPECT_EQ(ok.next_obs(0)[2], 9.0f);
}

}  // namespace
