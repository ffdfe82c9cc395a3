// SPDX-License-Identifier: MIT
#include "dynchan/sim/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/tolerances.hpp"

namespace dynchan::sim {
namespace {

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw std::invalid_argument(std::string("PurePursuitConfig.") + field + " must be " + rule);
}

/// A path vertex after merging consecutive duplicates: the first and last stamp it carries.
struct Vertex {
  Vec2 p;
  double s = 0.0;        // arc length from the path start (m)
  double t_first = 0.0;  // first time stamp at this point (s)
  double t_last = 0.0;   // last time stamp at this point (s); > t_first when the path waits here
};

std::vector<Vertex> merge_vertices(std::span<const Vec2> points, std::span<const double> times_s) {
  const bool timed = !times_s.empty();
  std::vector<Vertex> out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double t = timed ? times_s[i] : 0.0;
    if (!out.empty() && distance(points[i], out.back().p) <= tol::length_m) {
      out.back().t_last = t;
      continue;
    }
    const double s = out.empty() ? 0.0 : out.back().s + distance(points[i], out.back().p);
    out.push_back({points[i], s, t, t});
  }
  return out;
}

/// Index j of the segment [j, j+1] holding arc length s (the one ahead at a vertex).
std::size_t segment_at(const std::vector<Vertex>& v, double s) {
  // First vertex with arc length > s, minus one; clamped to the last segment.
  const auto it = std::upper_bound(v.begin(), v.end(), s, [](double x, const Vertex& w) { return x < w.s; });
  const auto k = static_cast<std::size_t>(it - v.begin());
  return std::clamp<std::size_t>(k == 0 ? 0 : k - 1, 0, v.size() - 2);
}

Vec2 point_at(const std::vector<Vertex>& v, double s) {
  const std::size_t j = segment_at(v, s);
  const double len = v[j + 1].s - v[j].s;
  const double u = std::clamp((s - v[j].s) / len, 0.0, 1.0);
  return lerp(v[j].p, v[j + 1].p, u);
}

struct Projection {
  Vec2 point;
  double s = 0.0;
  double dist = 0.0;
};

/// Nearest point of the path to p with arc length in [s_lo, s_hi]; ties go to the earliest.
Projection project(const std::vector<Vertex>& v, Vec2 p, double s_lo, double s_hi) {
  Projection best{v.front().p, 0.0, std::numeric_limits<double>::infinity()};
  for (std::size_t j = 0; j + 1 < v.size(); ++j) {
    const Vertex& a = v[j];
    const Vertex& b = v[j + 1];
    if (b.s < s_lo || a.s > s_hi) continue;
    const double len = b.s - a.s;
    const Vec2 ab = b.p - a.p;
    const double u_lo = std::max(0.0, (s_lo - a.s) / len);
    const double u_hi = std::min(1.0, (s_hi - a.s) / len);
    const double u = std::clamp(dot(p - a.p, ab) / norm_sq(ab), u_lo, std::max(u_lo, u_hi));
    const Vec2 q = lerp(a.p, b.p, u);
    const double d = distance(p, q);
    if (d < best.dist) best = {q, a.s + u * len, d};
  }
  return best;
}

}  // namespace

void validate(const PurePursuitConfig& c) {
  require(std::isfinite(c.lookahead_gain_s) && c.lookahead_gain_s >= 0.0, "lookahead_gain_s", "finite and >= 0");
  require(std::isfinite(c.min_lookahead_m) && c.min_lookahead_m > 0.0, "min_lookahead_m", "finite and > 0");
  require(std::isfinite(c.max_lookahead_m) && c.max_lookahead_m >= c.min_lookahead_m, "max_lookahead_m",
          "finite and >= min_lookahead_m");
  require(std::isfinite(c.creep_speed_mps) && c.creep_speed_mps > 0.0, "creep_speed_mps", "finite and > 0");
  require(std::isfinite(c.stop_brake_fraction) && c.stop_brake_fraction > 0.0 && c.stop_brake_fraction <= 1.0,
          "stop_brake_fraction", "in (0, 1]");
  require(std::isfinite(c.arrival_tolerance_m) && c.arrival_tolerance_m > 0.0, "arrival_tolerance_m",
          "finite and > 0");
  require(std::isfinite(c.search_window_m) && c.search_window_m > 0.0, "search_window_m", "finite and > 0");
}

