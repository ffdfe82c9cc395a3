// SPDX-License-Identifier: MIT
#include "dynchan/planners/drivable_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace dynchan::planners {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Vec2 unit_at(double angle) { return {std::cos(angle), std::sin(angle)}; }
double angle_of(Vec2 v) { return std::atan2(v.y, v.x); }

/// The sweep from angle `from` to angle `to` turning to `side` (+1 left, -1 right), in [0, 2 pi).
double sweep_between(double from, double to, double side) {
  const double s = side * (to - from);
  return s - kTwoPi * std::floor(s / kTwoPi);
}

/// Appends the points of segment a -> b after a, every step_m at most.
void sample_segment(Vec2 a, Vec2 b, double step_m, std::vector<Vec2>& out) {
  const int n = std::max(1, static_cast<int>(std::ceil(distance(a, b) / step_m)));
  for (int i = 1; i < n; ++i) out.push_back(lerp(a, b, static_cast<double>(i) / n));
  out.push_back(b);
}

/// Appends the arc of radius r round `centre` from angle `start`, turning `sweep` to `side`, after
/// its first point, every step_m at most.
void sample_arc(Vec2 centre, double r, double start, double sweep, double side, double step_m, std::vector<Vec2>& out) {
  const int n = static_cast<int>(std::ceil(sweep * r / step_m));
  for (int i = 1; i <= n; ++i) out.push_back(centre + unit_at(start + side * sweep * i / n) * r);
}

/// Centre of the circle of radius r the car turns on to `side` (+1 left, -1 right).
Vec2 turning_centre(Vec2 position, Vec2 heading, double r, double side) {
  return position + Vec2{-heading.y, heading.x} * (side * r);
}

/// An arc of radius r along the heading, turning to the target's side, then the tangent straight
/// to `target` (at least r from that arc's centre).
std::vector<Vec2> arc_then_tangent(Vec2 position, Vec2 heading, double r, Vec2 target, double step_m) {
  const double side = cross(heading, target - position) >= 0.0 ? 1.0 : -1.0;
  const Vec2 centre = turning_centre(position, heading, r, side);
  const Vec2 w = target - centre;
  const double alpha = std::acos(std::clamp(r / norm(w), -1.0, 1.0));
  const double leave = angle_of(w) - side * alpha;  // where the tangent to the target leaves the circle
  const double start = angle_of(position - centre);
  std::vector<Vec2> out{position};
  sample_arc(centre, r, start, sweep_between(start, leave, side), side, step_m, out);
  sample_segment(out.back(), target, step_m, out);
  return out;
}

/// The shortest forward way to a target inside the circle of radius r the car turns on to `side`:
/// away from it round the other circle, then back to it round a circle of radius r touching that one.
std::vector<Vec2> two_arcs(Vec2 position, Vec2 heading, double r, Vec2 target, double side, double step_m) {
  const Vec2 first = turning_centre(position, heading, r, -side);
  // The second centre lies 2 r from the first (the circles touch) and r from the target.
  const Vec2 u = target - first;
  const double d = norm(u);  // in (r, 3 r): the target lies inside the circle on the other side
  const double a = (3.0 * r * r + d * d) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, 4.0 * r * r - a * a));
  const Vec2 e = u / d;
  const double start = angle_of(position - first);
  std::vector<Vec2> best;
  double best_length = std::numeric_limits<double>::infinity();
  for (const double sign : {1.0, -1.0}) {
    const Vec2 second = first + e * a + Vec2{-e.y, e.x} * (sign * h);
    const Vec2 touch = (first + second) * 0.5;
    const double sweep1 = sweep_between(start, angle_of(touch - first), -side);
    const double from = angle_of(touch - second);
    const double sweep2 = sweep_between(from, angle_of(target - second), side);
    if (const double length = r * (sweep1 + sweep2); length < best_length) {
      best_length = length;
      best.assign(1, position);
      sample_arc(first, r, start, sweep1, -side, step_m, best);
      sample_arc(second, r, from, sweep2, side, step_m, best);
      if (best.size() > 1) best.pop_back();  // the arc's last point is the target up to rounding
      best.push_back(target);
    }
  }
  return best;
}

