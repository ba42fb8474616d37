// The replay buffer: a ring of transitions in contiguous float32 arrays, one row per
// transition. Sampling draws row indices (it never shuffles the buffer), so the cost of an
// update round does not depend on how full the buffer is. Storage is reserved once, up front;
// pages are touched only as they fill.
//
// Each observation is stored once. The W worlds store one row each per vector step, in world
// order, so row n is world n % W and, within an episode, the next observation of row n is the
// observation of row n + W (the trainer passes the same values: its next step starts from the
// step's next observations). Only where that does not hold is a next observation kept of its
// own: at an episode's end (the world is reset, row n + W starts from the reset), in `finals`,
// a FIFO of about one row per episode; and for the newest row of every world, whose successor
// is not stored yet, in `pending`. The global state (critic_input = "state") is kept the same
// way. Memory: about half of storing obs and next_obs for every row.
//
// Rows are numbered in the order they were stored (rows_added() counts them), so that a
// checkpoint log (replay_log.hpp) can append only the rows stored since the previous one:
// write_records / read_records turn rows [from, end) into records and back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "dener/core/rng.hpp"

namespace dener::core::learn::maddpg {

struct ReplayShape {
  int32_t obs_len = 0;    // n_agents * obs_stride
  int32_t act_len = 0;    // n_agents * 2
  int32_t rew_len = 0;    // n_agents
  int32_t state_len = 0;  // critic state (0 when the critic reads observations)
  int32_t n_worlds = 1;   // rows stored per vector step
  int32_t episode_hint = 25;  // rows per episode and world, to size `finals` (it grows if short)
};

// One transition's observation or state, stored once and shared with its successor (see above).
// Slots are the buffer's row slots (row n in slot n % capacity).
class FrameRing {
 public:
  FrameRing(int64_t capacity, int32_t len, const ReplayShape& shape);

  int32_t len() const { return len_; }
  const float* at(int64_t slot) const { return rows_.get() + slot * len_; }
  // The next frame of the row in `slot`; `newest` is its world when it is among the newest W
  // rows (its successor not stored yet), else -1.
  const float* next(int64_t slot, int32_t newest, bool ended) const {
    if (len_ == 0) return nullptr;
    if (ended) return final_at(final_of_[static_cast<size_t>(slot)]);
    if (newest >= 0) return pending_.get() + static_cast<size_t>(newest) * len_;
    const int64_t s = slot + world_count_;
    return at(s >= capacity_ ? s - capacity_ : s);
  }

  // Row `slot` of world `world` gets frame x; its successor x_next is kept as a final if the
  // episode ended, else as the world's pending frame (until the world's next row arrives).
  // evicting: the slot held a row that ended (its final, the oldest, is dropped).
  // x_next may be null for a row that did not end (the pending frame is left as it is).
  template <class T>
  void put(int64_t slot, int32_t world, const T* x, const T* x_next, bool ended, bool evicting);

  float* pending(int32_t world) { return pending_.get() + static_cast<size_t>(world) * len_; }
  const float* pending(int32_t world) const { return pending_.get() + static_cast<size_t>(world) * len_; }

 private:
  const float* final_at(int64_t e) const { return finals_.get() + static_cast<size_t>(e & (final_cap_ - 1)) * len_; }
  float* push_final();

  int64_t capacity_;
  int32_t len_, world_count_;
  std::unique_ptr<float[]> rows_;     // [capacity][len], uninitialised until written
  std::unique_ptr<float[]> pending_;  // [W][len]
  // Finals: a FIFO ring whose entries are numbered (e, stored in final_of_) and live in slot
  // e mod final_cap_ (a power of two), so that growing it never renumbers an entry.
  std::unique_ptr<float[]> finals_;  // [final_cap_][len], uninitialised like rows_
  int64_t final_cap_ = 0, final_head_ = 0, final_count_ = 0;
  std::vector<int64_t> final_of_;  // per slot: the row's final entry (rows that ended)
};

class ReplayBuffer {
 public:
  ReplayBuffer(int64_t capacity, const ReplayShape& shape);

  const ReplayShape& shape() const { return shape_; }
  int64_t capacity() const { return capacity_; }
  int64_t size() const { return size_; }
  int64_t rows_added() const { return rows_added_; }          // rows stored since row 0
  int64_t oldest_row() const { return rows_added_ - size_; }  // the oldest row still kept

