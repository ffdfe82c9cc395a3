// SPDX-License-Identifier: MIT
// Plans the benchmark's crowds of N pedestrians CALLS times with one ChannelPlanner (after one
// warm-up pass over them); or with `bare` triangulates their positions CALLS times with CGAL alone
// (the floor bench_plan compares plan() with); or with `triangulation` runs the project's
// triangulation layer CALLS times on what plan() triangulates (the pedestrians and the workspace's
// corners, one object reused, as bench_plan's BM_Triangulation). For counting instructions with
// callgrind, which the machine's noise does not disturb: scripts/count_plan_instructions.sh runs it
// twice (CALLS and 0) and prints the difference per call.
// Usage: plan_instructions N CALLS [bare | triangulation | NAME=VALUE...], where NAME=VALUE
// overrides a planner parameter (as `dynchan plan --param` does).
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "benchmark_crowds.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/triangulation/triangulation.hpp"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

double run_bare(const std::vector<dynchan::Scene>& scenes, long calls) {
  std::vector<std::vector<Kernel::Point_2>> points(scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    for (const auto& p : scenes[s].pedestrians) points[s].emplace_back(p.position.x, p.position.y);
  }
  double checksum = 0.0;
  for (long i = 0; i < calls; ++i) {
    const auto& pts = points[static_cast<std::size_t>(i) % points.size()];
    CGAL::Delaunay_triangulation_2<Kernel> dt;  // as bench_plan's BM_BareTriangulation: new each call
    dt.insert(pts.begin(), pts.end());
    checksum += static_cast<double>(dt.number_of_faces());
  }
  return checksum;
}

double run_triangulation(const std::vector<dynchan::Scene>& scenes, long calls) {
  std::vector<std::vector<dynchan::Vec2>> points;
  for (const auto& scene : scenes) points.push_back(dynchan::bench::anchored_points(scene));
  dynchan::Triangulation t;
  for (const auto& p : points) t.assign(p);  // warm-up, as run_plan's
  double checksum = 0.0;
  for (long i = 0; i < calls; ++i) {
    t.assign(points[static_cast<std::size_t>(i) % points.size()]);
    checksum += static_cast<double>(t.faces().size());
  }
  return checksum;
}

double run_plan(const std::vector<dynchan::Scene>& scenes, long calls, const dynchan::PlannerConfig& config) {
  dynchan::ChannelPlanner planner(config);
  dynchan::PlanResult r;
  double checksum = 0.0;
  for (const auto& scene : scenes) planner.plan(scene, r);  // warm-up: storage reaches its size
  for (long i = 0; i < calls; ++i) {
    planner.plan(scenes[static_cast<std::size_t>(i) % scenes.size()], r);
    checksum += r.path.length_m;
  }
  return checksum;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 4 ? argv[3] : "";
  const bool bare = mode == "bare";
  const bool triangulation = mode == "triangulation";
  if (argc < 3) {
    std::fprintf(stderr, "usage: plan_instructions PEDESTRIANS CALLS [bare | triangulation | NAME=VALUE...]\n");
    return 2;
  }
  dynchan::PlannerConfig config;
  for (int a = 3; a < argc && !bare && !triangulation; ++a) {
    const std::string arg = argv[a];
    const auto eq = arg.find('=');
    const auto* field = eq == std::string::npos ? nullptr : dynchan::find_field<dynchan::PlannerConfig>(arg.substr(0, eq));
    char* end = nullptr;
    const double value = field == nullptr ? 0.0 : std::strtod(arg.c_str() + eq + 1, &end);
    if (field == nullptr || end == arg.c_str() + eq + 1 || *end != '\0') {
      std::fprintf(stderr, "plan_instructions: '%s' is not bare, triangulation or NAME=VALUE with a planner parameter's name\n",
                   arg.c_str());
      return 2;
    }
    if (const std::string problem = field->problem(value); !problem.empty()) {
      std::fprintf(stderr, "plan_instructions: parameter %s: %s\n", std::string(field->name).c_str(), problem.c_str());
      return 2;
    }
    field->set(config, value);
  }
  try {
    dynchan::validate(config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_instructions: %s\n", e.what());
    return 2;
  }
  int n = 0;
  long calls = -1;
  try {
    n = std::stoi(argv[1]);
    calls = std::stol(argv[2]);
  } catch (const std::exception&) {
  }
  if (n < 0 || calls < 0) {
    std::fprintf(stderr, "plan_instructions: PEDESTRIANS and CALLS must be whole numbers >= 0\n");
    return 2;
  }
  const auto scenes = dynchan::bench::benchmark_crowds(n);
  const double checksum = bare            ? run_bare(scenes, calls)
                          : triangulation ? run_triangulation(scenes, calls)
                                          : run_plan(scenes, calls, config);
  std::printf("%.6f\n", checksum);
  return 0;
}
