// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/speed_plan.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

// Rounding allowed between the search's cell arithmetic and the brute force's sums (m, m/s).
constexpr double kDistanceTol = 1e-9;
constexpr double kSpeedTol = 1e-9;
// The trials' collision distance (m): the time-stamped path keeps it between grid times too.
constexpr double kCollisionM = 1.0;

/// Pedestrians walking at constant velocity, predicted every dt_s for `steps` rows.
PredictedCrowd walking(const std::vector<Vec2>& positions, const std::vector<Vec2>& velocities, double dt_s,
                       int steps) {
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

/// A speed-planning problem, printable when a check fails.
struct Instance {
  std::vector<Vec2> path;
  double v0 = 0.0;
  SpeedLimits limits;
  PredictedCrowd crowd;
  SpeedPlanConfig config;

  [[nodiscard]] std::string describe() const {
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
  [[nodiscard]] SpeedPlan plan() const { return plan_speed(path, v0, limits, crowd, config); }
  [[nodiscard]] double clearance(double t) const { return config.clearance_m + config.clearance_growth_mps * t; }
  /// True when the robot at distance s at time t is within clearance of a pedestrian.
  [[nodiscard]] bool conflicts(double s, double t) const {
    const Vec2 q = along(path, s);
    for (std::size_t i = 0; i < crowd.count; ++i) {
      if (distance(q, predicted(crowd, i, t)) < clearance(t)) return true;
    }
    return false;
  }
};

/// The best objective over every sequence of speed levels on the grid, by enumeration.
struct BruteForce {
  SpeedPlanStatus status = SpeedPlanStatus::conflict;
  std::optional<double> arrival_s;  // the earliest arrival, among the profiles that count
  double final_s = 0.0;             // otherwise the greatest distance at the horizon
  double final_v = 0.0;             //   and the lowest speed there
  double conflict_s = 0.0;          // conflict: the latest first conflict
  std::optional<double> clear_from_s;  // conflict at t = 0: the earliest step from which any profile is clear
};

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

BruteForce brute_force(const Instance& in) {
  const SpeedGrid g = speed_grid(in.limits, in.config);
  const int K = g.steps;
  struct Leaf {
    std::vector<double> s, v;
    int first_conflict;  // K + 1: none
    int last_conflict;   // -1: none
  };
  std::vector<Leaf> leaves;
  std::vector<double> s(K + 1, 0.0), v(K + 1, in.v0);
  std::vector<int> lv(K + 1, -1);
  const bool conflict_now = in.conflicts(0.0, 0.0);
  std::function<void(int, int, int)> extend = [&](int k, int first_conflict, int last_conflict) {
    if (k > K) {
      leaves.push_back({s, v, first_conflict, last_conflict});
      return;
    }
    for (int j = 0; j <= g.top_level; ++j) {
      const double vj = j * g.dv_mps;
      if (k == 1) {
        if (vj - in.v0 > in.limits.accel_mps2 * g.dt_s + 1e-9 || in.v0 - vj > in.limits.brake_mps2 * g.dt_s + 1e-9)
          continue;
      } else if (j - lv[k - 1] > g.up_levels || lv[k - 1] - j > g.down_levels) {
        continue;
      }
      lv[k] = j;
      v[k] = vj;
      s[k] = s[k - 1] + (v[k - 1] + vj) * g.dt_s / 2.0;
      const bool c = in.conflicts(s[k], k * g.dt_s);
      extend(k + 1, c ? std::min(first_conflict, k) : first_conflict, c ? k : last_conflict);
    }
  };
  extend(1, conflict_now ? 0 : K + 1, conflict_now ? 0 : -1);
  // The end: the path's, or where braking at once stops when that is beyond it; the profiles that
  // can still stop before it.
  const double length = path_length(in.path);
  const auto stop_at = [&](const Leaf& l) {
    return l.s[K] + grid_stop_m(g, static_cast<int>(std::lround(l.v[K] / g.dv_mps)));
  };
  double soonest_stop = HUGE_VAL;
  for (const Leaf& l : leaves) soonest_stop = std::min(soonest_stop, stop_at(l));
  const double end = std::max(length, soonest_stop);
  std::erase_if(leaves, [&](const Leaf& l) { return stop_at(l) > end + kDistanceTol; });
  const double cell = g.dv_mps * g.dt_s / 2.0;
  BruteForce best;
  // The objective over the profiles without conflicts from step `from` on.
  const auto best_from = [&](int from) {
    double arrival = HUGE_VAL, best_s = -1.0, best_v = HUGE_VAL;
    for (const Leaf& l : leaves) {
      if (l.last_conflict >= from) continue;
      // At rest within two cells of the end from step a on.
      int a = K + 1;
      while (a > 0 && l.v[a - 1] == 0.0 && end - l.s[a - 1] < 2.0 * cell - kDistanceTol) --a;
      if (a <= K) arrival = std::min(arrival, a * g.dt_s);
      if (l.s[K] > best_s + kDistanceTol || (l.s[K] > best_s - kDistanceTol && l.v[K] < best_v)) {
        best_s = l.s[K];
        best_v = l.v[K];
      }
    }
    if (arrival < HUGE_VAL) best.arrival_s = arrival;
    best.final_s = best_s;
    best.final_v = best_v;
    return best_s >= 0.0;
  };
  if (conflict_now) {
    best.status = SpeedPlanStatus::conflict;
    best.conflict_s = 0.0;
    int escape = K + 1;
    for (const Leaf& l : leaves) {
      if (l.last_conflict < K) escape = std::min(escape, l.last_conflict + 1);
    }
    if (escape <= K && best_from(escape)) best.clear_from_s = escape * g.dt_s;
    return best;
  }
  if (best_from(1)) {
    best.status = best.arrival_s ? SpeedPlanStatus::reaches_end : SpeedPlanStatus::clear_to_horizon;
    return best;
  }
  best.status = SpeedPlanStatus::conflict;
  for (const Leaf& l : leaves) best.conflict_s = std::max(best.conflict_s, l.first_conflict * g.dt_s);
  return best;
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

/// The plan is valid, achieves the reference's optimum, and its own conflicts agree with its status.
void expect_optimal(const Instance& in, const SpeedPlan& plan, const BruteForce& best) {
  expect_valid_profile(in, plan);
  ASSERT_EQ(to_string(plan.status), to_string(best.status));
  const std::optional<double> fc = first_conflict(in, plan);
  // The arrival, or the final state, of the best profile among those that count.
  const auto expect_best_end = [&] {
    ASSERT_EQ(plan.arrival_s.has_value(), best.arrival_s.has_value());
    if (best.arrival_s) {
      EXPECT_NEAR(*plan.arrival_s, *best.arrival_s, 1e-9);
    } else {
      EXPECT_NEAR(plan.s_m.back(), best.final_s, 1e-9);
      EXPECT_NEAR(plan.v_mps.back(), best.final_v, 1e-9);
    }
  };
  switch (best.status) {
    case SpeedPlanStatus::reaches_end:
    case SpeedPlanStatus::clear_to_horizon:
      expect_best_end();
      EXPECT_FALSE(fc.has_value());
      break;
    case SpeedPlanStatus::conflict:
      EXPECT_NEAR(*plan.conflict_s, best.conflict_s, 1e-9);
      ASSERT_TRUE(fc.has_value());
      EXPECT_NEAR(*fc, best.conflict_s, 1e-9);
      ASSERT_EQ(plan.clear_from_s.has_value(), best.clear_from_s.has_value());
      if (best.clear_from_s) {
        EXPECT_NEAR(*plan.clear_from_s, *best.clear_from_s, 1e-9);
        EXPECT_LT(*last_conflict(in, plan), *plan.clear_from_s - 1e-9);
        expect_best_end();
      }
      break;
  }
}

/// A small random instance: a short polyline, a few pedestrians walking near it with some wobble,
/// a coarse grid over a short horizon (every level sequence enumerable).
Instance random_instance(Random& rng) {
  Instance in;
  in.config.resolution_s = 0.25;
  in.config.horizon_s = 2.0;
  in.config.clearance_m = rng.uniform(0.3, 0.9);
  in.config.clearance_growth_mps = rng.uniform(0.0, 0.3);
  const int shape = rng.integer(0, 2);
  in.limits = shape == 0 ? SpeedLimits{1.0, 1.0, 2.0} : (shape == 1 ? SpeedLimits{1.0, 2.0, 1.0} : SpeedLimits{0.9, 1.5, 1.0});
  const SpeedGrid g = speed_grid(in.limits, in.config);
  const int v0_kind = rng.integer(0, 2);
  in.v0 = v0_kind == 0 ? 0.0 : (v0_kind == 1 ? rng.integer(0, g.top_level) * g.dv_mps : rng.uniform(0.0, in.limits.v_max_mps));
  const int corners = rng.integer(1, 4);
  in.path.push_back({0.0, 0.0});
  double heading = rng.uniform(-M_PI, M_PI);
  const double total = rng.uniform(0.1, 2.5);
  for (int c = 0; c < corners; ++c) {
    heading += rng.uniform(-1.2, 1.2);
    const Vec2 step = Vec2{std::cos(heading), std::sin(heading)} * (total / corners);
    in.path.push_back(in.path.back() + step);
    if (rng.integer(0, 5) == 0) in.path.push_back(in.path.back());  // a repeated point
  }
  const int peds = rng.integer(0, 3);
  const bool finer_rows = rng.integer(0, 1) == 1;
  in.crowd.dt_s = finer_rows ? in.config.resolution_s / 2.0 : in.config.resolution_s;
  in.crowd.steps = finer_rows ? 2 * g.steps : g.steps;
  in.crowd.count = static_cast<std::size_t>(peds);
  std::vector<Vec2> p0(peds), vel(peds);
  for (int i = 0; i < peds; ++i) {
    const Vec2 near = along(in.path, rng.uniform(0.0, total));
    const double a = rng.uniform(-M_PI, M_PI);
    const double speed = rng.uniform(0.0, 1.5);
    vel[i] = Vec2{std::cos(a), std::sin(a)} * speed;
    p0[i] = near - vel[i] * rng.uniform(0.0, 2.0) + Vec2{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)};
  }
  for (int k = 0; k <= in.crowd.steps; ++k) {
    for (int i = 0; i < peds; ++i) {
      const Vec2 wobble{rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)};
      in.crowd.positions.push_back(p0[i] + vel[i] * (k * in.crowd.dt_s) + wobble);
    }
  }
  return in;
}

/// Compares the plan of `count` seeded random instances with a reference's optimum, stopping at the
/// first failure (whose input the trace prints); returns how many had each optimal status, and
/// then how many started within a clearance but could leave it.
std::array<int, 4> compare_with_reference(Instance (*make)(Random&), BruteForce (*reference)(const Instance&),
                                          int count, std::uint64_t stride) {
  const std::uint64_t seed = testkit::test_seed();
  std::array<int, 4> by_status{0, 0, 0, 0};
  for (int c = static_cast<int>(testkit::test_first()); c < count; ++c) {
    Random rng(seed + stride * static_cast<std::uint64_t>(c));
    const Instance in = make(rng);
    SCOPED_TRACE("case " + std::to_string(c) + " (seed " + std::to_string(seed) + ")\n" + in.describe());
    const BruteForce best = reference(in);
    ++by_status[static_cast<std::size_t>(best.status)];
    if (best.clear_from_s) ++by_status[3];
    expect_optimal(in, in.plan(), best);
    if (::testing::Test::HasFailure()) break;
  }
  return by_status;
}

TEST(SpeedPlan, MatchesTheBruteForceOptimumOnSmallInstances) {
  const int count = testkit::test_count(300);
  const std::array<int, 4> by_status = compare_with_reference(random_instance, brute_force, count, 7919u);
  // The instances exercise every outcome, and robots that start within a clearance.
  for (const int n : by_status) EXPECT_GT(n, count / 50);
}

/// The same optimum by a plain dynamic programme over every (step, level, cell) state, with the
/// conflicts computed cell by cell: a slow reference for grids too large to enumerate.
BruteForce reference_sweep(const Instance& in) {
  const SpeedGrid g = speed_grid(in.limits, in.config);
  const int K = g.steps, J = g.top_level;
  const double off = in.v0 * g.dt_s / 2.0, cell = g.cell_m;
  const long cells = 2L * J * K + J + 1;
  std::vector<int> first;
  for (int j = 0; j <= J; ++j) {
    const double vj = j * g.dv_mps;
    if (vj - in.v0 <= in.limits.accel_mps2 * g.dt_s + 1e-9 && in.v0 - vj <= in.limits.brake_mps2 * g.dt_s + 1e-9)
      first.push_back(j);
  }
  const double end = std::max(path_length(in.path), off + first.front() * cell + grid_stop_m(g, first.front()));
  const auto feasible = [&](long n, int j) { return off + n * cell + grid_stop_m(g, j) <= end + kDistanceTol; };
  std::vector<std::vector<signed char>> conflict(K + 1, std::vector<signed char>(cells, -1));
  const auto conflicts = [&](int k, long n) {
    signed char& c = conflict[k][n];
    if (c < 0) c = in.conflicts(off + n * cell, k * g.dt_s) ? 1 : 0;
    return c == 1;
  };
  // reach[k][j][n]: a profile without conflicts at the steps from `checked` on is at cell n and
  // level j at step k. Returns the first step at which none is left, or 0.
  std::vector<std::vector<std::vector<char>>> reach(K + 1, std::vector<std::vector<char>>(J + 1, std::vector<char>(cells, 0)));
  const auto run = [&](int checked) {
    for (int k = 1; k <= K; ++k) {
      bool any = false;
      for (int j = 0; j <= J; ++j) {
        for (long n = 0; n < cells; ++n) {
          bool from = false;
          if (k == 1) {
            from = n == j && std::find(first.begin(), first.end(), j) != first.end();
          } else {
            for (int i = std::max(0, j - g.up_levels); i <= std::min(J, j + g.down_levels) && !from; ++i) {
              from = n - i - j >= 0 && reach[k - 1][i][n - i - j];
            }
          }
          reach[k][j][n] = from && feasible(n, j) && (k < checked || !conflicts(k, n));
          any = any || reach[k][j][n];
        }
      }
      if (!any) return k;
    }
    return 0;
  };
  BruteForce best;
  int checked = 1;
  const int k_fail = run(1);
  if (in.conflicts(0.0, 0.0)) {
    best.status = SpeedPlanStatus::conflict;
    best.conflict_s = 0.0;
    if (k_fail > 0) {
      // The earliest step from which a profile can be clear to the horizon, by bisection.
      if (K < 2 || run(K) > 0) return best;
      int lo = 2, hi = K;
      while (lo < hi) {
        const int mid = (lo + hi) / 2;
        if (run(mid) == 0) {
          hi = mid;
        } else {
          lo = mid + 1;
        }
      }
      checked = lo;
      run(checked);
    }
    best.clear_from_s = checked * g.dt_s;
  } else if (k_fail > 0) {
    best.status = SpeedPlanStatus::conflict;
    best.conflict_s = k_fail * g.dt_s;
    return best;
  }
  double arrival = HUGE_VAL;
  for (long n = 0; n < cells; ++n) {
    if (!(end - (off + n * cell) < 2.0 * cell - kDistanceTol) || !feasible(n, 0) || !reach[K][0][n]) continue;
    int a = K;
    while (a > 1 && reach[a - 1][0][n]) --a;
    if (a == 1 && n == 0 && in.v0 == 0.0) a = 0;
    arrival = std::min(arrival, a * g.dt_s);
  }
  if (arrival < HUGE_VAL) {
    if (!best.clear_from_s) best.status = SpeedPlanStatus::reaches_end;
    best.arrival_s = arrival;
    return best;
  }
  if (!best.clear_from_s) best.status = SpeedPlanStatus::clear_to_horizon;
  best.final_s = -1.0;
  for (long n = cells - 1; n >= 0 && best.final_s < 0.0; --n) {
    for (int j = 0; j <= J; ++j) {
      if (reach[K][j][n]) {
        best.final_s = off + n * cell;
        best.final_v = j * g.dv_mps;
        break;
      }
    }
  }
  return best;
}

/// A larger random instance: the default grid (or a fast robot whose speed levels span more than
/// a word of cells) along a longer path through up to a dozen pedestrians.
Instance larger_instance(Random& rng) {
  Instance in;
  const bool fast = rng.integer(0, 3) == 0;
  if (fast) {
    in.limits = SpeedLimits{15.0, 1.0, 2.0};
    in.config.horizon_s = 1.0;
  }
  in.config.clearance_m = rng.uniform(0.5, 1.5);
  in.config.clearance_growth_mps = rng.uniform(0.0, 0.3);
  in.v0 = rng.integer(0, 3) == 0 ? 0.0 : rng.uniform(0.0, in.limits.v_max_mps);
  const double total = rng.uniform(0.2, fast ? 25.0 : 10.0);
  const int corners = rng.integer(1, 6);
  in.path.push_back({rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)});
  double heading = rng.uniform(-M_PI, M_PI);
  for (int c = 0; c < corners; ++c) {
    heading += rng.uniform(-1.0, 1.0);
    in.path.push_back(in.path.back() + Vec2{std::cos(heading), std::sin(heading)} * (total / corners));
  }
  const int peds = rng.integer(0, 12);
  const SpeedGrid g = speed_grid(in.limits, in.config);
  std::vector<Vec2> p0, vel;
  for (int i = 0; i < peds; ++i) {
    const double a = rng.uniform(-M_PI, M_PI);
    vel.push_back(Vec2{std::cos(a), std::sin(a)} * rng.uniform(0.0, 1.6));
    p0.push_back(along(in.path, rng.uniform(0.0, total)) - vel.back() * rng.uniform(0.0, in.config.horizon_s) +
                 Vec2{rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)});
  }
  in.crowd = walking(p0, vel, g.dt_s, g.steps);
  return in;
}