  // Stores one vector step of n_worlds rows (converted to float32), world b's arrays at
  // b * len: obs, act, rew, next_obs, state and next_state (state arrays null when
  // shape.state_len is 0), done (a terminal state: no bootstrap) and ended (the world is reset
  // after this step: terminal or truncated).
  void add_step(const double* obs, const double* act, const double* rew, const double* next_obs,
                const double* state, const double* next_state, const uint8_t* done, const uint8_t* ended);

  // One transition on its own, its next observation and state kept with it whatever the next
  // row holds (tests and tools that store unrelated transitions; shape.n_worlds must be 1).
  void add(const double* obs, const double* act, const double* rew, const double* next_obs, const double* state,
           const double* next_state, bool done);

  // batch slots uniform over the stored rows (with replacement, as openai/maddpg).
  void sample(Rng& rng, int32_t batch, std::vector<int64_t>& out) const;

  const float* obs(int64_t i) const { return obs_.at(i); }
  const float* next_obs(int64_t i) const { return obs_.next(i, newest_world(i), ended_[static_cast<size_t>(i)] != 0); }
  const float* act(int64_t i) const { return act_.get() + i * shape_.act_len; }
  const float* rew(int64_t i) const { return rew_.get() + i * shape_.rew_len; }
  const float* state(int64_t i) const { return state_.at(i); }
  const float* next_state(int64_t i) const {
    return state_.next(i, newest_world(i), ended_[static_cast<size_t>(i)] != 0);
  }
  float done(int64_t i) const { return done_[static_cast<size_t>(i)]; }

  // Records: rows [from, rows_added()) as float32 records, one per row in order, each
  //   [done, ended, obs, state, act, rew] and, for a row that ended, [next_obs, next_state],
  // handed to `sink` a record at a time. from must be within [oldest_row(), rows_added()].
  using RecordSink = std::function<void(std::span<const float>)>;
  void write_records(int64_t from, const RecordSink& sink) const;
  // Restores rows from records (write_records' format) appended after the rows stored so far;
  // the first call on an empty buffer numbers its first row `first_row` (a multiple of W plus
  // the world it belongs to: row numbers keep n % W the row's world). Errc::format (naming
  // `source`) for records that do not parse. Returns the rows read.
  int64_t read_records(std::span<const float> records, int64_t first_row, const std::string& source);
  // The next observation and state of every world's newest row (the successors of rows that
  // did not end), for a checkpoint and back: [W][obs_len] and [W][state_len].
  std::vector<float> pending_obs() const;
  std::vector<float> pending_state() const;
  void restore_pending(std::span<const float> obs, std::span<const float> state);

  // The rows as separate arrays in slot order (the single-file checkpoint's "replay.*" tensors,
  // as every dener version writes them): obs, next_obs, act, rew, state, next_state, done.
  struct Columns {
    std::vector<float> obs, next_obs, act, rew, state, next_state, done;
  };
  Columns columns() const;
  // Restores from those arrays, rows in slot order with (size, next) the ring's cursor, into an
  // empty buffer. A row ended where its next observation is not the observation of its world's
  // next row (or it is among the newest). Errc::format for a cursor that does not fit.
  void restore_columns(const Columns& c, int64_t size, int64_t next);

 private:
  // The world of the row in slot i if it is among the newest W rows, else -1.
  int32_t newest_world(int64_t i) const {
    int64_t d = next_ - 1 - i;  // how many rows were stored after it
    if (d < 0) d += capacity_;
    return d < shape_.n_worlds ? shape_.n_worlds - 1 - static_cast<int32_t>(d) : -1;
  }
  template <class T>
  void put_row(const T* obs, const T* act, const T* rew, const T* next_obs, const T* state, const T* next_state,
               bool done, bool ended);

  int64_t capacity_;
  ReplayShape shape_;
  int64_t size_ = 0, rows_added_ = 0;
  int64_t next_ = 0;  // the slot the next row goes to: rows_added_ mod capacity_
  FrameRing obs_, state_;
  // new float[] leaves the memory uninitialised: a 1e6-row buffer costs nothing until used.
  std::unique_ptr<float[]> act_, rew_, done_;
  std::vector<uint8_t> ended_;
};

}  // namespace dener::core::learn::maddpg
