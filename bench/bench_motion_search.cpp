// SPDX-License-Identifier: MIT
// The motion search (planners::MotionSearch::search) as dc calls it (holds of 1 s over 4 s on a
// 0.1 s prediction grid, a beam of 6, 1.2 m + 0.1 m/s clearance) among the benchmark crowds of 10, 50
// and 200 pedestrians, the car at the crowd's centre heading anywhere, guided by the straight line
// to the goal; at a quarter of the density; with nobody around; checking last cycle's sequence
// alone (what dc does between two full searches); and at the quarter density with holds of 0.5 s
// and with a beam of 12. Run:
//   build/bench/bench_motion_search --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "car_in_crowd.hpp"
#include "dynchan/planners/motion_search.hpp"

namespace {

using namespace dynchan;

constexpr double kGridStepS = 0.1;  ///< The prediction grid's step (s).
constexpr double kHorizonS = 4.0;   ///< dc's horizon (s), which the grid covers.
const GrowingClearance kClearance{1.2, 0.1};  ///< dc's motion_clearance_m and clearance_growth_mps.
constexpr double kGoalToleranceM = 0.5;

planners::MotionSearchConfig as_dc() {
  planners::MotionSearchConfig c;
  c.hold_s = 1.0;
  c.beam_width = 6;
  c.horizon_s = kHorizonS;
  return c;
}

/// Searches among n pedestrians, cycling through the sixteen crowds, one MotionSearch reused from
/// call to call as dc holds it; with `check_only`, each crowd's own best sequence is checked alone.
void run(benchmark::State& state, planners::MotionSearch& search, int n, bool check_only = false,
         double density_per_m2 = 0.2) {
  const sim::RobotLimits limits;
  const auto inputs = bench::cars_in_crowds(n, limits, kGridStepS, kHorizonS, density_per_m2);
  std::vector<std::vector<std::size_t>> best;
  for (const bench::CarInCrowd& in : inputs) {
    const std::vector<Vec2> guide{in.robot.position, in.goal};
    best.push_back(search.search(in.robot, limits, in.crowd, kClearance, guide, in.goal, kGoalToleranceM).command_indices);
  }
  std::size_t i = 0;
  int found = 0;
  for (auto _ : state) {
    const std::size_t k = i % inputs.size();
    const bench::CarInCrowd& in = inputs[k];
    const Vec2 guide[2] = {in.robot.position, in.goal};
    const planners::MotionPlan m =
        search.search(in.robot, limits, in.crowd, kClearance, guide, in.goal, kGoalToleranceM, best[k], check_only);
    benchmark::DoNotOptimize(m);
    found += m.found ? 1 : 0;
    ++i;
  }
  state.counters["found_share"] = static_cast<double>(found) / static_cast<double>(i);
  state.counters["calls_per_s"] = benchmark::Counter(static_cast<double>(i), benchmark::Counter::kIsRate);
}

// As dc calls it among range(0) pedestrians.
void BM_MotionSearchAsDc(benchmark::State& state) {
  planners::MotionSearch search(as_dc());
  run(state, search, static_cast<int>(state.range(0)));
}

// As dc calls it among range(0) pedestrians at a quarter of the density (0.05 per m^2), where the
// car mostly finds a way and the search runs to the horizon.
void BM_MotionSearchAsDcSparse(benchmark::State& state) {
  planners::MotionSearch search(as_dc());
  run(state, search, static_cast<int>(state.range(0)), false, 0.05);
}

// Last cycle's sequence checked alone, as dc does between two full searches.
void BM_MotionSearchCheckOnly(benchmark::State& state) {
  planners::MotionSearch search(as_dc());
  run(state, search, static_cast<int>(state.range(0)), true);
}

// Holds of 0.5 s (twice the holds), at the quarter density.
void BM_MotionSearchHalfSecondHoldsSparse(benchmark::State& state) {
  planners::MotionSearchConfig c = as_dc();
  c.hold_s = 0.5;
  planners::MotionSearch search(c);
  run(state, search, static_cast<int>(state.range(0)), false, 0.05);
}

// A beam of 12 (twice the sequences kept), at the quarter density.
void BM_MotionSearchWideBeamSparse(benchmark::State& state) {
  planners::MotionSearchConfig c = as_dc();
  c.beam_width = 12;
  planners::MotionSearch search(c);
  run(state, search, static_cast<int>(state.range(0)), false, 0.05);
}

}  // namespace

BENCHMARK(BM_MotionSearchAsDc)->Arg(0)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MotionSearchAsDcSparse)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MotionSearchCheckOnly)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MotionSearchHalfSecondHoldsSparse)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MotionSearchWideBeamSparse)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
