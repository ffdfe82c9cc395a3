// SPDX-License-Identifier: MIT
// Plans the benchmark's crowds of N pedestrians CALLS times with one ChannelPlanner (after one
// warm-up pass over them), for counting instructions with callgrind, which the machine's noise does
// not disturb. scripts/count_plan_instructions.sh runs it twice (CALLS and 0) and prints the
// difference per call. Usage: plan_instructions N CALLS
#include <cstdio>
#include <cstdlib>
#include <string>

#include "benchmark_crowds.hpp"
#include "dynchan/plan.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: plan_instructions PEDESTRIANS CALLS\n");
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
  dynchan::ChannelPlanner planner;
  dynchan::PlanResult r;
  double checksum = 0.0;
  for (const auto& scene : scenes) planner.plan(scene, r);  // warm-up: storage reaches its size
  for (long i = 0; i < calls; ++i) {
    planner.plan(scenes[static_cast<std::size_t>(i) % scenes.size()], r);
    checksum += r.path.length_m;
  }
  std::printf("%.6f\n", checksum);
  return 0;
}
