#include "dener/core/learn/maddpg/replay.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core::learn::maddpg {
namespace {

std::unique_ptr<float[]> rows(int64_t capacity, int32_t len) {
  if (len == 0) return nullptr;
  return std::unique_ptr<float[]>(new float[static_cast<size_t>(capacity) * static_cast<size_t>(len)]);
}

void put(float* dst, const double* src, int32_t n) {
  for (int32_t k = 0; k < n; ++k) dst[k] = static_cast<float>(src[k]);
}
void put(float* dst, const float* src, int32_t n) { std::copy(src, src + n, dst); }

bool same(const float* a, const float* b, int32_t n) {
  return n == 0 || std::memcmp(a, b, static_cast<size_t>(n) * sizeof(float)) == 0;
}

}  // namespace

FrameRing::FrameRing(int64_t capacity, int32_t len, const ReplayShape& shape)
    : capacity_(capacity), len_(len), world_count_(shape.n_worlds), rows_(rows(capacity, len)) {
  if (len_ == 0) return;
  pending_.reset(new float[static_cast<size_t>(world_count_) * len_]());
  // About one final per episode and world, and the newest rows of every world.
  const int64_t expected = capacity / std::max(shape.episode_hint, 1) + 2 * int64_t{world_count_} + 1;
  final_cap_ = static_cast<int64_t>(std::bit_ceil(static_cast<uint64_t>(std::min(expected, capacity + world_count_))));
  finals_ = rows(final_cap_, len_);
  final_of_.assign(static_cast<size_t>(capacity), -1);
}

float* FrameRing::push_final() {
  if (final_count_ == final_cap_) {
    // More episodes ended than expected (terminal states): double the ring. Entry e moves from
    // slot e mod cap to e mod 2cap; final_of_ keeps the numbers. Rare, so an allocation here.
    std::unique_ptr<float[]> grown = rows(2 * final_cap_, len_);
    for (int64_t e = final_head_; e < final_head_ + final_count_; ++e)
      std::copy_n(finals_.get() + static_cast<size_t>(e & (final_cap_ - 1)) * len_, len_,
                  grown.get() + static_cast<size_t>(e & (2 * final_cap_ - 1)) * len_);
    finals_ = std::move(grown);
    final_cap_ *= 2;
  }
  const int64_t e = final_head_ + final_count_++;
  return finals_.get() + static_cast<size_t>(e & (final_cap_ - 1)) * len_;
}

template <class T>
void FrameRing::put(int64_t slot, int32_t world, const T* x, const T* x_next, bool ended, bool evicting) {
  if (len_ == 0) return;
  if (evicting) {  // the slot's old row ended: its final is the oldest
    ++final_head_;
    --final_count_;
  }
  maddpg::put(rows_.get() + slot * len_, x, len_);
  if (ended) {
    maddpg::put(push_final(), x_next, len_);
    final_of_[static_cast<size_t>(slot)] = final_head_ + final_count_ - 1;
  } else if (x_next) {  // null: restoring records, whose pending frames come last
    maddpg::put(pending(world), x_next, len_);
  }
}

// ---------------------------------------------------------------------------------------------

ReplayBuffer::ReplayBuffer(int64_t capacity, const ReplayShape& shape)
    : capacity_(capacity),
      shape_(shape),
      obs_(capacity, shape.obs_len, shape),
      state_(capacity, shape.state_len, shape),
      act_(rows(capacity, shape.act_len)),
      rew_(rows(capacity, shape.rew_len)),
      done_(rows(capacity, 1)),
      ended_(static_cast<size_t>(capacity), 0) {}

template <class T>
void ReplayBuffer::put_row(const T* obs, const T* act, const T* rew, const T* next_obs, const T* state,
                           const T* next_state, bool done, bool ended) {
  const int64_t i = next_;
  const int32_t world = static_cast<int32_t>(rows_added_ % shape_.n_worlds);
  const bool evicting = size_ == capacity_ && ended_[static_cast<size_t>(i)] != 0;
  obs_.put(i, world, obs, next_obs, ended, evicting);
  state_.put(i, world, state, next_state, ended, evicting);
  put(act_.get() + i * shape_.act_len, act, shape_.act_len);
  put(rew_.get() + i * shape_.rew_len, rew, shape_.rew_len);
  done_[static_cast<size_t>(i)] = done ? 1.0f : 0.0f;
  ended_[static_cast<size_t>(i)] = ended ? 1 : 0;
  ++rows_added_;
  next_ = next_ + 1 == capacity_ ? 0 : next_ + 1;
  if (size_ < capacity_) ++size_;
}

