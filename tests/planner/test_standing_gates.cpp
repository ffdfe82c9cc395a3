// SPDX-License-Identifier: MIT
// PlannerConfig::standing_speed_mps: a gate narrower now than its ends' circles, between a standing
// and a walking pedestrian, keeps the standing one's circle and takes the room from the walker's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "dynchan/planner/plan.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

double closest_approach(const PlanResult& r, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < r.path.points.size(); ++i) {
    const Vec2 a = r.path.points[i - 1];
    const Vec2 ab = r.path.points[i] - a;
    const double len_sq = norm_sq(ab);
    const double u = len_sq > 0.0 ? std::clamp(dot(p - a, ab) / len_sq, 0.0, 1.0) : 0.0;
    best = std::min(best, distance(p, a + ab * u));
  }
  return best;
}

TEST(StandingGates, TheStandingEndOfANarrowGateKeepsItsCircleAndTheWalkersGivesWay) {
  // A standing pedestrian 1 m above the robot's line, a walker 1 m below it heading away: the gate
  // between them is 2 m wide now, and wide enough by the time the robot gets there.
  Scene scene;
  scene.robot.position = {-6.0, 0.0};
  scene.goal = {6.0, 0.0};
  scene.workspace = Workspace{{-10.0, -10.0}, {10.0, 10.0}};
  const Vec2 standing{0.0, 1.0};
  scene.pedestrians = {{PedId{1}, standing, {0.0, 0.0}}, {PedId{2}, {0.0, -1.0}, {0.0, -1.0}}};
  PlannerConfig proportional;
  PlannerConfig keeps = proportional;
  keeps.standing_speed_mps = 0.1;
  const PlanResult a = plan(scene, proportional);
  const PlanResult b = plan(scene, keeps);
  ASSERT_EQ(a.status, PlanStatus::ok) << a.reason;
  ASSERT_EQ(b.status, PlanStatus::ok) << b.reason;
  const auto between = [](const PlanResult& r) {
    return std::any_of(r.gates.begin(), r.gates.end(), [](const GateCrossing& g) {
      return std::min(g.a.value, g.b.value) == 1 && std::max(g.a.value, g.b.value) == 2;
    });
  };
  ASSERT_TRUE(between(a)) << "the route goes through the gate between the two";
  ASSERT_TRUE(between(b));
  std::size_t s = 0;
  while (s < b.vertices.size() && b.vertices[s].id != PedId{1}) ++s;
  ASSERT_LT(s, b.vertices.size());
  // In proportion both shrink, and the path passes the standing pedestrian closer than r_base.
  EXPECT_LT(a.circles[s].radius, proportional.r_base() - 0.2);
  EXPECT_LT(closest_approach(a, standing), proportional.r_base() - 0.2);
  // With the option the standing pedestrian's circle is whole, and the path keeps it.
  EXPECT_NEAR(b.circles[s].radius, keeps.r_base(), 1e-9);
  EXPECT_GE(closest_approach(b, standing), keeps.r_base() - 0.01) << "up to the chords of the sampled arc";
}

TEST(StandingGates, ACrowdWithNobodyStandingPlansAsInProportion) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(100);
  PlannerConfig keeps;
  keeps.standing_speed_mps = 0.1;
  for (int k = 0; k < count; ++k) {
    Scene scene = testkit::moving_crowd(seed, k, 6);
    for (Pedestrian& p : scene.pedestrians) {
      if (norm(p.velocity) < 0.1) p.velocity = {0.0, 0.5};  // everyone walks
    }
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    const PlanResult a = plan(scene, PlannerConfig{});
    const PlanResult b = plan(scene, keeps);
    ASSERT_EQ(a.status, b.status);
    ASSERT_EQ(a.path.points, b.path.points);
  }
}

}  // namespace
}  // namespace dynchan
