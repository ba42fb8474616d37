// Run directories that stop early (issue 12): a stop mid-episode leaves the newest checkpoint as
// the run's state and a reopened run ends as an uninterrupted one; a directory interrupted before
// its first checkpoint (run.json, config.toml, metrics.csv rows, a dead writer's temp file, no
// checkpoint) is started over by both Run::open and Run::create, to the results of a new run.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <functional>
#include <future>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dener/core/error.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/run/run.hpp"
#include "temp_dir.hpp"

namespace dener::core::run {
namespace {

namespace fs = std::filesystem;
using learn::EpisodeMetrics;
using learn::StopTiming;
using learn::TrainerConfig;

WorldConfig small_world() {
  WorldConfig w;
  w.n_pursuers = 2;
  w.n_evaders = 1;
  w.n_obstacles = 1;
  w.arena_half_size = 1.0;
  w.episode_length = 25;
  w.protocol = Protocol::knn;
  w.knn_k = 2;
  return w;
}

TrainerConfig small_trainer() {
  TrainerConfig c;
  c.hidden = 16;
  c.batch_size = 64;
  c.learning_starts = 256;
  c.update_every = 5;
  c.replay_capacity = 5000;
  c.n_worlds = 4;
  c.n_threads = 1;
  c.seed = 99;
  return c;
}

RunConfig run_config(int64_t episodes, int64_t every) {
  RunConfig r;
  r.episodes = episodes;
  r.checkpoint_every = every;
  r.eval_episodes = 0;
  return r;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// metrics.csv without its elapsed_seconds column (wall time), row by row.
std::vector<std::string> rows_without_time(const fs::path& p) {
  std::vector<std::string> out;
  std::istringstream in(read(p));
  for (std::string line; std::getline(in, line);) out.push_back(line.substr(0, line.rfind(',')));
  return out;
}

// Every tensor of two checkpoint files, byte for byte.
void expect_same_tensors(const std::string& pa, const std::string& pb) {
  const learn::SafetensorsFile a = learn::load_safetensors(pa), b = learn::load_safetensors(pb);
  ASSERT_EQ(a.names(), b.names());
  for (const std::string& n : a.names()) {
    const auto x = a.bytes(n), y = b.bytes(n);
    ASSERT_EQ(x.size(), y.size()) << n;
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size()), 0) << "tensor " << n;
  }
}

// The files of the run in `dir` are those of `reference` (an uninterrupted run of the configs).
void expect_same_run(const fs::path& dir, const fs::path& reference) {
  expect_same_tensors((dir / "checkpoint.safetensors").string(), (reference / "checkpoint.safetensors").string());
  expect_same_tensors((dir / "policy.safetensors").string(), (reference / "policy.safetensors").string());
  EXPECT_EQ(rows_without_time(dir / "metrics.csv"), rows_without_time(reference / "metrics.csv"));
}

// An uninterrupted run of the test's configs in dir.
void train_reference(const fs::path& dir, int64_t episodes) {
  auto r = Run::create(dir.string(), small_world(), small_trainer(), run_config(episodes, 8), "");
  r->train(0, nullptr);
}

// A pid no process has now (kill answers ESRCH).
long dead_pid() {
  for (long pid = 4194000; pid > 300000; --pid)
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) return pid;
  return 0;
}

// What a kill -9 (or a full disk) during the first checkpoint leaves: run.json, config.toml,
// metrics.csv with rows, the checkpoint's temp file of the dead writer, no checkpoint.
void interrupted_before_first_checkpoint(const fs::path& dir) {
  {
    auto r = Run::create(dir.string(), small_world(), small_trainer(), run_config(16, 8), R"({"who": "first"})");
    int64_t seen = 0;
    r->train(0, [&](const EpisodeMetrics&) { return ++seen == 4; });  // rows 0..3, then checkpoint
  }
  fs::remove(dir / "checkpoint.safetensors");
  fs::remove(dir / "policy.safetensors");
  const long pid = dead_pid();
  ASSERT_NE(pid, 0);
  std::ofstream(dir / ("checkpoint.safetensors.tmp." + std::to_string(pid) + ".0"), std::ios::binary) << "torn";
  ASSERT_GE(rows_without_time(dir / "metrics.csv").size(), 5u);
}