void ReplayBuffer::add_step(const double* obs, const double* act, const double* rew, const double* next_obs,
                            const double* state, const double* next_state, const uint8_t* done,
                            const uint8_t* ended) {
  const ReplayShape& s = shape_;
  for (size_t b = 0; b < static_cast<size_t>(s.n_worlds); ++b) {
    const double* st = s.state_len ? state + b * s.state_len : nullptr;
    const double* nst = s.state_len ? next_state + b * s.state_len : nullptr;
    put_row(obs + b * s.obs_len, act + b * s.act_len, rew + b * s.rew_len, next_obs + b * s.obs_len, st, nst,
            done[b] != 0, ended[b] != 0);
  }
}

void ReplayBuffer::add(const double* obs, const double* act, const double* rew, const double* next_obs,
                       const double* state, const double* next_state, bool done) {
  if (shape_.n_worlds != 1) fail(Errc::state, "ReplayBuffer::add stores one world's rows; this buffer has " +
                                                   std::to_string(shape_.n_worlds) + " worlds (use add_step)");
  put_row(obs, act, rew, next_obs, shape_.state_len ? state : nullptr, shape_.state_len ? next_state : nullptr, done,
          true);
}

void ReplayBuffer::sample(Rng& rng, int32_t batch, std::vector<int64_t>& out) const {
  if (size_ == 0) fail(Errc::state, "replay buffer is empty");
  out.resize(static_cast<size_t>(batch));
  for (auto& i : out) i = static_cast<int64_t>(rng.next_u64() % static_cast<uint64_t>(size_));
}

// ---------------------------------------------------------------------------------------------
// Records

void ReplayBuffer::write_records(int64_t from, const RecordSink& sink) const {
  if (from < oldest_row() || from > rows_added_)
    fail(Errc::invalid_argument, "replay records from row " + std::to_string(from) + ": rows kept are [" +
                                     std::to_string(oldest_row()) + ", " + std::to_string(rows_added_) + ")");
  const ReplayShape& s = shape_;
  std::vector<float> rec(static_cast<size_t>(2 + 2 * (s.obs_len + s.state_len) + s.act_len + s.rew_len));
  for (int64_t n = from; n < rows_added_; ++n) {
    const int64_t i = n % capacity_;
    const bool ended = ended_[static_cast<size_t>(i)] != 0;
    float* r = rec.data();
    *r++ = done_[static_cast<size_t>(i)];
    *r++ = ended ? 1.0f : 0.0f;
    r = std::copy_n(obs(i), s.obs_len, r);
    if (s.state_len) r = std::copy_n(state(i), s.state_len, r);
    r = std::copy_n(act(i), s.act_len, r);
    r = std::copy_n(rew(i), s.rew_len, r);
    if (ended) {
      r = std::copy_n(next_obs(i), s.obs_len, r);
      if (s.state_len) r = std::copy_n(next_state(i), s.state_len, r);
    }
    sink(std::span<const float>(rec.data(), static_cast<size_t>(r - rec.data())));
  }
}

int64_t ReplayBuffer::read_records(std::span<const float> records, int64_t first_row, const std::string& source) {
  const ReplayShape& s = shape_;
  if (rows_added_ == 0) {
    if (first_row < 0) fail(Errc::format, source + ": replay records start at row " + std::to_string(first_row));
    rows_added_ = first_row;
    next_ = first_row % capacity_;
  }
  const size_t head = static_cast<size_t>(2 + s.obs_len + s.state_len + s.act_len + s.rew_len);
  const size_t tail = static_cast<size_t>(s.obs_len + s.state_len);
  size_t k = 0;
  int64_t n = 0;
  const auto bad = [&](const std::string& what) {
    fail(Errc::format, source + ": replay record " + std::to_string(n) + " (row " + std::to_string(rows_added_) +
                           ") " + what);
  };
  while (k < records.size()) {
    if (records.size() - k < head) bad("is cut short");
    const float* r = records.data() + k;
    const float done = r[0], ended = r[1];
    if ((done != 0.0f && done != 1.0f) || (ended != 0.0f && ended != 1.0f))
      bad("has flags (done " + std::to_string(done) + ", ended " + std::to_string(ended) + ") that are not 0 or 1");
    if (ended != 0.0f && records.size() - k < head + tail) bad("is cut short");
    const float* o = r + 2;
    const float* st = o + s.obs_len;
    const float* a = st + s.state_len;
    const float* rw = a + s.act_len;
    const float* no = ended != 0.0f ? rw + s.rew_len : nullptr;
    const float* nst = no ? no + s.obs_len : nullptr;
    put_row(o, a, rw, no, s.state_len ? st : nullptr, nst, done != 0.0f, ended != 0.0f);
    k += head + (ended != 0.0f ? tail : 0);
    ++n;
  }
  return n;
}

