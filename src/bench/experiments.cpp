// SPDX-License-Identifier: MIT
// The benchmark over its experiments (experiment.hpp): the configuration checked and written as
// JSON, every cell and a shard's, a cell's identity and run, the manifest and the aggregates.
#include "dynchan/bench/experiments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

#include "dynchan/bench/cell_files.hpp"
#include "dynchan/io/results.hpp"
#include "dynchan/text.hpp"
#include "dynchan/trials/named_trials.hpp"
#include "dynchan/trials/oracle.hpp"
#include "stages.hpp"

namespace dynchan::bench {

using nlohmann::json;

std::span<const Experiment* const> experiments() {
  static const Experiment* const all[] = {&comparison_experiment(), &observability_experiment(), &scaling_experiment()};
  return all;
}

const Experiment& experiment(std::string_view name) {
  for (const Experiment* e : experiments())
    if (e->name() == name) return *e;
  throw std::invalid_argument("unknown experiment '" + std::string(name) + "'");
}

std::vector<Cell> Experiment::cells(const BenchConfig& config) const {
  std::vector<Cell> out;
  const std::vector<std::string> planner_names = planners(config);
  for (const std::string& g : groups(config))
    for (const std::string& p : planner_names) out.push_back({std::string(name()), g, p});
  return out;
}

void select_experiments(BenchConfig& config, std::string_view which) {
  if (which != "paper") experiment(which);  // throws naming an unknown one
  for (const Experiment* e : experiments()) e->enable(config, which == "paper" || which == e->name());
}

void set_planners(BenchConfig& config, std::string_view which, std::vector<std::string> planners) {
  experiment(which == "paper" ? "comparison" : which).set_planners(config, std::move(planners));
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("bench parameter " + what);
}

void check_planners(const std::vector<std::string>& names, std::span<const NamedParam> params, const std::string& where) {
  check(!names.empty(), where + " needs at least one planner");
  std::set<std::string> seen;
  for (const std::string& n : names) {
    sim::named_planner_params(n, params);  // throws naming an unknown planner or parameter
    check(seen.insert(n).second, where + " lists planner '" + n + "' twice");
  }
}

json planner_params_json(const BenchConfig& b, const std::string& name) {
  json j = json::object();
  for (const auto& [k, v] : sim::named_planner_params(name, b.params)) j[k] = number_or_null(v);
  return j;
}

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

void validate(const BenchConfig& b) {
  const auto experiments_run = experiments();
  check(std::any_of(experiments_run.begin(), experiments_run.end(), [&](const Experiment* e) { return e->enabled(b); }),
        "choose at least one experiment");
  sim::validate(b.sim);
  for (const Experiment* e : experiments())
    if (e->enabled(b)) e->validate(b);
}

json config_json(const BenchConfig& b) {
  json j;
  j["sim"] = io::sim_config_json(b.sim);
  if (!b.params.empty()) {  // only when given: the configurations of runs with the defaults stay as they were
    json p = json::object();
    for (const auto& [k, v] : b.params) p[k] = v;
    j["params"] = p;
  }
  for (const Experiment* e : experiments())
    if (e->enabled(b)) j[std::string(e->name())] = e->config_json(b);
  return j;
}

std::vector<Cell> all_cells(const BenchConfig& b) {
  std::vector<Cell> cells;
  for (const Experiment* e : experiments())
    if (e->enabled(b))
      for (Cell& c : e->cells(b)) cells.push_back(std::move(c));
  return cells;
}

std::vector<Cell> shard_cells(const std::vector<Cell>& cells, int k, int n) {
  if (n < 1 || k < 1 || k > n) throw std::invalid_argument("shard must be K/N with 1 <= K <= N");
  std::vector<Cell> out;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(n)) == k - 1) out.push_back(cells[i]);
  return out;
}

json cell_params(const BenchConfig& b, const Cell& cell) {
  // The build is part of a cell's identity: a rerun after a new commit recomputes, and shards made
  // by different builds do not merge.
  const json prov = io::provenance();
  json j{{"experiment", cell.experiment}, {"group", cell.group}, {"planner", cell.planner},
         {"planner_params", planner_params_json(b, cell.planner)},
         {"build", {{"dynchan_version", prov["dynchan_version"]}, {"git_commit", prov["git_commit"]}}}};
  experiment(cell.experiment).add_cell_params(b, cell, j);
  return j;
}

bool cell_complete(const BenchConfig& b, const Cell& cell, const fs::path& out) {
  return complete_with(read_summary(out / cell.summary_path()), cell_params(b, cell), out / cell.csv_path());
}

double run_cell(const BenchConfig& b, const Cell& cell, const fs::path& out, int jobs, const CellProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  CellOutput output = experiment(cell.experiment).run_cell(b, cell, jobs, progress);
  write_text(out / cell.csv_path(), output.csv);
  json& summary = output.summary;
  summary["csv_file"] = csv_record(output.csv);
  summary["cell_params"] = cell_params(b, cell);
  summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  for (const Experiment* e : experiments())
    if (manifest.at("config").contains(e->name())) out.emplace_back(e->name());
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
  for (const Experiment* e : bench::experiments()) {
    std::error_code ec;
    if (std::find(experiments.begin(), experiments.end(), e->name()) == experiments.end())
      fs::remove(out / (std::string(e->name()) + ".json"), ec);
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

}  // namespace dynchan::bench
