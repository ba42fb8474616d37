// A run's checkpoints with the replay in a log (core/learn/storage_log.hpp): a checkpoint
// appends only the rows stored since the previous one and leaves the bytes before untouched;
// segments the ring has moved past are removed; a damaged, cut or missing segment is refused with
// a message naming it; bytes after the committed length (a killed append) are ignored; the
// segment list cannot name files outside the log's directory. (Bit-identical resume through the
// log: test_trainer.cpp's TrainerResume *_log cases; SIGKILL at every step: cli.checkpoint_kill.)
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/maddpg/maddpg_learner.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/trainer.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using dener::core::Errc;
using dener::core::Error;
using dener::core::WorldConfig;
using namespace dener::core::learn;
using dener::test::TempDir;

WorldConfig world() {
  WorldConfig w;
  w.n_pursuers = 2;
  w.n_evaders = 1;
  w.n_obstacles = 1;
  w.episode_length = 25;
  return w;
}

TrainerConfig trainer() {
  TrainerConfig c;
  c.hidden = 8;
  c.batch_size = 32;
  c.learning_starts = 100;
  c.update_every = 50;
  c.replay_capacity = 800;  // segments of 100 rows
  c.n_worlds = 2;
  c.n_threads = 1;
  return c;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::map<std::string, std::string> segment_files(const StorageLog& log) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(log.dir())) out[e.path().filename().string()] = bytes_of(e.path());
  return out;
}

// Rows of one record without and with its episode-end successor, for 3 agents of obs_stride s.
struct Sizes {
  uint64_t plain, ended;
};
Sizes record_bytes(const Trainer& t) {
  const AgentLayout& l = t.layout();
  const uint64_t obs = static_cast<uint64_t>(l.n_agents) * l.obs_stride, state = static_cast<uint64_t>(l.state_len);
  const uint64_t plain = 4 * (2 + obs + state + 2 * static_cast<uint64_t>(l.n_agents) + static_cast<uint64_t>(l.n_agents));
  return {plain, plain + 4 * (obs + state)};
}

void expect_error(const std::function<void()>& f, Errc code, const std::vector<std::string>& parts, const char* what) {
  try {
    f();
    ADD_FAILURE() << what << ": no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << what << ": " << e.what();
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << what << ": " << e.what();
  }
}

TEST(StorageLog, ACheckpointAppendsOnlyTheNewRowsAndKeepsTheBytesBefore) {
  TempDir dir;
  const std::string ckpt = dir.file("checkpoint.safetensors");
  Trainer t(world(), trainer());
  StorageLog log = checkpoint_log(ckpt, t.config());
  t.train(2, nullptr);  // 2 worlds x 1 episode x 25 steps = 50 rows
  save_checkpoint(t, ckpt, log);
  ASSERT_EQ(log.segments().size(), 1u);
  const std::map<std::string, std::string> before = segment_files(log);
  const Sizes rec = record_bytes(t);
  // 50 rows, 2 of them episode ends (2 worlds x 1 episode), after the 16-byte header: each
  // observation once, and a second one only where an episode ended.
  EXPECT_EQ(log.segments()[0].bytes, 16 + 48 * rec.plain + 2 * rec.ended);
  EXPECT_EQ(fs::path(log.dir()).filename(), "checkpoint.replay");

  t.train(2, nullptr);  // 50 more rows, into the same 100-row segment
  save_checkpoint(t, ckpt, log);
  ASSERT_EQ(log.segments().size(), 1u);
  const std::string after = segment_files(log).begin()->second;
  EXPECT_EQ(after.size(), 16 + 96 * rec.plain + 4 * rec.ended) << "exactly the new rows were appended";
  EXPECT_EQ(after.substr(0, before.begin()->second.size()), before.begin()->second) << "the bytes before are untouched";
  EXPECT_EQ(load_safetensors(ckpt).metadata_value("replay"), "log");
}

