// SPDX-License-Identifier: MIT
// Velocity tracking: the holonomic planners (ORCA, social force) output a velocity; the car
// follows it with this law.
#pragma once

#include <optional>
#include <span>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::planners {

/// Parameters of track_velocity().
struct VelocityTrackingConfig {
  /// Proportional steering gain: steering = clamp(gain * heading error, +-max_steering) (rad/rad). [Limit: > 0]
  double steering_gain = 1.0;
  /// Speed while the desired velocity points behind the car (|heading error| > pi/2): a car cannot
  /// turn in place, so it steers fully towards it and creeps forward (m/s). [Limit: >= 0]
  double creep_speed_mps = 0.2;

  /// The fields by name, with unit and range.
  static std::span<const ConfigField<VelocityTrackingConfig>> fields();
};

/// Throws std::invalid_argument naming the first field out of range.
void validate(const VelocityTrackingConfig& config);

/// Desired speeds below this are "stand still" (m/s).
inline constexpr double stand_still_mps = 1e-6;

/// The car's command that follows the desired velocity `desired` (m/s, world frame):
///   e        = desired heading - current heading, wrapped to [-pi, pi]
///   steering = clamp(steering_gain * e, -max_steering_rad, max_steering_rad)
///   speed    = min(|desired|, max_speed_mps) * cos(e)                      when |e| <= pi/2
///   speed    = min(|desired|, max_speed_mps, creep_speed_mps), full lock   when |e| >  pi/2
/// so the car slows in proportion to its heading error. A desired speed below stand_still_mps
/// commands speed 0 and keeps the current steering angle. Throws std::invalid_argument for a
/// non-finite desired velocity or state, or invalid limits/config.
sim::Command track_velocity(const sim::CarState& state, Vec2 desired, const sim::RobotLimits& limits,
                       const VelocityTrackingConfig& config);

/// Earliest time t >= 0 at which |p - v t| < radius (p: position of the other relative to the
/// robot, v: velocity of the robot relative to the other); 0 when already closer than radius;
/// std::nullopt when never. This is the velocity-obstacle test: v is in VO(p, radius) iff a value
/// is returned.
std::optional<double> time_to_collision(Vec2 p, Vec2 v, double radius);

}  // namespace dynchan::planners