std::string_view to_string(PursuitMode mode) {
  switch (mode) {
    case PursuitMode::no_path: return "no_path";
    case PursuitMode::track: return "track";
    case PursuitMode::behind: return "behind";
    case PursuitMode::arrived: return "arrived";
  }
  return "unknown";
}

namespace {

/// Throws std::invalid_argument naming the first input that is not finite, or time stamps that do
/// not match the points or decrease.
void check_inputs(const CarState& state, std::span<const Vec2> points, std::span<const double> times_s,
                  std::optional<double> previous_progress_m) {
  if (!is_finite(state.position) || !std::isfinite(state.heading_rad) || !std::isfinite(state.speed_mps) ||
      !std::isfinite(state.steering_rad)) {
    throw std::invalid_argument("pure_pursuit: the car state must be finite");
  }
  if (!times_s.empty() && times_s.size() != points.size()) {
    throw std::invalid_argument("pure_pursuit: times_s has " + std::to_string(times_s.size()) +
                                " entries for " + std::to_string(points.size()) + " points (must be equal or 0)");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!is_finite(points[i])) throw std::invalid_argument("pure_pursuit: path point " + std::to_string(i) + " is not finite");
  }
  for (std::size_t i = 0; i < times_s.size(); ++i) {
    if (!std::isfinite(times_s[i])) throw std::invalid_argument("pure_pursuit: time " + std::to_string(i) + " is not finite");
    if (i > 0 && times_s[i] < times_s[i - 1]) {
      throw std::invalid_argument("pure_pursuit: times_s decreases at index " + std::to_string(i));
    }
  }
  if (previous_progress_m && !std::isfinite(*previous_progress_m)) {
    throw std::invalid_argument("pure_pursuit: previous_progress_m is not finite");
  }
}

/// The projection of p onto the path (within the search window after previous_progress_m), the
/// goal point a look-ahead further and the length that remains, in r; returns the path's own speed
/// there (v_max without time stamps).
double locate(PursuitResult& r, const std::vector<Vertex>& v, Vec2 p, bool timed, double v_max,
              const PurePursuitConfig& config, std::optional<double> previous_progress_m) {
  double path_speed = v_max;
  if (v.size() == 1) {
    r.projection = v.front().p;
    r.progress_m = 0.0;
    r.goal_point = v.front().p;
    r.remaining_m = distance(p, v.front().p);
  } else {
    const double total = v.back().s;
    double s_lo = 0.0;
    double s_hi = total;
    if (previous_progress_m) {
      s_lo = std::clamp(*previous_progress_m, 0.0, total);
      s_hi = std::min(total, s_lo + config.search_window_m);
    }
    const Projection proj = project(v, p, s_lo, s_hi);
    r.projection = proj.point;
    r.progress_m = proj.s;
    r.remaining_m = std::max(0.0, total - proj.s);
    r.goal_point = point_at(v, std::min(total, proj.s + r.lookahead_m));
    const std::size_t j = segment_at(v, proj.s);
    r.path_direction = v[j + 1].p - v[j].p;
    if (timed) {
      const double dt = v[j + 1].t_first - v[j].t_last;
      path_speed = dt > 0.0 ? (v[j + 1].s - v[j].s) / dt : v_max;
    }
  }
  return path_speed;
}

