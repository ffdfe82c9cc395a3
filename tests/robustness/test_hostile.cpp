// SPDX-License-Identifier: MIT
// Hostile crowds: seeded degenerate scenes (see hostile_scenes.hpp) must each give ok or no_path
// with a reason and no NaN or infinity anywhere in the result. DYNCHAN_TEST_COUNT sets the number
// of scenes (default 3000, a few seconds; the full run is DYNCHAN_TEST_COUNT=1000000, see
// docs/robustness.md), DYNCHAN_TEST_SEED the seed, DYNCHAN_TEST_FIRST the first case (so that
// DYNCHAN_TEST_FIRST=k DYNCHAN_TEST_COUNT=1 reruns and times case k alone). The worst plan() time is
// reported, not asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "robustness/hostile_scenes.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using testkit::hostile::Kind;

struct Worst {
  double us = 0.0;
  std::uint64_t index = 0;
};

// Path ends are where the scene says, up to the rounding of coordinates of this magnitude.
double end_tolerance(const Scene& s) {
  const double scale = std::max({1.0, std::abs(s.robot.position.x), std::abs(s.robot.position.y),
                                 std::abs(s.goal.x), std::abs(s.goal.y)});
  return 1e-12 * scale + 1e-12;
}

TEST(HostileCrowds, EveryGeneratedSceneGivesOkOrNoPathWithFiniteNumbers) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(3000);
  const std::uint64_t first = testkit::test_first();
  std::array<Worst, static_cast<std::size_t>(Kind::count_)> worst{};
  std::array<int, static_cast<std::size_t>(Kind::count_)> ok{}, no_path{};
  int failures = 0;
  const auto t_run = std::chrono::steady_clock::now();
  for (int k = 0; k < count; ++k) {
    const std::uint64_t index = first + static_cast<std::uint64_t>(k);
    const Scene scene = testkit::hostile::hostile_scene(seed, index);
    const auto kind = static_cast<std::size_t>(index % static_cast<std::uint64_t>(Kind::count_));
    std::string problem;
    PlanResult r;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      r = plan(scene);
    } catch (const std::exception& e) {
      problem = std::string("plan() threw: ") + e.what();
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (us > worst[kind].us) worst[kind] = {us, index};
    if (problem.empty()) {
      problem = testkit::hostile::check_result(r);
      if (has_path(r.status)) {  // ok or stray_path: a path from the robot to the goal
        ++ok[kind];
        if (problem.empty() && (distance(r.path.points.front(), scene.robot.position) > end_tolerance(scene) ||
                                distance(r.path.points.back(), scene.goal) > end_tolerance(scene))) {
          problem = "the path does not run from the robot to the goal";
        }
      } else {
        ++no_path[kind];
      }
    }
    if (!problem.empty()) {
      ++failures;
      ADD_FAILURE() << "seed " << seed << " case " << index << " (" << to_string(static_cast<Kind>(kind)) << "): " << problem
                    << "\nscene: "
                    << (scene.pedestrians.size() <= 200
                            ? testkit::describe(scene)
                            : "(10,000 pedestrians: rerun it alone with DYNCHAN_TEST_SEED=" + std::to_string(seed) +
                                  " DYNCHAN_TEST_FIRST=" + std::to_string(index) + " DYNCHAN_TEST_COUNT=1)");
      if (failures >= 20) break;
    }
    if ((k + 1) % 100000 == 0) {
      std::fprintf(stderr, "hostile: %d scenes, %d failures\n", k + 1, failures);
    }
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count();
  std::printf("hostile: %d scenes from case %llu (seed %llu) in %.1f s, %d failures\n", count,
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(seed), total_s, failures);
  for (std::size_t i = 0; i < worst.size(); ++i) {
    std::printf("  %-14s ok %7d  no_path %7d  worst plan() %10.0f us (case %llu)\n",
                to_string(static_cast<Kind>(i)), ok[i], no_path[i], worst[i].us,
                static_cast<unsigned long long>(worst[i].index));
  }
}

// Case 177993 of the million-scene run (seed 20190520): 10,000 collinear pedestrians with the
// start and goal on their line. The funnel's tightening cycled, dropping and inserting circles
// until the path had 31,000 nodes for 6,000 circles: minutes in one plan() call. Its work is now
// bounded, and plan() reports no_path when it gives up.
TEST(HostileCrowds, TheCollinearSceneThatTookMinutesEndsWithOkOrNoPath) {
  const Scene scene = testkit::hostile::hostile_scene(20190520, 177993);
  ASSERT_EQ(scene.pedestrians.size(), 10000u);
  const PlanResult r = plan(scene);
  EXPECT_EQ(testkit::hostile::check_result(r), "");
  if (r.status == PlanStatus::no_path) {
    EXPECT_FALSE(r.reason.empty());
  }
  std::printf("case 177993: %s%s%s\n", std::string(to_string(r.status)).c_str(), r.reason.empty() ? "" : ": ",
              r.reason.c_str());
}

// The 10,000-pedestrian scenes, one of each kind, whatever DYNCHAN_TEST_COUNT says.
TEST(HostileCrowds, TenThousandPedestriansOfEveryKindGiveOkOrNoPath) {
  const std::uint64_t seed = testkit::test_seed();
  for (std::uint64_t kind = 0; kind < static_cast<std::uint64_t>(Kind::count_); ++kind) {
    std::uint64_t index = 1000 - static_cast<std::uint64_t>(Kind::count_);
    while (index % static_cast<std::uint64_t>(Kind::count_) != kind) ++index;
    ASSERT_TRUE(testkit::hostile::is_large(index));
    const Scene scene = testkit::hostile::hostile_scene(seed, index);
    ASSERT_GE(scene.pedestrians.size(), 10000u);
    const auto t0 = std::chrono::steady_clock::now();
    PlanResult r;
    ASSERT_NO_THROW(r = plan(scene)) << "seed " << seed << " case " << index;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(testkit::hostile::check_result(r), "") << "seed " << seed << " case " << index;
    std::printf("  10,000 pedestrians, %-14s %-8s %8.1f ms\n", to_string(static_cast<Kind>(kind)),
                std::string(to_string(r.status)).c_str(), ms);
  }
}

}  // namespace
}  // namespace dynchan
