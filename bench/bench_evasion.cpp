// SPDX-License-Identifier: MIT
// The evasive manoeuvre (planners::Evasion::choose) with its default config (3 s horizon on a 0.1 s
// prediction grid) among the benchmark crowds of 10, 50 and 200 pedestrians, the robot at the
// crowd's centre; with nobody around, which is the crowd-independent part (the rollouts); without
// the switching manoeuvres; with dc's 4 s horizon, also scoring every candidate over the whole
// horizon (no branch and bound); with fewer and more sampled levels; and on coarser prediction
// grids. Run:
//   build/bench/bench_evasion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "car_in_crowd.hpp"
#include "dynchan/planners/evasion.hpp"
#include "dynchan/sim/prediction.hpp"

namespace {

using namespace dynchan;

constexpr double kGridStepS = 0.1;  ///< The prediction grid's step (s).
constexpr double kHorizonS = 3.0;   ///< The default horizon (s), which the grid covers.

/// One call's input: the robot at the crowd's centre in a seeded state, the crowd predicted at
/// constant velocity, and a preferred command at full speed towards the goal.
struct Input {
  sim::CarState robot;
  PredictedCrowd crowd;
  sim::Command preferred;
};

std::vector<Input> inputs_of(int n, const sim::RobotLimits& limits, double grid_step_s = kGridStepS,
                             double horizon_s = kHorizonS) {
  std::vector<Input> inputs;
  for (bench::CarInCrowd& c : bench::cars_in_crowds(n, limits, grid_step_s, horizon_s)) {
    const Vec2 to_goal = c.goal - c.robot.position;
    const double error = std::remainder(std::atan2(to_goal.y, to_goal.x) - c.robot.heading_rad, 2 * std::numbers::pi);
    // Clamped to the steering limit by choose().
    inputs.push_back({c.robot, std::move(c.crowd), {limits.max_speed_mps, error}});
  }
  return inputs;
}

/// Calls `evasion` on the inputs of n pedestrians, cycling through the sixteen crowds, one Evasion
/// reused from call to call as a planner holds it.
void run(benchmark::State& state, planners::Evasion& evasion, int n, double grid_step_s = kGridStepS) {
  const sim::RobotLimits limits;
  const auto inputs = inputs_of(n, limits, grid_step_s, evasion.config().horizon_s);
  std::size_t i = 0;
  int free = 0;
  std::size_t candidates = 0;
  std::size_t complete = 0;
  for (auto _ : state) {
    const Input& in = inputs[i % inputs.size()];
    const planners::EvasionChoice c = evasion.choose(in.robot, limits, in.crowd, in.preferred);
    benchmark::DoNotOptimize(c);
    free += c.status == planners::EvasionStatus::free ? 1 : 0;
    candidates += evasion.candidates().size();
    for (const planners::Manoeuvre& m : evasion.candidates()) complete += m.pruned ? 0 : 1;
    ++i;
  }
  // Per call, on average: the candidates, and those scored over the whole horizon (not pruned).
  state.counters["candidates"] = static_cast<double>(candidates) / static_cast<double>(i);
  state.counters["complete"] = static_cast<double>(complete) / static_cast<double>(i);
  state.counters["free_share"] = static_cast<double>(free) / static_cast<double>(i);
  state.counters["calls_per_s"] = benchmark::Counter(static_cast<double>(i), benchmark::Counter::kIsRate);
}

// The default config among range(0) pedestrians.
void BM_Evasion(benchmark::State& state) {
  planners::Evasion evasion;
  run(state, evasion, static_cast<int>(state.range(0)));
}

// Among 50 pedestrians with range(0) steering and range(1) speed levels: what the sampling costs.
void BM_EvasionLevels(benchmark::State& state) {
  planners::EvasionConfig config;
  config.steering_levels = static_cast<int>(state.range(0));
  config.speed_levels = static_cast<int>(state.range(1));
  planners::Evasion evasion(config);
  run(state, evasion, 50);
}

// Among 50 pedestrians on a prediction grid of range(0) ms: the rows checked, and simulated.
void BM_EvasionGrid(benchmark::State& state) {
  planners::Evasion evasion;
  run(state, evasion, 50, static_cast<double>(state.range(0)) * 1e-3);
}

// Among range(0) pedestrians with constant commands only (no switching manoeuvres).
void BM_EvasionConstant(benchmark::State& state) {
  planners::EvasionConfig config;
  config.switch_s = 0.0;
  planners::Evasion evasion(config);
  run(state, evasion, static_cast<int>(state.range(0)));
}

// As dc calls it, looking as far ahead as its speed planner (safety_horizon_s, 4 s).
void BM_EvasionAsDc(benchmark::State& state) {
  planners::EvasionConfig config;
  config.horizon_s = 4.0;
  planners::Evasion evasion(config);
  run(state, evasion, static_cast<int>(state.range(0)));
}

// As dc calls it, every candidate scored over the whole horizon: what the branch and bound saves.
void BM_EvasionAsDcExhaustive(benchmark::State& state) {
  planners::EvasionConfig config;
  config.horizon_s = 4.0;
  config.exhaustive = 1;
  planners::Evasion evasion(config);
  run(state, evasion, static_cast<int>(state.range(0)));
}

}  // namespace

BENCHMARK(BM_EvasionConstant)->Arg(0)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvasionAsDc)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvasionAsDcExhaustive)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Evasion)->Arg(0)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvasionLevels)->Args({3, 1})->Args({5, 1})->Args({7, 3})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvasionGrid)->Arg(200)->Arg(300)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
