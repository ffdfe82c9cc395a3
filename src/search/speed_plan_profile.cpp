// SPDX-License-Identifier: MIT
// The speed planner's profile: the chosen state traced back through the stored bitsets, completed
// to the horizon, and written as speeds, distances and the time-stamped path.
#include "speed_plan_stages.hpp"

#include <stdexcept>

namespace dynchan {

using namespace speed_plan_detail;

namespace {

/// The point at distance s along the cleaned path (clamped to its ends); `seg` is a hint, advanced.
Vec2 point_at(const std::vector<Vec2>& points, const std::vector<double>& dist, double s, std::size_t& seg) {
  if (points.size() == 1) return points[0];
  while (seg + 2 < points.size() && dist[seg + 1] < s) ++seg;
  const double len = dist[seg + 1] - dist[seg];
  const double f = std::clamp((s - dist[seg]) / len, 0.0, 1.0);
  return lerp(points[seg], points[seg + 1], f);
}

/// Time within a step at which the distance grows by ds, the speed going linearly from v_a to v_b
/// over dt: the root of v_a tau + (v_b - v_a) tau^2 / (2 dt) = ds, in the form stable for both signs.
double time_into_step(double ds, double v_a, double v_b, double dt) {
  const double acc = (v_b - v_a) / dt;
  const double disc = std::max(0.0, v_a * v_a + 2.0 * acc * ds);
  const double denom = v_a + std::sqrt(disc);
  if (denom <= 0.0) return 0.0;
  return std::clamp(2.0 * ds / denom, 0.0, dt);
}

}  // namespace

void SpeedPlanner::Workspace::trace_back(const Outcome& o) {
  const int K = g.steps, J = g.top_level;
  for (int k = o.k_last; k >= 2; --k) {
    const int j = level[k];
    const long n = cell[k];
    // The predecessor nearest the same level (the smoothest), among those that reach (n, j).
    bool found = false;
    for (int d = 0; d <= std::max(g.up_levels, g.down_levels) && !found; ++d) {
      for (const int i : {j + d, j - d}) {
        if (i < 0 || i > J || i - j > g.down_levels || j - i > g.up_levels) continue;
        if (reachable(k - 1, i, n - i - j)) {
          level[k - 1] = i;
          cell[k - 1] = n - i - j;
          found = true;
          break;
        }
      }
    }
    if (!found) throw std::logic_error("speed plan: a chosen state has no predecessor");
  }
  int from = o.k_last;
  if (from == 0) {
    // Not even the first step is conflict-free: brake at once.
    level[1] = first_lo;
    cell[1] = first_lo;
    from = 1;
  }
  for (int k = from + 1; k <= K; ++k) {
    // After arrival the robot stays at rest; after a conflict it brakes to rest.
    const int j = o.status == SpeedPlanStatus::reaches_end ? 0 : std::max(0, level[k - 1] - g.down_levels);
    level[k] = j;
    cell[k] = cell[k - 1] + level[k - 1] + j;
  }
}

void SpeedPlanner::Workspace::write(const Outcome& o, SpeedPlan& out) const {
  const int K = g.steps;
  out.status = conflict_now ? SpeedPlanStatus::conflict : o.status;
  out.dt_s = g.dt_s;
  out.s_m.resize(static_cast<std::size_t>(K) + 1);
  out.v_mps.resize(static_cast<std::size_t>(K) + 1);
  out.s_m[0] = 0.0;
  out.v_mps[0] = v0;
  for (int k = 1; k <= K; ++k) {
    out.s_m[k] = offset + static_cast<double>(cell[k]) * g.cell_m;
    out.v_mps[k] = level[k] * g.dv_mps;
  }
  out.arrival_s.reset();
  out.conflict_s.reset();
  out.clear_from_s.reset();
  if (o.status == SpeedPlanStatus::reaches_end) out.arrival_s = o.k_arrival * g.dt_s;
  if (conflict_now) {
    out.conflict_s = 0.0;
    if (o.k_fail == 0) out.clear_from_s = o.first_checked * g.dt_s;
  } else if (o.status == SpeedPlanStatus::conflict) {
    out.conflict_s = o.k_fail * g.dt_s;
  }
  out.command_speed_mps = out.v_mps[1];

  // The time-stamped path: every grid time to the arrival or the horizon, and every path vertex
  // passed in between at the time the profile reaches it.
  TimedPath& tp = out.path;
  tp.points.clear();
  tp.times_s.clear();
  const int k_end = o.status == SpeedPlanStatus::reaches_end ? o.k_arrival : K;
  std::size_t hint = 0;
  std::size_t vertex = 1;  // the next path vertex not yet passed
  for (int k = 0; k <= k_end; ++k) {
    tp.points.push_back(point_at(points, dist, out.s_m[k], hint));
    tp.times_s.push_back(k * g.dt_s);
    if (k == k_end) break;
    while (vertex + 1 < points.size() && dist[vertex] <= out.s_m[k]) ++vertex;
    while (vertex + 1 < points.size() && dist[vertex] < out.s_m[k + 1]) {
      const double tau = time_into_step(dist[vertex] - out.s_m[k], out.v_mps[k], out.v_mps[k + 1], g.dt_s);
      tp.points.push_back(points[vertex]);
      tp.times_s.push_back(k * g.dt_s + tau);
      ++vertex;
    }
  }
  tp.length_m = out.s_m[static_cast<std::size_t>(k_end)];
  tp.duration_s = k_end * g.dt_s;
}

}  // namespace dynchan
