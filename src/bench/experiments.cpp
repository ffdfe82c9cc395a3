// SPDX-License-Identifier: MIT
#include "dynchan/bench/experiments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dynchan/io/atomic_file.hpp"
#include "dynchan/text.hpp"
#include "dynchan/io/results.hpp"
#include "dynchan/random_scene.hpp"
#include "dynchan/sim/oracle.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string range_group(double r) {
  if (!std::isfinite(r)) return "range_inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "range_%gm", r);
  return buf;
}

std::vector<std::string> scaling_planners(const ScalingConfig& c) {
  if (!c.planners.empty()) return c.planners;
  std::vector<std::string> out;
  for (std::string_view n : sim::planner_names()) out.emplace_back(n);
  return out;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("bench parameter " + what);
}

void check_planners(const std::vector<std::string>& names, std::span<const sim::NamedParam> params, const std::string& where) {
  check(!names.empty(), where + " needs at least one planner");
  std::set<std::string> seen;
  for (const std::string& n : names) {
    sim::named_planner_params(n, params);  // throws naming an unknown planner or parameter
    check(seen.insert(n).second, where + " lists planner '" + n + "' twice");
  }
}

json synthetic_crowd_json(const sim::SyntheticCrowdConfig& c) {
  return {{"width_m", c.width_m},           {"height_m", c.height_m},         {"spawn_period_s", c.spawn_period_s},
          {"redraw_period_s", c.redraw_period_s}, {"min_speed_mps", c.min_speed_mps}, {"max_speed_mps", c.max_speed_mps},
          {"edge_margin_m", c.edge_margin_m}, {"duration_s", c.duration_s},   {"robot_inset_m", c.robot_inset_m}};
}

sim::SyntheticCrowdConfig synthetic_crowd_config(const ObservabilityConfig& c) {
  sim::SyntheticCrowdConfig cc;
  cc.duration_s = c.warmup_s + c.time_limit_s + 1.0;
  return cc;
}

json planner_params_json(const BenchConfig& b, const std::string& name) {
  json j = json::object();
  for (const auto& [k, v] : sim::named_planner_params(name, b.params)) j[k] = number_or_null(v);
  return j;
}

// Cells of one kind keyed by their group, to find the per-cell parameters again.
struct ParsedGroup {
  double range_m = 0.0;
  int size = 0;
};

ParsedGroup parse_group(const BenchConfig& config, const Cell& cell) {
  ParsedGroup g;
  if (cell.experiment == "observability") {
    for (double r : config.observability_config.ranges_m)
      if (range_group(r) == cell.group) g.range_m = r;
    if (g.range_m == 0.0) throw std::invalid_argument("unknown observability cell " + cell.id());
  } else if (cell.experiment == "scaling") {
    for (int n : config.scaling_config.sizes)
      if ("n_" + std::to_string(n) == cell.group) g.size = n;
    if (g.size == 0) throw std::invalid_argument("unknown scaling cell " + cell.id());
  }
  return g;
}

// Cycles binned by the number of pedestrians given to the planner, with their planning time.
json plan_time_by_peds(const std::vector<sim::TrialResult>& results) {
  static const std::vector<int> edges{0, 10, 20, 30, 50, 100, 200};
  std::vector<std::vector<double>> bins(edges.size());
  for (const sim::TrialResult& r : results) {
    for (std::size_t i = 0; i < r.plan_times_us.size() && i < r.peds_per_cycle.size(); ++i) {
      const int k = r.peds_per_cycle[i];
      std::size_t b = edges.size() - 1;
      while (b > 0 && k < edges[b]) --b;
      bins[b].push_back(r.plan_times_us[i]);
    }
  }
  json out = json::array();
  for (std::size_t b = 0; b < edges.size(); ++b) {
    json bin{{"peds_min", edges[b]}, {"peds_max", b + 1 < edges.size() ? json(edges[b + 1] - 1) : json(nullptr)},
             {"cycles", bins[b].size()}};
    if (!bins[b].empty()) {
      double sum = 0.0;
      for (double t : bins[b]) sum += t;
      std::vector<double> sorted = bins[b];
      std::sort(sorted.begin(), sorted.end());
      bin["plan_time_mean_us"] = sum / static_cast<double>(sorted.size());
      bin["plan_time_p99_us"] = sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size())))];
    }
    out.push_back(bin);
  }
  return out;
}