TEST(SpeedPlan, MatchesAPlainSweepOfEveryStateOnLargerGrids) {
  const std::array<int, 4> by_status =
      compare_with_reference(larger_instance, reference_sweep, testkit::test_count(40), 104729u);
  // The instances exercise conflict-free profiles and conflicts.
  EXPECT_GT(by_status[0] + by_status[1], 0);
  EXPECT_GT(by_status[2], 0);
}

TEST(SpeedPlan, AReusedPlannerGivesThePlansOfFreshCalls) {
  Random rng(testkit::test_seed() + 1);
  SpeedPlanner planner(SpeedPlanConfig{0.6, 0.2, 2.0, 0.25});
  SpeedPlan reused;
  for (int c = 0; c < 100; ++c) {
    Instance in = random_instance(rng);
    in.config = planner.config();
    SCOPED_TRACE(in.describe());
    planner.plan(in.path, in.v0, in.limits, in.crowd, reused);
    const SpeedPlan fresh = in.plan();
    ASSERT_EQ(reused.status, fresh.status);
    ASSERT_EQ(reused.s_m, fresh.s_m);
    ASSERT_EQ(reused.v_mps, fresh.v_mps);
    ASSERT_EQ(reused.path.points, fresh.path.points);
    ASSERT_EQ(reused.path.times_s, fresh.path.times_s);
  }
}

