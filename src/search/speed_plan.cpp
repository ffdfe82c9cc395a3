// SPDX-License-Identifier: MIT
// The speed planner: a breadth-first sweep of the path's distance-time plane in which the distances
// reachable at one time and one speed level are a bitset, and a step is shifts, ORs and one AND
// with the cells that step leaves free (docs/design.md, "Speed planning").
#include "dynchan/speed_plan.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynchan/tolerances.hpp"

namespace dynchan {

namespace {

using Word = std::uint64_t;
constexpr int kWordBits = 64;

/// Largest magnitude accepted for a coordinate or a speed (as plan() accepts for a scene).
constexpr double kMaxValue = 1e9;
/// Slack when a ratio of limits is rounded to whole levels or cells, so that e.g. 1.2 / 0.1 gives
/// 12 levels despite rounding.
constexpr double kLevelSlack = 1e-9;
/// Directions whose cross product (of unit vectors) is below this are one straight line.
constexpr double kCollinearSin = 1e-12;

std::string number(double v) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%g", v);
  return buf.data();
}

/// Throws std::invalid_argument naming owner.name when v is not finite or outside the range.
void check_field(std::string_view owner, std::string_view name, double v, double min, bool min_exclusive,
                 double max) {
  const bool too_low = min_exclusive ? !(v > min) : !(v >= min);
  if (!std::isfinite(v) || too_low || v > max) {
    throw std::invalid_argument(std::string(owner) + "." + std::string(name) + " = " + number(v) +
                                " is out of range (" + (min_exclusive ? "> " : ">= ") + number(min) +
                                ", <= " + number(max) + ")");
  }
}

/// Largest value of each speed limit (m/s, m/s^2).
constexpr double kMaxLimit = 1e3;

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

/// Squared distance from p to the box (0 inside).
double box_distance_sq(Vec2 p, Vec2 lo, Vec2 hi) {
  const double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
  const double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
  return dx * dx + dy * dy;
}

/// Where a time of the speed grid falls in the crowd's rows: row i0, and the fraction f towards
/// row i0 + 1 (0 on a row).
struct RowTime {
  int i0 = 0;
  double f = 0.0;
};

Vec2 crowd_at(const PredictedCrowd& crowd, RowTime rt, std::size_t i) {
  const Vec2 p = crowd.at(rt.i0, i);
  return rt.f == 0.0 ? p : lerp(p, crowd.at(rt.i0 + 1, i), rt.f);
}

}  // namespace

std::span<const SpeedPlanParam> speed_plan_params() {
  static const std::array<SpeedPlanParam, 4> params{{
      {"clearance_m", &SpeedPlanConfig::clearance_m, "m", 0.0, true, 1e3,
       "centre-to-centre distance kept from every predicted pedestrian at look-ahead 0"},
      {"clearance_growth_mps", &SpeedPlanConfig::clearance_growth_mps, "m/s", 0.0, false, 1e3,
       "added to the clearance per second of look-ahead"},
      {"horizon_s", &SpeedPlanConfig::horizon_s, "s", 0.0, true, 600.0, "how far ahead the profile is planned"},
      {"resolution_s", &SpeedPlanConfig::resolution_s, "s", 1e-3, false, 10.0, "time step of the grid"},
  }};
  return params;
}

void validate(const SpeedPlanConfig& config) {
  for (const SpeedPlanParam& p : speed_plan_params()) {
    check_field("SpeedPlanConfig", p.name, config.*(p.member), p.min, p.min_exclusive, p.max);
  }
  if (config.horizon_s < config.resolution_s) {
    throw std::invalid_argument("SpeedPlanConfig.horizon_s = " + number(config.horizon_s) +
                                " is shorter than one step (resolution_s = " + number(config.resolution_s) + ")");
  }
}

void validate(const SpeedLimits& limits) {
  check_field("SpeedLimits", "v_max_mps", limits.v_max_mps, 0.0, true, kMaxLimit);
  check_field("SpeedLimits", "accel_mps2", limits.accel_mps2, 0.0, true, kMaxLimit);
  check_field("SpeedLimits", "brake_mps2", limits.brake_mps2, 0.0, true, kMaxLimit);
}

