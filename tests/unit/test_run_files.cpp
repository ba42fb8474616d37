// The files of a run directory, at the level of core: what a resume keeps of metrics.csv
// (torn, malformed, out-of-order and surplus rows), config.toml's layout (tables from the config
// tables, the run fields split by the eval_ rule) and the run config read back from run.json.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "dener/core/error.hpp"
#include "dener/core/run/metrics_csv.hpp"
#include "dener/core/run/run_files.hpp"
#include "temp_dir.hpp"

namespace dener::core::run {
namespace {

// A row of metrics.csv for `episode`: 25 columns, elapsed_seconds = episode / 10.
std::string row(int episode) {
  std::string r = std::to_string(episode);
  for (int k = 1; k < 24; ++k) r += ",0";
  return r + "," + std::to_string(episode / 10.0) + "\n";
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(MetricsCsv, ResumeKeepsTheCheckpointsRowsInOrder) {
  const test::TempDir tmp;
  const std::string path = tmp.file("metrics.csv");
  const std::string head = MetricsCsv::header() + "\n";
  write(path, head + row(0) + row(1) + row(2) + row(3) + "4,1,2");  // a torn last row
  MetricsCsv::Kept k = MetricsCsv::read_kept(path, 3);                // rows past the checkpoint
  EXPECT_EQ(k.rows, 3);
  EXPECT_EQ(k.text, head + row(0) + row(1) + row(2));
  EXPECT_DOUBLE_EQ(k.elapsed, 0.2);
  EXPECT_TRUE(k.existed);
  EXPECT_EQ(MetricsCsv::read_kept(path, 100).rows, 4);  // the torn row is never kept

  write(path, head + row(0) + row(2) + row(3));  // a gap
  EXPECT_EQ(MetricsCsv::read_kept(path, 3).rows, 1);
  write(path, head + row(0) + "1,0,0\n" + row(2));  // a row of another shape
  EXPECT_EQ(MetricsCsv::read_kept(path, 3).rows, 1);

  k = MetricsCsv::read_kept(tmp.file("missing.csv"), 5);
  EXPECT_FALSE(k.existed);
  EXPECT_EQ(k.rows, 0);
  EXPECT_EQ(k.text, head);

  write(path, "episode,other\n" + row(0));
  try {
    MetricsCsv::read_kept(path, 1);
    FAIL() << "another header was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::format);
    EXPECT_NE(std::string(e.what()).find("header"), std::string::npos);
  }
}

TEST(MetricsCsv, AppendedRowsReadBack) {
  const test::TempDir tmp;
  const std::string path = tmp.file("metrics.csv");
  {
    MetricsCsv csv;
    csv.start(path, MetricsCsv::header() + "\n");
    for (int e = 0; e < 3; ++e) {
      learn::EpisodeMetrics m;
      m.episode = e;
      m.elapsed_seconds = 0.5 * e;
      csv.append(m);
    }
    csv.flush();
  }
  const MetricsCsv::Kept k = MetricsCsv::read_kept(path, 3);
  EXPECT_EQ(k.rows, 3);
  EXPECT_DOUBLE_EQ(k.elapsed, 1.0);
}

TEST(RunFiles, ConfigTomlHasEveryTableAndTheRunKeysWhereFilesPutThem) {
  Configs c;
  c.run.episodes = 40;
  c.run.eval_episodes = 5;
  c.world.seed = ~uint64_t{0};
  const std::string t = config_toml(c, {"a comment"});
  EXPECT_EQ(t.rfind("# a comment\n\n[world]\nn_pursuers = 3\n", 0), 0u) << t;
  EXPECT_NE(t.find("seed = \"18446744073709551615\"\n"), std::string::npos);  // past TOML's int64
  EXPECT_NE(t.find("np_weights = [1.0, 0.7, 0.4]\n"), std::string::npos);
  EXPECT_NE(t.find("\n[train]\nepisodes = 40\ncheckpoint_every = 1000\nhidden = 64\n"), std::string::npos) << t;
  EXPECT_NE(t.find("share_pursuers = false\n"), std::string::npos);
  EXPECT_NE(t.find("\n[eval]\nepisodes = 5\nseed = 12345\n"), std::string::npos) << t;
  EXPECT_EQ(t.find("eval_"), std::string::npos);
}

TEST(RunFiles, RunJsonRecordsTheRunConfigAndTheResumes) {
  Configs c;
  c.run.episodes = 40;
  c.run.checkpoint_every = 8;
  c.run.eval_seed = 7;
  const Session s{"runs/x", "2024-01-01T00:00:00Z", 0, R"({"command": "test"})"};
  const std::string created = new_run_json(s, c);
  EXPECT_NE(created.find("\"command\": \"test\""), std::string::npos);
  RunConfig back = run_config_from_run_json(created, "run.json");
  EXPECT_EQ(back.episodes, 40);
  EXPECT_EQ(back.checkpoint_every, 8);
  EXPECT_EQ(back.eval_seed, 7u);
  c.run.episodes = 60;
  const std::string resumed = resumed_run_json(created, Session{"runs/x", "later", 40, R"({"who": 2})"}, c);
  EXPECT_NE(resumed.find("\"from_episode\": 40"), std::string::npos);
  EXPECT_NE(resumed.find("\"who\": 2"), std::string::npos);
  EXPECT_NE(resumed.find("\"command\": \"test\""), std::string::npos);  // the creation's note stays
  EXPECT_EQ(run_config_from_run_json(resumed, "run.json").episodes, 60);
  // An unreadable run.json is started again rather than refused (the resume is recorded).
  EXPECT_NE(resumed_run_json("{not json", s, c).find("\"resumes\": ["), std::string::npos);
  EXPECT_THROW(run_config_from_run_json("[]", "run.json"), Error);
  EXPECT_THROW(check_note(R"({"resumes": 1})", kRunJsonKeys, "note_json"), Error);
  EXPECT_NO_THROW(check_note("", kRunJsonKeys, "note_json"));
}

}  // namespace
}  // namespace dener::core::run
