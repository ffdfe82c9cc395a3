// SPDX-License-Identifier: MIT
// The speed planner in scenes whose answer is known (wait for a crossing pedestrian, pass one who
// comes later, brake for a standing one, leave a clearance soonest), and its refusal of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/search/speed_plan.hpp"
#include "testkit/speed_plan_cases.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using namespace testkit;

/// A straight path along +x from the origin, `length` long, with the default grid (0.1 s, 5 s).
Instance straight(double length, double v0, PredictedCrowd crowd) {
  Instance in;
  in.path = {{0.0, 0.0}, {length / 2.0, 0.0}, {length, 0.0}};
  in.v0 = v0;
  in.crowd = std::move(crowd);
  return in;
}

/// When the profile first reaches distance s (linear between grid times), or infinity.
double time_at_distance(const SpeedPlan& plan, double s) {
  for (std::size_t k = 1; k < plan.s_m.size(); ++k) {
    if (plan.s_m[k] >= s) {
      const double ds = plan.s_m[k] - plan.s_m[k - 1];
      return plan.dt_s * (static_cast<double>(k - 1) + (ds > 0.0 ? (s - plan.s_m[k - 1]) / ds : 1.0));
    }
  }
  return HUGE_VAL;
}

/// The time-stamped path keeps the clearance at every grid time and the collision distance between.
void expect_clear_of_the_crowd(const Instance& in, const SpeedPlan& plan) {
  for (std::size_t k = 0; k < plan.s_m.size(); ++k) {
    const double t = k * plan.dt_s;
    const Vec2 q = timed_point(plan.path, t);
    for (std::size_t i = 0; i < in.crowd.count; ++i) {
      EXPECT_GE(distance(q, predicted(in.crowd, i, t)), in.clearance(t)) << "pedestrian " << i << " at " << t << " s";
    }
  }
  for (double t = 0.0; t <= in.config.horizon_s; t += 0.01) {
    const Vec2 q = timed_point(plan.path, t);
    for (std::size_t i = 0; i < in.crowd.count; ++i) {
      EXPECT_GE(distance(q, predicted(in.crowd, i, t)), kCollisionM) << "pedestrian " << i << " at " << t << " s";
    }
  }
}

