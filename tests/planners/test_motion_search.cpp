// SPDX-License-Identifier: MIT
// The motion search: the car's way to a point against a brute-force search of turns, hand-made
// encounters (an open road, a walker crossing, a wall), the sequence it returns checked against
// the car model stepped exactly and every predicted pedestrian on seeded random crowds, following
// a given sequence, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/planners/motion_search.hpp"
#include "dynchan/planners/safe_channel_planner.hpp"
#include "dynchan/sim/prediction.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::planners {
namespace {

constexpr double kDt = 0.1;
constexpr int kSteps = 40;  // the 4 s horizon
constexpr double kTolerance = 0.5;
const GrowingClearance kClearance{1.2, 0.1};

PredictedCrowd predicted(const std::vector<Pedestrian>& peds) { return testkit::cv_predictions(peds, kDt, kSteps); }

sim::CarState car(double speed_mps, double heading_rad = 0.0) {
  sim::CarState s;
  s.speed_mps = speed_mps;
  s.heading_rad = heading_rad;
  return s;
}

MotionSearchConfig config_with_holds_of(double hold_s) {
  MotionSearchConfig c;
  c.hold_s = hold_s;
  return c;
}

/// The shortest forward turn-then-straight way to `target`, by brute force: the turn's angle
/// sampled finely either way, the straight part along the tangent reaching the target.
double brute_turn_then_straight(Vec2 target, double r) {
  double best = std::numeric_limits<double>::infinity();
  constexpr int kSamples = 200'000;
  for (const double side : {1.0, -1.0}) {
    for (int i = 0; i < kSamples; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / kSamples;
      const Vec2 p{r * std::sin(phi), side * r * (1.0 - std::cos(phi))};
      const Vec2 dir{std::cos(phi), side * std::sin(phi)};
      const Vec2 to = target - p;
      const double ahead = dot(to, dir);
      const double off = std::abs(cross(dir, to));
      if (ahead >= 0.0 && off < 2e-4 * (1.0 + norm(to))) best = std::min(best, r * phi + ahead);
    }
  }
  return best;
}

TEST(MotionSearch, TheCarsWayToAPointMatchesABruteForceSearchOfItsTurns) {
  std::mt19937_64 rng(testkit::test_seed());
  std::uniform_real_distribution<double> coord(-6.0, 6.0);
  const double r = 1.0 / std::tan(0.6);
  for (int k = 0; k < 40; ++k) {
    const Vec2 target{coord(rng), coord(rng)};
    SCOPED_TRACE("case " + std::to_string(k) + ": target (" + std::to_string(target.x) + ", " + std::to_string(target.y) + ")");
    const double got = turn_then_straight_m({0.0, 0.0}, 0.0, target, r);
    const double want = brute_turn_then_straight(target, r);
    ASSERT_TRUE(std::isfinite(got));
    EXPECT_NEAR(got, want, 5e-3 * (1.0 + want));
    // The same way from any pose: rotated and moved with it.
    const double h = 0.7 * k;
    const Vec2 at{3.0, -2.0};
    const Vec2 moved = at + Vec2{std::cos(h) * target.x - std::sin(h) * target.y, std::sin(h) * target.x + std::cos(h) * target.y};
    EXPECT_NEAR(turn_then_straight_m(at, h, moved, r), got, 1e-9 * (1.0 + got));
  }
  EXPECT_NEAR(turn_then_straight_m({0.0, 0.0}, 0.0, {5.0, 0.0}, r), 5.0, 1e-12) << "straight ahead";
}

TEST(MotionSearch, OnAnOpenRoadDrivesStraightToTheGoalAtFullSpeed) {
  MotionSearch search(config_with_holds_of(1.0));
  const sim::RobotLimits limits;
  const PredictedCrowd none = predicted({});
  const MotionPlan m = search.search(car(1.2), limits, none, kClearance, {}, {10.0, 0.0}, kTolerance);
  ASSERT_TRUE(m.found);
  EXPECT_FALSE(m.reaches_goal) << "10 m is beyond the 4 s horizon";
  EXPECT_DOUBLE_EQ(m.command.speed_mps, limits.max_speed_mps);
  EXPECT_DOUBLE_EQ(m.command.steering_rad, 0.0);
  // Beyond the horizon the promise is the rest of the way to the goal itself at full speed.
  EXPECT_NEAR(m.arrival_s, 10.0 / limits.max_speed_mps, 0.05);
  ASSERT_EQ(m.commands.size(), 4u);
  ASSERT_GE(m.path.points.size(), 2u);
  EXPECT_NEAR(m.path.points.back().x, 4.8, 0.05);
  // A goal within reach: reached, and the arrival is when.
  const MotionPlan near = search.search(car(1.2), limits, none, kClearance, {}, {3.0, 0.0}, kTolerance);
  ASSERT_TRUE(near.found);
  EXPECT_TRUE(near.reaches_goal);
  EXPECT_NEAR(near.arrival_s, (3.0 - kTolerance) / 1.2, 0.1);
  EXPECT_LE(distance(near.path.points.back(), {3.0, 0.0}), kTolerance + 1e-9);
}

TEST(MotionSearch, LetsAWalkerCrossingItsWayPassOrGoesBehindItInsteadOfDrivingIntoIt) {
  // A walker crossing 4 m ahead from the right, due where the car would be at full speed.
  const std::vector<Pedestrian> peds{{PedId{1}, {4.0, -3.6}, {0.0, 1.2}}};
  const PredictedCrowd crowd = predicted(peds);
  MotionSearch search(config_with_holds_of(1.0));
  const sim::RobotLimits limits;
  const std::vector<Vec2> road{{0.0, 0.0}, {20.0, 0.0}};
  const MotionPlan m = search.search(car(1.2), limits, crowd, kClearance, road, {20.0, 0.0}, kTolerance);
  ASSERT_TRUE(m.found);
  // Holding straight at full speed meets the walker: the sequence does something else.
  bool held_straight = true;
  for (const sim::Command& u : m.commands) held_straight = held_straight && u.speed_mps == limits.max_speed_mps && u.steering_rad == 0.0;
  EXPECT_FALSE(held_straight);
  for (std::size_t k = 1; k < m.path.points.size(); ++k) {
    const Vec2 q = crowd.at(static_cast<int>(k), 0);
    EXPECT_GE(distance(m.path.points[k], q), kClearance.at(k * kDt) - 0.05) << "row " << k;
  }
}

TEST(MotionSearch, FindsNothingInsideAClosingRingOfWalkers) {
  std::vector<Pedestrian> ring;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 12;
    const Vec2 at{3.0 * std::cos(a), 3.0 * std::sin(a)};
    ring.push_back({PedId{i + 1}, at, at * -0.5});
  }
  MotionSearch search;
  const MotionPlan m = search.search(car(0.5), sim::RobotLimits{}, predicted(ring), kClearance, {}, {10.0, 0.0}, kTolerance);
  EXPECT_FALSE(m.found);
}

