// SPDX-License-Identifier: MIT
// Pure pursuit: tracking lines and circles, stopping at the end, degenerate paths.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/sim/pure_pursuit.hpp"
#include "dynchan/sim/robot.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::sim {
namespace {

using testkit::test_count;
using testkit::test_seed;

/// Control period of the closed-loop tests (s).
constexpr double control_dt_s = 0.05;
/// Cross-track error allowed once the robot has settled onto the path (m): the brief's bound.
constexpr double settled_cross_track_m = 0.1;

/// Brute-force distance from p to the polyline (reference for the controller's own projection).
double distance_to_polyline(Vec2 p, const std::vector<Vec2>& pts) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) best = std::min(best, distance_to_segment(p, pts[i], pts[i + 1]));
  return best;
}

/// Points every `spacing` along a polyline through `corners`, time-stamped at `speed`.
TimedPath sampled(const std::vector<Vec2>& corners, double spacing, double speed) {
  TimedPath path;
  double t = 0.0;
  path.points.push_back(corners.front());
  path.times_s.push_back(0.0);
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const double len = distance(corners[i], corners[i + 1]);
    const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int k = 1; k <= n; ++k) {
      path.points.push_back(lerp(corners[i], corners[i + 1], static_cast<double>(k) / n));
      t += len / n / speed;
      path.times_s.push_back(t);
    }
  }
  return path;
}

/// Counter-clockwise arc of `turns` turns of the circle (centre, radius) from angle 0.
TimedPath circle_path(Vec2 centre, double radius, double turns, double speed) {
  TimedPath path;
  const int n = static_cast<int>(std::ceil(turns * 2 * std::numbers::pi * radius / 0.1));
  for (int k = 0; k <= n; ++k) {
    const double a = turns * 2 * std::numbers::pi * k / n;
    path.points.push_back(centre + Vec2{std::cos(a), std::sin(a)} * radius);
    path.times_s.push_back(turns * 2 * std::numbers::pi * radius * k / n / speed);
  }
  return path;
}

struct ClosedLoop {
  CarState final_state;
  PursuitMode final_mode = PursuitMode::no_path;
  std::vector<double> times_s;
  std::vector<CarState> states;
  std::vector<double> progress_m;
};

/// Drives the robot with pure pursuit along a fixed path for duration_s.
ClosedLoop drive(const TimedPath& path, CarState state, double duration_s, bool use_hint,
          const RobotLimits& limits = {}, const PurePursuitConfig& config = {}) {
  ClosedLoop run;
  std::optional<double> hint;
  const int steps = static_cast<int>(std::lround(duration_s / control_dt_s));
  for (int i = 0; i < steps; ++i) {
    const PursuitResult r = pure_pursuit(state, path, limits, config, use_hint ? hint : std::nullopt);
    hint = r.progress_m;
    state = step(state, r.command, limits, control_dt_s);
    run.final_mode = r.mode;
    run.times_s.push_back((i + 1) * control_dt_s);
    run.states.push_back(state);
    run.progress_m.push_back(r.progress_m);
  }
  run.final_state = state;
  return run;
}

class PurePursuitTracking : public ::testing::TestWithParam<bool> {};

TEST_P(PurePursuitTracking, FollowsAStraightLineFromAnOffsetAndStopsAtItsEnd) {
  const bool use_hint = GetParam();
  const TimedPath path = sampled({{0, 0}, {40, 0}}, 0.5, 1.0);
  CarState start;
  start.position = {0.0, 1.5};
  start.heading_rad = 0.3;  // pointing away from the line
  const ClosedLoop run = drive(path, start, 70.0, use_hint);
  double worst = 0.0;
  for (std::size_t i = 0; i < run.states.size(); ++i) {
    if (run.times_s[i] < 15.0) continue;  // settling
    worst = std::max(worst, distance_to_polyline(run.states[i].position, path.points));
  }
  EXPECT_LT(worst, settled_cross_track_m);
  EXPECT_EQ(run.final_mode, PursuitMode::arrived);
  EXPECT_EQ(run.final_state.speed_mps, 0.0);
  EXPECT_LT(distance(run.final_state.position, {40, 0}), 0.15);
}

TEST_P(PurePursuitTracking, FollowsACircleOfRadius5mFromAnOffset) {
  const bool use_hint = GetParam();
  const Vec2 centre{3.0, -2.0};
  const double radius = 5.0;
  // Less than one turn, so that the plain projection is unambiguous.
  const TimedPath path = circle_path(centre, radius, 0.95, 1.0);
  CarState start;
  start.position = centre + Vec2{radius + 1.0, 0.0};  // 1 m outside
  start.heading_rad = std::numbers::pi / 2;
  const ClosedLoop run = drive(path, start, 40.0, use_hint);
  double worst = 0.0;
  for (std::size_t i = 0; i < run.states.size(); ++i) {
    if (run.times_s[i] < 12.0) continue;  // settling
    worst = std::max(worst, std::abs(distance(run.states[i].position, centre) - radius));
  }
  EXPECT_LT(worst, settled_cross_track_m);
  EXPECT_EQ(run.final_state.speed_mps, 0.0);
  EXPECT_LT(distance(run.final_state.position, path.points.back()), 0.15);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutHint, PurePursuitTracking, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "with_hint" : "plain_projection"; });

