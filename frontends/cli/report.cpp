// `dener report SWEEP_DIR`: a sweep's results as tables (table.csv, report.md) and figures.
//
// Points are grouped by every axis but the seeds' (an axis whose key, or label, ends in "seed"),
// and each group's metrics are the mean and standard deviation over its finished points:
//   train_min/ave/max  the paper's measure: the distance to the evader (min, average, max over
//                      pursuers) averaged over the training episodes after the first
//                      --skip-first (2,000), from metrics.csv
//   eval_min/ave/max   the library's evaluation after training (eval.json: deterministic actors)
//   capture_rate       of the evaluation episodes
//   converged_episode  the first episode from which the moving average (--window, 1,000
//                      episodes) of the average distance stays within 5% of its final value
//   wall_seconds, cpu_seconds   of every attempt at the point (status/NNN.json)
// --compare paper puts the paper's Table II (2 m) / III (10 m) training averages beside them.
// The figures are drawn by examples/plots/plot_sweep.py (matplotlib) from report.json.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "errors.hpp"
#include "sweep_spec.hpp"
#include "sweep_state.hpp"
#include "text_file.hpp"

namespace dener_cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kConvergenceBand = 0.05;

struct Metric {
  const char* key;
  const char* title;
  int digits;
};
// The table's columns, in order.
constexpr Metric kMetrics[] = {
    {"train_min", "train min (m)", 3},      {"train_ave", "train ave (m)", 3}, {"train_max", "train max (m)", 3},
    {"eval_min", "eval min (m)", 3},        {"eval_ave", "eval ave (m)", 3},   {"eval_max", "eval max (m)", 3},
    {"capture_rate", "capture rate", 2},    {"converged_episode", "converged at episode", 0},
    {"wall_seconds", "wall (s)", 0},        {"cpu_seconds", "CPU (s)", 0},
};
constexpr size_t kNumMetrics = sizeof kMetrics / sizeof kMetrics[0];

struct PointResult {
  const SweepPoint* point = nullptr;
  PointState state = PointState::pending;
  double m[kNumMetrics];
  double arena_side = kNaN;  // metres
  std::string protocol;
  bool paper_team = false;   // 10 pursuers and 1 evader, as the paper's tables
};

// The paper's Tables II and III (training averages after the first 2k episodes).
struct PaperRow {
  double side;
  const char* protocol;
  double min, ave, max;
};
constexpr PaperRow kPaper[] = {
    {2.0, "none", 0.379, 1.233, 2.309}, {2.0, "cr", 0.240, 0.640, 1.203}, {2.0, "knn", 0.200, 1.056, 3.715},
    {10.0, "none", 0.891, 2.629, 4.501}, {10.0, "cr", 0.385, 1.569, 3.577}, {10.0, "knn", 0.359, 1.956, 5.525},
};

bool is_seed_axis(const std::string& key) {
  const std::string last = key.substr(key.rfind('.') + 1);
  return last.size() >= 4 && last.compare(last.size() - 4, 4, "seed") == 0;
}

// metrics.csv's columns we need: per row, the episode and the distances.
struct Curves {
  std::vector<double> episode, dist_min, dist_mean, dist_max;
};