std::shared_ptr<const sim::DatasetCrowd> load_crowd(const std::string& data_dir, const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const sim::DatasetCrowd>> cache;
  if (data_dir.empty()) throw std::invalid_argument("no data folder given for data set '" + name + "' (--data-dir or DYNCHAN_DATA)");
  const fs::path path = fs::path(data_dir) / name;
  if (!fs::exists(path)) throw std::invalid_argument("no data set '" + name + "' under '" + data_dir + "'");
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[path.string()];
  if (!slot) slot = std::make_shared<const sim::DatasetCrowd>(load_dataset(path));
  return slot;
}

std::vector<sim::TrialSpec> comparison_specs(const ComparisonConfig& c, const sim::CrowdSource& crowd, int* protocol_trials) {
  const auto all = sim::paper_schedule(crowd, c.start_interval_s, c.seed);
  if (protocol_trials) *protocol_trials = static_cast<int>(all.size());
  std::vector<sim::TrialSpec> specs;
  for (const sim::TrialSpec& s : all)
    if ((s.index / 4) % c.start_stride == 0) specs.push_back(s);
  if (c.max_trials > 0 && specs.size() > static_cast<std::size_t>(c.max_trials)) specs.resize(static_cast<std::size_t>(c.max_trials));
  return specs;
}

struct Stats {
  double mean = 0, std = 0, p50 = 0, max = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0, sq = 0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  const double n = static_cast<double>(v.size());
  s.mean = sum / n;
  s.std = std::sqrt(std::max(0.0, sq / n - s.mean * s.mean));
  std::sort(v.begin(), v.end());
  s.p50 = v[v.size() / 2];
  s.max = v.back();
  return s;
}

json run_scaling_cell(const BenchConfig& config, const Cell& cell, int n, std::string& csv_text) {
  const ScalingConfig& c = config.scaling_config;
  std::ostringstream csv;
  csv << "n,scene,repeat,peds,ok,status,decide_time_us\n";
  std::vector<double> times;
  int ok = 0;
  for (int k = 0; k < c.scenes; ++k) {
    CrowdSpec spec;
    spec.pedestrians = n;
    spec.density_per_m2 = c.density_per_m2;
    const Scene scene = random_crowd(spec, c.seed + static_cast<std::uint64_t>(k));
    sim::Observation obs;
    obs.robot.position = scene.robot.position;
    obs.robot.heading_rad = scene.robot.heading_rad;
    obs.robot.speed_mps = scene.robot.speed_mps;
    obs.limits = config.sim.robot;
    obs.goal = scene.goal;
    obs.pedestrians = scene.pedestrians;
    obs.workspace = scene.workspace.value_or(Workspace{});
    const auto planner = sim::make_planner(cell.planner, config.params);
    planner->reset(c.seed + static_cast<std::uint64_t>(k));
    for (int r = 0; r < c.repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const sim::Decision d = planner->decide(obs);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      times.push_back(us);
      ok += d.ok ? 1 : 0;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6g", us);
      csv << n << ',' << k << ',' << r << ',' << scene.pedestrians.size() << ',' << (d.ok ? 1 : 0) << ',' << d.status << ','
          << buf << '\n';
    }
  }
  const Stats s = stats_of(times);
  json j;
  j["experiment"] = cell.experiment;
  j["cell"] = cell.id();
  j["planner"] = cell.planner;
  j["n"] = n;
  j["samples"] = times.size();
  j["ok_rate"] = times.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(times.size());
  j["decide_time_mean_us"] = s.mean;
  j["decide_time_std_us"] = s.std;
  j["decide_time_p50_us"] = s.p50;
  j["decide_time_max_us"] = s.max;
  j["rate_hz"] = s.mean > 0 ? 1e6 / s.mean : 0.0;
  j["params"] = {{"planner", planner_params_json(config, cell.planner)},
                 {"density_per_m2", c.density_per_m2}, {"scenes", c.scenes}, {"repeats", c.repeats}};
  j["seed"] = c.seed;
  j["provenance"] = io::provenance();
  csv_text = csv.str();
  return j;
}

}  // namespace

