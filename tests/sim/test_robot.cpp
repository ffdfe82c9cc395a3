// SPDX-License-Identifier: MIT
// The car-like robot model: limits, exact integration, robustness to any command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/sim/robot.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::sim {
namespace {

using testkit::test_count;
using testkit::test_seed;

constexpr double eps = 1e-9;

std::string describe(const CarState& s) {
  std::ostringstream o;
  o.precision(17);
  o << "{pos=(" << s.position.x << ", " << s.position.y << "), heading=" << s.heading_rad
    << ", speed=" << s.speed_mps << ", steering=" << s.steering_rad << "}";
  return o.str();
}

TEST(RobotLimits, DefaultsAreValidAndMatchThePaper) {
  const RobotLimits limits;
  EXPECT_NO_THROW(validate(limits));
  EXPECT_DOUBLE_EQ(limits.wheelbase_m, 1.0);
  EXPECT_DOUBLE_EQ(limits.max_speed_mps, 1.2);
}

TEST(RobotLimits, InvalidFieldsAreRejectedByName) {
  const auto expect_rejected = [](RobotLimits limits, const std::string& field) {
    try {
      validate(limits);
      ADD_FAILURE() << field << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()}) {
    RobotLimits l;
    l.wheelbase_m = bad;
    expect_rejected(l, "wheelbase_m");
    l = {};
    l.max_speed_mps = bad;
    expect_rejected(l, "max_speed_mps");
    l = {};
    l.max_accel_mps2 = bad;
    expect_rejected(l, "max_accel_mps2");
    l = {};
    l.max_brake_mps2 = bad;
    expect_rejected(l, "max_brake_mps2");
    l = {};
    l.max_steering_rad = bad;
    expect_rejected(l, "max_steering_rad");
    l = {};
    l.max_steering_rate_radps = bad;
    expect_rejected(l, "max_steering_rate_radps");
  }
  RobotLimits l;
  l.max_steering_rad = std::numbers::pi / 2;
  expect_rejected(l, "max_steering_rad");
}

TEST(RobotStep, ConstantSteeringDrivesACircleOfRadiusWheelbaseOverTanSteer) {
  const RobotLimits limits;
  for (double steer : {0.05, 0.3, -0.45, 0.6}) {
    const double radius = limits.wheelbase_m / std::tan(std::abs(steer));
    EXPECT_DOUBLE_EQ(turning_radius(steer, limits), radius);
    CarState s;
    s.position = {2.0, -1.0};
    s.heading_rad = 0.7;
    s.speed_mps = 1.0;
    s.steering_rad = steer;
    // Centre: a radius to the left (steer > 0) or right of the heading.
    const Vec2 left{-std::sin(s.heading_rad), std::cos(s.heading_rad)};
    const Vec2 centre = s.position + left * (steer > 0 ? radius : -radius);
    for (int i = 0; i < 200; ++i) {
      s = step(s, {1.0, steer}, limits, 0.1);
      ASSERT_NEAR(distance(s.position, centre), radius, 1e-9 * radius) << "steer " << steer << " step " << i;
    }
    // Heading turned by distance / radius: 20 m at 1 m/s.
    const double turned = std::remainder(s.heading_rad - 0.7, 2 * std::numbers::pi);
    const double expected = std::remainder((steer > 0 ? 1 : -1) * 20.0 / radius, 2 * std::numbers::pi);
    EXPECT_NEAR(std::remainder(turned - expected, 2 * std::numbers::pi), 0.0, 1e-9) << "steer " << steer;
  }
}

TEST(RobotStep, OneLongStepEqualsManyShortOnes) {
  const RobotLimits limits;
  CarState a;
  a.heading_rad = 0.2;
  a.speed_mps = 0.3;
  a.steering_rad = -0.2;
  CarState b = a;
  const Command cmd{1.1, 0.5};  // speed ramp and steering ramp
  a = step(a, cmd, limits, 2.0);
  for (int i = 0; i < 2000; ++i) b = step(b, cmd, limits, 0.001);
  EXPECT_NEAR(a.position.x, b.position.x, 1e-5);
  EXPECT_NEAR(a.position.y, b.position.y, 1e-5);
  EXPECT_NEAR(a.heading_rad, b.heading_rad, 1e-5);
  EXPECT_NEAR(a.speed_mps, b.speed_mps, 1e-12);
  EXPECT_NEAR(a.steering_rad, b.steering_rad, 1e-12);
}

TEST(RobotStep, AccelerationAndBrakingAreLimited) {
  const RobotLimits limits;
  CarState s;
  s = step(s, {100.0, 0.0}, limits, 0.5);
  EXPECT_NEAR(s.speed_mps, 0.5, eps);
  EXPECT_NEAR(s.position.x, 0.5 * 1.0 * 0.25, eps);  // distance of a ramp from rest
  s = step(s, {100.0, 0.0}, limits, 5.0);
  EXPECT_NEAR(s.speed_mps, 1.2, eps);  // speed limit
  s = step(s, {0.0, 0.0}, limits, 0.3);
  EXPECT_NEAR(s.speed_mps, 1.2 - 2.0 * 0.3, eps);
  const double x_before = s.position.x;
  s = step(s, {0.0, 0.0}, limits, 10.0);
  EXPECT_EQ(s.speed_mps, 0.0);
  EXPECT_NEAR(s.position.x - x_before, 0.6 * 0.6 / (2 * 2.0), eps);  // braking distance v^2 / 2b
}

TEST(RobotStep, ReverseIsNotAllowed) {
  const RobotLimits limits;
  CarState s;
  s.heading_rad = 1.0;
  s.speed_mps = 0.4;
  const Vec2 start = s.position;
  for (int i = 0; i < 50; ++i) s = step(s, {-5.0, 0.0}, limits, 0.1);
  EXPECT_EQ(s.speed_mps, 0.0);
  // Moved forward only: along the heading.
  EXPECT_GT(dot(s.position - start, Vec2{std::cos(1.0), std::sin(1.0)}), 0.0);
}

TEST(RobotStep, SteeringAngleAndRateAreLimited) {
  const RobotLimits limits;
  CarState s;
  s = step(s, {0.0, 5.0}, limits, 0.2);
  EXPECT_NEAR(s.steering_rad, 0.3, eps);
  s = step(s, {0.0, 5.0}, limits, 1.0);
  EXPECT_NEAR(s.steering_rad, 0.6, eps);
  s = step(s, {0.0, -std::numeric_limits<double>::infinity()}, limits, 0.4);
  EXPECT_NEAR(s.steering_rad, 0.0, eps);
  s = step(s, {0.0, -0.1}, limits, 1.0);
  EXPECT_NEAR(s.steering_rad, -0.1, eps);
}

TEST(RobotStep, NanCommandsAndBadInputsAreRejected) {
  const RobotLimits limits;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const CarState s;
  EXPECT_THROW((void)step(s, {nan, 0.0}, limits, 0.1), std::invalid_argument);
  EXPECT_THROW((void)step(s, {0.0, nan}, limits, 0.1), std::invalid_argument);
  EXPECT_THROW((void)step(s, {0.0, 0.0}, limits, -0.1), std::invalid_argument);
  EXPECT_THROW((void)step(s, {0.0, 0.0}, limits, nan), std::invalid_argument);
  EXPECT_THROW((void)step(s, {0.0, 0.0}, limits, 2 * max_step_s), std::invalid_argument);
  CarState bad = s;
  bad.speed_mps = 2.0;
  EXPECT_THROW((void)step(bad, {0.0, 0.0}, limits, 0.1), std::invalid_argument);
  bad = s;
  bad.steering_rad = -0.7;
  EXPECT_THROW((void)step(bad, {0.0, 0.0}, limits, 0.1), std::invalid_argument);
  bad = s;
  bad.position.x = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)step(bad, {0.0, 0.0}, limits, 0.1), std::invalid_argument);
  RobotLimits bad_limits;
  bad_limits.max_brake_mps2 = 0.0;
  EXPECT_THROW((void)step(s, {0.0, 0.0}, bad_limits, 0.1), std::invalid_argument);
  EXPECT_EQ(step(s, {1.0, 0.3}, limits, 0.0).position, s.position);
}