TEST(MotionSearch, TheSequenceItReturnsKeepsTheClearanceWhenTheCarModelDrivesIt) {
  // Seeded random crowds: the commands returned, each held for its hold and stepped with sim::step
  // from the car's own state, keep the clearance from every prediction at every row, within what
  // rounding the state to the table's grid moves the car (under 0.1 m over the horizon).
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(200);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  MotionSearch search(config_with_holds_of(1.0));
  const sim::RobotLimits limits;
  int found = 0;
  for (int k = 0; k < count; ++k) {
    std::vector<Pedestrian> peds;
    const int n = 3 + static_cast<int>(u(rng) * 12);
    for (int i = 0; i < n; ++i) {
      const Vec2 at{-4.0 + 16.0 * u(rng), -6.0 + 12.0 * u(rng)};
      if (norm(at) < 1.6) continue;
      const double heading = 2.0 * std::numbers::pi * u(rng);
      const double speed = 1.6 * u(rng);
      peds.push_back({PedId{i + 1}, at, {speed * std::cos(heading), speed * std::sin(heading)}});
    }
    sim::CarState robot = car(1.2 * u(rng), 0.5 * (u(rng) - 0.5));
    robot.steering_rad = 0.6 * (2.0 * u(rng) - 1.0);
    const PredictedCrowd crowd = predicted(peds);
    std::ostringstream input;
    input << "seed " << seed << " case " << k << ": robot v " << robot.speed_mps << " heading " << robot.heading_rad
          << " steering " << robot.steering_rad << "; pedestrians";
    for (const Pedestrian& p : peds) input << " (" << p.position.x << ", " << p.position.y << " v " << p.velocity.x << ", " << p.velocity.y << ")";
    SCOPED_TRACE(input.str());
    const MotionPlan m = search.search(robot, limits, crowd, kClearance, {}, {14.0, 0.0}, kTolerance);
    if (!m.found) continue;
    ++found;
    ASSERT_EQ(m.commands.size(), 4u);
    EXPECT_EQ(m.command.speed_mps, m.commands.front().speed_mps);
    sim::CarState s = robot;
    for (int row = 1; row <= kSteps; ++row) {
      s = sim::step(s, m.commands[static_cast<std::size_t>((row - 1) / 10)], limits, kDt);
      if (distance(s.position, {14.0, 0.0}) <= kTolerance) break;
      for (std::size_t i = 0; i < crowd.count; ++i) {
        ASSERT_GE(distance(s.position, crowd.at(row, i)), kClearance.at(row * kDt) - 0.1)
            << "row " << row << ", pedestrian " << i;
      }
      if (static_cast<std::size_t>(row) < m.path.points.size()) {
        EXPECT_LT(distance(s.position, m.path.points[static_cast<std::size_t>(row)]), 0.1) << "the path is the car's, row " << row;
      }
    }
  }
  EXPECT_GT(found, count / 4) << "most of these crowds leave the car a way";
}