TEST(SpeedPlan, WaitsForAPedestrianCrossingTheRobotsWayFirst) {
  // The pedestrian crosses x = 3 at t = 2.5 s; driving on at 1 m/s the robot would meet them there.
  const Instance in = straight(20.0, 1.0, walking({{3.0, -3.25}}, {{0.0, 1.3}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_GT(time_at_distance(plan, 3.0), 2.5) << "the pedestrian passes first";
  EXPECT_LT(plan.command_speed_mps, 1.0) << "it slows down at once";
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, PassesInFrontOfAPedestrianWhoArrivesLater) {
  // The robot at full speed passes x = 2 at 1.67 s, well before the pedestrian reaches the path
  // there at 4.6 s; waiting for them would lose distance.
  const Instance in = straight(20.0, 1.2, walking({{2.0, -6.0}}, {{0.0, 1.3}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_LT(time_at_distance(plan, 2.0), 6.0 / 1.3) << "the robot passes first";
  EXPECT_NEAR(plan.s_m.back(), 6.0, 1e-9) << "at full speed throughout";
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, APedestrianWalkingDownThePathAtTheRobotLeavesNoConflictFreeProfile) {
  // At rest at the start the robot keeps the clearance 1.3 + 0.3 t from the pedestrian at 6 - 1.3 t
  // until 6 - 1.3 t < 1.3 + 0.3 t, i.e. t > 2.9375 s: the latest first conflict is at 3.0 s.
  const Instance in = straight(20.0, 0.0, walking({{6.0, 0.0}}, {{-1.3, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::conflict);
  ASSERT_TRUE(plan.conflict_s.has_value());
  EXPECT_NEAR(*plan.conflict_s, 3.0, 1e-9);
  EXPECT_EQ(plan.v_mps.back(), 0.0) << "it ends at rest";
  EXPECT_LT(plan.s_m.back(), 0.1);
  EXPECT_EQ(to_string(plan.status), "conflict");
}

TEST(SpeedPlan, WithNobodyAroundItDrivesAtFullSpeedAndStopsAtTheEnd) {
  // 4 m: 1.2 s accelerating (0.72 m), 0.6 s braking (0.36 m), 2.43 s cruising: 4.23 s at best in
  // continuous time; the grid stops within two cells of the end.
  const Instance in = straight(4.0, 0.0, walking({}, {}, 0.1, 0));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  ASSERT_EQ(plan.status, SpeedPlanStatus::reaches_end);
  EXPECT_EQ(to_string(plan.status), "reaches_end");
  EXPECT_GE(*plan.arrival_s, (4.0 - 1.08) / 1.2 + 1.8 - 1e-9);
  EXPECT_LE(*plan.arrival_s, (4.0 - 1.08) / 1.2 + 1.8 + 0.2);
  const SpeedGrid g = speed_grid(in.limits, in.config);
  EXPECT_LE(plan.s_m.back(), 4.0 + kDistanceTol);
  EXPECT_GT(plan.s_m.back(), 4.0 - 2.0 * g.cell_m);
  EXPECT_NEAR(*std::max_element(plan.v_mps.begin(), plan.v_mps.end()), 1.2, 1e-9);
  for (std::size_t k = 1; k <= 12; ++k) EXPECT_NEAR(plan.v_mps[k], 0.1 * k, 1e-9) << "full acceleration, step " << k;
  EXPECT_NEAR(plan.path.points.back().x, plan.s_m.back(), 1e-9);
}

TEST(SpeedPlan, WithNobodyAroundOnALongPathItReachesTheHorizonAtFullSpeed) {
  const Instance in = straight(50.0, 0.0, walking({}, {}, 0.1, 0));
  const SpeedPlan plan = in.plan();
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_EQ(to_string(plan.status), "clear_to_horizon");
  EXPECT_NEAR(plan.s_m.back(), 0.72 + 3.8 * 1.2, 1e-9);
  EXPECT_NEAR(plan.v_mps.back(), 1.2, 1e-9);
  EXPECT_NEAR(plan.command_speed_mps, 0.1, 1e-9);
}

TEST(SpeedPlan, AFastRobotOnAPathShorterThanItsBrakingDistanceBrakesAtOnce) {
  // From 1.2 m/s braking at 2 m/s^2 takes 0.36 m; the path is 0.2 m long.
  const Instance in = straight(0.2, 1.2, walking({}, {}, 0.1, 0));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::reaches_end);
  for (std::size_t k = 1; k <= 6; ++k) EXPECT_NEAR(plan.v_mps[k], 1.2 - 0.2 * k, 1e-9) << "step " << k;
  EXPECT_NEAR(plan.s_m.back(), 0.36, 1e-9);
  EXPECT_NEAR(*plan.arrival_s, 0.6, 1e-9);
}

TEST(SpeedPlan, AFastRobotBeforeAStandingPedestrianBrakesAtOnceWithinItsLimit) {
  // From 1.2 m/s braking at once at 2 m/s^2 stops at 0.36 m; the pedestrian standing on the path at
  // 3.2 m allows at most 3.2 - 2.8 = 0.4 m (the clearance at 5 s is 2.8 m), and a first step to
  // 1.1 m/s or more stops at 0.42 m at the soonest: the robot must brake fully at once.
  const Instance in = straight(20.0, 1.2, walking({{3.2, 0.0}}, {{0.0, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_NEAR(plan.command_speed_mps, 1.0, 1e-9);
  EXPECT_LE(plan.s_m.back(), 0.4 + kDistanceTol);
  EXPECT_GE(plan.s_m.back(), 0.36 - kDistanceTol);
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, ARobotAlreadyInsideAClearanceReportsAConflictNow) {
  const Instance in = straight(10.0, 0.5, walking({{0.0, 1.0}}, {{0.0, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::conflict);
  EXPECT_EQ(plan.conflict_s, 0.0);
}

TEST(SpeedPlan, ARobotStartingWithinAClearanceLeavesTheConflictSoonestThenDrivesOn) {
  // A pedestrian 1.12 m away walks off the path at 1.3 m/s. At rest the robot keeps
  // 1.3 + 0.3 t from them once 1.6 t^2 + 1.82 t - 0.44 >= 0, i.e. from t = 0.205 s: the third step;
  // driving on first would only bring it nearer.
  const Instance in = straight(20.0, 0.0, walking({{0.5, 1.0}}, {{0.0, 1.3}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::conflict);
  EXPECT_EQ(plan.conflict_s, 0.0);
  ASSERT_TRUE(plan.clear_from_s.has_value());
  EXPECT_NEAR(*plan.clear_from_s, 0.3, 1e-9);
  EXPECT_LT(*last_conflict(in, plan), 0.3 - 1e-9);
  EXPECT_GT(plan.s_m.back(), 4.0) << "then it drives on";
}

TEST(SpeedPlan, AStandingPedestrianAtTheEndIsWaitedShortOf) {
  // The robot cannot rest at the end (inside the clearance): the best is to stop short of it.
  const Instance in = straight(3.0, 0.0, walking({{3.0, 0.5}}, {{0.0, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  // At rest at s it keeps sqrt((3 - s)^2 + 0.5^2) >= 2.8 m (the clearance at 5 s) for s <= 0.245 m.
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_LE(plan.s_m.back(), 3.0 - std::sqrt(2.8 * 2.8 - 0.25) + 1e-9);
  EXPECT_GT(plan.s_m.back(), 3.0 - std::sqrt(2.8 * 2.8 - 0.25) - 0.02);
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, APathOfOnePointKeepsTheRobotThere) {
  const Instance in{{{1.0, 2.0}}, 0.0, {}, walking({}, {}, 0.1, 0), {}};
  const SpeedPlan plan = in.plan();
  EXPECT_EQ(plan.status, SpeedPlanStatus::reaches_end);
  EXPECT_EQ(plan.arrival_s, 0.0);
  EXPECT_EQ(plan.s_m.back(), 0.0);
  ASSERT_EQ(plan.path.points.size(), 1u);
  EXPECT_EQ(plan.path.points[0], (Vec2{1.0, 2.0}));
}

TEST(SpeedPlan, PredictionsOnAFinerGridThanThePlansAreInterpolated) {
  // Rows every 0.05 s: the same plan as rows every 0.1 s of the same walk.
  const Instance coarse = straight(20.0, 1.0, walking({{3.0, -3.25}}, {{0.0, 1.3}}, 0.1, 50));
  const Instance fine = straight(20.0, 1.0, walking({{3.0, -3.25}}, {{0.0, 1.3}}, 0.05, 100));
  EXPECT_EQ(coarse.plan().s_m, fine.plan().s_m);
}

std::string thrown_by(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(SpeedPlan, AMovedFromPlannerRefusesToPlan) {
  SpeedPlanner a;
  SpeedPlanner b(std::move(a));
  const Instance in = straight(3.0, 0.0, walking({}, {}, 0.1, 0));
  SpeedPlan out;
  EXPECT_THROW(a.plan(in.path, in.v0, in.limits, in.crowd, out), std::logic_error);  // NOLINT(bugprone-use-after-move)
  b.plan(in.path, in.v0, in.limits, in.crowd, out);
  EXPECT_EQ(out.status, SpeedPlanStatus::reaches_end);
}

TEST(SpeedPlan, BadConfigsAreRejectedNamingTheField) {
  const auto with = [](auto edit) {
    SpeedPlanConfig c;
    edit(c);
    return thrown_by([&] { SpeedPlanner p(c); });
  };
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.clearance_m = 0.0; }).find("clearance_m"), std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.clearance_growth_mps = -1.0; }).find("clearance_growth_mps"),
            std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.horizon_s = NAN; }).find("horizon_s"), std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.horizon_s = 0.05; }).find("horizon_s"), std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.resolution_s = 0.0; }).find("resolution_s"), std::string::npos);
  SpeedPlanConfig too_fine;
  too_fine.resolution_s = 1e-3;
  too_fine.horizon_s = 600.0;
  EXPECT_NE(thrown_by([&] { (void)speed_grid(SpeedLimits{}, too_fine); }).find("horizon_s / resolution_s"),
            std::string::npos);
  const Instance ok = straight(5.0, 0.0, walking({}, {}, 0.1, 0));
  const auto limits = [&](SpeedLimits l) { return thrown_by([&] { (void)plan_speed(ok.path, 0.0, l, ok.crowd); }); };
  EXPECT_NE(limits({0.0, 1.0, 1.0}).find("v_max_mps"), std::string::npos);
  EXPECT_NE(limits({1.0, -1.0, 1.0}).find("accel_mps2"), std::string::npos);
  EXPECT_NE(limits({1.0, 1.0, INFINITY}).find("brake_mps2"), std::string::npos);
  EXPECT_NE(limits({1e3, 1e-3, 1.0}).find("speed levels"), std::string::npos);
  EXPECT_EQ(SpeedPlanConfig::fields().size(), 4u);
}

TEST(SpeedPlan, BadInputIsRejectedWithAOneLineMessage) {
  const Instance ok = straight(5.0, 0.5, walking({{2.0, 3.0}}, {{0.0, 0.0}}, 0.1, 50));
  const auto run = [](const Instance& in) { return thrown_by([&] { (void)in.plan(); }); };
  EXPECT_EQ(run(ok), "(nothing thrown)");
  Instance bad = ok;
  bad.path.clear();
  EXPECT_NE(run(bad).find("no points"), std::string::npos);
  bad = ok;
  bad.path[1].x = NAN;
  EXPECT_NE(run(bad).find("path point 1"), std::string::npos);
  bad = ok;
  bad.v0 = -0.1;
  EXPECT_NE(run(bad).find("v0"), std::string::npos);
  bad.v0 = 1.3;
  EXPECT_NE(run(bad).find("v0"), std::string::npos);
  bad.v0 = 1.2 * (1.0 + 1e-12);  // a rounding above v_max is v_max
  EXPECT_EQ(run(bad), "(nothing thrown)");
  EXPECT_EQ(bad.plan().v_mps[0], 1.2);
  bad = ok;
  bad.crowd.positions.pop_back();
  EXPECT_NE(run(bad).find("positions"), std::string::npos);
  bad = ok;
  bad.crowd.positions[7] = {INFINITY, 0.0};
  EXPECT_NE(run(bad).find("pedestrian 0 at row 7"), std::string::npos);
  bad = ok;
  bad.crowd = walking({{2.0, 3.0}}, {{0.0, 0.0}}, 0.1, 40);
  EXPECT_NE(run(bad).find("before the horizon"), std::string::npos);
  bad.crowd.dt_s = 0.0;
  EXPECT_NE(run(bad).find("dt_s"), std::string::npos);
  for (const std::string& m : {run(bad)}) EXPECT_EQ(m.find('\n'), std::string::npos);
}

/// Every number of the plan is finite and its times never go back.
void expect_finite(const SpeedPlan& plan) {
  for (const double v : plan.s_m) EXPECT_TRUE(std::isfinite(v));
  for (const double v : plan.v_mps) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(plan.command_speed_mps));
  for (const Vec2 p : plan.path.points) EXPECT_TRUE(is_finite(p));
  for (std::size_t i = 0; i < plan.path.times_s.size(); ++i) {
    EXPECT_TRUE(std::isfinite(plan.path.times_s[i]));
    if (i > 0) {
      EXPECT_GE(plan.path.times_s[i], plan.path.times_s[i - 1]);
    }
  }
  EXPECT_TRUE(std::isfinite(plan.path.length_m));
  EXPECT_TRUE(std::isfinite(plan.path.duration_s));
}

TEST(SpeedPlan, ExtremeButValidInputGivesFinitePlans) {
  struct Case {
    const char* what;
    std::vector<Vec2> path;
    double v0;
    SpeedLimits limits;
    SpeedPlanConfig config;
    std::vector<Vec2> peds;
    std::vector<Vec2> vel;
  };
  const double big = 1e9;
  const std::vector<Case> cases{
      {"coordinates at 1e9 m", {{big, big}, {-big, big}}, 1.0, {}, {}, {{big - 1.0, big}}, {{0.0, 0.0}}},
      {"a pedestrian 1e9 m away", {{0.0, 0.0}, {5.0, 0.0}}, 0.0, {}, {}, {{big, -big}}, {{-1.0, 1.0}}},
      {"the fastest limits over the longest horizon", {{0.0, 0.0}, {1e5, 0.0}}, 1e3, {1e3, 1e3, 1e3},
       {1.0, 0.0, 600.0, 1.0}, {{5e4, -10.0}}, {{0.0, 1.0}}},
      {"the slowest limits", {{0.0, 0.0}, {0.01, 0.0}}, 0.0, {1e-3, 1e-3, 1e-3}, {1.0, 0.0, 5.0, 1.0},
       {{0.005, 2.0}}, {{0.0, -1.0}}},
      {"a tiny path and a pedestrian on it", {{0.0, 0.0}, {1e-12, 0.0}}, 0.5, {}, {}, {{0.0, 0.5}}, {{0.0, 0.0}}},
      {"a huge clearance", {{0.0, 0.0}, {3.0, 4.0}}, 0.3, {}, {1e3, 1e3, 5.0, 0.1}, {{100.0, 100.0}}, {{0.0, 0.0}}},
      {"braking weaker than accelerating by far", {{0.0, 0.0}, {30.0, 0.0}}, 1.2, {1.2, 100.0, 0.5}, {},
       {{5.0, -2.0}}, {{0.0, 1.0}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const SpeedGrid g = speed_grid(c.limits, c.config);
    const PredictedCrowd crowd = walking(c.peds, c.vel, g.dt_s, g.steps);
    const SpeedPlan plan = plan_speed(c.path, c.v0, c.limits, crowd, c.config);
    expect_finite(plan);
    EXPECT_EQ(plan.s_m.size(), static_cast<std::size_t>(g.steps) + 1);
  }
}

}  // namespace
}  // namespace dynchan