std::vector<float> ReplayBuffer::pending_obs() const {
  std::vector<float> out;
  for (int32_t w = 0; w < shape_.n_worlds && shape_.obs_len; ++w)
    out.insert(out.end(), obs_.pending(w), obs_.pending(w) + shape_.obs_len);
  return out;
}

std::vector<float> ReplayBuffer::pending_state() const {
  std::vector<float> out;
  for (int32_t w = 0; w < shape_.n_worlds && shape_.state_len; ++w)
    out.insert(out.end(), state_.pending(w), state_.pending(w) + shape_.state_len);
  return out;
}

void ReplayBuffer::restore_pending(std::span<const float> obs, std::span<const float> state) {
  for (int32_t w = 0; w < shape_.n_worlds; ++w) {
    if (shape_.obs_len) std::copy_n(obs.data() + static_cast<size_t>(w) * shape_.obs_len, shape_.obs_len, obs_.pending(w));
    if (shape_.state_len)
      std::copy_n(state.data() + static_cast<size_t>(w) * shape_.state_len, shape_.state_len, state_.pending(w));
  }
}

// ---------------------------------------------------------------------------------------------
// Columns (the single-file checkpoint's layout)

ReplayBuffer::Columns ReplayBuffer::columns() const {
  const ReplayShape& s = shape_;
  Columns c;
  const auto column = [&](std::vector<float>& v, int32_t len, auto row) {
    v.resize(static_cast<size_t>(size_) * len);
    for (int64_t i = 0; i < size_; ++i) std::copy_n(row(i), len, v.data() + static_cast<size_t>(i) * len);
  };
  column(c.obs, s.obs_len, [&](int64_t i) { return obs(i); });
  column(c.next_obs, s.obs_len, [&](int64_t i) { return next_obs(i); });
  column(c.act, s.act_len, [&](int64_t i) { return act(i); });
  column(c.rew, s.rew_len, [&](int64_t i) { return rew(i); });
  if (s.state_len) {
    column(c.state, s.state_len, [&](int64_t i) { return state(i); });
    column(c.next_state, s.state_len, [&](int64_t i) { return next_state(i); });
  }
  c.done.assign(done_.get(), done_.get() + size_);
  return c;
}

void ReplayBuffer::restore_columns(const Columns& c, int64_t size, int64_t next) {
  const ReplayShape& s = shape_;
  const int64_t cap = capacity_, w = s.n_worlds;
  if (size < 0 || size > cap || next < 0 || next >= cap || (size < cap && next != size))
    fail(Errc::format, "replay cursor (size " + std::to_string(size) + ", next " + std::to_string(next) +
                           ") does not fit a buffer of capacity " + std::to_string(cap));
  if (rows_added_ != 0) fail(Errc::state, "replay columns restore into a buffer that holds rows");
  if (size == 0) return;
  // Number the rows as they were stored: the newest (slot next - 1) is the last world's, W - 1,
  // so its number n has n mod capacity = its slot and n mod W = W - 1, and n >= size - 1. Such
  // an n exists among slot + k capacity, k < 2W (the true number is one of them mod cap x W).
  const int64_t newest_slot = (next - 1 + cap) % cap;
  int64_t newest = -1;
  for (int64_t k = 0; k < 2 * w && newest < 0; ++k) {
    const int64_t n = newest_slot + k * cap;
    if (n % w == w - 1 && n >= size - 1) newest = n;
  }
  if (newest < 0) fail(Errc::format, "replay cursor (size " + std::to_string(size) + ", next " + std::to_string(next) +
                                         ") cannot number the rows of " + std::to_string(w) + " worlds");
  const int64_t first = newest - size + 1;
  rows_added_ = first;
  next_ = first % cap;
  for (int64_t n = first; n <= newest; ++n) {
    const int64_t i = n % cap;
    const auto row = [&](const std::vector<float>& v, int32_t len, int64_t slot) {
      return len ? v.data() + static_cast<size_t>(slot) * len : nullptr;
    };
    // A row ended (its next observation kept of its own) unless the same world's next row,
    // stored, starts from exactly its next observation and state.
    bool ended = n + w > newest;
    if (!ended) {
      const int64_t j = (n + w) % cap;
      ended = !same(row(c.next_obs, s.obs_len, i), row(c.obs, s.obs_len, j), s.obs_len) ||
              !same(row(c.next_state, s.state_len, i), row(c.state, s.state_len, j), s.state_len);
    }
    put_row(row(c.obs, s.obs_len, i), row(c.act, s.act_len, i), row(c.rew, s.rew_len, i), row(c.next_obs, s.obs_len, i),
            row(c.state, s.state_len, i), row(c.next_state, s.state_len, i), c.done[static_cast<size_t>(i)] != 0.0f,
            ended);
  }
}

}  // namespace dener::core::learn::maddpg