fs::path Cell::csv_path() const { return fs::path(experiment) / group / (planner + ".csv"); }
fs::path Cell::summary_path() const { return fs::path(experiment) / group / (planner + ".json"); }

BenchConfig quick_config(BenchConfig b) {
  b.comparison_config.start_stride = 50;  // start times 150 s apart
  b.comparison_config.max_trials = 8;     // two start times, four directions each
  b.observability_config.ranges_m = {2, 5, 10, std::numeric_limits<double>::infinity()};
  b.observability_config.trials = 4;
  b.scaling_config.sizes = {10, 100, 1000};
  b.scaling_config.scenes = 2;
  b.scaling_config.repeats = 1;
  return b;
}

void load_comparison_datasets(const ComparisonConfig& c) {
  for (const std::string& name : c.datasets) load_crowd(c.data_dir, name);
}

void validate(const BenchConfig& b) {
  check(b.comparison || b.observability || b.scaling, "choose at least one experiment");
  sim::validate(b.sim);
  const ComparisonConfig& c = b.comparison_config;
  if (b.comparison) {
    check(!c.datasets.empty(), "comparison needs at least one data set");
    check_planners(c.planners, b.params, "comparison");
    check(std::isfinite(c.start_interval_s) && c.start_interval_s > 0, "start_interval_s must be > 0");
    check(c.start_stride >= 1, "start_stride must be >= 1");
    check(c.max_trials >= 0, "max_trials must be >= 0");
  }
  const ObservabilityConfig& o = b.observability_config;
  if (b.observability) {
    check(!o.ranges_m.empty(), "observability needs at least one sensor range");
    for (double r : o.ranges_m) check(!std::isnan(r) && r > 0, "sensor ranges must be > 0");
    check_planners(o.planners, b.params, "observability");
    check(o.trials >= 1, "observability trials must be >= 1");
    check(std::isfinite(o.warmup_s) && o.warmup_s >= 0, "warmup_s must be >= 0");
    check(std::isfinite(o.time_limit_s) && o.time_limit_s > 0, "time_limit_s must be > 0");
  }
  const ScalingConfig& s = b.scaling_config;
  if (b.scaling) {
    check(!s.sizes.empty(), "scaling needs at least one crowd size");
    for (int n : s.sizes) check(n >= 1 && n <= 1000000, "crowd sizes must be in [1, 1000000]");
    check_planners(scaling_planners(s), b.params, "scaling");
    for (const std::string& p : scaling_planners(s))
      check(p != sim::kOracleName, "scaling times one planning cycle, and the oracle has none (one search per trial)");
    check(std::isfinite(s.density_per_m2) && s.density_per_m2 > 0, "density_per_m2 must be > 0");
    check(s.scenes >= 1, "scenes must be >= 1");
    check(s.repeats >= 1, "repeats must be >= 1");
  }
}

