// SPDX-License-Identifier: MIT
// What the stages of the speed planner hand one another (internal, not installed): the grid's
// bitsets, the path's pieces and the working memory kept from call to call. SpeedPlanner::plan()
// (speed_plan.cpp) runs the stages: the problem on the grid (speed_plan_problem.cpp: the path, the
// reach, the cells the crowd leaves free), the sweep and the choice of the final state
// (speed_plan_sweep.cpp), and the profile traced back and written (speed_plan_profile.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "dynchan/search/speed_plan.hpp"

namespace dynchan {

namespace speed_plan_detail {

using Word = std::uint64_t;
constexpr int kWordBits = 64;

/// Largest magnitude accepted for a coordinate or a speed (as plan() accepts for a scene).
constexpr double kMaxValue = 1e9;
/// Slack when a ratio of limits is rounded to whole levels or cells, so that e.g. 1.2 / 0.1 gives
/// 12 levels despite rounding.
constexpr double kLevelSlack = 1e-9;
/// Directions whose cross product (of unit vectors) is below this are one straight line.
constexpr double kCollinearSin = 1e-12;

inline std::string number(double v) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%g", v);
  return buf.data();
}

/// A straight piece of the path: from `a` along the unit vector `u` (zero for a path without
/// length) over [s0, s0 + len] of the path's distance.
struct Segment {
  Vec2 a;
  Vec2 u;
  double s0 = 0.0;
  double len = 0.0;
  Vec2 lo;  // bounding box
  Vec2 hi;
};

/// Bounding boxes.
struct Box {
  Vec2 lo{HUGE_VAL, HUGE_VAL};
  Vec2 hi{-HUGE_VAL, -HUGE_VAL};
  void add(Vec2 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  [[nodiscard]] bool overlaps(Vec2 olo, Vec2 ohi, double margin) const {
    return olo.x < hi.x + margin && ohi.x > lo.x - margin && olo.y < hi.y + margin && ohi.y > lo.y - margin;
  }
};

/// Where a time of the speed grid falls in the crowd's rows: row i0, and the fraction f towards
/// row i0 + 1 (0 on a row).
struct RowTime {
  int i0 = 0;
  double f = 0.0;
};

inline bool test_bit(const Word* bits, long n) { return ((bits[n / kWordBits] >> (n % kWordBits)) & 1u) != 0; }


}  // namespace speed_plan_detail

/// One call's problem and the search's working memory, kept from call to call.
struct SpeedPlanner::Workspace {
  using Word = speed_plan_detail::Word;
  using Segment = speed_plan_detail::Segment;
  using Box = speed_plan_detail::Box;
  using RowTime = speed_plan_detail::RowTime;

  /// What the sweep found and what the profile is made of.
  struct Outcome {
    SpeedPlanStatus status = SpeedPlanStatus::conflict;  // of the profile, t = 0 aside
    int first_checked = 1;  // the first step whose conflicts count
    int k_fail = 0;         // the first checked step no profile passes conflict-free (0: none)
    int k_arrival = -1;     // reaches_end: the step from which the robot rests at the end
    int k_last = 0;         // the chosen state's step: traced back before it, completed after it
  };

  // --- The call's problem. ---
  SpeedGrid g;
  SpeedPlanConfig config;
  const PredictedCrowd* crowd = nullptr;
  double v0 = 0.0;
  double offset = 0.0;   // every distance after the first step is offset + n * cell
  int first_lo = 0;      // the levels the first step can reach
  int first_hi = 0;
  double end_m = 0.0;    // the path's end (continued if the robot cannot stop before it)
  long n_end = 0;        // the last cell at or before end_m
  long cells = 0;        // cells searched: 0 .. cells - 1
  int words = 0;         // words of a bitset over m (n = level + 2 m)
  bool conflict_now = false;  // the robot is within someone's clearance at t = 0
  // The path without repeated points and with collinear runs merged, its distances, the pieces
  // within the horizon's reach and their bounding box.
  std::vector<Vec2> points;
  std::vector<double> dist;
  std::vector<Segment> segments;
  Box window;
  std::vector<long> stop_cells;  // per level: cells braking at once to rest takes
  std::vector<long> reach_lo;    // per step: the fewest cells reachable (braking at once)
  std::vector<long> reach_hi;    // per step: the most (accelerating at once)
  std::vector<RowTime> rows;     // per step: where it falls among the crowd's rows
  // Pedestrians near the path's reach, and the segments each may come within clearance of.
  std::vector<std::size_t> near_peds;
  std::vector<std::size_t> near_first;  // into near_segs, one more entry than near_peds
  std::vector<int> near_segs;

  // --- The sweep. ---
  std::vector<Word> free;        // per step: the free cells n = 2 c, then n = 2 c + 1, by bit c
  int free_steps = 0;            // steps whose free cells are computed (1 .. free_steps)
  std::vector<std::array<bool, 2>> end_free;  // per step: are cells n_end - 1 and n_end free?
  std::vector<Word> reach;       // per (step, level): the reachable m, `words` words
  std::vector<char> nonempty;    // per (step, level)
  std::vector<std::pair<int, int>> step_words;  // per step: the words its states may occupy
  std::vector<Word> shifted;     // per level: the previous step's states, shifted
  std::vector<const Word*> sources;  // the shifted states a level is reached from
  std::vector<Word> zeros;           // a row of zero words
  int unchecked_steps = 0;       // leading steps whose states are those of a sweep checking none
  // The chosen profile: level and cell per step.
  std::vector<int> level;
  std::vector<long> cell;

  void prepare(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits);
  void prepare_crowd();
  [[nodiscard]] double clearance(int k) const { return config.clearance_m + config.clearance_growth_mps * k * g.dt_s; }
  [[nodiscard]] std::size_t slot(int k, int j) const { return static_cast<std::size_t>(k) * (g.top_level + 1) + j; }
  [[nodiscard]] Word* bits(int k, int j) { return reach.data() + slot(k, j) * static_cast<std::size_t>(words); }
  [[nodiscard]] const Word* bits(int k, int j) const {
    return reach.data() + slot(k, j) * static_cast<std::size_t>(words);
  }
  /// The last cell level j may occupy: from it the robot still stops at or before the end.
  [[nodiscard]] long last_cell(int j) const { return std::min(cells - 1, n_end - stop_cells[j]); }
  /// The free cells of step k, of parity p (computed on first use).
  const Word* free_cells(int k, int p);
  bool cell_free(int k, long n) { return speed_plan_detail::test_bit(free_cells(k, static_cast<int>(n % 2)), n / 2); }
  void compute_free(int k);
  int sweep(int first_checked);
  void sweep_step(int k, bool checked);
  [[nodiscard]] bool reachable(int k, int j, long n) const;
  [[nodiscard]] long farthest(int k, int j) const;
  Outcome search();
  void choose(Outcome& o);
  void trace_back(const Outcome& o);
  void write(const Outcome& o, SpeedPlan& out) const;
};

}  // namespace dynchan