TEST(RobotStep, TheHeadingIsWrappedExactlyAsStdRemainderWrapsIt) {
  // A step of zero length returns the state's heading wrapped: bit for bit std::remainder's, also
  // at +-pi, at signed zeros and far outside [-pi, pi].
  std::mt19937_64 rng(test_seed());
  const auto u = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  const double pi = std::numbers::pi;
  std::vector<double> headings{0.0, -0.0, pi, -pi, std::nextafter(pi, 4.0), std::nextafter(-pi, -4.0), 2 * pi, 3 * pi,
                               -3 * pi, 1e300, -1e-300};
  for (int i = 0; i < test_count(20000); ++i) headings.push_back(i % 2 == 0 ? u(-4.0, 4.0) : u(-1e4, 1e4));
  const RobotLimits limits;
  for (const double h : headings) {
    CarState s;
    s.heading_rad = h;
    const double wrapped = step(s, {1.0, 0.3}, limits, 0.0).heading_rad;
    const double want = std::remainder(h, 2.0 * pi);
    EXPECT_EQ(std::signbit(wrapped), std::signbit(want)) << std::hexfloat << h;
    EXPECT_EQ(wrapped, want) << std::hexfloat << h;
  }
}

TEST(RobotStep, ACarAtRestTurningItsWheelsKeepsItsPoseBitForBit) {
  // Braking at rest while the steering angle ramps: no motion at all.
  const RobotLimits limits;
  for (const Vec2 position : {Vec2{3.5, -2.25}, Vec2{0.0, 1.0}, Vec2{-0.0, -0.0}}) {
    for (const double heading : {0.7, 0.0, -0.0, -std::numbers::pi}) {
      CarState s;
      s.position = position;
      s.heading_rad = heading;
      s.steering_rad = -0.5;
      const CarState next = step(s, {0.0, 0.6}, limits, 0.3);
      SCOPED_TRACE(describe(s) + " -> " + describe(next));
      EXPECT_EQ(next.speed_mps, 0.0);
      EXPECT_NEAR(next.steering_rad, -0.5 + limits.max_steering_rate_radps * 0.3, 1e-12);
      EXPECT_EQ(next.position, position);
      EXPECT_EQ(next.heading_rad, heading);
    }
  }
}

