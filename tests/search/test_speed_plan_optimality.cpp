// SPDX-License-Identifier: MIT
// The speed planner against slow references: an enumeration of every level sequence on small
// grids, and a plain state-by-state sweep on larger ones; and a reused planner against fresh calls.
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

#include "dynchan/search/speed_plan.hpp"
#include "testkit/speed_plan_cases.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using namespace testkit;

/// The best objective over every sequence of speed levels on the grid, by enumeration.
struct BruteForce {
  SpeedPlanStatus status = SpeedPlanStatus::conflict;
  std::optional<double> arrival_s;  // the earliest arrival, among the profiles that count
  double final_s = 0.0;             // otherwise the greatest distance at the horizon
  double final_v = 0.0;             //   and the lowest speed there
  double conflict_s = 0.0;          // conflict: the latest first conflict
  std::optional<double> clear_from_s;  // conflict at t = 0: the earliest step from which any profile is clear
};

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

}  // namespace
}  // namespace dynchan
