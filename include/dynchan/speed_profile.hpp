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

  /// Speed allowed through a corner of turning angle phi_rad in [0, pi].
  [[nodiscard]] double corner_speed(double phi_rad) const;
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