TEST(StorageLog, SegmentsTheRingHasLeftAreRemovedAndAKilledWritersFilesToo) {
  TempDir dir;
  const std::string ckpt = dir.file("checkpoint.safetensors");
  Trainer t(world(), trainer());
  StorageLog log = checkpoint_log(ckpt, t.config());
  t.train(4, nullptr);
  save_checkpoint(t, ckpt, log);
  // What a writer killed before its commit leaves: an unlisted segment.
  std::ofstream(fs::path(log.dir()) / "000000000099999.seg") << "junk";
  for (int k = 0; k < 12; ++k) {
    t.train(4, nullptr);
    save_checkpoint(t, ckpt, log);
  }
  // 1300 rows stored, 800 kept: rows [500, 1300), 100-row segments.
  EXPECT_EQ(log.segments().front().first, 500);
  EXPECT_EQ(log.segments().back().first + log.segments().back().rows, 1300);
  std::vector<std::string> listed, present;
  for (const LogSegment& s : log.segments()) listed.push_back(s.file);
  for (const auto& [name, bytes] : segment_files(log)) present.push_back(name);
  EXPECT_EQ(present, listed);
  const auto loaded = load_checkpoint(ckpt);
  EXPECT_EQ(dynamic_cast<const maddpg::MaddpgLearner&>(loaded->learner()).replay().size(), 800);
}

class StorageLogDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    ckpt_ = dir_.file("checkpoint.safetensors");
    Trainer t(world(), trainer());
    StorageLog log = checkpoint_log(ckpt_, t.config());
    t.train(4, nullptr);
    save_checkpoint(t, ckpt_, log);
    segment_ = fs::path(log.dir()) / log.segments()[0].file;
    ASSERT_NO_THROW((void)load_checkpoint(ckpt_));
  }
  TempDir dir_;
  std::string ckpt_;
  fs::path segment_;
};

TEST_F(StorageLogDamage, AFlippedByteIsACrcMismatchNamingTheSegment) {
  std::fstream f(segment_, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(1000);
  f.put('\x7f');
  f.close();
  expect_error([&] { (void)load_checkpoint(ckpt_); }, Errc::format, {segment_.string(), "CRC-32"}, "flipped byte");
}

TEST_F(StorageLogDamage, ACutOrMissingSegmentIsAnIoErrorNamingIt) {
  fs::resize_file(segment_, fs::file_size(segment_) - 4);
  expect_error([&] { (void)load_checkpoint(ckpt_); }, Errc::io, {segment_.string(), "committed"}, "cut");
  fs::remove(segment_);
  expect_error([&] { (void)load_checkpoint(ckpt_); }, Errc::io, {segment_.string()}, "missing");
}

TEST_F(StorageLogDamage, BytesAfterTheCommittedLengthAreIgnored) {
  std::ofstream(segment_, std::ios::app | std::ios::binary) << std::string(333, 'x');
  EXPECT_NO_THROW((void)load_checkpoint(ckpt_));
}

TEST_F(StorageLogDamage, TheSegmentListCannotNameFilesElsewhere) {
  const SafetensorsFile f = load_safetensors(ckpt_);
  std::string json = f.metadata_value("replay_log");
  const std::string name = segment_.filename().string();
  json.replace(json.find(name), name.size(), "../../etc/passwd");
  std::map<std::string, std::string> meta = f.metadata();
  meta["replay_log"] = json;
  std::vector<TensorView> views;
  for (const std::string& n : f.names()) {
    const TensorInfo& info = f.info(n);
    views.push_back(TensorView{n, info.dtype, info.shape, f.bytes(n).data(), f.bytes(n).size()});
  }
  const std::string tampered = dir_.file("tampered.safetensors");
  save_safetensors(tampered, views, meta);
  expect_error([&] { (void)load_checkpoint(tampered); }, Errc::format, {"replay_log", "../../etc/passwd"}, "path");
}

}  // namespace

namespace {

// A log that holds rows a trainer does not have (another trainer's) is never overwritten: the
// checkpoint it belongs to must keep loading.
TEST(StorageLog, AnotherTrainersLogIsRefusedNotOverwritten) {
  TempDir dir;
  const std::string ckpt = dir.file("checkpoint.safetensors");
  Trainer a(world(), trainer());
  StorageLog log = checkpoint_log(ckpt, a.config());
  a.train(4, nullptr);
  save_checkpoint(a, ckpt, log);
  Trainer b(world(), trainer());
  b.train(2, nullptr);  // fewer rows than the log holds
  expect_error([&] { save_checkpoint(b, ckpt, log); }, Errc::state, {"replay log", "write the checkpoint elsewhere"},
               "another trainer");
  EXPECT_EQ(load_checkpoint(ckpt)->episodes(), 4) << "the first trainer's checkpoint still loads";
}

}  // namespace