SpeedGrid speed_grid(const SpeedLimits& limits, const SpeedPlanConfig& config) {
  validate(config);
  validate(limits);
  SpeedGrid g;
  g.dt_s = config.resolution_s;
  const double steps = std::floor(config.horizon_s / g.dt_s + kLevelSlack);
  if (steps > kMaxSpeedPlanSteps) {
    throw std::invalid_argument("SpeedPlanConfig.horizon_s / resolution_s = " + number(steps) + " steps exceeds " +
                                std::to_string(kMaxSpeedPlanSteps));
  }
  g.steps = static_cast<int>(steps);
  const double a_unit = std::min(limits.accel_mps2, limits.brake_mps2);
  g.dv_mps = a_unit * g.dt_s;
  const double levels = std::floor(limits.v_max_mps / g.dv_mps + kLevelSlack);
  if (levels > kMaxSpeedLevels) {
    throw std::invalid_argument("SpeedLimits.v_max_mps / (min(accel, brake) * resolution_s) = " + number(levels) +
                                " speed levels exceeds " + std::to_string(kMaxSpeedLevels));
  }
  if (levels < 1.0) {
    throw std::invalid_argument("SpeedLimits.v_max_mps = " + number(limits.v_max_mps) +
                                " is below one speed level (min(accel, brake) * resolution_s = " + number(g.dv_mps) +
                                " m/s)");
  }
  g.top_level = static_cast<int>(levels);
  g.up_levels = static_cast<int>(std::floor(limits.accel_mps2 / a_unit + kLevelSlack));
  g.down_levels = static_cast<int>(std::floor(limits.brake_mps2 / a_unit + kLevelSlack));
  g.cell_m = g.dv_mps * g.dt_s / 2.0;
  // The distance cells reachable within the horizon: at most 2 * top_level per step.
  const double cells = 2.0 * g.top_level * static_cast<double>(g.steps) + 2.0;
  const double words = static_cast<double>(g.steps + 1) * (g.top_level + 1) * std::ceil(cells / kWordBits);
  if (words > kMaxSpeedPlanWords) {
    throw std::invalid_argument("SpeedPlanConfig.resolution_s = " + number(g.dt_s) +
                                " makes the grid too large for the horizon and limits (" + number(words) +
                                " words of 64 cells, at most " + number(kMaxSpeedPlanWords) + ")");
  }
  return g;
}

std::string_view to_string(SpeedPlanStatus status) {
  switch (status) {
    case SpeedPlanStatus::reaches_end: return "reaches_end";
    case SpeedPlanStatus::clear_to_horizon: return "clear_to_horizon";
    case SpeedPlanStatus::conflict: return "conflict";
  }
  return "unknown";
}


