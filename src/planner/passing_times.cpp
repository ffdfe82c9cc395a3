// SPDX-License-Identifier: MIT
// The time-consistent channel: each pedestrian's circle placed where the pedestrian will be when
// the time-stamped path passes it, not where it is now.
#include <algorithm>
#include <cmath>
#include <utility>

#include "stages.hpp"

namespace dynchan::planner_detail {

namespace {

/// The time in [t0, t1] at which a point moving from a (at t0) to b (at t1) comes closest to a
/// pedestrian at x + v t, and their distance squared then.
std::pair<double, double> closest_on_leg(Vec2 a, double t0, Vec2 b, double t1, Vec2 x, Vec2 v) {
  // The gap r(t) = a + (t - t0) w - x - v t, with w the leg's velocity, is linear in t.
  const double span = t1 - t0;
  const Vec2 w = span > 0.0 ? (b - a) / span : Vec2{};
  const Vec2 r0 = a - (x + v * t0);
  const Vec2 rate = w - v;
  const double rr = norm_sq(rate);
  const double u = rr > 0.0 ? std::clamp(-dot(r0, rate) / rr, 0.0, span) : 0.0;
  return {t0 + u, norm_sq(r0 + rate * u)};
}

}  // namespace

void passing_times(std::span<const Vec2> points, std::span<const double> times,
                   std::span<const SearchVertex> vertices, double horizon_s, std::vector<double>& out) {
  out.assign(vertices.size(), 0.0);
  const std::size_t n = std::min(points.size(), times.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const SearchVertex& p = vertices[i];
    if (p.velocity == Vec2{} || n == 0) continue;  // a static anchor is where it is at every time
    double best_t = times[0];
    double best_d = norm_sq(points[0] - (p.position + p.velocity * times[0]));
    for (std::size_t j = 0; j + 1 < n && times[j] < horizon_s; ++j) {
      const auto [t, d] = closest_on_leg(points[j], times[j], points[j + 1], times[j + 1], p.position, p.velocity);
      if (d < best_d) {
        best_d = d;
        best_t = t;
      }
    }
    out[i] = std::clamp(best_t, 0.0, horizon_s);
  }
}

void search_polyline(const SearchProblem& problem, const SearchResult& found, std::vector<Vec2>& points,
                     std::vector<double>& times) {
  points.assign(1, problem.start);
  times.assign(1, 0.0);
  for (const SearchGate& g : found.gates) {
    if (!(g.eta_s >= times.back())) continue;  // the search's ETAs grow; this guards rounding
    points.push_back(g.point);
    times.push_back(g.eta_s);
  }
  points.push_back(problem.goal);
  times.push_back(std::max(found.eta_goal_s, times.back()));
}

void shift_vertices(std::span<const SearchVertex> now, std::span<const double> times, std::vector<SearchVertex>& out) {
  out.assign(now.begin(), now.end());
  for (std::size_t i = 0; i < out.size(); ++i) out[i].position += now[i].velocity * times[i];
}

}  // namespace dynchan::planner_detail