/// A straight path along +x from the origin, `length` long, with the default grid (0.1 s, 5 s).
Instance straight(double length, double v0, PredictedCrowd crowd) {
  Instance in;
  in.path = {{0.0, 0.0}, {length / 2.0, 0.0}, {length, 0.0}};
  in.v0 = v0;
  in.crowd = std::move(crowd);
  return in;
}

/// When the profile first reaches distance s (linear between grid times), or infinity.
double time_at_distance(const SpeedPlan& plan, double s) {
  for (std::size_t k = 1; k < plan.s_m.size(); ++k) {
    if (plan.s_m[k] >= s) {
      const double ds = plan.s_m[k] - plan.s_m[k - 1];
      return plan.dt_s * (static_cast<double>(k - 1) + (ds > 0.0 ? (s - plan.s_m[k - 1]) / ds : 1.0));
    }
  }
  return HUGE_VAL;
}

/// The time-stamped path keeps the clearance at every grid time and the collision distance between.
void expect_clear_of_the_crowd(const Instance& in, const SpeedPlan& plan) {
  for (std::size_t k = 0; k < plan.s_m.size(); ++k) {
    const double t = k * plan.dt_s;
    const Vec2 q = timed_point(plan.path, t);
    for (std::size_t i = 0; i < in.crowd.count; ++i) {
      EXPECT_GE(distance(q, predicted(in.crowd, i, t)), in.clearance(t)) << "pedestrian " << i << " at " << t << " s";
    }
  }
  for (double t = 0.0; t <= in.config.horizon_s; t += 0.01) {
    const Vec2 q = timed_point(plan.path, t);
    for (std::size_t i = 0; i < in.crowd.count; ++i) {
      EXPECT_GE(distance(q, predicted(in.crowd, i, t)), kCollisionM) << "pedestrian " << i << " at " << t << " s";
    }
  }
}

