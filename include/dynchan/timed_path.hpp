// SPDX-License-Identifier: MIT
// A time-stamped path, what a controller tracks: the planner's output and the speed planner's.
#pragma once

#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

/// A time-stamped path for a controller.
struct TimedPath {
  std::vector<Vec2> points;     ///< Polyline from start to goal (m).
  std::vector<double> times_s;  ///< Time of each point from now (s), non-decreasing.
  double length_m = 0.0;        ///< Length of the exact segments-and-arcs path.
  double duration_s = 0.0;      ///< Time to drive it under the speed profile.
};

}  // namespace dynchan