TEST(RobotStep, RandomCommandsKeepTheStateFiniteAndWithinEveryLimit) {
  std::mt19937_64 rng(test_seed());
  const auto u = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  const double inf = std::numeric_limits<double>::infinity();
  const double specials[] = {1e300, -1e300, inf, -inf, 0.0, -0.0, 1e-300};
  const int count = test_count(20000);
  RobotLimits limits;
  CarState s;
  for (int i = 0; i < count; ++i) {
    if (i % 500 == 0) {  // new limits and a new random state now and then
      limits.wheelbase_m = u(0.2, 5.0);
      limits.max_speed_mps = u(0.1, 3.0);
      limits.max_accel_mps2 = u(0.1, 5.0);
      limits.max_brake_mps2 = u(0.1, 8.0);
      limits.max_steering_rad = u(0.05, 1.5);
      limits.max_steering_rate_radps = u(0.05, 5.0);
      s.position = {u(-1e6, 1e6), u(-1e6, 1e6)};
      s.heading_rad = u(-1e3, 1e3);
      s.speed_mps = u(0.0, limits.max_speed_mps);
      s.steering_rad = u(-limits.max_steering_rad, limits.max_steering_rad);
    }
    Command cmd{u(-5.0, 5.0), u(-2.0, 2.0)};
    const auto pick = rng() % 8;
    if (pick == 0) cmd.speed_mps = specials[rng() % 7];
    if (pick == 1) cmd.steering_rad = specials[rng() % 7];
    const double dt = (rng() % 20 == 0) ? u(0.0, 100.0) : u(0.0, 0.5);
    const CarState before = s;
    std::ostringstream input;
    input.precision(17);
    input << "seed=" << test_seed() << " i=" << i << " state=" << describe(before) << " cmd={" << cmd.speed_mps
          << ", " << cmd.steering_rad << "} dt=" << dt << " limits={L=" << limits.wheelbase_m
          << ", v=" << limits.max_speed_mps << ", a=" << limits.max_accel_mps2 << ", b=" << limits.max_brake_mps2
          << ", d=" << limits.max_steering_rad << ", r=" << limits.max_steering_rate_radps << "}";
    SCOPED_TRACE(input.str());
    if (rng() % 50 == 0) {  // NaN commands are rejected, and the state is left alone
      cmd.speed_mps = std::numeric_limits<double>::quiet_NaN();
      ASSERT_THROW((void)step(s, cmd, limits, dt), std::invalid_argument);
      continue;
    }
    s = step(s, cmd, limits, dt);
    ASSERT_TRUE(is_finite(s.position) && std::isfinite(s.heading_rad)) << describe(s);
    ASSERT_GE(s.speed_mps, 0.0);
    ASSERT_LE(s.speed_mps, limits.max_speed_mps);
    ASSERT_LE(std::abs(s.steering_rad), limits.max_steering_rad);
    ASSERT_LE(std::abs(s.heading_rad), std::numbers::pi);
    ASSERT_LE(s.speed_mps - before.speed_mps, limits.max_accel_mps2 * dt + eps);
    ASSERT_LE(before.speed_mps - s.speed_mps, limits.max_brake_mps2 * dt + eps);
    ASSERT_LE(std::abs(s.steering_rad - before.steering_rad), limits.max_steering_rate_radps * dt + eps);
    ASSERT_LE(distance(s.position, before.position), limits.max_speed_mps * dt * (1 + 1e-12) + 1e-6) << describe(s);
  }
}

}  // namespace
}  // namespace dynchan::sim
