// SPDX-License-Identifier: MIT
// Experiment 2: the planners on the synthetic crowd with a limited sensor range, one cell per
// range and planner; every range sees the same crowds.
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "dynchan/io/results.hpp"
#include "stages.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

std::string range_group(double r) {
  if (!std::isfinite(r)) return "range_inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "range_%gm", r);
  return buf;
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

class Observability final : public Experiment {
 public:
  [[nodiscard]] std::string_view name() const override { return "observability"; }
  [[nodiscard]] std::string_view description() const override {
    return "Experiment 2: dc on the synthetic crowd against the sensor range";
  }
  [[nodiscard]] bool enabled(const BenchConfig& b) const override { return b.observability; }
  void enable(BenchConfig& b, bool on) const override { b.observability = on; }
  void set_planners(BenchConfig& b, std::vector<std::string> planners) const override {
    b.observability_config.planners = std::move(planners);
  }

  void validate(const BenchConfig& b) const override {
    const ObservabilityConfig& o = b.observability_config;
    check(!o.ranges_m.empty(), "observability needs at least one sensor range");
    for (double r : o.ranges_m) check(!std::isnan(r) && r > 0, "sensor ranges must be > 0");
    check_planners(o.planners, b.params, "observability");
    check(o.trials >= 1, "observability trials must be >= 1");
    check(std::isfinite(o.warmup_s) && o.warmup_s >= 0, "warmup_s must be >= 0");
    check(std::isfinite(o.time_limit_s) && o.time_limit_s > 0, "time_limit_s must be > 0");
  }

  [[nodiscard]] json config_json(const BenchConfig& b) const override {
    const ObservabilityConfig& o = b.observability_config;
    json ranges = json::array();
    for (double r : o.ranges_m) ranges.push_back(number_or_null(r));
    return {{"ranges_m", ranges},        {"planners", o.planners},
            {"trials", o.trials},        {"warmup_s", o.warmup_s},
            {"time_limit_s", o.time_limit_s}, {"seed", o.seed},
            {"crowd", synthetic_crowd_json(synthetic_crowd_config(o))}};
  }

  [[nodiscard]] std::vector<std::string> groups(const BenchConfig& b) const override {
    std::vector<std::string> out;
    for (double r : b.observability_config.ranges_m) out.push_back(range_group(r));
    return out;
  }
  [[nodiscard]] std::vector<std::string> planners(const BenchConfig& b) const override { return b.observability_config.planners; }

  void add_cell_params(const BenchConfig& b, const Cell& cell, json& j) const override {
    const ObservabilityConfig& o = b.observability_config;
    const double range_m = range_of(b, cell);
    j["range_m"] = number_or_null(range_m);
    j["trials"] = o.trials;
    j["warmup_s"] = o.warmup_s;
    j["time_limit_s"] = o.time_limit_s;
    j["seed"] = o.seed;
    j["crowd"] = synthetic_crowd_json(synthetic_crowd_config(o));
    j["sim"] = io::sim_config_json(sim_config(b, range_m));
  }

  [[nodiscard]] CellOutput run_cell(const BenchConfig& b, const Cell& cell, int jobs, const CellProgress& progress) const override {
    const ObservabilityConfig& o = b.observability_config;
    const sim::SyntheticCrowdConfig cc = synthetic_crowd_config(o);
    const double range_m = range_of(b, cell);
    TrialCell t;
    t.specs = sim::synthetic_schedule(cc, o.trials, o.seed, o.warmup_s, o.time_limit_s);
    t.protocol_trials = o.trials;
    t.crowds = [cc](const sim::TrialSpec& s) { return std::make_shared<sim::SyntheticCrowdSource>(cc, s.seed); };
    t.sim = sim_config(b, range_m);
    t.crowd_name = "synthetic";
    t.seed = o.seed;
    CellOutput output = run_trial_cell(b, cell, t, jobs, progress);
    output.summary["range_m"] = number_or_null(range_m);
    return output;
  }

 private:
  // The sensor range of a cell's group.
  static double range_of(const BenchConfig& b, const Cell& cell) {
    double range_m = 0.0;
    for (double r : b.observability_config.ranges_m)
      if (range_group(r) == cell.group) range_m = r;
    if (range_m == 0.0) throw std::invalid_argument("unknown observability cell " + cell.id());
    return range_m;
  }

  // The shared simulator config with the cell's sensor range.
  static sim::SimConfig sim_config(const BenchConfig& b, double range_m) {
    sim::SimConfig sc = b.sim;
    sc.sensor_range_m = range_m;
    return sc;
  }
};

}  // namespace

const Experiment& observability_experiment() {
  static const Observability experiment;
  return experiment;
}

}  // namespace dynchan::bench