bool has_temp_file(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

TEST(RunStop, AStopMidEpisodeKeepsTheNewestCheckpointAndTheReopenedRunEndsAsAnUninterruptedOne) {
  const test::TempDir tmp;
  const fs::path ref = tmp.path() / "ref", dir = tmp.path() / "run";
  train_reference(ref, 24);
  {
    auto r = Run::create(dir.string(), small_world(), small_trainer(), run_config(24, 8), "");
    // Stops mid-episode in the second checkpoint interval (episodes 8..15: vector steps 50..99),
    // at step 70 of the run.
    const learn::Trainer& t = r->trainer();
    r->trainer().set_stop_poll([&] { return t.env_steps() >= 4 * 70; }, StopTiming{0.0, 0.0});
    r->train(0, nullptr);
    const Info i = r->info();
    EXPECT_TRUE(i.stopped);
    EXPECT_TRUE(r->trainer().mid_episode());
    EXPECT_EQ(i.checkpoint_episode, 8);
    EXPECT_EQ(i.episodes, 8);  // inside episodes 8..11, whose steps are not saved
    EXPECT_EQ(r->trainer().env_steps(), 4 * 70);
    EXPECT_EQ(i.metrics_rows, 8);
    EXPECT_FALSE(fs::exists(dir / "policy.safetensors")) << "no policy of a state no checkpoint holds";
  }
  {
    auto r = Run::open(dir.string(), nullptr, "");
    EXPECT_EQ(r->info().start_episode, 8);
    r->train(0, nullptr);
  }
  expect_same_run(dir, ref);
  const nlohmann::json j = nlohmann::json::parse(read(dir / "run.json"));
  ASSERT_EQ(j["resumes"].size(), 1u);
  EXPECT_EQ(j["resumes"][0]["from_episode"], 8);
}

TEST(RunStop, AHandleStoppedMidEpisodeTrainsOnToTheSameResults) {
  const test::TempDir tmp;
  const fs::path ref = tmp.path() / "ref", dir = tmp.path() / "run";
  train_reference(ref, 16);
  auto r = Run::create(dir.string(), small_world(), small_trainer(), run_config(16, 8), "");
  const learn::Trainer& t = r->trainer();
  r->trainer().set_stop_poll([&] { return t.env_steps() >= 4 * 57; }, StopTiming{0.0, 0.0});
  r->train(0, nullptr);
  ASSERT_TRUE(r->trainer().mid_episode());
  r->trainer().set_stop_poll({});
  r->train(0, nullptr);
  EXPECT_FALSE(r->info().stopped);
  expect_same_run(dir, ref);
}

TEST(RunRestart, OpenStartsARunWithoutACheckpointOverFromEpisodeZero) {
  const test::TempDir tmp;
  const fs::path ref = tmp.path() / "ref", dir = tmp.path() / "run";
  train_reference(ref, 16);
  interrupted_before_first_checkpoint(dir);
  {
    auto r = Run::open(dir.string(), nullptr, R"({"who": "resume"})");
    const Info i = r->info();
    EXPECT_EQ(i.start_episode, 0);
    EXPECT_EQ(i.checkpoint_episode, -1);
    EXPECT_EQ(r->config().episodes, 16);  // run.json's run config
    EXPECT_EQ(r->trainer().config().seed, 99u);
    EXPECT_EQ(r->trainer().world_config().n_obstacles, 1);
    EXPECT_TRUE(has_temp_file(dir)) << "opening only reads";
    r->train(0, nullptr);
  }
  EXPECT_FALSE(has_temp_file(dir)) << "the dead writer's temp file is removed";
  expect_same_run(dir, ref);
  const nlohmann::json j = nlohmann::json::parse(read(dir / "run.json"));
  EXPECT_EQ(j["who"], "first");  // the history stays
  ASSERT_EQ(j["resumes"].size(), 1u);
  EXPECT_EQ(j["resumes"][0]["from_episode"], 0);
  EXPECT_EQ(j["resumes"][0]["who"], "resume");
}

TEST(RunRestart, CreateStartsANewRunInADirectoryWithoutACheckpoint) {
  const test::TempDir tmp;
  const fs::path ref = tmp.path() / "ref", dir = tmp.path() / "run";
  train_reference(ref, 16);
  interrupted_before_first_checkpoint(dir);
  {
    auto r = Run::create(dir.string(), small_world(), small_trainer(), run_config(16, 8), R"({"who": "second"})");
    EXPECT_FALSE(has_temp_file(dir));
    r->train(0, nullptr);
  }
  expect_same_run(dir, ref);
  const nlohmann::json j = nlohmann::json::parse(read(dir / "run.json"));
  EXPECT_EQ(j["who"], "second");
  EXPECT_EQ(j["resumes"].size(), 0u);
  ASSERT_TRUE(j.contains("restarted_from"));
  EXPECT_EQ(j["restarted_from"]["who"], "first");
}

TEST(RunRestart, ADirectoryWithACheckpointKeepsTodaysBehaviour) {
  const test::TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  train_reference(dir, 8);
  try {
    Run::create(dir.string(), small_world(), small_trainer(), run_config(8, 8), "");
    FAIL() << "a run with a checkpoint was replaced";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::state);
    EXPECT_NE(std::string(e.what()).find("already holds a run"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Run::open(dir.string(), nullptr, "")->info().start_episode, 8);
}

TEST(RunRestart, WithoutACheckpointOrARunJsonThereIsNothingToContinue) {
  const test::TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  fs::create_directories(dir);
  std::ofstream(dir / "metrics.csv") << MetricsCsv::header() << "\n";
  try {
    Run::open(dir.string(), nullptr, "");
    FAIL() << "opened a directory without a checkpoint or run.json";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::io);
    EXPECT_NE(std::string(e.what()).find("no run to continue"), std::string::npos) << e.what();
  }
  // A run.json without the configs of a run: refused, naming the file.
  std::ofstream(dir / "run.json") << R"({"start_time": "x"})";
  const RunConfig rc = run_config(8, 8);
  try {
    Run::open(dir.string(), &rc, "");
    FAIL() << "opened a run.json without configs";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::format);
    EXPECT_NE(std::string(e.what()).find("run.json"), std::string::npos) << e.what();
  }
}