json config_json(const BenchConfig& b) {
  json j;
  j["sim"] = io::sim_config_json(b.sim);
  if (!b.params.empty()) {  // only when given: the configurations of runs with the defaults stay as they were
    json p = json::object();
    for (const auto& [k, v] : b.params) p[k] = v;
    j["params"] = p;
  }
  if (b.comparison) {
    const ComparisonConfig& c = b.comparison_config;
    j["comparison"] = {{"datasets", c.datasets},       {"planners", c.planners},     {"start_interval_s", c.start_interval_s},
                       {"start_stride", c.start_stride}, {"max_trials", c.max_trials}, {"seed", c.seed}};
  }
  if (b.observability) {
    const ObservabilityConfig& o = b.observability_config;
    json ranges = json::array();
    for (double r : o.ranges_m) ranges.push_back(number_or_null(r));
    j["observability"] = {{"ranges_m", ranges},        {"planners", o.planners},
                          {"trials", o.trials},        {"warmup_s", o.warmup_s},
                          {"time_limit_s", o.time_limit_s}, {"seed", o.seed},
                          {"crowd", synthetic_crowd_json(synthetic_crowd_config(o))}};
  }
  if (b.scaling) {
    const ScalingConfig& s = b.scaling_config;
    j["scaling"] = {{"sizes", s.sizes},   {"planners", scaling_planners(s)}, {"density_per_m2", s.density_per_m2},
                    {"scenes", s.scenes}, {"repeats", s.repeats},           {"seed", s.seed}};
  }
  return j;
}

std::vector<Cell> all_cells(const BenchConfig& b) {
  std::vector<Cell> cells;
  if (b.comparison)
    for (const std::string& d : b.comparison_config.datasets)
      for (const std::string& p : b.comparison_config.planners) cells.push_back({"comparison", d, p});
  if (b.observability)
    for (double r : b.observability_config.ranges_m)
      for (const std::string& p : b.observability_config.planners) cells.push_back({"observability", range_group(r), p});
  if (b.scaling)
    for (int n : b.scaling_config.sizes)
      for (const std::string& p : scaling_planners(b.scaling_config)) cells.push_back({"scaling", "n_" + std::to_string(n), p});
  return cells;
}

std::vector<Cell> shard_cells(const std::vector<Cell>& cells, int k, int n) {
  if (n < 1 || k < 1 || k > n) throw std::invalid_argument("shard must be K/N with 1 <= K <= N");
  std::vector<Cell> out;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(n)) == k - 1) out.push_back(cells[i]);
  return out;
}

