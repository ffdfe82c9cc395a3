// SPDX-License-Identifier: MIT
// plan() on random crowds of 10 to 3,000 pedestrians, stage by stage, next to a bare CGAL Delaunay
// triangulation of the same points (the method's floor). Run:
//   build/bench/bench_plan --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <vector>

#include "benchmark_crowds.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/triangulation/triangulation.hpp"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel>;

std::vector<dynchan::Scene> scenes_of(int n) { return dynchan::bench::benchmark_crowds(n); }

void BM_BareTriangulation(benchmark::State& state) {
  const auto scenes = scenes_of(static_cast<int>(state.range(0)));
  std::vector<std::vector<Kernel::Point_2>> points(scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    for (const auto& p : scenes[s].pedestrians) points[s].emplace_back(p.position.x, p.position.y);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    Delaunay dt;
    dt.insert(points[i % points.size()].begin(), points[i % points.size()].end());
    benchmark::DoNotOptimize(dt.number_of_faces());
    ++i;
  }
}

// The project's triangulation layer on the points plan() triangulates (the pedestrians and the
// workspace corners, its anchors), one object reused as ChannelPlanner reuses it: CGAL plus the
// copy into the project's own face arrays.
void BM_Triangulation(benchmark::State& state) {
  const auto scenes = scenes_of(static_cast<int>(state.range(0)));
  std::vector<std::vector<dynchan::Vec2>> points;
  for (const auto& scene : scenes) points.push_back(dynchan::bench::anchored_points(scene));
  dynchan::Triangulation t;
  std::size_t i = 0;
  for (auto _ : state) {
    t.assign(points[i % points.size()]);
    benchmark::DoNotOptimize(t.faces().size());
    ++i;
  }
}

// plan() as a robot replanning at a high rate calls it: one ChannelPlanner, its working memory and
// the result's storage reused from call to call.
void BM_Plan(benchmark::State& state) {
  const auto scenes = scenes_of(static_cast<int>(state.range(0)));
  dynchan::ChannelPlanner planner;
  dynchan::PlanResult r;
  std::size_t i = 0;
  double tri = 0.0, search = 0.0, funnel = 0.0, ok = 0.0, expansions = 0.0;
  for (auto _ : state) {
    planner.plan(scenes[i % scenes.size()], r);
    benchmark::DoNotOptimize(r.path.length_m);
    tri += r.timing.triangulation_us;
    search += r.timing.search_us;
    funnel += r.timing.funnel_us;
    ok += dynchan::has_path(r.status) ? 1.0 : 0.0;
    expansions += static_cast<double>(r.expansions);
    ++i;
  }
  const double n = static_cast<double>(i);
  state.counters["tri_us"] = tri / n;
  state.counters["search_us"] = search / n;
  state.counters["funnel_us"] = funnel / n;
  state.counters["ok_frac"] = ok / n;
  state.counters["expansions"] = expansions / n;
}

// The one-shot free function: every call allocates its working memory and result anew.
void BM_PlanOneShot(benchmark::State& state) {
  const auto scenes = scenes_of(static_cast<int>(state.range(0)));
  const dynchan::PlannerConfig config;
  std::size_t i = 0;
  for (auto _ : state) {
    const dynchan::PlanResult r = dynchan::plan(scenes[i % scenes.size()], config);
    benchmark::DoNotOptimize(r.path.length_m);
    ++i;
  }
}

}  // namespace

BENCHMARK(BM_BareTriangulation)->Arg(10)->Arg(30)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Triangulation)->Arg(10)->Arg(30)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Plan)->Arg(10)->Arg(30)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanOneShot)->Arg(10)->Arg(30)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