TEST(PurePursuit, TheHintKeepsProgressMonotoneOnAPathThatOverlapsItself) {
  const Vec2 centre{0.0, 0.0};
  const TimedPath path = circle_path(centre, 5.0, 1.75, 1.0);
  CarState start;
  start.position = {5.0, 0.0};
  start.heading_rad = std::numbers::pi / 2;
  const ClosedLoop run = drive(path, start, 30.0, true);
  for (std::size_t i = 1; i < run.progress_m.size(); ++i) {
    ASSERT_GE(run.progress_m[i], run.progress_m[i - 1] - 1e-9) << "step " << i;
    ASSERT_LT(run.progress_m[i] - run.progress_m[i - 1], 0.5) << "jumped ahead at step " << i;
  }
  EXPECT_GT(run.progress_m.back(), 20.0);
}

TEST(PurePursuit, StopsAtThePathEndWithoutOvershooting) {
  const TimedPath path = sampled({{0, 0}, {6, 0}, {10, 3}}, 0.25, 1.2);
  CarState start;
  const ClosedLoop run = drive(path, start, 30.0, true);
  EXPECT_EQ(run.final_mode, PursuitMode::arrived);
  EXPECT_EQ(run.final_state.speed_mps, 0.0);
  EXPECT_LT(distance(run.final_state.position, {10, 3}), 0.1);
  // Never further along the last segment's direction than 0.1 m past the end.
  const Vec2 dir = normalized(Vec2{10, 3} - Vec2{6, 0});
  for (const CarState& s : run.states) ASSERT_LT(dot(s.position - Vec2{10, 3}, dir), 0.1);
}

TEST(PurePursuit, AnEmptyPathCommandsStop) {
  CarState s;
  s.speed_mps = 1.0;
  const PursuitResult r = pure_pursuit(s, TimedPath{}, RobotLimits{});
  EXPECT_EQ(r.mode, PursuitMode::no_path);
  EXPECT_EQ(r.command.speed_mps, 0.0);
}

TEST(PurePursuit, AOnePointPathIsDrivenToAndStoppedAt) {
  TimedPath path;
  path.points = {{6.0, 2.0}};
  path.times_s = {0.0};
  const ClosedLoop run = drive(path, CarState{}, 30.0, false);
  EXPECT_EQ(run.final_mode, PursuitMode::arrived);
  EXPECT_EQ(run.final_state.speed_mps, 0.0);
  EXPECT_LE(distance(run.final_state.position, {6.0, 2.0}), PurePursuitConfig{}.arrival_tolerance_m + 0.05);
}

TEST(PurePursuit, DuplicateConsecutivePointsChangeNothing) {
  const TimedPath clean = sampled({{0, 0}, {5, 0}, {8, 4}}, 1.0, 1.0);
  TimedPath dup;
  for (std::size_t i = 0; i < clean.points.size(); ++i) {
    const int copies = (i % 3 == 1) ? 3 : 1;
    for (int c = 0; c < copies; ++c) {
      dup.points.push_back(clean.points[i]);
      dup.times_s.push_back(clean.times_s[i]);
    }
  }
  CarState s;
  s.position = {1.3, 0.4};
  s.heading_rad = 0.1;
  s.speed_mps = 0.8;
  const PursuitResult a = pure_pursuit(s, clean, RobotLimits{});
  const PursuitResult b = pure_pursuit(s, dup, RobotLimits{});
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_DOUBLE_EQ(a.command.speed_mps, b.command.speed_mps);
  EXPECT_DOUBLE_EQ(a.command.steering_rad, b.command.steering_rad);
  EXPECT_DOUBLE_EQ(a.progress_m, b.progress_m);
}