Curves read_curves(const fs::path& path) {
  Curves c;
  std::ifstream f(path);
  std::string line;
  if (!std::getline(f, line)) return c;
  std::vector<std::string> header;
  {
    std::stringstream s(line);
    for (std::string h; std::getline(s, h, ',');) header.push_back(h);
  }
  auto col = [&](const char* name) {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw RuntimeError(path.string() + ": no column '" + name + "': not a dener metrics.csv");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t ep = col("episode"), lo = col("dist_min"), mid = col("dist_mean"), hi = col("dist_max");
  std::vector<std::string> cells;
  while (std::getline(f, line)) {
    cells.clear();
    std::stringstream s(line);
    for (std::string v; std::getline(s, v, ',');) cells.push_back(v);
    if (cells.size() < header.size()) continue;  // a torn last line
    c.episode.push_back(std::strtod(cells[ep].c_str(), nullptr));
    c.dist_min.push_back(std::strtod(cells[lo].c_str(), nullptr));
    c.dist_mean.push_back(std::strtod(cells[mid].c_str(), nullptr));
    c.dist_max.push_back(std::strtod(cells[hi].c_str(), nullptr));
  }
  return c;
}

double mean_after(const std::vector<double>& v, const std::vector<double>& episode, double skip) {
  double sum = 0.0;
  int64_t n = 0;
  for (size_t i = 0; i < v.size(); ++i)
    if (episode[i] >= skip) sum += v[i], ++n;
  return n > 0 ? sum / static_cast<double>(n) : kNaN;
}

// The first episode from which the trailing moving average stays within the band of its last value.
double converged_episode(const Curves& c, int64_t window) {
  const size_t n = c.dist_mean.size();
  if (n == 0) return kNaN;
  const size_t w = static_cast<size_t>(std::min<int64_t>(window, std::max<int64_t>(1, static_cast<int64_t>(n) / 10)));
  std::vector<double> ma(n);
  double acc = 0.0;
  for (size_t i = 0; i < n; ++i) {
    acc += c.dist_mean[i];
    if (i >= w) acc -= c.dist_mean[i - w];
    ma[i] = acc / static_cast<double>(std::min(i + 1, w));
  }
  const double final_value = ma[n - 1], band = kConvergenceBand * std::abs(final_value);
  size_t first = 0;
  for (size_t i = n; i-- > 0;)
    if (std::abs(ma[i] - final_value) > band) {
      first = i + 1;
      break;
    }
  return first < n ? c.episode[first] : kNaN;
}

PointResult result_of(const std::string& dir, const SweepPoint& p, double skip, int64_t window) {
  PointResult r;
  r.point = &p;
  std::fill(std::begin(r.m), std::end(r.m), kNaN);
  const PointStatus st = read_point_status(dir, p);
  r.state = st.state;
  const fs::path run = point_run_dir(dir, p);
  if (const auto j = read_json_file((run / "run.json").string())) {
    try {
      const json& w = j->at("config").at("world");
      r.arena_side = 2.0 * w.at("arena_half_size").get<double>();
      r.protocol = w.at("protocol").get<std::string>();
      r.paper_team = w.at("n_pursuers").get<int64_t>() == 10 && w.at("n_evaders").get<int64_t>() == 1;
    } catch (const json::exception&) {
    }
  }
  if (st.state != PointState::done) return r;
  const Curves c = read_curves(run / "metrics.csv");
  r.m[0] = mean_after(c.dist_min, c.episode, skip);
  r.m[1] = mean_after(c.dist_mean, c.episode, skip);
  r.m[2] = mean_after(c.dist_max, c.episode, skip);
  if (const auto e = read_json_file((run / "eval.json").string())) {
    try {
      r.m[3] = e->at("distance").at("min").at("mean").get<double>();
      r.m[4] = e->at("distance").at("ave").at("mean").get<double>();
      r.m[5] = e->at("distance").at("max").at("mean").get<double>();
      r.m[6] = e->at("capture_rate").get<double>();
    } catch (const json::exception&) {
    }
  }
  r.m[7] = converged_episode(c, window);
  r.m[8] = st.total_seconds > 0 ? st.total_seconds : st.seconds;
  r.m[9] = st.cpu_seconds > 0 ? st.cpu_seconds : kNaN;
  return r;
}

struct Group {
  std::string name;                 // the non-seed axes, "arena=2m protocol=knn"
  std::vector<std::string> values;  // per non-seed axis
  std::vector<const PointResult*> points;
  double mean[kNumMetrics], sd[kNumMetrics];
  int64_t n_done = 0;
  const PaperRow* paper = nullptr;
};

std::string num(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string pm(double m, double s, int digits, int64_t n) {
  if (!std::isfinite(m)) return "–";
  return n > 1 && std::isfinite(s) ? num(m, digits) + " ± " + num(s, digits) : num(m, digits);
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The plotting script: $DENER_PLOT_SWEEP, next to an installed dener (share/dener), or this
// source tree's.
std::string plot_script() {
  if (const char* env = std::getenv("DENER_PLOT_SWEEP")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "dener" / "plot_sweep.py";
    if (fs::exists(installed, ec)) return installed.string();
  }
#ifdef DENER_SOURCE_DIR
  const fs::path source = fs::path(DENER_SOURCE_DIR) / "examples" / "plots" / "plot_sweep.py";
  if (fs::exists(source, ec)) return source.string();
#endif
  return "";
}

}  // namespace

int run_report(const ReportOptions& opt) {
  std::error_code ec;
  const std::string dir = fs::absolute(opt.dir, ec).lexically_normal().string();
  const SweepSpec spec = read_manifest(dir);
  const fs::path out = opt.out_dir.empty() ? fs::path(dir) : fs::path(opt.out_dir);
  fs::create_directories(out, ec);
  if (ec) throw RuntimeError("cannot create " + out.string() + ": " + ec.message());

  std::vector<PointResult> results;
  for (const SweepPoint& p : spec.points) results.push_back(result_of(dir, p, static_cast<double>(opt.skip_first), opt.window));
  std::vector<size_t> group_axes;
  for (size_t a = 0; a < spec.axis_keys.size(); ++a)
    if (!is_seed_axis(spec.axis_keys[a])) group_axes.push_back(a);

  std::vector<Group> groups;
  std::map<std::vector<std::string>, size_t> index;
  for (const PointResult& r : results) {
    std::vector<std::string> key;
    std::string name;
    for (size_t a : group_axes) {
      key.push_back(r.point->values[a]);
      std::string shown = r.point->values[a];  // a string's TOML text without its quotes
      if (shown.size() >= 2 && shown.front() == '"') shown = shown.substr(1, shown.size() - 2);
      const std::string& k = spec.axis_keys[a];
      name += (name.empty() ? "" : " ") + k.substr(k.rfind('.') + 1) + "=" + shown;
      key.back() = shown;
    }
    auto [it, added] = index.emplace(key, groups.size());
    if (added) {
      Group g;
      g.name = name.empty() ? "all points" : name;
      g.values = key;
      groups.push_back(std::move(g));
    }
    groups[it->second].points.push_back(&r);
  }
  for (Group& g : groups) {
    for (size_t m = 0; m < kNumMetrics; ++m) {
      std::vector<double> v;
      for (const PointResult* r : g.points)
        if (r->state == PointState::done && std::isfinite(r->m[m])) v.push_back(r->m[m]);
      double mean = kNaN, sd = kNaN;
      if (!v.empty()) {
        mean = 0.0;
        for (double x : v) mean += x;
        mean /= static_cast<double>(v.size());
        sd = 0.0;
        for (double x : v) sd += (x - mean) * (x - mean);
        sd = v.size() > 1 ? std::sqrt(sd / static_cast<double>(v.size() - 1)) : 0.0;
      }
      g.mean[m] = mean;
      g.sd[m] = sd;
    }
    g.n_done = std::count_if(g.points.begin(), g.points.end(), [](const PointResult* r) { return r->state == PointState::done; });
    if (opt.compare == "paper" && !g.points.empty())
      for (const PaperRow& row : kPaper)
        if (g.points.front()->paper_team && std::abs(g.points.front()->arena_side - row.side) < 1e-9 &&
            g.points.front()->protocol == row.protocol)
          g.paper = &row;
  }

  // table.csv
  std::ostringstream csv;
  for (size_t a : group_axes) csv << csv_cell(spec.axis_keys[a]) << ",";
  csv << "points,done";
  for (const Metric& m : kMetrics) csv << "," << m.key << "_mean," << m.key << "_std";
  if (opt.compare == "paper") csv << ",paper_min,paper_ave,paper_max";
  csv << "\n";
  for (const Group& g : groups) {
    for (const std::string& v : g.values) csv << csv_cell(v) << ",";
    csv << g.points.size() << "," << g.n_done;
    for (size_t m = 0; m < kNumMetrics; ++m) csv << "," << num(g.mean[m], 6) << "," << num(g.sd[m], 6);
    if (opt.compare == "paper")
      csv << "," << (g.paper ? num(g.paper->min, 3) + "," + num(g.paper->ave, 3) + "," + num(g.paper->max, 3) : ",,");
    csv << "\n";
  }
  write_text_file((out / "table.csv").string(), csv.str());

  // report.json: the groups and their points' run folders, for the figures.
  json jg = json::array();
  for (const Group& g : groups) {
    json pts = json::array();
    for (const PointResult* r : g.points)
      if (r->state == PointState::done) pts.push_back(point_run_dir(dir, *r->point));
    json stats = json::object();
    for (size_t m = 0; m < kNumMetrics; ++m)
      stats[kMetrics[m].key] = {{"mean", std::isfinite(g.mean[m]) ? json(g.mean[m]) : json()},
                                {"std", std::isfinite(g.sd[m]) ? json(g.sd[m]) : json()}};
    const PointResult& first = *g.points.front();
    jg.push_back({{"name", g.name}, {"runs", pts}, {"protocol", first.protocol},
                  {"arena_side", std::isfinite(first.arena_side) ? json(first.arena_side) : json()}, {"stats", stats}});
  }
  write_text_file((out / "report.json").string(),
                  json{{"sweep", dir}, {"skip_first", opt.skip_first}, {"groups", jg}}.dump(2) + "\n");

  // Figures.
  std::vector<std::string> figures;
  std::string figure_note;
  if (!opt.no_figures) {
    const std::string script = plot_script();
    if (script.empty()) {
      figure_note = "figures skipped: plot_sweep.py not found (set DENER_PLOT_SWEEP)";
    } else {
      // Debian's python3 (which has python3-matplotlib), not the first on PATH; or $DENER_PYTHON.
      const char* py_env = std::getenv("DENER_PYTHON");
      const std::string python = py_env ? py_env : fs::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
      const std::string cmd = "'" + python + "' '" + script + "' '" + (out / "report.json").string() + "' --out '" +
                              out.string() + "' --skip-first " + std::to_string(opt.skip_first) + " 2>&1";
      FILE* pipe = popen(cmd.c_str(), "r");
      std::string text;
      char buf[512];
      while (pipe && fgets(buf, sizeof buf, pipe)) text += buf;
      const int rc = pipe ? pclose(pipe) : -1;
      std::stringstream lines(text);
      for (std::string line; std::getline(lines, line);)
        if (line.rfind("wrote ", 0) == 0) figures.push_back(fs::path(line.substr(6)).filename().string());
      if (rc != 0) figure_note = "figures skipped: " + (text.empty() ? std::string("python3 failed") : text);
    }
  }

  // report.md
  std::ostringstream md;
  const int64_t done = std::count_if(results.begin(), results.end(), [](const PointResult& r) { return r.state == PointState::done; });
  md << "# Sweep report\n\n"
     << "Sweep `" << dir << "` (spec `" << spec.spec_path << "`, base `" << spec.base << "`): " << done << " of "
     << results.size() << " points done, written " << utc_now() << ".\n\n"
     << "Mean ± standard deviation over each group's finished seeds (n). *train*: the distance to the evader "
        "(min / average / max over pursuers) averaged over the training episodes after the first "
     << opt.skip_first
     << " (the paper's measure, with exploration); *eval*: the library's evaluation after training "
        "(deterministic actors, `eval.json`); *converged*: the first episode from which the "
     << opt.window << "-episode moving average of the average distance stays within 5% of its final value.\n\n";
  md << "| group | n |";
  for (const Metric& m : kMetrics) md << " " << m.title << " |";
  if (opt.compare == "paper") md << " paper min / ave / max (m) |";
  md << "\n|---|---|";
  for (size_t m = 0; m < kNumMetrics; ++m) md << "---|";
  if (opt.compare == "paper") md << "---|";
  md << "\n";
  for (const Group& g : groups) {
    md << "| " << g.name << " | " << g.n_done << " |";
    for (size_t m = 0; m < kNumMetrics; ++m) md << " " << pm(g.mean[m], g.sd[m], kMetrics[m].digits, g.n_done) << " |";
    if (opt.compare == "paper")
      md << " " << (g.paper ? num(g.paper->min, 3) + " / " + num(g.paper->ave, 3) + " / " + num(g.paper->max, 3) : "–")
         << " |";
    md << "\n";
  }
  if (std::none_of(results.begin(), results.end(), [](const PointResult& r) { return std::isfinite(r.m[0]); }) && done > 0)
    md << "\n(No run has training episodes after the first " << opt.skip_first
       << ": the training averages are empty; see --skip-first.)\n";
  md << "\n## Points\n\n| point | state | train ave (m) | eval ave (m) | capture | folder |\n|---|---|---|---|---|---|\n";
  for (const PointResult& r : results)
    md << "| " << r.point->name << " | " << point_state_name(r.state) << " | " << num(r.m[1], 3) << " | "
       << num(r.m[4], 3) << " | " << num(r.m[6], 2) << " | `" << r.point->dir << "` |\n";
  if (!figures.empty()) {
    md << "\n## Figures\n\n";
    for (const std::string& f : figures) md << "![" << f << "](" << f << ")\n\n";
  }
  if (!figure_note.empty()) md << "\n" << figure_note << "\n";
  write_text_file((out / "report.md").string(), md.str());

  std::printf("dener report: %lld of %zu points done, %zu group%s: wrote %s, %s and %s\n", static_cast<long long>(done),
              results.size(), groups.size(), groups.size() == 1 ? "" : "s", (out / "report.md").c_str(),
              (out / "table.csv").c_str(), (out / "report.json").c_str());
  for (const std::string& f : figures) std::printf("  figure %s\n", (out / f).c_str());
  if (!figure_note.empty()) std::fprintf(stderr, "dener report: %s\n", figure_note.c_str());
  return 0;
}

}  // namespace dener_cli