/// The arc from `position` along `heading` through `target`, of radius `radius` (the circle
/// tangent to the heading there through the target), turning to `side`.
std::vector<Vec2> arc_to(Vec2 position, Vec2 heading, double radius, Vec2 target, double side, double step_m) {
  const Vec2 centre = turning_centre(position, heading, radius, side);
  const double start = angle_of(position - centre);
  std::vector<Vec2> out{position};
  sample_arc(centre, radius, start, sweep_between(start, angle_of(target - centre), side), side, step_m, out);
  if (out.size() > 1) out.pop_back();
  out.push_back(target);
  return out;
}

}  // namespace

std::vector<Vec2> drivable_start(std::span<const Vec2> path, Vec2 position, double heading_rad, double turn_radius_m,
                                 double step_m, std::optional<EndReach> end) {
  if (!(turn_radius_m > 0.0) || !(step_m > 0.0) || !std::isfinite(turn_radius_m) || !std::isfinite(step_m)) {
    throw std::invalid_argument("drivable_start: the turning radius and the step must be finite and > 0");
  }
  if (end && !(end->min_radius_m > 0.0 && end->min_radius_m <= turn_radius_m && end->tolerance_m >= 0.0 &&
               std::isfinite(end->tolerance_m))) {
    throw std::invalid_argument(
        "drivable_start: the smallest turning radius must be in (0, the turning radius] and the tolerance >= 0");
  }
  std::vector<Vec2> out(path.begin(), path.end());
  const double r = turn_radius_m;
  const Vec2 h = unit_at(heading_rad);
  const Vec2 left = turning_centre(position, h, r, 1.0);
  const Vec2 right = turning_centre(position, h, r, -1.0);
  const auto outside = [&](Vec2 q) {
    return dot(q - position, h) >= 0.0 && distance(q, left) >= r - 1e-9 && distance(q, right) >= r - 1e-9;
  };
  std::size_t join = 0;
  while (join < path.size() && distance(path[join], position) < 2.0 * r) ++join;
  if (join == path.size()) {
    // The whole path within 2 r: the car's way to its end. Outside the turning circle on its side:
    // the arc and the tangent. Inside it: the arc through the end tangent to the heading when that
    // is no tighter than full lock; full lock when it passes within the tolerance of the end; else
    // two arcs, where pure pursuit would circle the end for ever.
    if (!end || path.empty()) return out;
    const Vec2 target = path.back();
    const Vec2 to = target - position;
    const double lateral = cross(h, to);
    const double side = lateral >= 0.0 ? 1.0 : -1.0;
    if (to == Vec2{} || std::all_of(path.begin(), path.end(), outside)) return out;
    if (distance(target, turning_centre(position, h, r, side)) >= r) return arc_then_tangent(position, h, r, target, step_m);
    const double through = norm_sq(to) / (2.0 * std::abs(lateral));  // > 0: the target is off the heading's line
    if (through >= end->min_radius_m) return arc_to(position, h, through, target, side, step_m);
    const Vec2 tightest = turning_centre(position, h, end->min_radius_m, side);
    const double off = end->min_radius_m - distance(target, tightest);  // how far inside full lock's circle
    if (off <= end->tolerance_m && target != tightest) {
      const Vec2 nearest = tightest + (target - tightest) * (end->min_radius_m / distance(target, tightest));
      std::vector<Vec2> lead = arc_to(position, h, end->min_radius_m, nearest, side, step_m);
      lead.push_back(target);
      return lead;
    }
    return two_arcs(position, h, r, target, side, step_m);
  }
  // A path whose every point before the join lies ahead of the car and outside both turning
  // circles is drivable as it is: the car reaches each along an arc no tighter than the radius,
  // turning less than half a circle.
  if (std::all_of(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(join), outside)) return out;
  std::vector<Vec2> lead = arc_then_tangent(position, h, r, path[join], step_m);
  lead.insert(lead.end(), path.begin() + static_cast<std::ptrdiff_t>(join) + 1, path.end());
  return lead;
}

}  // namespace dynchan::planners
