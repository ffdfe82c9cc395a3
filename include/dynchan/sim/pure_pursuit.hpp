// SPDX-License-Identifier: MIT
// Pure-pursuit path tracking (Coulter 1992) of a time-stamped polyline, for the car-like robot.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "dynchan/geometry.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::sim {

/// Parameters of the pure-pursuit controller. Validated by validate(); every field must be finite.
struct PurePursuitConfig {
  /// Look-ahead gain k_ld: L_d = clamp(k_ld * speed + L_min, L_min, L_max) (s). [Limit: >= 0]
  double lookahead_gain_s = 1.0;
  /// Shortest look-ahead distance L_min (m); about one wheelbase. [Limit: > 0]
  double min_lookahead_m = 1.0;
  /// Longest look-ahead distance L_max (m). [Limit: >= min_lookahead_m]
  double max_lookahead_m = 3.0;
  /// Speed while the goal point lies behind the robot (|alpha| > pi/2): a car cannot turn in
  /// place, so it steers fully and creeps forward at this speed (m/s). [Limit: > 0]
  double creep_speed_mps = 0.2;
  /// Fraction of the braking limit used to plan the stop at the path end, leaving margin for the
  /// lag of one control cycle (dimensionless). [Limit: 0 < x <= 1]
  double stop_brake_fraction = 0.8;
  /// The robot has arrived (speed command 0) when the path left ahead of its projection, or for a
  /// one-point path its distance to the point, is at most this (m). [Limit: > 0]
  double arrival_tolerance_m = 0.05;
  /// With a previous projection, the new one is searched on [previous, previous + window] (m).
  /// [Limit: > 0]
  double search_window_m = 5.0;
  /// What the turn slowdown measures: the angle alpha from the heading to the goal point (true),
  /// which slows the car on an arc it tracks exactly (on a full-lock circle to about 0.94 m/s with
  /// the defaults, tests/sim/test_pure_pursuit.cpp); or the heading error, the angle from the heading to the path's direction at the
  /// projection (false), which leaves a curve the car can drive at the path's own speed and still
  /// slows a car that points away from its path. [Limit: true or false]
  bool slow_for_goal_angle = true;
};

/// Throws std::invalid_argument naming the first field of `config` out of its range.
void validate(const PurePursuitConfig& config);

/// What the controller did this cycle.
enum class PursuitMode {
  no_path,   ///< The path was empty: command stop.
  track,     ///< Normal pure pursuit.
  behind,    ///< Goal point behind the robot: full steering, creep speed.
  arrived,   ///< At the path end: command stop.
};

/// "no_path", "track", "behind" or "arrived".
std::string_view to_string(PursuitMode mode);

/// The controller's output and the quantities behind it (for logging and tests).
struct PursuitResult {
  Command command;               ///< Desired speed and steering for RobotLimits-aware step().
  PursuitMode mode = PursuitMode::no_path;
  double progress_m = 0.0;       ///< Arc length of the robot's projection onto the path (m); pass back as hint.
  Vec2 projection;               ///< Closest point of the path to the robot (m).
  double cross_track_m = 0.0;    ///< Distance from the robot to the path (m).
  Vec2 goal_point;               ///< The pursued point (m).
  double lookahead_m = 0.0;      ///< L_d used this cycle (m).
  double alpha_rad = 0.0;        ///< Angle from the heading to the goal point, in [-pi, pi] (rad).
  double remaining_m = 0.0;      ///< Path length left after the projection (m).
  double path_speed_mps = 0.0;   ///< Speed implied by the path's time stamps at the projection (m/s).
  Vec2 path_direction;           ///< The path's segment at the projection, as a vector (zero for a one-point path).
  double heading_error_rad = 0.0;  ///< Angle from the heading to the path's direction at the projection, in [-pi, pi] (rad).
};

/// One pure-pursuit control cycle.
///
/// `points` is the path; `times_s` its time stamps (seconds from now, non-decreasing), or empty
/// for an untimed path (then the path speed is max_speed_mps). Consecutive duplicate points are
/// merged. The robot is projected onto the path (nearest point; with `previous_progress_m`, the
/// nearest point on [previous, previous + search_window_m] so that it never jumps backwards; the
/// hint only makes sense for the same path). The goal point lies L_d further along the path
/// (the path end when less is left), and
///   steering = atan(2 * wheelbase * sin(alpha) / l),
/// where l = max(|goal point - robot|, L_min) is the chord to the goal point (equal to L_d on a
/// straight path; using the chord makes a circle of any radius a fixed point of the controller).
/// Speed: v = min(path speed, max_speed_mps), slowed for a large turn angle a to
/// max(v * cos(a), min(v, creep_speed_mps)), where a is alpha (config.slow_for_goal_angle) or the
/// heading error to the path's direction at the projection (0 for a one-point path), and capped by
/// sqrt(2 * stop_brake_fraction * max_brake_mps2 * remaining) so that the robot stops at the
/// path end. Goal point behind (|alpha| > pi/2): steering +-max_steering_rad towards it (left when
/// exactly behind) and speed min(creep_speed_mps, v, stop cap). At the end (remaining <=
/// arrival_tolerance_m) the command is speed 0 with the steering held.
/// The path speed at the projection is the length of the segment holding it over its time
/// difference (from the last stamp of its first point to the first stamp of its last point); a
/// zero time difference means max_speed_mps. When the path waits at its first point (duplicates
/// with later stamps, the last one after now) and the robot projects within
/// arrival_tolerance_m of that point, the path speed is 0.
/// A one-point path is a goal point: remaining is the distance to it.
///
/// Throws std::invalid_argument for invalid limits or config, a non-finite state, point or time,
/// times_s of a size other than 0 or points.size(), or decreasing times.
PursuitResult pure_pursuit(const CarState& state, std::span<const Vec2> points, std::span<const double> times_s,
                           const RobotLimits& limits, const PurePursuitConfig& config = {},
                           std::optional<double> previous_progress_m = std::nullopt);

/// Same, for a planner's TimedPath.
PursuitResult pure_pursuit(const CarState& state, const TimedPath& path, const RobotLimits& limits,
                           const PurePursuitConfig& config = {},
                           std::optional<double> previous_progress_m = std::nullopt);

}  // namespace dynchan::sim
