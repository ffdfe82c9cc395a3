// SPDX-License-Identifier: MIT
#include "dynchan/planners/drivable_start.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dynchan::planners {

namespace {

Vec2 unit_at(double angle) { return {std::cos(angle), std::sin(angle)}; }

/// Appends the points of segment a -> b after a, every step_m at most.
void sample_segment(Vec2 a, Vec2 b, double step_m, std::vector<Vec2>& out) {
  const int n = std::max(1, static_cast<int>(std::ceil(distance(a, b) / step_m)));
  for (int i = 1; i < n; ++i) out.push_back(lerp(a, b, static_cast<double>(i) / n));
  out.push_back(b);
}

}  // namespace

std::vector<Vec2> drivable_start(std::span<const Vec2> path, Vec2 position, double heading_rad, double turn_radius_m,
                                 double step_m) {
  if (!(turn_radius_m > 0.0) || !(step_m > 0.0) || !std::isfinite(turn_radius_m) || !std::isfinite(step_m)) {
    throw std::invalid_argument("drivable_start: the turning radius and the step must be finite and > 0");
  }
  std::vector<Vec2> out(path.begin(), path.end());
  std::size_t join = 0;
  while (join < path.size() && distance(path[join], position) < 2.0 * turn_radius_m) ++join;
  if (join == path.size()) return out;
  // A path whose every point before the join lies ahead of the car and outside both turning
  // circles is drivable as it is: the car reaches each along an arc no tighter than the radius,
  // turning less than half a circle.
  const Vec2 h = unit_at(heading_rad);
  const Vec2 left = position + Vec2{-h.y, h.x} * turn_radius_m;
  const Vec2 right = position - Vec2{-h.y, h.x} * turn_radius_m;
  const auto outside = [&](Vec2 q) {
    return dot(q - position, h) >= 0.0 && distance(q, left) >= turn_radius_m - 1e-9 &&
           distance(q, right) >= turn_radius_m - 1e-9;
  };
  if (std::all_of(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(join), outside)) return out;
  const Vec2 target = path[join];
  const double side = cross(h, target - position) >= 0.0 ? 1.0 : -1.0;  // +1: turn left
  const Vec2 centre = position + Vec2{-h.y, h.x} * (side * turn_radius_m);
  const Vec2 w = target - centre;
  const double d = norm(w);  // >= turn_radius_m: the target is 2 r from the position
  const double alpha = std::acos(std::clamp(turn_radius_m / d, -1.0, 1.0));
  const double beta = std::atan2(w.y, w.x);
  const double leave = beta - side * alpha;  // where the tangent to the target leaves the circle
  const Vec2 from = position - centre;
  const double start = std::atan2(from.y, from.x);
  // The sweep in the turning direction, in [0, 2 pi).
  double sweep = side * (leave - start);
  sweep = sweep - 2.0 * std::numbers::pi * std::floor(sweep / (2.0 * std::numbers::pi));
  std::vector<Vec2> lead{position};
  const int n = static_cast<int>(std::ceil(sweep * turn_radius_m / step_m));
  for (int i = 1; i <= n; ++i) lead.push_back(centre + unit_at(start + side * sweep * i / n) * turn_radius_m);
  sample_segment(lead.back(), target, step_m, lead);
  lead.insert(lead.end(), path.begin() + static_cast<std::ptrdiff_t>(join) + 1, path.end());
  return lead;
}

}  // namespace dynchan::planners