namespace {

bool test_bit(const Word* bits, long n) { return ((bits[n / kWordBits] >> (n % kWordBits)) & 1u) != 0; }

/// Clears bits [from, to] of `bits`.
void clear_range(Word* bits, long from, long to) {
  if (from > to) return;
  const long w0 = from / kWordBits, w1 = to / kWordBits;
  const Word m0 = ~Word{0} << (from % kWordBits);
  const Word m1 = ~Word{0} >> (kWordBits - 1 - to % kWordBits);
  if (w0 == w1) {
    bits[w0] &= ~(m0 & m1);
    return;
  }
  bits[w0] &= ~m0;
  for (long w = w0 + 1; w < w1; ++w) bits[w] = 0;
  bits[w1] &= ~m1;
}

/// out[a..b] = the bits of src shifted up by `shift`; src holds words [pa, pb], zero elsewhere.
void shift_up(const Word* src, int pa, int pb, int shift, Word* out, int a, int b) {
  const int q = shift / kWordBits, r = shift % kWordBits;
  const auto word = [&](int w) { return w >= pa && w <= pb ? src[w] : Word{0}; };
  for (int w = a; w <= b; ++w) {
    const Word hi = word(w - q);
    out[w] = r == 0 ? hi : (hi << r) | (word(w - q - 1) >> (kWordBits - r));
  }
}

void validate_input(std::span<const Vec2> path, double v0, const SpeedLimits& limits, const PredictedCrowd& crowd,
                    const SpeedGrid& g) {
  if (path.empty()) throw std::invalid_argument("speed plan: the path has no points");
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!is_finite(path[i]) || std::abs(path[i].x) > kMaxValue || std::abs(path[i].y) > kMaxValue) {
      throw std::invalid_argument("speed plan: path point " + std::to_string(i) + " is not finite or beyond 1e9 m");
    }
  }
  if (!std::isfinite(v0) || v0 < 0.0 || v0 > limits.v_max_mps * (1.0 + kLevelSlack)) {
    throw std::invalid_argument("speed plan: v0 = " + number(v0) + " m/s is outside [0, v_max_mps = " +
                                number(limits.v_max_mps) + "]");
  }
  if (!std::isfinite(crowd.dt_s) || crowd.dt_s <= 0.0 || crowd.steps < 0) {
    throw std::invalid_argument("speed plan: the predicted crowd's dt_s must be > 0 and steps >= 0");
  }
  const double rows = static_cast<double>(crowd.steps) + 1.0;
  if (static_cast<double>(crowd.positions.size()) != rows * static_cast<double>(crowd.count)) {
    throw std::invalid_argument("speed plan: the predicted crowd holds " + std::to_string(crowd.positions.size()) +
                                " positions, not (steps + 1) * count");
  }
  if (crowd.count > 0 && crowd.steps * crowd.dt_s < g.steps * g.dt_s - tol::time_s) {
    throw std::invalid_argument("speed plan: the prediction ends at " + number(crowd.steps * crowd.dt_s) +
                                " s, before the horizon's last step at " + number(g.steps * g.dt_s) + " s");
  }
}

/// The path without repeated points, collinear runs merged into one segment, up to the first
/// point beyond `max_length`.
void clean_path(std::span<const Vec2> path, double max_length, std::vector<Vec2>& points, std::vector<double>& dist) {
  points.clear();
  dist.clear();
  points.push_back(path[0]);
  dist.push_back(0.0);
  for (std::size_t i = 1; i < path.size() && dist.back() <= max_length; ++i) {
    const Vec2 p = path[i];
    if (distance(p, points.back()) <= tol::length_m) continue;
    if (points.size() >= 2) {
      const Vec2 a = points[points.size() - 2], b = points.back();
      const Vec2 u = normalized(b - a), w = normalized(p - b);
      if (std::abs(cross(u, w)) < kCollinearSin && dot(u, w) > 0.0) {
        points.back() = p;
        dist.back() = dist[dist.size() - 2] + distance(a, p);
        continue;
      }
    }
    dist.push_back(dist.back() + distance(points.back(), p));
    points.push_back(p);
  }
}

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