namespace {

/// What a comparison cell's results rest on besides the config: the data set's content (its
/// sample count, time span and an FNV-1a hash of every sample), so that a rerun on other or edited
/// data (another --data-dir) recomputes instead of reusing the cells of the old data.
json dataset_fingerprint(const Dataset& d) {
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const Track& t : d.tracks()) {
    mix(&t.id.value, sizeof t.id.value);
    for (const TrackSample& s : t.samples) {
      mix(&s.t_s, sizeof s.t_s);
      mix(&s.position.x, sizeof s.position.x);
      mix(&s.position.y, sizeof s.position.y);
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return {{"tracks", d.tracks().size()}, {"samples", d.n_samples()}, {"t_first_s", d.t_first_s()},
          {"t_last_s", d.t_last_s()}, {"fnv1a", hex}};
}

}  // namespace

json cell_params(const BenchConfig& b, const Cell& cell) {
  // The build is part of a cell's identity: a rerun after a new commit recomputes, and shards made
  // by different builds do not merge.
  const json prov = io::provenance();
  json j{{"experiment", cell.experiment}, {"group", cell.group}, {"planner", cell.planner},
         {"planner_params", planner_params_json(b, cell.planner)},
         {"build", {{"dynchan_version", prov["dynchan_version"]}, {"git_commit", prov["git_commit"]}}}};
  const ParsedGroup g = parse_group(b, cell);
  if (cell.experiment == "comparison") {
    const ComparisonConfig& c = b.comparison_config;
    j["dataset"] = cell.group;
    if (!c.data_dir.empty()) j["data"] = dataset_fingerprint(load_crowd(c.data_dir, cell.group)->dataset());
    j["start_interval_s"] = c.start_interval_s;
    j["start_stride"] = c.start_stride;
    j["max_trials"] = c.max_trials;
    j["seed"] = c.seed;
    j["sim"] = io::sim_config_json(b.sim);
  } else if (cell.experiment == "observability") {
    const ObservabilityConfig& o = b.observability_config;
    sim::SimConfig sc = b.sim;
    sc.sensor_range_m = g.range_m;
    j["range_m"] = number_or_null(g.range_m);
    j["trials"] = o.trials;
    j["warmup_s"] = o.warmup_s;
    j["time_limit_s"] = o.time_limit_s;
    j["seed"] = o.seed;
    j["crowd"] = synthetic_crowd_json(synthetic_crowd_config(o));
    j["sim"] = io::sim_config_json(sc);
  } else if (cell.experiment == "scaling") {
    const ScalingConfig& s = b.scaling_config;
    j["n"] = g.size;
    j["density_per_m2"] = s.density_per_m2;
    j["scenes"] = s.scenes;
    j["repeats"] = s.repeats;
    j["seed"] = s.seed;
    j["robot"] = io::sim_config_json(b.sim)["robot"];
  } else {
    throw std::invalid_argument("unknown experiment '" + cell.experiment + "'");
  }
  return j;
}

std::string fnv1a64_hex(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // the FNV-1a 64-bit offset basis and prime
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json csv_record(std::string_view csv_text) { return {{"bytes", csv_text.size()}, {"fnv1a64", fnv1a64_hex(csv_text)}}; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw io::WriteError("cannot make the folder '" + path.parent_path().string() + "': " + ec.message());
  io::write_file_atomically(path, text);
}

namespace {

// The summary of a cell file when it exists and parses; else null.
json read_summary(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return nullptr;
  try {
    return json::parse(read_text(path));
  } catch (const std::exception&) {
    return nullptr;
  }
}

bool complete_with(const json& summary, const json& params, const fs::path& csv) {
  std::error_code ec;
  if (!summary.is_object() || !summary.contains("cell_params") || summary["cell_params"] != params ||
      !summary.contains("csv_file") || !fs::is_regular_file(csv, ec))
    return false;
  // The CSV must be the one the summary was written with: not truncated, edited or replaced.
  const auto size = fs::file_size(csv, ec);
  if (ec || summary["csv_file"].value("bytes", json()) != size) return false;
  try {
    return csv_record(read_text(csv)) == summary["csv_file"];
  } catch (const std::runtime_error&) {
    return false;
  }
}

}  // namespace

bool cell_complete(const BenchConfig& b, const Cell& cell, const fs::path& out) {
  return complete_with(read_summary(out / cell.summary_path()), cell_params(b, cell), out / cell.csv_path());
}

double run_cell(const BenchConfig& b, const Cell& cell, const fs::path& out, int jobs, const CellProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const ParsedGroup g = parse_group(b, cell);
  json summary;
  std::string csv_text;
  if (cell.experiment == "scaling") {
    summary = run_scaling_cell(b, cell, g.size, csv_text);
  } else {
    std::vector<sim::TrialSpec> specs;
    sim::CrowdFactory crowds;
    sim::SimConfig sc = b.sim;
    std::string name;
    std::uint64_t seed = 0;
    int protocol_trials = 0;
    if (cell.experiment == "comparison") {
      const auto crowd = load_crowd(b.comparison_config.data_dir, cell.group);
      specs = comparison_specs(b.comparison_config, *crowd, &protocol_trials);
      crowds = [crowd](const sim::TrialSpec&) { return crowd; };
      name = cell.group;
      seed = b.comparison_config.seed;
    } else {
      const ObservabilityConfig& o = b.observability_config;
      const sim::SyntheticCrowdConfig cc = synthetic_crowd_config(o);
      specs = sim::synthetic_schedule(cc, o.trials, o.seed, o.warmup_s, o.time_limit_s);
      protocol_trials = o.trials;
      crowds = [cc](const sim::TrialSpec& s) { return std::make_shared<sim::SyntheticCrowdSource>(cc, s.seed); };
      sc.sensor_range_m = g.range_m;
      name = "synthetic";
      seed = o.seed;
    }
    const std::string planner = cell.planner;
    const auto results = sim::run_named_trials(planner, b.params, specs, crowds, sc, jobs, progress);
    summary = io::summary_json(name, planner, sim::named_planner_params(planner, b.params), sc, results, seed);
    summary["experiment"] = cell.experiment;
    summary["cell"] = cell.id();
    summary["protocol_trials"] = protocol_trials;
    if (cell.experiment == "observability") summary["range_m"] = number_or_null(g.range_m);
    summary["plan_time_by_peds"] = plan_time_by_peds(results);
    csv_text = io::trials_csv(results);
  }
  write_text(out / cell.csv_path(), csv_text);
  summary["csv_file"] = csv_record(csv_text);
  summary["cell_params"] = cell_params(b, cell);
  summary["wall_time_s"] = wall();
  write_text(out / cell.summary_path(), summary.dump(2, ' ', false, json::error_handler_t::replace) + "\n");  // last: marks the cell complete
  return summary["wall_time_s"].get<double>();
}

json manifest_json(const BenchConfig& b, const std::string& command) {
  json cells = json::array();
  for (const Cell& c : all_cells(b))
    cells.push_back({{"id", c.id()}, {"experiment", c.experiment}, {"group", c.group}, {"planner", c.planner},
                     {"params", cell_params(b, c)}});
  return {{"format", "dynchan-bench-1"}, {"config", config_json(b)}, {"command", command}, {"cells", cells}};
}

std::vector<std::string> manifest_experiments(const json& manifest) {
  std::vector<std::string> out;
  for (const char* e : {"comparison", "observability", "scaling"})
    if (manifest.at("config").contains(e)) out.emplace_back(e);
  return out;
}

json aggregate(const json& manifest, const std::string& experiment, const fs::path& out) {
  json cells = json::array();
  json missing = json::array();
  double wall = 0.0;
  for (const json& c : manifest.at("cells")) {
    if (c.at("experiment") != experiment) continue;
    const Cell cell{c.at("experiment"), c.at("group"), c.at("planner")};
    json s = read_summary(out / cell.summary_path());
    if (!complete_with(s, c.at("params"), out / cell.csv_path())) {
      missing.push_back(cell.id());
      continue;
    }
    wall += s.value("wall_time_s", 0.0);
    s["group"] = cell.group;
    if (s.contains("provenance")) s["machine"] = s["provenance"]["machine"];
    s.erase("params");
    s.erase("cell_params");
    s.erase("csv_file");
    s.erase("provenance");
    cells.push_back(s);
  }
  return {{"experiment", experiment},
          {"config", manifest.at("config").at(experiment)},
          {"sim", manifest.at("config").at("sim")},
          {"command", manifest.value("command", "")},
          {"provenance", io::provenance()},
          {"cells", cells},
          {"missing", missing},
          {"complete", missing.empty()},
          {"wall_time_s", wall}};
}

std::vector<json> write_aggregates(const json& manifest, const fs::path& out) {
  // An aggregate of an experiment this manifest does not run (the folder held another run before)
  // would pass for one of this run's results: it goes.
  const std::vector<std::string> experiments = manifest_experiments(manifest);
  for (const char* e : {"comparison", "observability", "scaling"}) {
    std::error_code ec;
    if (std::find(experiments.begin(), experiments.end(), e) == experiments.end()) fs::remove(out / (std::string(e) + ".json"), ec);
  }
  std::vector<json> all;
  for (const std::string& e : manifest_experiments(manifest)) {
    json a = aggregate(manifest, e, out);
    write_text(out / (e + ".json"), a.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
    all.push_back(std::move(a));
  }
  return all;
}

json read_manifest(const fs::path& dir) {
  const fs::path p = dir / "manifest.json";
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    if (ec && ec != std::errc::no_such_file_or_directory) throw std::runtime_error("cannot read '" + p.string() + "': " + ec.message());
    throw std::runtime_error("no bench output in '" + dir.string() + "' (manifest.json missing)");
  }
  try {
    json m = json::parse(read_text(p));
    if (!m.contains("config") || !m.contains("cells")) throw std::runtime_error("no config or cells");
    // A cell's names become folder and file names: plain names only, never a way out of the folder.
    for (const json& c : m.at("cells")) {
      for (const char* key : {"experiment", "group", "planner"}) {
        const std::string name = c.at(key).get<std::string>();
        if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
          throw std::runtime_error("a cell's " + std::string(key) + " is '" + name + "', not a plain name");
      }
    }
    return m;
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + p.string() + "' is not a bench manifest: " + json_error_message(e.what()));
  }
}

json without_timing(const json& j) {
  if (j.is_array()) {
    json out = json::array();
    for (const json& v : j) out.push_back(without_timing(v));
    return out;
  }
  if (!j.is_object()) return j;
  json out = json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k.rfind("plan_time", 0) == 0 || k.rfind("decide_time", 0) == 0 || k == "wall_time_s" || k == "rate_hz" ||
        k == "provenance" || k == "machine" || k == "command" || k == "csv_file")
      continue;
    out[k] = without_timing(it.value());
  }
  return out;
}