TEST(PurePursuit, FollowsThePathTiming) {
  CarState s;
  s.speed_mps = 0.5;
  TimedPath slow = sampled({{0, 0}, {10, 0}}, 0.5, 0.5);
  PursuitResult r = pure_pursuit(s, slow, RobotLimits{});
  EXPECT_NEAR(r.path_speed_mps, 0.5, 1e-12);
  EXPECT_NEAR(r.command.speed_mps, 0.5, 1e-12);
  // Faster than the robot can go: capped by its limit.
  r = pure_pursuit(s, sampled({{0, 0}, {10, 0}}, 0.5, 3.0), RobotLimits{});
  EXPECT_NEAR(r.command.speed_mps, 1.2, 1e-12);
  // Untimed, or all stamps equal: the speed limit.
  TimedPath untimed = slow;
  untimed.times_s.clear();
  EXPECT_NEAR(pure_pursuit(s, untimed, RobotLimits{}).command.speed_mps, 1.2, 1e-12);
  TimedPath flat = slow;
  for (double& t : flat.times_s) t = 0.0;
  EXPECT_NEAR(pure_pursuit(s, flat, RobotLimits{}).command.speed_mps, 1.2, 1e-12);
  // A wait at the start holds the robot.
  TimedPath wait = slow;
  wait.points.insert(wait.points.begin(), wait.points.front());
  for (double& t : wait.times_s) t += 2.0;
  wait.times_s.insert(wait.times_s.begin(), 0.0);
  EXPECT_EQ(pure_pursuit(s, wait, RobotLimits{}).command.speed_mps, 0.0);
}

TEST(PurePursuit, SlowsDownForLargeAlpha) {
  const TimedPath path = sampled({{0, 0}, {10, 0}}, 0.5, 1.2);
  CarState s;
  s.speed_mps = 1.0;
  const double straight = pure_pursuit(s, path, RobotLimits{}).command.speed_mps;
  s.heading_rad = 1.0;
  const PursuitResult turned = pure_pursuit(s, path, RobotLimits{});
  EXPECT_EQ(turned.mode, PursuitMode::track);
  EXPECT_LT(turned.command.speed_mps, straight);
  EXPECT_GT(turned.command.speed_mps, 0.0);
  EXPECT_LT(turned.command.steering_rad, 0.0);  // turn right, back towards the path
}

TEST(PurePursuit, TheHeadingErrorSlowdownDrivesATightCircleAtThePathSpeed) {
  // A circle of the car's full-lock radius, time-stamped at the speed limit, tracked from on it.
  const RobotLimits limits;
  const double radius = limits.wheelbase_m / std::tan(limits.max_steering_rad);
  const Vec2 centre{0.0, 0.0};
  const TimedPath path = circle_path(centre, radius, 0.9, limits.max_speed_mps);
  CarState start;
  start.position = {radius, 0.0};
  start.heading_rad = std::numbers::pi / 2;
  start.speed_mps = limits.max_speed_mps;
  start.steering_rad = limits.max_steering_rad;
  PurePursuitConfig goal_angle;
  PurePursuitConfig heading_error;
  heading_error.slow_for_goal_angle = false;
  // The speed after 3 s on the circle, well before either run slows for the end.
  const auto settled_speed = [&](const PurePursuitConfig& config, double& worst_off) {
    const ClosedLoop run = drive(path, start, 3.0, true, limits, config);
    worst_off = 0.0;
    for (const CarState& s : run.states) worst_off = std::max(worst_off, std::abs(distance(s.position, centre) - radius));
    return run.final_state.speed_mps;
  };
  double off_goal_angle = 0.0;
  double off_heading_error = 0.0;
  const double v_goal_angle = settled_speed(goal_angle, off_goal_angle);
  const double v_heading_error = settled_speed(heading_error, off_heading_error);
  EXPECT_LT(v_goal_angle, 0.9 * limits.max_speed_mps) << "the angle to the goal point slows a tight arc";
  EXPECT_GT(v_heading_error, 0.97 * limits.max_speed_mps) << "an arc tracked exactly is driven at its speed";
  EXPECT_LT(off_heading_error, settled_cross_track_m);
  EXPECT_LT(off_goal_angle, settled_cross_track_m);
  // A car pointing away from its path still slows down.
  const TimedPath line = sampled({{0, 0}, {10, 0}}, 0.5, 1.2);
  CarState away;
  away.speed_mps = 1.0;
  away.heading_rad = 1.0;
  const PursuitResult r = pure_pursuit(away, line, limits, heading_error);
  EXPECT_NEAR(r.heading_error_rad, -1.0, 1e-9);
  EXPECT_NEAR(r.command.speed_mps, 1.2 * std::cos(1.0), 1e-9);
}

TEST(PurePursuit, AGoalBehindTheRobotMeansFullSteeringAndCreeping) {
  const TimedPath path = sampled({{-5, 0.5}, {-10, 0.5}}, 0.5, 1.0);
  CarState s;
  s.speed_mps = 1.0;
  const PurePursuitConfig config;
  const PursuitResult r = pure_pursuit(s, path, RobotLimits{}, config);
  EXPECT_EQ(r.mode, PursuitMode::behind);
  EXPECT_DOUBLE_EQ(r.command.steering_rad, RobotLimits{}.max_steering_rad);  // the goal is to the left
  EXPECT_DOUBLE_EQ(r.command.speed_mps, config.creep_speed_mps);
  // And the robot eventually comes round and reaches the end.
  const ClosedLoop run = drive(path, s, 60.0, false);
  EXPECT_EQ(run.final_mode, PursuitMode::arrived);
  EXPECT_LT(distance(run.final_state.position, {-10, 0.5}), 0.15);
}

