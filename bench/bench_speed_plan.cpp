// SPDX-License-Identifier: MIT
// The speed planner (plan_speed) along the Dynamic Channel planner's path through the benchmark
// crowds of 10, 50 and 200 pedestrians, against their constant-velocity predictions over a 5 s
// horizon at the default grid (0.1 s). Run:
//   build/bench/bench_speed_plan --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "benchmark_crowds.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/search/speed_plan.hpp"

namespace {

// One call's input: the path plan() finds (the straight line to the goal when it finds none), the
// robot's speed, and the crowd predicted at constant velocity.
struct SpeedCase {
  std::vector<dynchan::Vec2> path;
  double v0 = 0.0;
  dynchan::PredictedCrowd crowd;
};

std::vector<SpeedCase> cases_of(int n, const dynchan::SpeedPlanConfig& config) {
  std::vector<SpeedCase> cases;
  dynchan::ChannelPlanner planner;
  const int steps = static_cast<int>(config.horizon_s / config.resolution_s + 0.5);
  int index = 0;
  for (const dynchan::Scene& scene : dynchan::bench::benchmark_crowds(n)) {
    SpeedCase c;
    const dynchan::PlanResult r = planner.plan(scene);
    c.path = dynchan::has_path(r.status) ? r.path.points
                                                 : std::vector<dynchan::Vec2>{scene.robot.position, scene.goal};
    // At rest, at half and at full speed, in turn.
    c.v0 = dynchan::SpeedLimits{}.v_max_mps * (index++ % 3) / 2.0;
    c.crowd.dt_s = config.resolution_s;
    c.crowd.steps = steps;
    c.crowd.count = scene.pedestrians.size();
    for (int k = 0; k <= steps; ++k) {
      for (const dynchan::Pedestrian& p : scene.pedestrians) {
        c.crowd.positions.push_back(p.position + p.velocity * (k * config.resolution_s));
      }
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

// A robot replanning its speed at a high rate: one SpeedPlanner, the result's storage reused.
void run(benchmark::State& state, const dynchan::SpeedPlanConfig& config) {
  const dynchan::SpeedLimits limits;
  const auto cases = cases_of(static_cast<int>(state.range(0)), config);
  dynchan::SpeedPlanner planner(config);
  dynchan::SpeedPlan plan;
  std::size_t i = 0;
  double reaches_end = 0.0, clear = 0.0, conflict = 0.0, at_start = 0.0;
  for (auto _ : state) {
    const SpeedCase& c = cases[i % cases.size()];
    planner.plan(c.path, c.v0, limits, c.crowd, plan);
    benchmark::DoNotOptimize(plan.command_speed_mps);
    reaches_end += plan.status == dynchan::SpeedPlanStatus::reaches_end ? 1.0 : 0.0;
    clear += plan.status == dynchan::SpeedPlanStatus::clear_to_horizon ? 1.0 : 0.0;
    conflict += plan.status == dynchan::SpeedPlanStatus::conflict ? 1.0 : 0.0;
    at_start += plan.conflict_s == 0.0 ? 1.0 : 0.0;
    ++i;
  }
  const double n = static_cast<double>(i);
  state.counters["calls_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["reaches_end_frac"] = reaches_end / n;
  state.counters["clear_frac"] = clear / n;
  state.counters["conflict_frac"] = conflict / n;
  state.counters["at_start_frac"] = at_start / n;  // conflicts already at t = 0: the costlier search
}

// The default config (1.3 m growing by 0.3 m/s). In these dense crowds (0.2 per m^2) most calls
// find no conflict-free profile, and the sweep stops at the step where none is left.
void BM_SpeedPlan(benchmark::State& state) { run(state, dynchan::SpeedPlanConfig{}); }

// A clearance of 0.5 m that does not grow: most calls sweep the whole horizon (the costlier case).
void BM_SpeedPlanFullSweep(benchmark::State& state) {
  dynchan::SpeedPlanConfig config;
  config.clearance_m = 0.5;
  config.clearance_growth_mps = 0.0;
  run(state, config);
}

}  // namespace

BENCHMARK(BM_SpeedPlan)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SpeedPlanFullSweep)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