/// One call's problem and the search's working memory, kept from call to call.
struct SpeedPlanner::Workspace {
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
  bool cell_free(int k, long n) { return test_bit(free_cells(k, static_cast<int>(n % 2)), n / 2); }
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

void SpeedPlanner::Workspace::prepare(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits) {
  const int K = g.steps, J = g.top_level;
  v0 = v0_mps;
  offset = v0 * g.dt_s / 2.0;
  // The first step goes from v0 to any level within the limits.
  first_lo = std::max(0, static_cast<int>(std::ceil((v0 - limits.brake_mps2 * g.dt_s) / g.dv_mps - kLevelSlack)));
  first_hi = std::min(J, static_cast<int>(std::floor((v0 + limits.accel_mps2 * g.dt_s) / g.dv_mps + kLevelSlack)));
  stop_cells.assign(static_cast<std::size_t>(J) + 1, 0);
  for (int j = 1; j <= J; ++j) {
    const int next = std::max(0, j - g.down_levels);
    stop_cells[j] = j + next + stop_cells[next];
  }
  reach_lo.assign(static_cast<std::size_t>(K) + 1, 0);
  reach_hi.assign(static_cast<std::size_t>(K) + 1, 0);
  int jl = first_lo, jh = first_hi;
  reach_lo[1] = jl;
  reach_hi[1] = jh;
  for (int k = 2; k <= K; ++k) {
    const int nl = std::max(0, jl - g.down_levels), nh = std::min(J, jh + g.up_levels);
    reach_lo[k] = reach_lo[k - 1] + jl + nl;
    reach_hi[k] = reach_hi[k - 1] + jh + nh;
    jl = nl;
    jh = nh;
  }

  // The path up to where it matters: beyond the farthest reach and the braking from there, its end
  // no longer constrains the profile.
  const double beyond_reach = static_cast<double>(reach_hi[K] + stop_cells[J]) + 2.0;
  clean_path(path, offset + (beyond_reach + 2.0) * g.cell_m, points, dist);
  const double length = dist.back();
  const double shortest_stop = offset + (first_lo + stop_cells[first_lo]) * g.cell_m;
  end_m = std::max(length, shortest_stop);
  if (end_m > length && points.size() >= 2) {
    // The robot cannot stop before the end: continue the last segment straight to where it can.
    const std::size_t m = points.size();
    points.back() = points.back() + normalized(points[m - 1] - points[m - 2]) * (end_m - length);
    dist.back() = end_m;
  }
  // The last cell at or before the end (clamped in floating point first: the cells are tiny for
  // tiny limits), at least where braking at once stops.
  const double end_cell = std::floor((end_m - offset) / g.cell_m + kLevelSlack);
  n_end = static_cast<long>(std::min(end_cell, beyond_reach));
  n_end = std::max(n_end, static_cast<long>(first_lo) + stop_cells[first_lo]);
  cells = std::min(n_end, reach_hi[K]) + 1;
  words = static_cast<int>((cells / 2 + 1 + kWordBits - 1) / kWordBits);  // m = 0 .. cells / 2
  const double reach_m = offset + static_cast<double>(cells - 1) * g.cell_m;

  segments.clear();
  window = Box{};
  for (std::size_t i = 0; i + 1 < points.size() && dist[i] <= reach_m + g.cell_m; ++i) {
    Segment sg;
    sg.a = points[i];
    sg.len = dist[i + 1] - dist[i];
    sg.u = (points[i + 1] - sg.a) / sg.len;
    sg.s0 = dist[i];
    const Vec2 b = points[i + 1];
    sg.lo = {std::min(sg.a.x, b.x), std::min(sg.a.y, b.y)};
    sg.hi = {std::max(sg.a.x, b.x), std::max(sg.a.y, b.y)};
    window.add(sg.lo);
    window.add(sg.hi);
    segments.push_back(sg);
  }
  if (segments.empty()) {
    // A path without length: every distance is its one point.
    Segment sg;
    sg.a = points[0];
    sg.len = end_m + g.cell_m;
    sg.lo = sg.hi = sg.a;
    window.add(sg.a);
    segments.push_back(sg);
  }
}

void SpeedPlanner::Workspace::prepare_crowd() {
  const int K = g.steps;
  const PredictedCrowd& c = *crowd;
  rows.assign(static_cast<std::size_t>(K) + 1, RowTime{});
  for (int k = 0; k <= K && c.count > 0; ++k) {
    const double r = k * g.dt_s / c.dt_s;
    RowTime rt;
    rt.i0 = static_cast<int>(std::floor(r + kLevelSlack));
    rt.f = r - rt.i0;
    if (rt.f < kLevelSlack || rt.i0 >= c.steps) {
      rt.f = 0.0;
      rt.i0 = std::min(rt.i0, c.steps);
    }
    rows[k] = rt;
  }
  // Pedestrians whose predicted sweep comes within the largest clearance of the reachable path, and
  // for each the segments near that sweep.
  near_peds.clear();
  near_segs.clear();
  near_first.assign(1, 0);
  conflict_now = false;
  const int last_row = c.count > 0 ? std::min(c.steps, rows[K].i0 + (rows[K].f > 0.0 ? 1 : 0)) : 0;
  const double r_max = clearance(K);
  for (std::size_t i = 0; i < c.count; ++i) {
    Box sweep;
    for (int row = 0; row <= last_row; ++row) {
      const Vec2 p = c.at(row, i);
      if (!is_finite(p) || std::abs(p.x) > kMaxValue || std::abs(p.y) > kMaxValue) {
        throw std::invalid_argument("speed plan: predicted position of pedestrian " + std::to_string(i) + " at row " +
                                    std::to_string(row) + " is not finite or beyond 1e9 m");
      }
      sweep.add(p);
    }
    if (distance(c.at(0, i), points[0]) < config.clearance_m) conflict_now = true;
    if (!window.overlaps(sweep.lo, sweep.hi, r_max)) continue;
    const std::size_t before = near_segs.size();
    for (std::size_t sg = 0; sg < segments.size(); ++sg) {
      if (sweep.overlaps(segments[sg].lo, segments[sg].hi, r_max)) near_segs.push_back(static_cast<int>(sg));
    }
    if (near_segs.size() == before) continue;
    near_peds.push_back(i);
    near_first.push_back(near_segs.size());
  }
}

const Word* SpeedPlanner::Workspace::free_cells(int k, int p) {
  while (free_steps < k) compute_free(++free_steps);
  return free.data() + (static_cast<std::size_t>(k) * 2 + p) * static_cast<std::size_t>(words);
}

void SpeedPlanner::Workspace::compute_free(int k) {
  const std::size_t W = static_cast<std::size_t>(words);
  Word* free_even = free.data() + static_cast<std::size_t>(k) * 2 * W;
  Word* free_odd = free_even + W;
  std::fill(free_even, free_even + 2 * W, ~Word{0});
  clear_range(free_even, (cells + 1) / 2, static_cast<long>(words) * kWordBits - 1);
  clear_range(free_odd, cells / 2, static_cast<long>(words) * kWordBits - 1);
  // A cell index from a floating-point one, clamped to just beyond the cells searched.
  const auto to_cell = [&](double x) { return static_cast<long>(std::clamp(x, -2.0, static_cast<double>(cells) + 2.0)); };
  const double r = clearance(k);
  const double r_sq = r * r;
  const double s_lo = offset + reach_lo[k] * g.cell_m - g.cell_m;
  const double s_hi = offset + std::min(reach_hi[k], cells - 1) * g.cell_m + g.cell_m;
  for (std::size_t q = 0; q < near_peds.size(); ++q) {
    const Vec2 p = crowd_at(*crowd, rows[k], near_peds[q]);
    if (box_distance_sq(p, window.lo, window.hi) >= r_sq) continue;
    for (std::size_t e = near_first[q]; e < near_first[q + 1]; ++e) {
      const Segment& sg = segments[near_segs[e]];
      if (sg.s0 > s_hi || sg.s0 + sg.len < s_lo) continue;
      const Vec2 w = p - sg.a;
      double lo_m, hi_m;  // the open interval of the segment's line within clearance
      if (sg.u == Vec2{}) {
        if (norm_sq(w) >= r_sq) continue;
        lo_m = sg.s0 - 1.0;
        hi_m = sg.s0 + sg.len + 1.0;
      } else {
        const double across = cross(sg.u, w);
        if (across * across >= r_sq) continue;
        const double along = dot(sg.u, w);
        const double h = std::sqrt(r_sq - across * across);
        lo_m = sg.s0 + along - h;
        hi_m = sg.s0 + along + h;
      }
      // Cells strictly inside (lo_m, hi_m) and on the closed segment [s0, s0 + len] (its ends taken
      // with a little slack: the path's end often falls on a cell by construction).
      const long from = std::max({to_cell(std::floor((lo_m - offset) / g.cell_m)) + 1,
                                  to_cell(std::ceil((sg.s0 - offset) / g.cell_m - kLevelSlack)), 0L});
      const long to = std::min({to_cell(std::ceil((hi_m - offset) / g.cell_m)) - 1,
                                to_cell(std::floor((sg.s0 + sg.len - offset) / g.cell_m + kLevelSlack)), cells - 1});
      if (from > to) continue;
      clear_range(free_even, (from + 1) / 2, to / 2);
      if (to >= 1) clear_range(free_odd, from / 2, (to - 1) / 2);
    }
  }
  for (int e = 0; e < 2; ++e) {
    const long n = n_end - 1 + e;
    if (n >= 0 && n < cells) end_free[k][e] = test_bit(n % 2 == 0 ? free_even : free_odd, n / 2);
  }
}

bool SpeedPlanner::Workspace::reachable(int k, int j, long n) const {
  if (n < j || n >= cells || (n - j) % 2 != 0 || !nonempty[slot(k, j)]) return false;
  const long m = (n - j) / 2;
  const auto [a, b] = step_words[k];
  return m / kWordBits >= a && m / kWordBits <= b && test_bit(bits(k, j), m);
}

long SpeedPlanner::Workspace::farthest(int k, int j) const {
  if (!nonempty[slot(k, j)]) return -1;
  const Word* row = bits(k, j);
  int w = step_words[k].second;
  while (row[w] == 0) --w;
  const long m = static_cast<long>(w) * kWordBits + (kWordBits - 1 - std::countl_zero(row[w]));
  return j + 2 * m;
}

int SpeedPlanner::Workspace::sweep(int first_checked) {
  // The steps before first_checked are the same in every sweep: those a previous sweep left are kept.
  const int from = std::min(unchecked_steps, first_checked - 1) + 1;
  std::fill(nonempty.begin() + static_cast<std::ptrdiff_t>(slot(from, 0)), nonempty.end(), 0);
  unchecked_steps = first_checked - 1;
  for (int k = from; k <= g.steps; ++k) {
    sweep_step(k, k >= first_checked);
    bool any = false;
    for (int j = 0; j <= g.top_level && !any; ++j) any = nonempty[slot(k, j)] != 0;
    if (!any) return k;
  }
  return 0;
}

// A profile at level j has covered n = j + 2 m cells, m the sum of the levels before (a step from
// level i to level j covers i + j cells). So the states of one level are indexed by m, half as
// many as the cells, and a step from level i shifts them by i whatever level it goes to: each
// level's states are shifted once, and the states at level j are the OR of the shifted states of
// levels j - up .. j + down, ANDed with the free cells of j's parity (shifted down by j / 2) when
// the step's conflicts are checked.
void SpeedPlanner::Workspace::sweep_step(int k, bool checked) {
  const int J = g.top_level;
  const std::size_t W = static_cast<std::size_t>(words);
  if (k == 1) {
    step_words[1] = {0, 0};
    for (int j = first_lo; j <= first_hi; ++j) {
      if (j > last_cell(j) || (checked && !cell_free(1, j))) continue;
      bits(1, j)[0] = 1;  // m = 0
      nonempty[slot(1, j)] = 1;
    }
    return;
  }
  // The words step k can occupy, from the cells it can reach.
  const int pa = step_words[k - 1].first, pb = step_words[k - 1].second;
  const int a = static_cast<int>(std::max(0L, (reach_lo[k] - J) / 2) / kWordBits);
  const int b = static_cast<int>(std::min(static_cast<long>(words) - 1, reach_hi[k] / 2 / kWordBits));
  step_words[k] = {a, b};
  for (int i = 0; i <= J; ++i) {
    if (nonempty[slot(k - 1, i)]) shift_up(bits(k - 1, i), pa, pb, i, shifted.data() + i * W, a, b);
  }
  const Word* free_even = checked ? free_cells(k, 0) : nullptr;
  const Word* free_odd = checked ? free_cells(k, 1) : nullptr;
  for (int j = 0; j <= J; ++j) {
    const long limit = last_cell(j);
    if (limit < j) continue;
    sources.clear();
    for (int i = std::max(0, j - g.up_levels); i <= std::min(J, j + g.down_levels); ++i) {
      if (nonempty[slot(k - 1, i)]) sources.push_back(shifted.data() + i * W);
    }
    if (sources.empty()) continue;
    // One pass: the OR of the sources, the free cells, and nothing beyond the last cell from which
    // the robot still stops before the end.
    const long m_limit = (limit - j) / 2;
    const long w_limit = m_limit / kWordBits;
    const Word last_mask =
        (m_limit % kWordBits == kWordBits - 1) ? ~Word{0} : (Word{2} << (m_limit % kWordBits)) - 1;
    const Word* mask = j % 2 == 0 ? free_even : free_odd;
    const int q = (j / 2) / kWordBits, r = (j / 2) % kWordBits;
    Word* dst = bits(k, j);
    Word seen = 0;
    // Up to four sources (the default limits have three or four) are ORed without a loop, the
    // missing ones read from a row of zeros.
    const bool four = sources.size() <= 4;
    while (four && sources.size() < 4) sources.push_back(zeros.data());
    for (int w = a; w <= b; ++w) {
      Word acc = 0;
      if (four) {
        acc = sources[0][w] | sources[1][w] | sources[2][w] | sources[3][w];
      } else {
        for (const Word* src : sources) acc |= src[w];
      }
      if (mask != nullptr) {
        const Word lo = w + q < words ? mask[w + q] : Word{0};
        const Word hi = w + q + 1 < words ? mask[w + q + 1] : Word{0};
        acc &= r == 0 ? lo : (lo >> r) | (hi << (kWordBits - r));
      }
      acc &= w < w_limit ? ~Word{0} : (w == w_limit ? last_mask : Word{0});
      dst[w] = acc;
      seen |= acc;
    }
    nonempty[slot(k, j)] = seen != 0;
  }
}

SpeedPlanner::Workspace::Outcome SpeedPlanner::Workspace::search() {
  const int K = g.steps;
  const std::size_t W = static_cast<std::size_t>(words);
  const std::size_t L = static_cast<std::size_t>(g.top_level) + 1;
  reach.resize((static_cast<std::size_t>(K) + 1) * L * W);
  shifted.resize(L * W);
  zeros.assign(W, 0);
  nonempty.assign((static_cast<std::size_t>(K) + 1) * L, 0);
  step_words.assign(static_cast<std::size_t>(K) + 1, {0, -1});
  free.resize((static_cast<std::size_t>(K) + 1) * 2 * W);
  free_steps = 0;
  unchecked_steps = 0;
  end_free.assign(static_cast<std::size_t>(K) + 1, {true, true});
  Outcome o;
  o.k_fail = sweep(1);
  if (conflict_now && o.k_fail > 0) {
    // Every profile conflicts at t = 0 (the robot is already within someone's clearance): the one
    // kept leaves the conflicts soonest, and is the best from there on. The first step from which a
    // profile can be conflict-free to the horizon: ignoring the conflicts of more steps never hurts,
    // so probe steps 2, 4, 8, 16, ... (a failing probe stops where it fails, and each reuses the
    // unchecked steps of the one before), then bisect.
    int failed = 1, found = 0, last = 1;
    for (int step = 1; found == 0 && failed < K; step *= 2) {
      last = std::min(K, failed + step);
      if (sweep(last) == 0) {
        found = last;
      } else {
        failed = last;
      }
    }
    while (found != 0 && found - failed > 1) {
      const int mid = failed + (found - failed) / 2;
      last = mid;
      if (sweep(mid) == 0) {
        found = mid;
      } else {
        failed = mid;
      }
    }
    // The profile is read from the sweep of the step found (or, when none is, of step 1).
    if (found == 0) {
      if (last != 1) o.k_fail = sweep(1);
    } else {
      o.first_checked = found;
      o.k_fail = last == found ? 0 : sweep(found);
    }
  }
  choose(o);
  return o;
}

void SpeedPlanner::Workspace::choose(Outcome& o) {
  const int K = g.steps, J = g.top_level;
  level.assign(static_cast<std::size_t>(K) + 1, 0);
  cell.assign(static_cast<std::size_t>(K) + 1, 0);
  if (o.k_fail > 0) {
    // No profile passes the checked steps conflict-free: the latest first conflict is at k_fail.
    // Keep the slowest, then farthest, state before it (and brake from there).
    o.status = SpeedPlanStatus::conflict;
    o.k_last = o.k_fail - 1;
    for (int j = 0; j <= J && o.k_last >= 1; ++j) {
      const long n = farthest(o.k_last, j);
      if (n >= 0) {
        level[o.k_last] = j;
        cell[o.k_last] = n;
        break;
      }
    }
    return;
  }
  // The earliest arrival: at rest in one of the two end cells (a profile at rest has covered an
  // even number of cells, so one of any two neighbours is reachable), and free there to the horizon.
  for (int e = 0; e < 2 && o.k_arrival != 0; ++e) {
    const long n = n_end - 1 + e;
    if (n < 0 || n >= cells || !reachable(K, 0, n)) continue;
    int wait_from = 1;
    for (int k = K; k >= o.first_checked; --k) {
      (void)free_cells(k, 0);
      if (!end_free[k][e]) {
        wait_from = k + 1;
        break;
      }
    }
    if (n == 0 && v0 == 0.0 && wait_from == 1) {
      o.k_arrival = 0;  // already at rest at the end
      cell[K] = 0;
      continue;
    }
    for (int k = wait_from; k <= K && (o.k_arrival < 0 || k < o.k_arrival); ++k) {
      if (reachable(k, 0, n)) {
        o.k_arrival = k;
        cell[K] = n;
        break;
      }
    }
  }
  if (o.k_arrival >= 0) {
    o.status = SpeedPlanStatus::reaches_end;
    o.k_last = std::max(o.k_arrival, 1);
    level[o.k_last] = 0;
    cell[o.k_last] = cell[K];
    return;
  }
  // The farthest state at the horizon, the slowest among equals.
  o.status = SpeedPlanStatus::clear_to_horizon;
  o.k_last = K;
  long best = -1;
  for (int j = 0; j <= J; ++j) {
    const long n = farthest(K, j);
    if (n > best) {
      best = n;
      level[K] = j;
      cell[K] = n;
    }
  }
}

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

SpeedPlanner::SpeedPlanner(const SpeedPlanConfig& config) : config_(config), ws_(std::make_unique<Workspace>()) {
  validate(config_);
}
SpeedPlanner::~SpeedPlanner() = default;
SpeedPlanner::SpeedPlanner(SpeedPlanner&&) noexcept = default;
SpeedPlanner& SpeedPlanner::operator=(SpeedPlanner&&) noexcept = default;

SpeedPlan plan_speed(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits,
                     const PredictedCrowd& crowd, const SpeedPlanConfig& config) {
  SpeedPlanner planner(config);
  SpeedPlan out;
  planner.plan(path, v0_mps, limits, crowd, out);
  return out;
}

void SpeedPlanner::plan(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits,
                        const PredictedCrowd& crowd, SpeedPlan& out) {
  if (!ws_) throw std::logic_error("SpeedPlanner: plan() on a moved-from planner");
  Workspace& ws = *ws_;
  ws.g = speed_grid(limits, config_);
  validate_input(path, v0_mps, limits, crowd, ws.g);
  ws.config = config_;
  ws.crowd = &crowd;
  ws.prepare(path, std::min(v0_mps, limits.v_max_mps), limits);  // a rounding above v_max is v_max
  ws.prepare_crowd();
  const Workspace::Outcome outcome = ws.search();
  ws.trace_back(outcome);
  ws.write(outcome, out);
}

}  // namespace dynchan