std::string csv_without_timing(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line;
  std::vector<bool> keep;
  std::string out;
  bool header = true;
  while (std::getline(lines, line)) {
    // Split on commas outside quotes.
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      if (ch == ',' && !quoted) fields.emplace_back();
      else fields.back() += ch;
    }
    if (header) {
      for (const std::string& f : fields) keep.push_back(f.rfind("plan_time", 0) != 0 && f.rfind("decide_time", 0) != 0);
      header = false;
    }
    std::string row;
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (i >= keep.size() || keep[i]) row += (row.empty() ? "" : ",") + fields[i];
    out += row + "\n";
  }
  return out;
}

json merge(const std::vector<fs::path>& parts, const fs::path& out) {
  if (parts.empty()) throw std::runtime_error("merge needs at least one part");
  std::vector<json> manifests;
  for (const fs::path& p : parts) manifests.push_back(read_manifest(p));
  const json& first = manifests.front();
  for (std::size_t i = 1; i < manifests.size(); ++i) {
    if (manifests[i]["config"] != first["config"] || manifests[i]["cells"] != first["cells"]) {
      throw std::runtime_error("'" + parts[i].string() + "' was made with another configuration than '" + parts[0].string() + "'");
    }
  }
  // First choose a part for every cell (and find any that differ), then write: a merge that fails
  // writes nothing, and never into one of its parts.
  std::vector<std::pair<Cell, std::size_t>> chosen_cells;
  for (const json& c : first.at("cells")) {
    const Cell cell{c.at("experiment"), c.at("group"), c.at("planner")};
    std::optional<std::size_t> chosen;
    json chosen_summary;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const json s = read_summary(parts[i] / cell.summary_path());
      if (!complete_with(s, c.at("params"), parts[i] / cell.csv_path())) continue;
      if (!chosen) {
        chosen = i;
        chosen_summary = s;
      } else if (without_timing(s) != without_timing(chosen_summary) ||
                 csv_without_timing(read_text(parts[i] / cell.csv_path())) !=
                     csv_without_timing(read_text(parts[*chosen] / cell.csv_path()))) {
        throw std::runtime_error("cell " + cell.id() + " differs between '" + parts[*chosen].string() + "' and '" +
                                 parts[i].string() + "'");
      }
    }
    if (chosen) chosen_cells.emplace_back(cell, *chosen);
  }
  for (const auto& [cell, chosen] : chosen_cells) {
    const fs::path& from = parts[chosen];
    std::error_code ec;
    if (fs::equivalent(from, out, ec)) continue;
    write_text(out / cell.csv_path(), read_text(from / cell.csv_path()));
    write_text(out / cell.summary_path(), read_text(from / cell.summary_path()));
  }
  json manifest = first;
  manifest.erase("shard");
  std::string command;
  for (const json& m : manifests) {
    const std::string c = m.value("command", "");
    if (!c.empty() && command.find(c) == std::string::npos) command += (command.empty() ? "" : " && ") + c;
  }
  manifest["command"] = command;
  write_text(out / "manifest.json", manifest.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  write_aggregates(manifest, out);
  return manifest;
}

}  // namespace dynchan::bench