/// The command towards the goal point: steering by the pure-pursuit law, at the path's speed
/// slowed for the turn and for stopping at the end; turning tightly and slowly when the goal point
/// is behind.
void steer(PursuitResult& r, const CarState& state, double path_speed, const RobotLimits& limits,
           const PurePursuitConfig& config) {
  const Vec2 p = state.position;
  const double v_max = limits.max_speed_mps;
  const Vec2 heading{std::cos(state.heading_rad), std::sin(state.heading_rad)};
  const Vec2 to_goal = r.goal_point - p;
  r.alpha_rad = std::atan2(cross(heading, to_goal), dot(heading, to_goal));
  const Vec2 along = r.path_direction;
  r.heading_error_rad = along == Vec2{} ? 0.0 : std::atan2(cross(heading, along), dot(heading, along));
  const double v_stop =
      std::sqrt(2.0 * config.stop_brake_fraction * limits.max_brake_mps2 * r.remaining_m);
  const double v_path = std::min(path_speed, v_max);

  if (std::abs(r.alpha_rad) > 0.5 * std::numbers::pi) {
    // Goal point behind: a car cannot turn in place, so turn as tightly as it can, slowly.
    r.mode = PursuitMode::behind;
    r.command.steering_rad = r.alpha_rad >= 0.0 ? limits.max_steering_rad : -limits.max_steering_rad;
    r.command.speed_mps = std::min({config.creep_speed_mps, v_path, v_stop});
    return;
  }

  r.mode = PursuitMode::track;
  const double chord = std::max(norm(to_goal), config.min_lookahead_m);
  const double steering = std::atan(2.0 * limits.wheelbase_m * std::sin(r.alpha_rad) / chord);
  r.command.steering_rad = std::clamp(steering, -limits.max_steering_rad, limits.max_steering_rad);
  // Slow down for a large turn angle, but turning alone never drops the speed below creep speed.
  const double turn = config.slow_for_goal_angle ? r.alpha_rad : r.heading_error_rad;
  const double v_turn = std::max(v_path * std::cos(turn), std::min(v_path, config.creep_speed_mps));
  r.command.speed_mps = std::min(v_turn, v_stop);
}

}  // namespace

PursuitResult pure_pursuit(const CarState& state, std::span<const Vec2> points, std::span<const double> times_s,
                           const RobotLimits& limits, const PurePursuitConfig& config,
                           std::optional<double> previous_progress_m) {
  validate(limits);
  validate(config);
  check_inputs(state, points, times_s, previous_progress_m);
  PursuitResult r;
  if (points.empty()) {
    r.mode = PursuitMode::no_path;
    r.command = {0.0, 0.0};
    r.projection = state.position;
    r.goal_point = state.position;
    return r;
  }
  const std::vector<Vertex> v = merge_vertices(points, times_s);
  const Vec2 p = state.position;
  const double speed = std::clamp(state.speed_mps, 0.0, limits.max_speed_mps);
  r.lookahead_m = std::clamp(config.lookahead_gain_s * speed + config.min_lookahead_m, config.min_lookahead_m,
                             config.max_lookahead_m);
  double path_speed = locate(r, v, p, !times_s.empty(), limits.max_speed_mps, config, previous_progress_m);
  r.cross_track_m = distance(p, r.projection);
  // A wait at the first point, still under way now, holds the robot there.
  if (!times_s.empty() && v.front().t_last > v.front().t_first && v.front().t_last > 0.0 &&
      r.progress_m <= config.arrival_tolerance_m) {
    path_speed = 0.0;
  }
  r.path_speed_mps = path_speed;

  if (r.remaining_m <= config.arrival_tolerance_m) {
    r.mode = PursuitMode::arrived;
    r.command = {0.0, state.steering_rad};
    return r;
  }

  steer(r, state, path_speed, limits, config);
  return r;
}

PursuitResult pure_pursuit(const CarState& state, const TimedPath& path, const RobotLimits& limits,
                           const PurePursuitConfig& config, std::optional<double> previous_progress_m) {
  return pure_pursuit(state, path.points, path.times_s, limits, config, previous_progress_m);
}

}  // namespace dynchan::sim