// What Run::open (or Run::create) finds in place of run.json or metrics.csv may be a FIFO: it is
// refused (Errc::io, naming the file) instead of opened, which would block until a writer comes.
// A watchdog opens the FIFO's writing end after 20 s so that a regression fails instead of
// hanging (ctest's TIMEOUT on unit.non_regular_files backs it up).
std::string refusal_without_blocking(const fs::path& fifo, const std::function<void()>& open_run) {
  auto refused = std::async(std::launch::async, [&]() -> std::string {
    try {
      open_run();
      return "accepted";
    } catch (const Error& e) {
      return std::string(e.code() == Errc::io ? "io: " : "other: ") + e.what();
    }
  });
  if (refused.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << "blocked opening the FIFO " << fifo;
    const int w = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (w >= 0) ::close(w);
  }
  return refused.get();
}

TEST(RunDirectory, AFifoInPlaceOfRunJsonOrMetricsCsvIsRefusedNotOpened) {
  const test::TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  train_reference(dir, 8);  // a checkpoint at episode 8
  const RunConfig rc = run_config(16, 8);
  for (const char* name : {"run.json", "metrics.csv"}) {
    SCOPED_TRACE(name);
    const fs::path file = dir / name, kept = dir / (std::string(name) + ".kept");
    fs::rename(file, kept);
    ASSERT_EQ(::mkfifo(file.c_str(), 0600), 0) << std::strerror(errno);
    const std::string message = refusal_without_blocking(file, [&] { (void)Run::open(dir.string(), &rc, ""); });
    EXPECT_NE(message.find("io: " + file.string() + ": not a regular file (a FIFO)"), std::string::npos) << message;
    fs::remove(file);
    fs::rename(kept, file);
  }
  // A run.json FIFO in a directory without a checkpoint (which Run::create starts over).
  fs::remove(dir / "checkpoint.safetensors");
  fs::rename(dir / "run.json", dir / "run.json.kept");
  ASSERT_EQ(::mkfifo((dir / "run.json").c_str(), 0600), 0) << std::strerror(errno);
  const std::string message = refusal_without_blocking(
      dir / "run.json", [&] { (void)Run::create(dir.string(), small_world(), small_trainer(), rc, ""); });
  EXPECT_NE(message.find("not a regular file (a FIFO)"), std::string::npos) << message;
  // Everything else still opens.
  fs::remove(dir / "run.json");
  fs::rename(dir / "run.json.kept", dir / "run.json");
  EXPECT_EQ(Run::open(dir.string(), nullptr, "")->info().start_episode, 0);
}

}  // namespace
}  // namespace dener::core::run
