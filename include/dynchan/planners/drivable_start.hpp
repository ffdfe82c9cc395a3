// SPDX-License-Identifier: MIT
// The way a car-like robot drives onto a path: from its position along its heading, turning no
// tighter than its turning radius, then straight to the path. A path planned round circles ignores
// the car's heading: it can start sideways or behind the car, where no car goes.
#pragma once

#include <span>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan::planners {

/// `path` (from `position`) with its start replaced by what the car drives: an arc of radius
/// `turn_radius_m` from `position` along `heading_rad`, turning to the side of the path's join
/// point, then the tangent straight to it, then the rest of `path`. The join point is the path's
/// first point at least 2 * turn_radius_m from `position` (outside both turning circles); a path
/// that ends closer than that, or whose every point before the join lies ahead of the car and
/// outside both turning circles (the car reaches each along an arc no tighter than the radius),
/// is returned unchanged. Sampled every `step_m` (m). Throws
/// std::invalid_argument for a non-positive radius or step.
std::vector<Vec2> drivable_start(std::span<const Vec2> path, Vec2 position, double heading_rad, double turn_radius_m,
                                 double step_m);

}  // namespace dynchan::planners
