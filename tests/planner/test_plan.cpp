// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "dynchan/planner/plan.hpp"
#include "testkit/reference_path.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

Scene open_scene(std::vector<Pedestrian> peds) {
  Scene s;
  s.robot.position = {0, 0};
  s.goal = {10, 0};
  s.pedestrians = std::move(peds);
  return s;
}

void expect_valid_path(const PlanResult& r, const Scene& s) {
  ASSERT_EQ(r.status, PlanStatus::ok) << r.reason;
  ASSERT_FALSE(r.path.points.empty());
  EXPECT_LE(distance(r.path.points.front(), s.robot.position), 1e-9);
  EXPECT_LE(distance(r.path.points.back(), s.goal), 1e-9);
  for (const Vec2& p : r.path.points) EXPECT_TRUE(is_finite(p));
  EXPECT_TRUE(std::isfinite(r.path.length_m));
  EXPECT_GE(r.path.length_m, distance(s.robot.position, s.goal) - 1e-9);
}

TEST(Plan, EmptyCrowdGivesTheStraightLine) {
  const Scene s = open_scene({});
  const PlanResult r = plan(s);
  expect_valid_path(r, s);
  EXPECT_NEAR(r.path.length_m, 10.0, 1e-9);
  // Accelerating from rest at 1 m/s^2 to 1.2 m/s: 1.2 s, then (10 - 0.72) / 1.2.
  EXPECT_NEAR(r.path.duration_s, 1.2 + (10.0 - 0.72) / 1.2, 1e-6);
}

TEST(Plan, OneAndTwoPedestriansAreHandled) {
  const Scene one = open_scene({{PedId{1}, {5, 0.2}, {}}});
  const PlanResult r1 = plan(one);
  expect_valid_path(r1, one);
  EXPECT_GT(r1.path.length_m, 10.0) << "goes around the pedestrian";
  const Scene two = open_scene({{PedId{1}, {5, 3}, {}}, {PedId{2}, {5, -3}, {}}});
  const PlanResult r2 = plan(two);
  expect_valid_path(r2, two);
  EXPECT_NEAR(r2.path.length_m, 10.0, 1e-6) << "straight between two pedestrians 6 m apart";
}

TEST(Plan, CollinearAndDuplicatePedestriansAreHandled) {
  std::vector<Pedestrian> row;
  for (int i = 0; i < 8; ++i) row.push_back({PedId{i}, {2.0 + i, 1.5}, {0.5, 0}});
  row.push_back({PedId{100}, {4.0, 1.5}, {0.5, 0}});  // same position as pedestrian 2
  const Scene s = open_scene(row);
  expect_valid_path(plan(s), s);
}

TEST(Plan, StartAndGoalOutsideTheCrowdsHullAreHandled) {
  std::vector<Pedestrian> peds;
  for (int i = 0; i < 5; ++i) peds.push_back({PedId{i}, {4.0 + i * 0.5, 5.0 + (i % 2)}, {}});
  const Scene s = open_scene(peds);  // the crowd sits above the straight line
  const PlanResult r = plan(s);
  expect_valid_path(r, s);
  EXPECT_NEAR(r.path.length_m, 10.0, 1e-6);
}

TEST(Plan, StartOnAPedestrianGivesAFiniteResult) {
  const Scene s = open_scene({{PedId{1}, {0, 0}, {1, 0}}, {PedId{2}, {3, 1}, {}}});
  const PlanResult r = plan(s);
  if (r.status == PlanStatus::ok) {
    expect_valid_path(r, s);
  } else {
    EXPECT_FALSE(r.reason.empty());
  }
}

TEST(Plan, GoalInsideAClosedRingIsNoPathWithALocalFreeCircle) {
  std::vector<Pedestrian> ring;
  for (int i = 0; i < 14; ++i) {
    const double a = 2 * M_PI * i / 14;
    ring.push_back({PedId{i}, {8 + 2.5 * std::cos(a), 2.5 * std::sin(a)}, {}});
  }
  Scene s = open_scene(ring);
  s.goal = {8, 0};
  PlannerConfig config;
  config.horizon_s = 100.0;
  const PlanResult r = plan(s, config);
  EXPECT_EQ(r.status, PlanStatus::no_path);
  EXPECT_NE(r.reason.find("no channel"), std::string::npos);
  ASSERT_TRUE(r.local_free_circle.has_value());
  // The circumcircle of the robot's face holds no pedestrian.
  for (const Pedestrian& p : ring) EXPECT_GE(distance(p.position, r.local_free_circle->center), r.local_free_circle->radius - 1e-9);
  EXPECT_TRUE(r.path.points.empty());
}

TEST(Plan, PassesBehindACrossingPedestrian) {
  // A pedestrian crossing the robot's line from below at walking speed, 5 m ahead: the paper's
  // planner prefers to pass behind it (the channel closes ahead of it).
  const Scene s = open_scene({{PedId{1}, {5, -1.5}, {0, 1.3}}});
  const PlanResult r = plan(s);
  expect_valid_path(r, s);
  // Behind = below the pedestrian's current position, on the side it comes from.
  double min_y = 0.0;
  for (const Vec2& p : r.path.points) min_y = std::min(min_y, p.y);
  EXPECT_LT(min_y, -1.5) << "the path dips behind the pedestrian";
}

