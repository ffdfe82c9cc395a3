// SPDX-License-Identifier: MIT
// The simulated car-like robot: a kinematic bicycle referenced at the rear axle, with speed,
// acceleration, braking, steering-angle and steering-rate limits.
#pragma once

#include "dynchan/geometry.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::sim {

/// Physical limits of the car-like robot. Validated by validate(); every field must be finite.
struct RobotLimits {
  double wheelbase_m = 1.0;              ///< Rear to front axle (m); 1 m as in the paper. [Limit: > 0]
  double max_speed_mps = 1.2;            ///< Speed limit (m/s); the paper's 1.2 m/s. No reverse. [Limit: > 0]
  double max_accel_mps2 = 1.0;           ///< Largest speed increase rate (m/s^2). [Limit: > 0]
  double max_brake_mps2 = 2.0;           ///< Largest speed decrease rate (m/s^2). [Limit: > 0]
  double max_steering_rad = 0.6;         ///< Largest |steering angle| (rad). [Limit: 0 < x < pi/2]
  double max_steering_rate_radps = 1.5;  ///< Largest |steering angle rate| (rad/s). [Limit: > 0]
};

/// Throws std::invalid_argument naming the first field of `limits` out of its range.
void validate(const RobotLimits& limits);

/// Full state of the car: pose of the rear-axle centre, forward speed and steering angle.
struct CarState {
  Vec2 position;               ///< Rear-axle centre (m).
  double heading_rad = 0.0;    ///< Heading, counter-clockwise from +x (rad).
  double speed_mps = 0.0;      ///< Forward speed (m/s). [Limit: 0 <= x <= max_speed_mps]
  double steering_rad = 0.0;   ///< Front-wheel steering angle, > 0 turns left (rad). [Limit: |x| <= max_steering_rad]
};

/// A *desired* speed and steering angle; step() moves towards it within the limits.
/// Any finite or infinite value is accepted (it is clamped); NaN is rejected by step().
struct Command {
  double speed_mps = 0.0;     ///< Desired forward speed (m/s); clamped to [0, max_speed_mps].
  double steering_rad = 0.0;  ///< Desired steering angle (rad); clamped to [-max, max].
};

/// Longest time step step() accepts (s); longer steps are treated as misuse.
inline constexpr double max_step_s = 1.0e4;

/// Advances `state` by dt_s under `command`.
///
/// The desired speed is clamped to [0, max_speed_mps] and approached at max_accel_mps2 (speeding
/// up) or max_brake_mps2 (slowing down); the desired steering angle is clamped to
/// [-max_steering_rad, max_steering_rad] and approached at max_steering_rate_radps. Speed and
/// steering are therefore piecewise linear in time and are returned exactly. Motion follows
///   x' = v cos(theta), y' = v sin(theta), theta' = v tan(delta) / wheelbase,
/// integrated exactly once the steering angle is constant (arcs with the exact distance of the
/// speed ramp) and with fine midpoint sub-steps (<= 5 ms) while the steering angle changes.
/// The returned heading is wrapped to [-pi, pi].
///
/// Throws std::invalid_argument when: limits are invalid; the state is not finite or violates
/// the limits (speed outside [0, max] or |steering| > max, beyond 1e-9 of rounding, which is
/// clamped); a command field is NaN (NaN is rejected, never treated as stop); dt_s is not in
/// [0, max_step_s]. dt_s = 0 returns the state (clamped) unchanged.
CarState step(const CarState& state, const Command& command, const RobotLimits& limits, double dt_s);

/// Radius of the circle driven by the rear axle at constant steering angle: wheelbase / |tan(delta)|
/// (m); +infinity for delta = 0.
double turning_radius(double steering_rad, const RobotLimits& limits);

/// The longest distance the car can drive in t_s from speed v0_mps (clamped to [0, max]): speeding
/// up at full acceleration to full speed, then holding it (m). Every motion from that state stays
/// within this distance of where it starts.
double farthest_travel_m(double v0_mps, const RobotLimits& limits, double t_s);

/// The planner's view of the car (position, heading, speed).
RobotState to_robot_state(const CarState& state);

/// The velocity of the car's rear-axle centre: speed along the heading (m/s).
Vec2 car_velocity(const CarState& state);

}  // namespace dynchan::sim
