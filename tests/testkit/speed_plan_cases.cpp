// SPDX-License-Identifier: MIT
#include "testkit/speed_plan_cases.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynchan::testkit {

/// Pedestrians walking at constant velocity, predicted every dt_s for `steps` rows.
PredictedCrowd walking(const std::vector<Vec2>& positions, const std::vector<Vec2>& velocities, double dt_s, int steps) {
  PredictedCrowd c;
  c.dt_s = dt_s;
  c.steps = steps;
  c.count = positions.size();
  for (int k = 0; k <= steps; ++k) {
    for (std::size_t i = 0; i < positions.size(); ++i) c.positions.push_back(positions[i] + velocities[i] * (k * dt_s));
  }
  return c;
}

/// The crowd's pedestrian i at time t, interpolated between rows.
Vec2 predicted(const PredictedCrowd& c, std::size_t i, double t) {
  const double r = std::min(t / c.dt_s, static_cast<double>(c.steps));
  const int i0 = std::min(static_cast<int>(std::floor(r + 1e-9)), c.steps);
  const double f = std::max(0.0, r - i0);
  if (i0 >= c.steps || f < 1e-9) return c.at(i0, i);
  return c.at(i0, i) + (c.at(i0 + 1, i) - c.at(i0, i)) * f;
}

/// The point at distance s along the polyline, continued straight beyond its end.
Vec2 along(const std::vector<Vec2>& path, double s) {
  double walked = 0.0;
  Vec2 last_dir{};
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = distance(path[i], path[i + 1]);
    if (len == 0.0) continue;
    last_dir = (path[i + 1] - path[i]) / len;
    if (s <= walked + len) return path[i] + last_dir * std::max(0.0, s - walked);
    walked += len;
  }
  return path.back() + last_dir * (s - walked);
}

double path_length(const std::vector<Vec2>& path) {
  double l = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) l += distance(path[i], path[i + 1]);
  return l;
}

/// The time-stamped path's point at time t (linear between its points).
Vec2 timed_point(const TimedPath& tp, double t) {
  if (t <= tp.times_s.front()) return tp.points.front();
  for (std::size_t i = 0; i + 1 < tp.points.size(); ++i) {
    if (t <= tp.times_s[i + 1]) {
      const double span = tp.times_s[i + 1] - tp.times_s[i];
      return span > 0.0 ? lerp(tp.points[i], tp.points[i + 1], (t - tp.times_s[i]) / span) : tp.points[i + 1];
    }
  }
  return tp.points.back();
}

std::string Instance::describe() const {
  std::ostringstream o;
  o.precision(17);
  o << "path:";
  for (const Vec2 p : path) o << " (" << p.x << ", " << p.y << ")";
  o << "\nv0 " << v0 << ", v_max " << limits.v_max_mps << ", accel " << limits.accel_mps2 << ", brake "
    << limits.brake_mps2 << "\nclearance " << config.clearance_m << " + " << config.clearance_growth_mps
    << " t, horizon " << config.horizon_s << ", resolution " << config.resolution_s << "\ncrowd dt "
    << crowd.dt_s << ", steps " << crowd.steps << ", count " << crowd.count << "\n";
  for (std::size_t i = 0; i < crowd.count; ++i) {
    o << "  pedestrian " << i << ":";
    for (int k = 0; k <= crowd.steps; ++k) o << " (" << crowd.at(k, i).x << ", " << crowd.at(k, i).y << ")";
    o << "\n";
  }
  return o.str();
}

bool Instance::conflicts(double s, double t) const {
  const Vec2 q = along(path, s);
  for (std::size_t i = 0; i < crowd.count; ++i) {
    if (distance(q, predicted(crowd, i, t)) < clearance(t)) return true;
  }
  return false;
}

/// Distance braking at once from level j to rest takes on the grid.
double grid_stop_m(const SpeedGrid& g, int j) {
  double s = 0.0;
  while (j > 0) {
    const int next = std::max(0, j - g.down_levels);
    s += (j + next) * g.dv_mps * g.dt_s / 2.0;
    j = next;
  }
  return s;
}

