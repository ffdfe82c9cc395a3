// SPDX-License-Identifier: MIT
// The way a car-like robot drives onto a path: from its position along its heading, turning no
// tighter than its turning radius, then straight to the path. A path planned round circles ignores
// the car's heading: it can start sideways or behind the car, where no car goes.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan::planners {

/// How the car reaches a path's end: within `tolerance_m` of it (the trial's goal tolerance),
/// turning no tighter than `min_radius_m` (full lock, what pure pursuit turns at most).
struct EndReach {
  double min_radius_m = 0.0;  ///< (m) [Limit: > 0, <= the turning radius]
  double tolerance_m = 0.0;   ///< (m) [Limit: >= 0]
};

/// `path` (from `position`) with its start replaced by what the car drives: an arc of radius
/// `turn_radius_m` from `position` along `heading_rad`, turning to the side of the path's join
/// point, then the tangent straight to it, then the rest of `path`. The join point is the path's
/// first point at least 2 * turn_radius_m from `position` (outside both turning circles). A path
/// whose every point before the join (every point, for a path that ends within 2 * turn_radius_m)
/// lies ahead of the car and outside both turning circles (the car reaches each along an arc no
/// tighter than the radius) is returned unchanged. A path that ends within 2 * turn_radius_m is
/// returned unchanged without `end`; with it, it becomes the car's way to its end: the arc and the
/// tangent when the end lies outside the turning circle on its side; inside it, the arc through the
/// end tangent to the heading when that is no tighter than end->min_radius_m; else the full-lock
/// arc to its point nearest the end, when that is within end->tolerance_m of it; else the shortest
/// forward way to the end, two arcs of turn_radius_m (away from it, then back to it), where pure
/// pursuit would circle the end for ever. Sampled every `step_m` (m). Throws
/// std::invalid_argument for a non-positive radius or step, or an `end` out of its limits.
std::vector<Vec2> drivable_start(std::span<const Vec2> path, Vec2 position, double heading_rad, double turn_radius_m,
                                 double step_m, std::optional<EndReach> end = std::nullopt);

}  // namespace dynchan::planners
