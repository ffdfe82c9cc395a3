// SPDX-License-Identifier: MIT
// PlannerConfig::alternatives: the paths through the other candidate channels, reported beside the
// chosen one, which stays the same.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "dynchan/planner/plan.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

TEST(Alternatives, ReportsTheOtherCandidateChannelsPathsFromTheRobotToTheGoalAndKeepsTheChosenPath) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(150);
  PlannerConfig with;
  with.alternatives = 1;
  const PlannerConfig without;
  std::size_t reported = 0;
  for (int k = 0; k < count; ++k) {
    const Scene scene = testkit::moving_crowd(seed, k, 6);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    const PlanResult a = plan(scene, with);
    const PlanResult b = plan(scene, without);
    ASSERT_EQ(a.status, b.status);
    ASSERT_EQ(a.path.points, b.path.points) << "reporting the alternatives changes the chosen path";
    ASSERT_EQ(a.path.times_s, b.path.times_s);
    EXPECT_TRUE(b.alternatives.empty());
    if (a.status == PlanStatus::no_path) {
      EXPECT_TRUE(a.alternatives.empty());
      continue;
    }
    EXPECT_LE(a.alternatives.size(), static_cast<std::size_t>(with.channel_candidates - 1));
    for (const TimedPath& alt : a.alternatives) {
      ++reported;
      ASSERT_GE(alt.points.size(), 2u);
      ASSERT_EQ(alt.points.size(), alt.times_s.size());
      EXPECT_EQ(alt.points.front(), scene.robot.position);
      EXPECT_EQ(alt.points.back(), scene.goal);
      EXPECT_EQ(alt.times_s.front(), 0.0);
      double polyline = 0.0;
      for (std::size_t i = 1; i < alt.points.size(); ++i) {
        ASSERT_GE(alt.times_s[i], alt.times_s[i - 1]);
        polyline += distance(alt.points[i - 1], alt.points[i]);
      }
      EXPECT_DOUBLE_EQ(alt.duration_s, alt.times_s.back());
      // Chords of the funnel's arcs: never longer than the path, and close to it.
      EXPECT_LE(polyline, alt.length_m + 1e-9);
      EXPECT_GE(polyline, 0.99 * alt.length_m);
      EXPECT_NE(alt.points, a.path.points) << "an alternative is another channel's path";
    }
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(reported, static_cast<std::size_t>(count) / 4) << "crowds like these offer alternative channels";
}

}  // namespace
}  // namespace dynchan
