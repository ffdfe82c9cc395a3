// SPDX-License-Identifier: MIT
// Experiment 1: the planners on the ETH/UCY sets under the paper's trial protocol, one cell per
// data set and planner.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "dynchan/io/results.hpp"
#include "stages.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

// Every data set loaded once per run, shared by its cells and threads.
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

// The paper's schedule on one set, every start_stride-th start time, at most max_trials trials.
std::vector<sim::TrialSpec> comparison_specs(const ComparisonConfig& c, const sim::CrowdSource& crowd, int* protocol_trials) {
  const auto all = sim::paper_schedule(crowd, c.start_interval_s, c.seed);
  if (protocol_trials) *protocol_trials = static_cast<int>(all.size());
  std::vector<sim::TrialSpec> specs;
  for (const sim::TrialSpec& s : all)
    if ((s.index / 4) % c.start_stride == 0) specs.push_back(s);
  if (c.max_trials > 0 && specs.size() > static_cast<std::size_t>(c.max_trials)) specs.resize(static_cast<std::size_t>(c.max_trials));
  return specs;
}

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

class Comparison final : public Experiment {
 public:
  [[nodiscard]] std::string_view name() const override { return "comparison"; }
  [[nodiscard]] std::string_view description() const override { return "Experiment 1: the planners on the five ETH/UCY sets"; }
  [[nodiscard]] bool enabled(const BenchConfig& b) const override { return b.comparison; }
  void enable(BenchConfig& b, bool on) const override { b.comparison = on; }
  void set_planners(BenchConfig& b, std::vector<std::string> planners) const override {
    b.comparison_config.planners = std::move(planners);
  }

  void validate(const BenchConfig& b) const override {
    const ComparisonConfig& c = b.comparison_config;
    check(!c.datasets.empty(), "comparison needs at least one data set");
    check_planners(c.planners, b.params, "comparison");
    check(std::isfinite(c.start_interval_s) && c.start_interval_s > 0, "start_interval_s must be > 0");
    check(c.start_stride >= 1, "start_stride must be >= 1");
    check(c.max_trials >= 0, "max_trials must be >= 0");
  }

  [[nodiscard]] json config_json(const BenchConfig& b) const override {
    const ComparisonConfig& c = b.comparison_config;
    return {{"datasets", c.datasets},       {"planners", c.planners},     {"start_interval_s", c.start_interval_s},
            {"start_stride", c.start_stride}, {"max_trials", c.max_trials}, {"seed", c.seed}};
  }

  [[nodiscard]] std::vector<std::string> groups(const BenchConfig& b) const override { return b.comparison_config.datasets; }
  [[nodiscard]] std::vector<std::string> planners(const BenchConfig& b) const override { return b.comparison_config.planners; }

  void add_cell_params(const BenchConfig& b, const Cell& cell, json& j) const override {
    const ComparisonConfig& c = b.comparison_config;
    j["dataset"] = cell.group;
    if (!c.data_dir.empty()) j["data"] = dataset_fingerprint(load_crowd(c.data_dir, cell.group)->dataset());
    j["start_interval_s"] = c.start_interval_s;
    j["start_stride"] = c.start_stride;
    j["max_trials"] = c.max_trials;
    j["seed"] = c.seed;
    j["sim"] = io::sim_config_json(b.sim);
  }

  /// Its table's figure, and every trial by outcome class.
  [[nodiscard]] std::vector<std::string> figures() const override { return {"comparison", "outcomes"}; }
  /// Its planners against the oracle, trial by trial (oracle_joins).
  void add_report_input(const json& aggregate, const fs::path& out, ReportInput& input) const override {
    input.oracle = oracle_joins(aggregate, out);
  }

  [[nodiscard]] CellOutput run_cell(const BenchConfig& b, const Cell& cell, int jobs, const CellProgress& progress) const override {
    const auto crowd = load_crowd(b.comparison_config.data_dir, cell.group);
    TrialCell t;
    t.specs = comparison_specs(b.comparison_config, *crowd, &t.protocol_trials);
    t.crowds = [crowd](const sim::TrialSpec&) { return crowd; };
    t.sim = b.sim;
    t.crowd_name = cell.group;
    t.seed = b.comparison_config.seed;
    return run_trial_cell(b, cell, t, jobs, progress);
  }
};

}  // namespace

const Experiment& comparison_experiment() {
  static const Comparison experiment;
  return experiment;
}

void load_comparison_datasets(const ComparisonConfig& c) {
  for (const std::string& name : c.datasets) load_crowd(c.data_dir, name);
}

}  // namespace dynchan::bench