TEST(Plan, ReportsEveryStageTiming) {
  CrowdSpec spec;
  spec.pedestrians = 50;
  const PlanResult r = plan(random_crowd(spec, 3));
  EXPECT_GT(r.timing.total_us, 0.0);
  EXPECT_GE(r.timing.total_us, r.timing.triangulation_us + r.timing.search_us);
}

TEST(Plan, InvalidInputThrowsWithAMessage) {
  Scene s = open_scene({{PedId{1}, {5, 1}, {}}});
  Scene same = s;
  same.goal = same.robot.position;
  EXPECT_THROW(plan(same), std::invalid_argument);
  Scene nan_ped = s;
  nan_ped.pedestrians[0].velocity.x = NAN;
  EXPECT_THROW(plan(nan_ped), std::invalid_argument);
  Scene dup = s;
  dup.pedestrians.push_back(dup.pedestrians[0]);
  try {
    plan(dup);
    FAIL() << "duplicate ids accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate"), std::string::npos);
  }
  Scene neg = s;
  neg.robot.speed_mps = -1;
  EXPECT_THROW(plan(neg), std::invalid_argument);
  // A negative id would be taken for a workspace anchor's in the reported gates; the reader refuses it too.
  Scene anchor_id = s;
  anchor_id.pedestrians[0].id = PedId{-1};
  try {
    plan(anchor_id);
    FAIL() << "a negative id accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pedestrian id -1 is negative"), std::string::npos) << e.what();
  }

  PlannerConfig bad;
  bad.v_max = -1.0;
  EXPECT_THROW(plan(s, bad), std::invalid_argument);
  bad = {};
  bad.r_obs = NAN;
  EXPECT_THROW(plan(s, bad), std::invalid_argument);
  Scene ws = s;
  ws.workspace = Workspace{{5, 5}, {0, 0}};
  EXPECT_THROW(plan(ws), std::invalid_argument);
}

TEST(Plan, WorkspaceCornersAreAnchorsWithNegativeIds) {
  Scene s = open_scene({{PedId{1}, {5, 1}, {}}});
  s.workspace = Workspace{{0, -5}, {10, 5}};
  const PlanResult r = plan(s);
  expect_valid_path(r, s);
  int anchors = 0;
  for (const ChannelVertex& v : r.vertices) {
    if (v.is_anchor) {
      ++anchors;
      EXPECT_LT(v.id.value, 0);
    }
  }
  EXPECT_EQ(anchors, 4) << "the workspace encloses everything: no extra frame";
}

// Case k of the static comparison planned with every gate checked, and its length over the
// brute-force shortest path's.
double static_comparison_ratio(std::uint64_t seed, int k, PlanResult& r) {
  const Scene scene = testkit::static_comparison_crowd(seed, k);
  PlannerConfig config;
  config.horizon_s = kInfinity;
  std::vector<Circle> disks;
  for (const Pedestrian& p : scene.pedestrians) disks.push_back({p.position, config.r_base()});
  const double reference = testkit::reference_shortest_path(scene.robot.position, scene.goal, disks);
  r = plan(scene, config);
  EXPECT_EQ(r.status, PlanStatus::ok) << r.reason << "\n" << testkit::describe(scene);
  return r.path.length_m / reference;
}

// The goal on the workspace's right edge, a pedestrian's circle bulging 3 mm across that edge just
// before it, and the top-right corner anchor further up the same edge (case 42 of the static
// comparison at seed 8): the funnel kept the corner as a turning point, and the path went 12 m up
// the edge to the corner and back down to the goal (50.75 m against a shortest 26.26 m).
TEST(Plan, GoalOnAWorkspaceEdgeIsReachedWithoutGoingRoundTheCornerFurtherUp) {
  PlanResult r;
  EXPECT_LE(static_comparison_ratio(8, 42, r), 1.05);
  const Scene scene = testkit::static_comparison_crowd(8, 42);
  expect_valid_path(r, scene);
  double highest = -kInfinity;
  for (const Vec2& p : r.path.points) highest = std::max(highest, p.y);
  EXPECT_LE(highest, scene.goal.y + 2.0) << "the path went up towards the corner";
}

// Channels whose crossing points zigzag (target-attractive points at alternate ends of the gates)
// were charged for corners the funnel then pulls straight, and lost to a slower channel: 1.126,
// 1.159, 1.143 and 1.111 times the shortest path before the search's legs went any-angle.
TEST(Plan, ChannelsWhoseCrossingPointsZigzagAreNotOvercharged) {
  for (const auto& [seed, k] : {std::pair{42, 649}, std::pair{7, 268}, std::pair{11, 728}, std::pair{5, 1009}}) {
    PlanResult r;
    EXPECT_LE(static_comparison_ratio(static_cast<std::uint64_t>(seed), k, r), 1.08) << "seed " << seed << " case " << k;
  }
}

}  // namespace
}  // namespace dynchan