TEST(SpeedPlan, WaitsForAPedestrianCrossingTheRobotsWayFirst) {
  // The pedestrian crosses x = 3 at t = 2.5 s; driving on at 1 m/s the robot would meet them there.
  const Instance in = straight(20.0, 1.0, walking({{3.0, -3.25}}, {{0.0, 1.3}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_GT(time_at_distance(plan, 3.0), 2.5) << "the pedestrian passes first";
  EXPECT_LT(plan.command_speed_mps, 1.0) << "it slows down at once";
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, PassesInFrontOfAPedestrianWhoArrivesLater) {
  // The robot at full speed passes x = 2 at 1.67 s, well before the pedestrian reaches the path
  // there at 4.6 s; waiting for them would lose distance.
  const Instance in = straight(20.0, 1.2, walking({{2.0, -6.0}}, {{0.0, 1.3}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_LT(time_at_distance(plan, 2.0), 6.0 / 1.3) << "the robot passes first";
  EXPECT_NEAR(plan.s_m.back(), 6.0, 1e-9) << "at full speed throughout";
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, APedestrianWalkingDownThePathAtTheRobotLeavesNoConflictFreeProfile) {
  // At rest at the start the robot keeps the clearance 1.3 + 0.3 t from the pedestrian at 6 - 1.3 t
  // until 6 - 1.3 t < 1.3 + 0.3 t, i.e. t > 2.9375 s: the latest first conflict is at 3.0 s.
  const Instance in = straight(20.0, 0.0, walking({{6.0, 0.0}}, {{-1.3, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::conflict);
  ASSERT_TRUE(plan.conflict_s.has_value());
  EXPECT_NEAR(*plan.conflict_s, 3.0, 1e-9);
  EXPECT_EQ(plan.v_mps.back(), 0.0) << "it ends at rest";
  EXPECT_LT(plan.s_m.back(), 0.1);
  EXPECT_EQ(to_string(plan.status), "conflict");
}

TEST(SpeedPlan, WithNobodyAroundItDrivesAtFullSpeedAndStopsAtTheEnd) {
  // 4 m: 1.2 s accelerating (0.72 m), 0.6 s braking (0.36 m), 2.43 s cruising: 4.23 s at best in
  // continuous time; the grid stops within two cells of the end.
  const Instance in = straight(4.0, 0.0, walking({}, {}, 0.1, 0));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  ASSERT_EQ(plan.status, SpeedPlanStatus::reaches_end);
  EXPECT_EQ(to_string(plan.status), "reaches_end");
  EXPECT_GE(*plan.arrival_s, (4.0 - 1.08) / 1.2 + 1.8 - 1e-9);
  EXPECT_LE(*plan.arrival_s, (4.0 - 1.08) / 1.2 + 1.8 + 0.2);
  const SpeedGrid g = speed_grid(in.limits, in.config);
  EXPECT_LE(plan.s_m.back(), 4.0 + kDistanceTol);
  EXPECT_GT(plan.s_m.back(), 4.0 - 2.0 * g.cell_m);
  EXPECT_NEAR(*std::max_element(plan.v_mps.begin(), plan.v_mps.end()), 1.2, 1e-9);
  for (std::size_t k = 1; k <= 12; ++k) EXPECT_NEAR(plan.v_mps[k], 0.1 * k, 1e-9) << "full acceleration, step " << k;
  EXPECT_NEAR(plan.path.points.back().x, plan.s_m.back(), 1e-9);
}

TEST(SpeedPlan, WithNobodyAroundOnALongPathItReachesTheHorizonAtFullSpeed) {
  const Instance in = straight(50.0, 0.0, walking({}, {}, 0.1, 0));
  const SpeedPlan plan = in.plan();
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_EQ(to_string(plan.status), "clear_to_horizon");
  EXPECT_NEAR(plan.s_m.back(), 0.72 + 3.8 * 1.2, 1e-9);
  EXPECT_NEAR(plan.v_mps.back(), 1.2, 1e-9);
  EXPECT_NEAR(plan.command_speed_mps, 0.1, 1e-9);
}

TEST(SpeedPlan, AFastRobotOnAPathShorterThanItsBrakingDistanceBrakesAtOnce) {
  // From 1.2 m/s braking at 2 m/s^2 takes 0.36 m; the path is 0.2 m long.
  const Instance in = straight(0.2, 1.2, walking({}, {}, 0.1, 0));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::reaches_end);
  for (std::size_t k = 1; k <= 6; ++k) EXPECT_NEAR(plan.v_mps[k], 1.2 - 0.2 * k, 1e-9) << "step " << k;
  EXPECT_NEAR(plan.s_m.back(), 0.36, 1e-9);
  EXPECT_NEAR(*plan.arrival_s, 0.6, 1e-9);
}

TEST(SpeedPlan, AFastRobotBeforeAStandingPedestrianBrakesAtOnceWithinItsLimit) {
  // From 1.2 m/s braking at once at 2 m/s^2 stops at 0.36 m; the pedestrian standing on the path at
  // 3.2 m allows at most 3.2 - 2.8 = 0.4 m (the clearance at 5 s is 2.8 m), and a first step to
  // 1.1 m/s or more stops at 0.42 m at the soonest: the robot must brake fully at once.
  const Instance in = straight(20.0, 1.2, walking({{3.2, 0.0}}, {{0.0, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_NEAR(plan.command_speed_mps, 1.0, 1e-9);
  EXPECT_LE(plan.s_m.back(), 0.4 + kDistanceTol);
  EXPECT_GE(plan.s_m.back(), 0.36 - kDistanceTol);
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, ARobotAlreadyInsideAClearanceReportsAConflictNow) {
  const Instance in = straight(10.0, 0.5, walking({{0.0, 1.0}}, {{0.0, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::conflict);
  EXPECT_EQ(plan.conflict_s, 0.0);
}

TEST(SpeedPlan, ARobotStartingWithinAClearanceLeavesTheConflictSoonestThenDrivesOn) {
  // A pedestrian 1.12 m away walks off the path at 1.3 m/s. At rest the robot keeps
  // 1.3 + 0.3 t from them once 1.6 t^2 + 1.82 t - 0.44 >= 0, i.e. from t = 0.205 s: the third step;
  // driving on first would only bring it nearer.
  const Instance in = straight(20.0, 0.0, walking({{0.5, 1.0}}, {{0.0, 1.3}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  EXPECT_EQ(plan.status, SpeedPlanStatus::conflict);
  EXPECT_EQ(plan.conflict_s, 0.0);
  ASSERT_TRUE(plan.clear_from_s.has_value());
  EXPECT_NEAR(*plan.clear_from_s, 0.3, 1e-9);
  EXPECT_LT(*last_conflict(in, plan), 0.3 - 1e-9);
  EXPECT_GT(plan.s_m.back(), 4.0) << "then it drives on";
}

TEST(SpeedPlan, AStandingPedestrianAtTheEndIsWaitedShortOf) {
  // The robot cannot rest at the end (inside the clearance): the best is to stop short of it.
  const Instance in = straight(3.0, 0.0, walking({{3.0, 0.5}}, {{0.0, 0.0}}, 0.1, 50));
  const SpeedPlan plan = in.plan();
  SCOPED_TRACE(in.describe());
  expect_valid_profile(in, plan);
  // At rest at s it keeps sqrt((3 - s)^2 + 0.5^2) >= 2.8 m (the clearance at 5 s) for s <= 0.245 m.
  EXPECT_EQ(plan.status, SpeedPlanStatus::clear_to_horizon);
  EXPECT_LE(plan.s_m.back(), 3.0 - std::sqrt(2.8 * 2.8 - 0.25) + 1e-9);
  EXPECT_GT(plan.s_m.back(), 3.0 - std::sqrt(2.8 * 2.8 - 0.25) - 0.02);
  expect_clear_of_the_crowd(in, plan);
}

TEST(SpeedPlan, APathOfOnePointKeepsTheRobotThere) {
  const Instance in{{{1.0, 2.0}}, 0.0, {}, walking({}, {}, 0.1, 0), {}};
  const SpeedPlan plan = in.plan();
  EXPECT_EQ(plan.status, SpeedPlanStatus::reaches_end);
  EXPECT_EQ(plan.arrival_s, 0.0);
  EXPECT_EQ(plan.s_m.back(), 0.0);
  ASSERT_EQ(plan.path.points.size(), 1u);
  EXPECT_EQ(plan.path.points[0], (Vec2{1.0, 2.0}));
}

TEST(SpeedPlan, PredictionsOnAFinerGridThanThePlansAreInterpolated) {
  // Rows every 0.05 s: the same plan as rows every 0.1 s of the same walk.
  const Instance coarse = straight(20.0, 1.0, walking({{3.0, -3.25}}, {{0.0, 1.3}}, 0.1, 50));
  const Instance fine = straight(20.0, 1.0, walking({{3.0, -3.25}}, {{0.0, 1.3}}, 0.05, 100));
  EXPECT_EQ(coarse.plan().s_m, fine.plan().s_m);
}

std::string thrown_by(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(SpeedPlan, AMovedFromPlannerRefusesToPlan) {
  SpeedPlanner a;
  SpeedPlanner b(std::move(a));
  const Instance in = straight(3.0, 0.0, walking({}, {}, 0.1, 0));
  SpeedPlan out;
  EXPECT_THROW(a.plan(in.path, in.v0, in.limits, in.crowd, out), std::logic_error);  // NOLINT(bugprone-use-after-move)
  b.plan(in.path, in.v0, in.limits, in.crowd, out);
  EXPECT_EQ(out.status, SpeedPlanStatus::reaches_end);
}

TEST(SpeedPlan, BadConfigsAreRejectedNamingTheField) {
  const auto with = [](auto edit) {
    SpeedPlanConfig c;
    edit(c);
    return thrown_by([&] { SpeedPlanner p(c); });
  };
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.clearance_m = 0.0; }).find("clearance_m"), std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.clearance_growth_mps = -1.0; }).find("clearance_growth_mps"),
            std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.horizon_s = NAN; }).find("horizon_s"), std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.horizon_s = 0.05; }).find("horizon_s"), std::string::npos);
  EXPECT_NE(with([](SpeedPlanConfig& c) { c.resolution_s = 0.0; }).find("resolution_s"), std::string::npos);
  SpeedPlanConfig too_fine;
  too_fine.resolution_s = 1e-3;
  too_fine.horizon_s = 600.0;
  EXPECT_NE(thrown_by([&] { (void)speed_grid(SpeedLimits{}, too_fine); }).find("horizon_s / resolution_s"),
            std::string::npos);
  const Instance ok = straight(5.0, 0.0, walking({}, {}, 0.1, 0));
  const auto limits = [&](SpeedLimits l) { return thrown_by([&] { (void)plan_speed(ok.path, 0.0, l, ok.crowd); }); };
  EXPECT_NE(limits({0.0, 1.0, 1.0}).find("v_max_mps"), std::string::npos);
  EXPECT_NE(limits({1.0, -1.0, 1.0}).find("accel_mps2"), std::string::npos);
  EXPECT_NE(limits({1.0, 1.0, INFINITY}).find("brake_mps2"), std::string::npos);
  EXPECT_NE(limits({1e3, 1e-3, 1.0}).find("speed levels"), std::string::npos);
  EXPECT_EQ(speed_plan_params().size(), 4u);
}

TEST(SpeedPlan, BadInputIsRejectedWithAOneLineMessage) {
  const Instance ok = straight(5.0, 0.5, walking({{2.0, 3.0}}, {{0.0, 0.0}}, 0.1, 50));
  const auto run = [](const Instance& in) { return thrown_by([&] { (void)in.plan(); }); };
  EXPECT_EQ(run(ok), "(nothing thrown)");
  Instance bad = ok;
  bad.path.clear();
  EXPECT_NE(run(bad).find("no points"), std::string::npos);
  bad = ok;
  bad.path[1].x = NAN;
  EXPECT_NE(run(bad).find("path point 1"), std::string::npos);
  bad = ok;
  bad.v0 = -0.1;
  EXPECT_NE(run(bad).find("v0"), std::string::npos);
  bad.v0 = 1.3;
  EXPECT_NE(run(bad).find("v0"), std::string::npos);
  bad.v0 = 1.2 * (1.0 + 1e-12);  // a rounding above v_max is v_max
  EXPECT_EQ(run(bad), "(nothing thrown)");
  EXPECT_EQ(bad.plan().v_mps[0], 1.2);
  bad = ok;
  bad.crowd.positions.pop_back();
  EXPECT_NE(run(bad).find("positions"), std::string::npos);
  bad = ok;
  bad.crowd.positions[7] = {INFINITY, 0.0};
  EXPECT_NE(run(bad).find("pedestrian 0 at row 7"), std::string::npos);
  bad = ok;
  bad.crowd = walking({{2.0, 3.0}}, {{0.0, 0.0}}, 0.1, 40);
  EXPECT_NE(run(bad).find("before the horizon"), std::string::npos);
  bad.crowd.dt_s = 0.0;
  EXPECT_NE(run(bad).find("dt_s"), std::string::npos);
  for (const std::string& m : {run(bad)}) EXPECT_EQ(m.find('\n'), std::string::npos);
}

/// Every number of the plan is finite and its times never go back.
void expect_finite(const SpeedPlan& plan) {
  for (const double v : plan.s_m) EXPECT_TRUE(std::isfinite(v));
  for (const double v : plan.v_mps) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(plan.command_speed_mps));
  for (const Vec2 p : plan.path.points) EXPECT_TRUE(is_finite(p));
  for (std::size_t i = 0; i < plan.path.times_s.size(); ++i) {
    EXPECT_TRUE(std::isfinite(plan.path.times_s[i]));
    if (i > 0) {
      EXPECT_GE(plan.path.times_s[i], plan.path.times_s[i - 1]);
    }
  }
  EXPECT_TRUE(std::isfinite(plan.path.length_m));
  EXPECT_TRUE(std::isfinite(plan.path.duration_s));
}

TEST(SpeedPlan, ExtremeButValidInputGivesFinitePlans) {
  struct Case {
    const char* what;
    std::vector<Vec2> path;
    double v0;
    SpeedLimits limits;
    SpeedPlanConfig config;
    std::vector<Vec2> peds;
    std::vector<Vec2> vel;
  };
  const double big = 1e9;
  const std::vector<Case> cases{
      {"coordinates at 1e9 m", {{big, big}, {-big, big}}, 1.0, {}, {}, {{big - 1.0, big}}, {{0.0, 0.0}}},
      {"a pedestrian 1e9 m away", {{0.0, 0.0}, {5.0, 0.0}}, 0.0, {}, {}, {{big, -big}}, {{-1.0, 1.0}}},
      {"the fastest limits over the longest horizon", {{0.0, 0.0}, {1e5, 0.0}}, 1e3, {1e3, 1e3, 1e3},
       {1.0, 0.0, 600.0, 1.0}, {{5e4, -10.0}}, {{0.0, 1.0}}},
      {"the slowest limits", {{0.0, 0.0}, {0.01, 0.0}}, 0.0, {1e-3, 1e-3, 1e-3}, {1.0, 0.0, 5.0, 1.0},
       {{0.005, 2.0}}, {{0.0, -1.0}}},
      {"a tiny path and a pedestrian on it", {{0.0, 0.0}, {1e-12, 0.0}}, 0.5, {}, {}, {{0.0, 0.5}}, {{0.0, 0.0}}},
      {"a huge clearance", {{0.0, 0.0}, {3.0, 4.0}}, 0.3, {}, {1e3, 1e3, 5.0, 0.1}, {{100.0, 100.0}}, {{0.0, 0.0}}},
      {"braking weaker than accelerating by far", {{0.0, 0.0}, {30.0, 0.0}}, 1.2, {1.2, 100.0, 0.5}, {},
       {{5.0, -2.0}}, {{0.0, 1.0}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const SpeedGrid g = speed_grid(c.limits, c.config);
    const PredictedCrowd crowd = walking(c.peds, c.vel, g.dt_s, g.steps);
    const SpeedPlan plan = plan_speed(c.path, c.v0, c.limits, crowd, c.config);
    expect_finite(plan);
    EXPECT_EQ(plan.s_m.size(), static_cast<std::size_t>(g.steps) + 1);
  }
}

}  // namespace
}  // namespace dynchan
