// SPDX-License-Identifier: MIT
// Following a desired velocity with the car, and the velocity-obstacle time to collision.
#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dynchan/planners/velocity_tracking.hpp"

namespace dynchan::planners {

std::span<const ConfigField<VelocityTrackingConfig>> VelocityTrackingConfig::fields() {
  using C = VelocityTrackingConfig;
  constexpr double kAnyFinite = std::numeric_limits<double>::max();
  static const std::array<ConfigField<C>, 2> f{{
      {"steering_gain", &C::steering_gain, "rad/rad", 0.0, true, kAnyFinite, "proportional steering gain"},
      {"creep_speed_mps", &C::creep_speed_mps, "m/s", 0.0, false, kAnyFinite,
       "speed while the desired velocity points behind the car"},
  }};
  return f;
}

void validate(const VelocityTrackingConfig& c) { validate_fields(c, "VelocityTrackingConfig"); }

sim::Command track_velocity(const sim::CarState& state, Vec2 desired, const sim::RobotLimits& limits,
                       const VelocityTrackingConfig& config) {
  validate(limits);
  validate(config);
  if (!is_finite(desired)) throw std::invalid_argument("track_velocity: the desired velocity must be finite");
  if (!std::isfinite(state.heading_rad) || !std::isfinite(state.steering_rad)) {
    throw std::invalid_argument("track_velocity: the car state must be finite");
  }
  const double speed = std::min(norm(desired), limits.max_speed_mps);
  if (speed < stand_still_mps) return {0.0, state.steering_rad};
  const double error =
      std::remainder(std::atan2(desired.y, desired.x) - state.heading_rad, 2.0 * std::numbers::pi);
  const double lock = limits.max_steering_rad;
  if (std::abs(error) > 0.5 * std::numbers::pi) {
    // Behind the car: full lock towards it, creeping forward.
    return {std::min(speed, config.creep_speed_mps), error >= 0.0 ? lock : -lock};
  }
  return {speed * std::cos(error), std::clamp(config.steering_gain * error, -lock, lock)};
}

std::optional<double> time_to_collision(Vec2 p, Vec2 v, double radius) {
  const double c = norm_sq(p) - radius * radius;
  if (c < 0.0) return 0.0;
  const double a = norm_sq(v);
  const double b = dot(p, v);  // |p - v t|^2 = a t^2 - 2 b t + |p|^2
  if (a <= 0.0 || b <= 0.0) return std::nullopt;  // not closing in
  const double disc = b * b - a * c;
  if (disc <= 0.0) return std::nullopt;  // passes at radius or farther
  // Smaller root, written to avoid cancellation: t = c / (b + sqrt(disc)).
  return c / (b + std::sqrt(disc));
}

}  // namespace dynchan::planners