TEST(MotionSearch, FollowingAGivenSequenceChecksItAsTheSearchWouldScoreIt) {
  MotionSearch search(config_with_holds_of(1.0));
  const sim::RobotLimits limits;
  const PredictedCrowd none = predicted({});
  const MotionPlan best = search.search(car(1.2), limits, none, kClearance, {}, {10.0, 0.0}, kTolerance);
  ASSERT_TRUE(best.found);
  const MotionPlan again = search.search(car(1.2), limits, none, kClearance, {}, {10.0, 0.0}, kTolerance,
                                         best.command_indices, true);
  ASSERT_TRUE(again.found);
  EXPECT_EQ(again.command_indices, best.command_indices);
  EXPECT_DOUBLE_EQ(again.arrival_s, best.arrival_s);
  // A walker standing on that way: the same sequence is no longer free, though the search finds another.
  const PredictedCrowd blocked = predicted({{PedId{1}, {3.0, 0.0}, {0.0, 0.0}}});
  EXPECT_FALSE(search.search(car(1.2), limits, blocked, kClearance, {}, {10.0, 0.0}, kTolerance, best.command_indices, true).found);
  const MotionPlan around = search.search(car(1.2), limits, blocked, kClearance, {}, {10.0, 0.0}, kTolerance, best.command_indices);
  ASSERT_TRUE(around.found);
  EXPECT_NE(around.command_indices, best.command_indices);
  // Too short a sequence, or one naming commands the grid does not have: nothing to follow.
  const std::vector<std::size_t> short_one{0};
  EXPECT_FALSE(search.search(car(1.2), limits, none, kClearance, {}, {10.0, 0.0}, kTolerance, short_one, true).found);
  const std::vector<std::size_t> unknown(4, 999);
  EXPECT_FALSE(search.search(car(1.2), limits, none, kClearance, {}, {10.0, 0.0}, kTolerance, unknown, true).found);
}