/// Every profile: starts at (0, v0), obeys the limits, advances by the trapezoid of each step, ends
/// at rest no farther than it can; the time-stamped path follows it.
void expect_valid_profile(const Instance& in, const SpeedPlan& plan) {
  const SpeedGrid g = speed_grid(in.limits, in.config);
  ASSERT_EQ(plan.s_m.size(), static_cast<std::size_t>(g.steps) + 1);
  ASSERT_EQ(plan.v_mps.size(), plan.s_m.size());
  EXPECT_EQ(plan.s_m[0], 0.0);
  EXPECT_EQ(plan.v_mps[0], in.v0);
  EXPECT_EQ(plan.command_speed_mps, plan.v_mps[1]);
  for (std::size_t k = 1; k < plan.s_m.size(); ++k) {
    const double dv = plan.v_mps[k] - plan.v_mps[k - 1];
    EXPECT_GE(plan.v_mps[k], 0.0) << "step " << k;
    EXPECT_LE(plan.v_mps[k], in.limits.v_max_mps + kSpeedTol) << "step " << k;
    EXPECT_LE(dv, in.limits.accel_mps2 * g.dt_s + kSpeedTol) << "step " << k;
    EXPECT_GE(dv, -in.limits.brake_mps2 * g.dt_s - kSpeedTol) << "step " << k;
    EXPECT_NEAR(plan.s_m[k] - plan.s_m[k - 1], (plan.v_mps[k] + plan.v_mps[k - 1]) * g.dt_s / 2.0, kDistanceTol)
        << "step " << k;
  }
  // Braking on the grid from the last state stops before the end (or where braking at once from
  // v0 stops, when that is beyond it).
  const int last_level = static_cast<int>(std::lround(plan.v_mps.back() / g.dv_mps));
  int first_level = 0;
  while (in.v0 - first_level * g.dv_mps > in.limits.brake_mps2 * g.dt_s + 1e-9) ++first_level;
  const double at_once = (in.v0 + first_level * g.dv_mps) * g.dt_s / 2.0 + grid_stop_m(g, first_level);
  EXPECT_LE(plan.s_m.back() + grid_stop_m(g, last_level), std::max(path_length(in.path), at_once) + kDistanceTol);
  const TimedPath& tp = plan.path;
  ASSERT_FALSE(tp.points.empty());
  ASSERT_EQ(tp.points.size(), tp.times_s.size());
  for (std::size_t i = 1; i < tp.times_s.size(); ++i) EXPECT_GE(tp.times_s[i], tp.times_s[i - 1]);
  for (std::size_t k = 0; k < plan.s_m.size() && k * g.dt_s <= tp.duration_s + 1e-12; ++k) {
    const Vec2 q = timed_point(tp, k * g.dt_s);
    EXPECT_LT(distance(q, along(in.path, plan.s_m[k])), 1e-9) << "time-stamped path off the profile at step " << k;
  }
  if (plan.status == SpeedPlanStatus::reaches_end) {
    ASSERT_TRUE(plan.arrival_s.has_value());
    EXPECT_DOUBLE_EQ(tp.duration_s, *plan.arrival_s);
    EXPECT_EQ(plan.v_mps.back(), 0.0);
  }
  if (plan.status == SpeedPlanStatus::conflict) {
    EXPECT_TRUE(plan.conflict_s.has_value());
  } else {
    EXPECT_FALSE(plan.conflict_s.has_value());
  }
}

/// The first grid time at which the profile conflicts, or nothing.
std::optional<double> first_conflict(const Instance& in, const SpeedPlan& plan) {
  for (std::size_t k = 0; k < plan.s_m.size(); ++k) {
    if (in.conflicts(plan.s_m[k], k * plan.dt_s)) return k * plan.dt_s;
  }
  return std::nullopt;
}

/// The last grid time at which the profile conflicts, or nothing.
std::optional<double> last_conflict(const Instance& in, const SpeedPlan& plan) {
  for (std::size_t k = plan.s_m.size(); k-- > 0;) {
    if (in.conflicts(plan.s_m[k], k * plan.dt_s)) return k * plan.dt_s;
  }
  return std::nullopt;
}

}  // namespace dynchan::testkit