TEST(PurePursuit, ARobotFarOffThePathComesBackToIt) {
  const TimedPath path = sampled({{0, 0}, {60, 0}}, 0.5, 1.0);
  CarState s;
  s.position = {5.0, 20.0};
  const ClosedLoop run = drive(path, s, 45.0, false);
  EXPECT_LT(distance_to_polyline(run.final_state.position, path.points), settled_cross_track_m);
}

TEST(PurePursuit, InvalidInputIsRejected) {
  const RobotLimits limits;
  const CarState s;
  TimedPath path = sampled({{0, 0}, {3, 0}}, 1.0, 1.0);
  TimedPath bad = path;
  bad.times_s.pop_back();
  EXPECT_THROW((void)pure_pursuit(s, bad, limits), std::invalid_argument);
  bad = path;
  std::swap(bad.times_s[1], bad.times_s[2]);
  EXPECT_THROW((void)pure_pursuit(s, bad, limits), std::invalid_argument);
  bad = path;
  bad.points[1].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)pure_pursuit(s, bad, limits), std::invalid_argument);
  CarState bad_state;
  bad_state.heading_rad = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)pure_pursuit(bad_state, path, limits), std::invalid_argument);
  PurePursuitConfig config;
  config.max_lookahead_m = 0.5;  // below min_lookahead_m
  try {
    (void)pure_pursuit(s, path, limits, config);
    ADD_FAILURE() << "accepted max_lookahead_m < min_lookahead_m";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_lookahead_m"), std::string::npos) << e.what();
  }
}

TEST(PurePursuit, RandomPathsAndStatesGiveFiniteCommandsWithinTheLimits) {
  std::mt19937_64 rng(test_seed() + 1);
  const auto u = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  const RobotLimits limits;
  const int count = test_count(3000);
  for (int i = 0; i < count; ++i) {
    TimedPath path;
    const int n = static_cast<int>(rng() % 8);
    double t = u(-1.0, 1.0);
    for (int k = 0; k < n; ++k) {
      // Some duplicates and some coarse points; times non-decreasing, sometimes flat.
      if (k > 0 && rng() % 4 == 0) path.points.push_back(path.points.back());
      else path.points.push_back({u(-20, 20), u(-20, 20)});
      if (rng() % 3 != 0) t += u(0.0, 5.0);
      path.times_s.push_back(t);
    }
    if (rng() % 5 == 0) path.times_s.clear();
    CarState s;
    s.position = {u(-30, 30), u(-30, 30)};
    s.heading_rad = u(-4, 4);
    s.speed_mps = u(0, limits.max_speed_mps);
    s.steering_rad = u(-limits.max_steering_rad, limits.max_steering_rad);
    const std::optional<double> hint = (rng() % 2) ? std::optional<double>(u(-5, 60)) : std::nullopt;
    std::ostringstream input;
    input.precision(17);
    input << "seed=" << test_seed() + 1 << " i=" << i << " state=(" << s.position.x << ", " << s.position.y << ", "
          << s.heading_rad << ", " << s.speed_mps << ", " << s.steering_rad << ") path=";
    for (std::size_t k = 0; k < path.points.size(); ++k) {
      input << "(" << path.points[k].x << ", " << path.points[k].y;
      if (!path.times_s.empty()) input << " @" << path.times_s[k];
      input << ") ";
    }
    SCOPED_TRACE(input.str());
    const PursuitResult r = pure_pursuit(s, path, limits, {}, hint);
    ASSERT_TRUE(std::isfinite(r.command.speed_mps) && std::isfinite(r.command.steering_rad));
    ASSERT_GE(r.command.speed_mps, 0.0);
    ASSERT_LE(r.command.speed_mps, limits.max_speed_mps);
    ASSERT_LE(std::abs(r.command.steering_rad), limits.max_steering_rad);
    ASSERT_TRUE(is_finite(r.goal_point) && is_finite(r.projection));
    if (path.points.size() >= 2) {
      // Without a hint the projection is the nearest point: compare with brute force.
      const PursuitResult plain = pure_pursuit(s, path, limits);
      ASSERT_NEAR(plain.cross_track_m, distance_to_polyline(s.position, path.points), 1e-9);
    }
    ASSERT_EQ(path.points.empty(), r.mode == PursuitMode::no_path);
  }
}

}  // namespace
}  // namespace dynchan::sim
