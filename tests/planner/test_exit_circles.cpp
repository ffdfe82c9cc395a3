// SPDX-License-Identifier: MIT
// No clearance ratchet (PlannerConfig::exit_circles): a robot inside a circle of its channel leaves
// it, straight away from the pedestrian, and the circle keeps its radius.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "dynchan/planner/plan.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

// A random crowd with one more pedestrian `gap_m` from the robot, ahead and to one side.
Scene crowd_close_to_robot(std::uint64_t seed, int k, double gap_m) {
  CrowdSpec spec;
  spec.pedestrians = 4 + k % 20;
  spec.density_per_m2 = 0.03 + 0.01 * (k % 4);
  Scene s = random_crowd(spec, seed + 6151u * static_cast<std::uint64_t>(k));
  std::int64_t id = 0;
  for (const Pedestrian& p : s.pedestrians) id = std::max(id, p.id.value + 1);
  const double a = (k % 2 == 0 ? 1.0 : -1.0) * (0.3 + 0.1 * (k % 7));
  s.pedestrians.push_back({PedId{id}, s.robot.position + Vec2{std::cos(a), std::sin(a)} * gap_m, {0.0, 0.0}});
  return s;
}

TEST(ExitCircles, ARobotInsideAChannelCircleLeavesItAndTheCircleKeepsItsRadius) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(120);
  PlannerConfig config;
  config.exit_circles = 1;
  int inside = 0;
  for (int k = 0; k < count; ++k) {
    const Scene scene = crowd_close_to_robot(seed, k, 1.2);  // inside its 1.5 m circle
    const PlanResult r = plan(scene, config);
    if (r.status != PlanStatus::ok) continue;
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    const std::vector<Vec2>& pts = r.path.points;
    ASSERT_EQ(pts.front(), scene.robot.position);
    ASSERT_EQ(pts.size(), r.path.times_s.size());
    EXPECT_NEAR(r.path.length_m, r.funnel.length_m, 1e-9);
    for (std::size_t i = 1; i < pts.size(); ++i) ASSERT_GE(r.path.times_s[i], r.path.times_s[i - 1]);
    // The circles that hold the robot: full size (not shrunk to the robot's distance), left along
    // the path's first piece and never entered after it.
    const PathPiece& lead = r.funnel.pieces.front();
    for (const Circle& c : r.circles) {
      if (!(c.radius > distance(scene.robot.position, c.center))) continue;
      ++inside;
      EXPECT_GE(distance(lead.to, c.center), c.radius - 1e-9);
    }
    for (const Vec2& q : pts) {
      if (distance(q, scene.robot.position) < distance(lead.to, scene.robot.position) - 1e-9) continue;  // the way out
      for (const Circle& c : r.circles) ASSERT_GE(distance(q, c.center), c.radius - 1e-6);
    }
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(inside, count / 4) << "most of these robots start inside a circle of their channel";
}

TEST(ExitCircles, OffTheCircleShrinksToTheRobotsDistanceAsInThePaper) {
  const Scene scene = crowd_close_to_robot(testkit::test_seed(), 0, 1.2);
  const PlanResult r = plan(scene);
  ASSERT_TRUE(has_path(r.status)) << r.reason;
  for (const Circle& c : r.circles) EXPECT_LE(c.radius, distance(scene.robot.position, c.center) + 1e-9);
}

TEST(ExitCircles, ARobotOutsideEveryCirclePlansAsThePaper) {
  CrowdSpec spec;
  spec.pedestrians = 12;
  spec.density_per_m2 = 0.04;
  const Scene scene = random_crowd(spec, testkit::test_seed());
  PlannerConfig config;
  config.exit_circles = 1;
  const PlanResult paper = plan(scene);
  const PlanResult r = plan(scene, config);
  bool robot_inside = false;
  for (const Circle& c : paper.circles) robot_inside |= c.radius >= distance(scene.robot.position, c.center) - 1e-9 && c.radius > 0.0;
  if (robot_inside) GTEST_SKIP() << "this crowd stands at the robot";
  EXPECT_EQ(r.path.points, paper.path.points);
}

}  // namespace
}  // namespace dynchan