TEST(MotionSearch, RejectsBadInputNamingTheProblem) {
  MotionSearch search;
  const sim::RobotLimits limits;
  const PredictedCrowd none = predicted({});
  const auto message = [&](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  sim::CarState lost = car(1.0);
  lost.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message([&] { search.search(lost, limits, none, kClearance, {}, {5.0, 0.0}, kTolerance); }).find("robot state"),
            std::string::npos);
  EXPECT_NE(message([&] { search.search(car(1.0), limits, none, kClearance, {}, {std::numeric_limits<double>::infinity(), 0.0}, kTolerance); }).find("goal"),
            std::string::npos);
  PredictedCrowd short_crowd;
  sim::predict_crowd(sim::constant_velocity_predictor(), {}, kDt, 10, short_crowd);
  EXPECT_NE(message([&] { search.search(car(1.0), limits, short_crowd, kClearance, {}, {5.0, 0.0}, kTolerance); }).find("before the horizon"),
            std::string::npos);
  MotionSearch odd(config_with_holds_of(0.25));
  EXPECT_NE(message([&] { odd.search(car(1.0), limits, none, kClearance, {}, {5.0, 0.0}, kTolerance); }).find("whole number"),
            std::string::npos);
  const std::vector<Vec2> bad_guide{{0.0, 0.0}, {std::numeric_limits<double>::quiet_NaN(), 1.0}};
  EXPECT_NE(message([&] { search.search(car(1.0), limits, none, kClearance, bad_guide, {5.0, 0.0}, kTolerance); }).find("guide"),
            std::string::npos);
  // A fast car: a coarser table, not a huge one; still a way down an open road.
  sim::RobotLimits fast;
  fast.max_speed_mps = 100.0;
  fast.max_accel_mps2 = 50.0;
  fast.max_brake_mps2 = 50.0;
  MotionSearch quick(config_with_holds_of(1.0));
  EXPECT_TRUE(quick.search(car(10.0), fast, none, kClearance, {}, {500.0, 0.0}, kTolerance).found);
  MotionSearchConfig zero_beam;
  zero_beam.beam_width = 0;
  EXPECT_THROW(MotionSearch{zero_beam}, std::invalid_argument);
  SafeChannelConfig dc;
  dc.motion_hold_s = 0.25;
  EXPECT_NE(message([&] { validate(dc); }).find("motion_hold_s"), std::string::npos);
}

TEST(MotionSearch, DcDrivesTheSearchsFirstCommandAndReportsTheCarsOwnMotion) {
  Observation obs;
  obs.robot.position = {0.0, 0.0};
  obs.robot.speed_mps = 1.0;
  obs.goal = {20.0, 0.0};
  obs.workspace = {{-5.0, -10.0}, {25.0, 10.0}};
  const std::vector<Pedestrian> peds{{PedId{1}, {6.0, -4.0}, {0.0, 1.0}}};
  obs.pedestrians = peds;
  SafeChannelPlanner dc(PlannerConfig{}, SafeChannelConfig{});
  dc.reset(1);
  const Decision d = dc.decide(obs);
  EXPECT_EQ(d.status, DecisionStatus::motion);
  ASSERT_EQ(d.kind, Decision::Kind::command);
  EXPECT_TRUE(d.ok());
  ASSERT_GE(d.path.points.size(), 2u);
  EXPECT_EQ(d.path.points.front(), obs.robot.position);
  EXPECT_DOUBLE_EQ(d.path.times_s.back(), d.path.duration_s);
  EXPECT_FALSE(dc.route().last_result().path.points.empty()) << "the route still guides it";
  // Without the search, the route is pursued as the speed planner times it.
  SafeChannelConfig off;
  off.motion_search = 0;
  SafeChannelPlanner pursued(PlannerConfig{}, off);
  pursued.reset(1);
  EXPECT_NE(pursued.decide(obs).status, DecisionStatus::motion);
}

}  // namespace
}  // namespace dynchan::planners
