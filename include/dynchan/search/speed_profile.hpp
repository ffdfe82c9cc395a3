// SPDX-License-Identifier: MIT
// The robot's time model along a path: acceleration from its current speed up to the speed
// limit, and slowdown at corners. Shared by the search (ETAs) and the final time stamps.
#pragma once

#include <span>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

/// Parameters of the time model (taken from PlannerConfig).
struct SpeedProfile {
  double v_max = 1.2;             ///< Speed limit (m/s).
  double a_max = 1.0;             ///< Acceleration (m/s^2).
  double turn_speed_floor = 0.25; ///< Lowest fraction of v_max kept through a sharp corner.

  /// Speed allowed through a corner of turning angle phi_rad in [0, pi]:
  /// v_max * max(turn_speed_floor, cos(phi / 2)).
  [[nodiscard]] double corner_speed(double phi_rad) const;
  /// The same from cos(phi), without trigonometry: cos(phi / 2) = sqrt((1 + cos(phi)) / 2).
  [[nodiscard]] double corner_speed_from_cos(double cos_phi) const;
  /// The corner between directions a and b (a zero vector: no corner).
  [[nodiscard]] double corner_speed_between(Vec2 a, Vec2 b) const;
  /// The same for a and b each a unit vector or zero (no normalisation: the search's hot path).
  [[nodiscard]] double corner_speed_between_units(Vec2 a, Vec2 b) const;
};

/// Time and exit speed for driving a straight stretch of length_m entered at speed v_in.
struct StretchTime {
  double time_s = 0.0;
  double v_out = 0.0;
};

/// Accelerates at a_max from v_in (capped at v_max) over length_m.
StretchTime drive_stretch(const SpeedProfile& profile, double length_m, double v_in);

/// Time stamps for a polyline driven from speed v0 with initial heading direction `heading`
/// (zero vector: no initial turn): one time per point, starting at 0.
std::vector<double> time_stamps(const SpeedProfile& profile, std::span<const Vec2> points,
                                double v0, Vec2 heading);

}  // namespace dynchan
