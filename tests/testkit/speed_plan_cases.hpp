// SPDX-License-Identifier: MIT
// Speed-planning problems for the tests of the speed planner (tests/search/test_speed_plan*.cpp):
// a printable instance, the geometry a check needs computed directly, and the checks every
// profile must pass, written once.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dynchan/search/speed_plan.hpp"

namespace dynchan::testkit {

// Rounding allowed between the search's cell arithmetic and the brute force's sums (m, m/s).
constexpr double kDistanceTol = 1e-9;
constexpr double kSpeedTol = 1e-9;
// The trials' collision distance (m): the time-stamped path keeps it between grid times too.
constexpr double kCollisionM = 1.0;

/// Pedestrians walking at constant velocity, predicted every dt_s for `steps` rows.
PredictedCrowd walking(const std::vector<Vec2>& positions, const std::vector<Vec2>& velocities, double dt_s, int steps);

/// The crowd's pedestrian i at time t, interpolated between rows.
Vec2 predicted(const PredictedCrowd& c, std::size_t i, double t);

/// The point at distance s along the polyline, continued straight beyond its end.
Vec2 along(const std::vector<Vec2>& path, double s);

/// The polyline's length.
double path_length(const std::vector<Vec2>& path);

/// The time-stamped path's point at time t (linear between its points).
Vec2 timed_point(const TimedPath& tp, double t);

/// A speed-planning problem, printable when a check fails.
struct Instance {
  std::vector<Vec2> path;
  double v0 = 0.0;
  SpeedLimits limits;
  PredictedCrowd crowd;
  SpeedPlanConfig config;

  [[nodiscard]] std::string describe() const;
  [[nodiscard]] SpeedPlan plan() const { return plan_speed(path, v0, limits, crowd, config); }
  [[nodiscard]] double clearance(double t) const { return config.clearance_m + config.clearance_growth_mps * t; }
  /// True when the robot at distance s at time t is within clearance of a pedestrian.
  [[nodiscard]] bool conflicts(double s, double t) const;
};

/// Distance braking at once from level j to rest takes on the grid.
double grid_stop_m(const SpeedGrid& g, int j);

/// Every profile: starts at (0, v0), obeys the limits, advances by the trapezoid of each step, ends
/// at rest no farther than it can; the time-stamped path follows it (GoogleTest expectations).
void expect_valid_profile(const Instance& in, const SpeedPlan& plan);

/// The first grid time at which the profile conflicts, or nothing.
std::optional<double> first_conflict(const Instance& in, const SpeedPlan& plan);

/// The last grid time at which the profile conflicts, or nothing.
std::optional<double> last_conflict(const Instance& in, const SpeedPlan& plan);

}  // namespace dynchan::testkit
