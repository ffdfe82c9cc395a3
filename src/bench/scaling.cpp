// SPDX-License-Identifier: MIT
// Experiment 3 (beyond the paper): planning time per cycle against crowd size, one cell per size
// and planner, each timing decide() on random crowds on one thread.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "dynchan/io/results.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "dynchan/stats.hpp"
#include "dynchan/trials/oracle.hpp"
#include "stages.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

std::vector<std::string> scaling_planners(const ScalingConfig& c) {
  if (!c.planners.empty()) return c.planners;
  std::vector<std::string> out;
  for (std::string_view n : planners::planner_names()) out.emplace_back(n);
  return out;
}

std::string size_group(int n) { return "n_" + std::to_string(n); }

// What the planner sees of a random scene: the robot at rest with the config's limits.
planners::Observation observation_of(const Scene& scene, const sim::RobotLimits& limits) {
  planners::Observation obs;
  obs.robot.position = scene.robot.position;
  obs.robot.heading_rad = scene.robot.heading_rad;
  obs.robot.speed_mps = scene.robot.speed_mps;
  obs.limits = limits;
  obs.goal = scene.goal;
  obs.pedestrians = scene.pedestrians;
  obs.workspace = scene.workspace.value_or(Workspace{});
  return obs;
}

class Scaling final : public Experiment {
 public:
  [[nodiscard]] std::string_view name() const override { return "scaling"; }
  [[nodiscard]] std::string_view description() const override {
    return "Experiment 3: planning time against crowd size, every planner";
  }
  [[nodiscard]] bool enabled(const BenchConfig& b) const override { return b.scaling; }
  void enable(BenchConfig& b, bool on) const override { b.scaling = on; }
  void set_planners(BenchConfig& b, std::vector<std::string> planners) const override {
    b.scaling_config.planners = std::move(planners);
  }

  void validate(const BenchConfig& b) const override {
    const ScalingConfig& s = b.scaling_config;
    check(!s.sizes.empty(), "scaling needs at least one crowd size");
    for (int n : s.sizes) check(n >= 1 && n <= 1000000, "crowd sizes must be in [1, 1000000]");
    check_planners(scaling_planners(s), b.params, "scaling");
    for (const std::string& p : scaling_planners(s))
      check(p != sim::kOracleName, "scaling times one planning cycle, and the oracle has none (one search per trial)");
    check(std::isfinite(s.density_per_m2) && s.density_per_m2 > 0, "density_per_m2 must be > 0");
    check(s.scenes >= 1, "scenes must be >= 1");
    check(s.repeats >= 1, "repeats must be >= 1");
  }

  [[nodiscard]] json config_json(const BenchConfig& b) const override {
    const ScalingConfig& s = b.scaling_config;
    return {{"sizes", s.sizes},   {"planners", scaling_planners(s)}, {"density_per_m2", s.density_per_m2},
            {"scenes", s.scenes}, {"repeats", s.repeats},           {"seed", s.seed}};
  }

  [[nodiscard]] std::vector<std::string> groups(const BenchConfig& b) const override {
    std::vector<std::string> out;
    for (int n : b.scaling_config.sizes) out.push_back(size_group(n));
    return out;
  }
  [[nodiscard]] std::vector<std::string> planners(const BenchConfig& b) const override { return scaling_planners(b.scaling_config); }

  void add_cell_params(const BenchConfig& b, const Cell& cell, json& j) const override {
    const ScalingConfig& s = b.scaling_config;
    j["n"] = size_of(b, cell);
    j["density_per_m2"] = s.density_per_m2;
    j["scenes"] = s.scenes;
    j["repeats"] = s.repeats;
    j["seed"] = s.seed;
    j["robot"] = io::sim_config_json(b.sim)["robot"];
  }

  [[nodiscard]] CellOutput run_cell(const BenchConfig& b, const Cell& cell, int, const CellProgress&) const override {
    const ScalingConfig& c = b.scaling_config;
    const int n = size_of(b, cell);
    std::ostringstream csv;
    csv << "n,scene,repeat,peds,ok,status,decide_time_us\n";
    std::vector<double> times;
    int ok = 0;
    for (int k = 0; k < c.scenes; ++k) {
      CrowdSpec spec;
      spec.pedestrians = n;
      spec.density_per_m2 = c.density_per_m2;
      const Scene scene = random_crowd(spec, c.seed + static_cast<std::uint64_t>(k));
      const planners::Observation obs = observation_of(scene, b.sim.robot);
      const auto planner = planners::make_planner(cell.planner, b.params);
      planner->reset(c.seed + static_cast<std::uint64_t>(k));
      for (int r = 0; r < c.repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const planners::Decision d = planner->decide(obs);
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        times.push_back(us);
        ok += d.ok() ? 1 : 0;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.6g", us);
        csv << n << ',' << k << ',' << r << ',' << scene.pedestrians.size() << ',' << (d.ok() ? 1 : 0) << ',' << to_string(d.status) << ','
            << buf << '\n';
      }
    }
    return {summary(b, cell, n, times, ok), csv.str()};
  }

 private:
  // The crowd size of a cell's group.
  static int size_of(const BenchConfig& b, const Cell& cell) {
    for (int n : b.scaling_config.sizes)
      if (size_group(n) == cell.group) return n;
    throw std::invalid_argument("unknown scaling cell " + cell.id());
  }

  // The cell's decide() times as mean, spread, median and worst, and the rate they allow.
  static json summary(const BenchConfig& b, const Cell& cell, int n, const std::vector<double>& times, int ok) {
    const ScalingConfig& c = b.scaling_config;
    const stats::Summary s = stats::summarize(times);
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
    j["params"] = {{"planner", planner_params_json(b, cell.planner)},
                   {"density_per_m2", c.density_per_m2}, {"scenes", c.scenes}, {"repeats", c.repeats}};
    j["seed"] = c.seed;
    j["provenance"] = io::provenance();
    return j;
  }
};

}  // namespace

const Experiment& scaling_experiment() {
  static const Scaling experiment;
  return experiment;
}

}  // namespace dynchan::bench
