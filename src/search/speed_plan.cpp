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

struct SpeedPlanner::Workspace {
  // The path without repeated points and with collinear runs merged, and its distances.
  std::vector<Vec2> points;
  std::vector<double> dist;
  std::vector<Segment> segments;  // the pieces within the horizon's reach
  // Per level: cells braking at once to rest takes.
  std::vector<long> stop_cells;
  // Per step: the fewest and most cells reachable (braking at once, accelerating at once).
  std::vector<long> reach_lo;
  std::vector<long> reach_hi;
  std::vector<RowTime> rows;
  // Reachable states per (step, level), indexed by m (n = level + 2 m), the same words each.
  std::vector<Word> reach;
  std::vector<char> nonempty;                  // per (step, level)
  std::vector<std::pair<int, int>> step_words;  // per step: the words its states may occupy
  std::vector<Word> shifted;                    // per level: the previous step's states, shifted
  std::vector<const Word*> sources;             // the shifted states a level is reached from
  std::vector<Word> free;  // the cells the current step leaves free, even then odd
  std::vector<std::array<bool, 2>> end_free;  // per step: are the two end cells free?
  // Pedestrians near the path's reach, and the segments each may come within clearance of.
  std::vector<std::size_t> near_peds;
  std::vector<std::size_t> near_first;  // into near_segs, one more entry than near_peds
  std::vector<int> near_segs;
  // The chosen profile: level and cell per step.
  std::vector<int> level;
  std::vector<long> cell;
};

namespace {

/// The grid and the path's extent in cells, for one call.
struct Frame {
  SpeedGrid g;
  double v0 = 0.0;
  double offset = 0.0;   // distance after the first step is offset + n * cell
  long n_end = 0;        // the last cell at or before the (possibly continued) path end
  long cells = 0;        // cells searched: 0..cells-1
  int levels = 0;        // top_level + 1
  int first_lo = 0;      // levels reachable by the first step
  int first_hi = 0;
  double end_m = 0.0;    // the path's end (continued if the robot cannot stop before it)
};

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

}  // namespace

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

namespace {

void validate_input(std::span<const Vec2> path, double v0, const SpeedLimits& limits, const PredictedCrowd& crowd,
                    const SpeedGrid& g) {
  if (path.empty()) throw std::invalid_argument("speed plan: the path has no points");
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!is_finite(path[i]) || std::abs(path[i].x) > kMaxValue || std::abs(path[i].y) > kMaxValue) {
      throw std::invalid_argument("speed plan: path point " + std::to_string(i) + " is not finite or beyond 1e9 m");
    }
  }
  if (!std::isfinite(v0) || v0 < 0.0 || v0 > limits.v_max_mps) {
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

void SpeedPlanner::plan(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits,
                        const PredictedCrowd& crowd, SpeedPlan& out) {
  if (!ws_) throw std::logic_error("SpeedPlanner: plan() on a moved-from planner");
  Workspace& ws = *ws_;
  Frame f;
  f.g = speed_grid(limits, config_);
  const SpeedGrid& g = f.g;
  validate_input(path, v0_mps, limits, crowd, g);
  const int K = g.steps;
  const int J = g.top_level;
  f.v0 = v0_mps;
  f.levels = J + 1;
  f.offset = v0_mps * g.dt_s / 2.0;

  // --- The first step's levels, braking distances and the path's end. ---
  f.first_lo = std::max(0, static_cast<int>(std::ceil((v0_mps - limits.brake_mps2 * g.dt_s) / g.dv_mps - kLevelSlack)));
  f.first_hi = std::min(J, static_cast<int>(std::floor((v0_mps + limits.accel_mps2 * g.dt_s) / g.dv_mps + kLevelSlack)));
  ws.stop_cells.assign(static_cast<std::size_t>(f.levels), 0);
  for (int j = 1; j <= J; ++j) {
    const int next = std::max(0, j - g.down_levels);
    ws.stop_cells[j] = j + next + ws.stop_cells[next];
  }
  // --- The cells each step can reach at all. ---
  ws.reach_lo.assign(static_cast<std::size_t>(K) + 1, 0);
  ws.reach_hi.assign(static_cast<std::size_t>(K) + 1, 0);
  {
    int jl = f.first_lo, jh = f.first_hi;
    ws.reach_lo[1] = jl;
    ws.reach_hi[1] = jh;
    for (int k = 2; k <= K; ++k) {
      const int nl = std::max(0, jl - g.down_levels), nh = std::min(J, jh + g.up_levels);
      ws.reach_lo[k] = ws.reach_lo[k - 1] + jl + nl;
      ws.reach_hi[k] = ws.reach_hi[k - 1] + jh + nh;
      jl = nl;
      jh = nh;
    }
  }
  // The path up to where it matters: beyond the farthest reach and the braking from there, its
  // end no longer constrains the profile.
  const double beyond_reach = static_cast<double>(ws.reach_hi[K] + ws.stop_cells[J]) + 2.0;
  clean_path(path, f.offset + (beyond_reach + 2.0) * g.cell_m, ws.points, ws.dist);
  const double length = ws.dist.back();
  const double shortest_stop = f.offset + (f.first_lo + ws.stop_cells[f.first_lo]) * g.cell_m;
  f.end_m = std::max(length, shortest_stop);
  if (f.end_m > length && ws.points.size() >= 2) {
    // The robot cannot stop before the end: continue the last segment straight to where it can.
    const std::size_t m = ws.points.size();
    const Vec2 u = normalized(ws.points[m - 1] - ws.points[m - 2]);
    ws.points.back() = ws.points.back() + u * (f.end_m - length);
    ws.dist.back() = f.end_m;
  }
  // The last cell at or before the end (clamped in floating point first: the cells are tiny for
  // tiny limits), at least where braking at once stops.
  const double end_cell = std::floor((f.end_m - f.offset) / g.cell_m + kLevelSlack);
  f.n_end = static_cast<long>(std::min(end_cell, beyond_reach));
  f.n_end = std::max(f.n_end, static_cast<long>(f.first_lo) + ws.stop_cells[f.first_lo]);
  f.cells = std::min(f.n_end, ws.reach_hi[K]) + 1;
  const double reach_m = f.offset + static_cast<double>(f.cells - 1) * g.cell_m;

  // --- The path's segments within reach, and their bounding box. ---
  ws.segments.clear();
  Box window;
  for (std::size_t i = 0; i + 1 < ws.points.size() && ws.dist[i] <= reach_m + g.cell_m; ++i) {
    Segment s;
    s.a = ws.points[i];
    s.len = ws.dist[i + 1] - ws.dist[i];
    s.u = (ws.points[i + 1] - s.a) / s.len;
    s.s0 = ws.dist[i];
    const Vec2 b = ws.points[i + 1];
    s.lo = {std::min(s.a.x, b.x), std::min(s.a.y, b.y)};
    s.hi = {std::max(s.a.x, b.x), std::max(s.a.y, b.y)};
    window.add(s.lo);
    window.add(s.hi);
    ws.segments.push_back(s);
  }
  if (ws.segments.empty()) {
    // A path without length: every distance is its one point.
    Segment s;
    s.a = ws.points[0];
    s.len = f.end_m + g.cell_m;
    s.lo = s.hi = s.a;
    window.add(s.a);
    ws.segments.push_back(s);
  }

  // --- Where each grid time falls among the crowd's rows. ---
  ws.rows.assign(static_cast<std::size_t>(K) + 1, RowTime{});
  for (int k = 0; k <= K && crowd.count > 0; ++k) {
    const double r = k * g.dt_s / crowd.dt_s;
    RowTime rt;
    rt.i0 = static_cast<int>(std::floor(r + kLevelSlack));
    rt.f = r - rt.i0;
    if (rt.f < kLevelSlack || rt.i0 >= crowd.steps) {
      rt.f = 0.0;
      rt.i0 = std::min(rt.i0, crowd.steps);
    }
    ws.rows[k] = rt;
  }
  // A cell index from a floating-point one, clamped to just beyond the cells searched.
  const auto to_cell = [&](double x) { return static_cast<long>(std::clamp(x, -2.0, static_cast<double>(f.cells) + 2.0)); };
  const auto clearance = [&](int k) { return config_.clearance_m + config_.clearance_growth_mps * k * g.dt_s; };

  // --- Pedestrians that may come within clearance of the reachable path, and of which segments. ---
  ws.near_peds.clear();
  ws.near_segs.clear();
  ws.near_first.assign(1, 0);
  const int last_row = crowd.count > 0 ? std::min(crowd.steps, ws.rows[K].i0 + (ws.rows[K].f > 0.0 ? 1 : 0)) : 0;
  const double r_max = clearance(K);
  bool conflict_now = false;
  for (std::size_t i = 0; i < crowd.count; ++i) {
    Box sweep;
    for (int row = 0; row <= last_row; ++row) {
      const Vec2 p = crowd.at(row, i);
      if (!is_finite(p) || std::abs(p.x) > kMaxValue || std::abs(p.y) > kMaxValue) {
        throw std::invalid_argument("speed plan: predicted position of pedestrian " + std::to_string(i) + " at row " +
                                    std::to_string(row) + " is not finite or beyond 1e9 m");
      }
      sweep.add(p);
    }
    if (distance(crowd.at(0, i), ws.points[0]) < config_.clearance_m) conflict_now = true;
    if (!window.overlaps(sweep.lo, sweep.hi, r_max)) continue;
    const std::size_t before = ws.near_segs.size();
    for (std::size_t s = 0; s < ws.segments.size(); ++s) {
      if (sweep.overlaps(ws.segments[s].lo, ws.segments[s].hi, r_max)) ws.near_segs.push_back(static_cast<int>(s));
    }
    if (ws.near_segs.size() == before) continue;
    ws.near_peds.push_back(i);
    ws.near_first.push_back(ws.near_segs.size());
  }

  // --- The sweep over time. ---
  // A profile at level j covers n = j + 2 m cells, m the sum of the levels before (the distance of
  // a step from level i to level j is i + j cells). So the states at one level are indexed by m,
  // half as many as the cells, and a step from level i shifts them by i whatever the level it
  // goes to: each level's states are shifted once, and the states at level j are the OR of the
  // shifted states of levels j - up .. j + down, ANDed with the cells of that parity left free
  // (shifted down by j / 2).
  const std::size_t L = static_cast<std::size_t>(f.levels);
  const long m_cells = f.cells / 2 + 1;  // m = 0 .. m_cells - 1 covers every n < cells
  const int W = static_cast<int>((m_cells + kWordBits - 1) / kWordBits);
  const std::size_t WS = static_cast<std::size_t>(W);
  ws.reach.resize((static_cast<std::size_t>(K) + 1) * L * WS);
  ws.shifted.resize(L * WS);
  ws.nonempty.assign((static_cast<std::size_t>(K) + 1) * L, 0);
  ws.step_words.assign(static_cast<std::size_t>(K) + 1, {0, -1});
  ws.free.resize(2 * WS);
  ws.end_free.assign(static_cast<std::size_t>(K) + 1, {true, true});
  const auto bits = [&](int k, int j) { return ws.reach.data() + (static_cast<std::size_t>(k) * L + j) * WS; };
  const auto slot = [&](int k, int j) { return static_cast<std::size_t>(k) * L + j; };
  Word* free_even = ws.free.data();  // cell n = 2 c is free: bit c
  Word* free_odd = free_even + W;    // cell n = 2 c + 1 is free: bit c
  const auto cell_free = [&](long n) { return test_bit(n % 2 == 0 ? free_even : free_odd, n / 2); };
  const auto reachable = [&](int k, int j, long n) {
    if (n < j || n >= f.cells || (n - j) % 2 != 0 || !ws.nonempty[slot(k, j)]) return false;
    const long m = (n - j) / 2;
    const auto [a, b] = ws.step_words[k];
    return m / kWordBits >= a && m / kWordBits <= b && test_bit(bits(k, j), m);
  };
  // The last cell level j may occupy: it must still stop at or before the end.
  const auto last_cell = [&](int j) { return std::min(f.cells - 1, f.n_end - ws.stop_cells[j]); };

  int k_fail = 0;  // the first step at which no profile is conflict-free (0: none)
  for (int k = 1; k <= K; ++k) {
    // The cells step k leaves free, by parity.
    std::fill(ws.free.begin(), ws.free.end(), ~Word{0});
    const long even_cells = (f.cells + 1) / 2, odd_cells = f.cells / 2;
    clear_range(free_even, even_cells, static_cast<long>(W) * kWordBits - 1);
    clear_range(free_odd, odd_cells, static_cast<long>(W) * kWordBits - 1);
    const double r = clearance(k);
    const double r_sq = r * r;
    const double s_lo = f.offset + ws.reach_lo[k] * g.cell_m - g.cell_m;
    const double s_hi = f.offset + std::min(ws.reach_hi[k], f.cells - 1) * g.cell_m + g.cell_m;
    for (std::size_t q = 0; q < ws.near_peds.size(); ++q) {
      const Vec2 p = crowd_at(crowd, ws.rows[k], ws.near_peds[q]);
      if (box_distance_sq(p, window.lo, window.hi) >= r_sq) continue;
      for (std::size_t e = ws.near_first[q]; e < ws.near_first[q + 1]; ++e) {
        const Segment& sg = ws.segments[ws.near_segs[e]];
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
        // Cells strictly inside (lo_m, hi_m) and on the closed segment [s0, s0 + len] (its ends
        // taken with a little slack: the path's end often falls on a cell by construction).
        const long from = std::max({to_cell(std::floor((lo_m - f.offset) / g.cell_m)) + 1,
                                    to_cell(std::ceil((sg.s0 - f.offset) / g.cell_m - kLevelSlack)), 0L});
        const long to = std::min({to_cell(std::ceil((hi_m - f.offset) / g.cell_m)) - 1,
                                  to_cell(std::floor((sg.s0 + sg.len - f.offset) / g.cell_m + kLevelSlack)),
                                  f.cells - 1});
        if (from > to) continue;
        clear_range(free_even, (from + 1) / 2, to / 2);
        if (to >= 1) clear_range(free_odd, from / 2, (to - 1) / 2);
      }
    }
    for (int e = 0; e < 2; ++e) {
      const long n = f.n_end - 1 + e;
      if (n >= 0 && n < f.cells) ws.end_free[k][e] = cell_free(n);
    }

    // The states of step k.
    bool any = false;
    if (k == 1) {
      ws.step_words[1] = {0, 0};
      for (int j = f.first_lo; j <= f.first_hi; ++j) {
        if (j > last_cell(j) || !cell_free(j)) continue;
        bits(1, j)[0] = 1;  // m = 0
        ws.nonempty[slot(1, j)] = 1;
        any = true;
      }
    } else {
      // The words step k can occupy, from the cells it can reach.
      const int pa = ws.step_words[k - 1].first, pb = ws.step_words[k - 1].second;
      const int a = static_cast<int>(std::max(0L, (ws.reach_lo[k] - J) / 2) / kWordBits);
      const int b = static_cast<int>(std::min(static_cast<long>(W) - 1, ws.reach_hi[k] / 2 / kWordBits));
      ws.step_words[k] = {a, b};
      for (int i = 0; i <= J; ++i) {
        if (!ws.nonempty[slot(k - 1, i)]) continue;
        shift_up(bits(k - 1, i), pa, pb, i, ws.shifted.data() + static_cast<std::size_t>(i) * WS, a, b);
      }
      for (int j = 0; j <= J; ++j) {
        const long limit = last_cell(j);
        if (limit < j) continue;
        const int i_lo = std::max(0, j - g.up_levels), i_hi = std::min(J, j + g.down_levels);
        ws.sources.clear();
        for (int i = i_lo; i <= i_hi; ++i) {
          if (ws.nonempty[slot(k - 1, i)]) ws.sources.push_back(ws.shifted.data() + static_cast<std::size_t>(i) * WS);
        }
        if (ws.sources.empty()) continue;
        // One pass: OR of the sources, AND the free cells of j's parity shifted down by j / 2,
        // and nothing beyond the last cell from which the robot still stops before the end.
        const long m_limit = (limit - j) / 2;
        const long w_limit = m_limit / kWordBits;
        const Word last_mask = (m_limit % kWordBits == kWordBits - 1) ? ~Word{0} : (Word{2} << (m_limit % kWordBits)) - 1;
        const Word* mask = j % 2 == 0 ? free_even : free_odd;
        const int q = (j / 2) / kWordBits, r = (j / 2) % kWordBits;
        Word* dst = bits(k, j);
        Word seen = 0;
        for (int w = a; w <= b; ++w) {
          Word acc = 0;
          for (const Word* src : ws.sources) acc |= src[w];
          const Word lo = w + q < W ? mask[w + q] : Word{0};
          const Word hi = w + q + 1 < W ? mask[w + q + 1] : Word{0};
          acc &= r == 0 ? lo : (lo >> r) | (hi << (kWordBits - r));
          acc &= w < w_limit ? ~Word{0} : (w == w_limit ? last_mask : Word{0});
          dst[w] = acc;
          seen |= acc;
        }
        ws.nonempty[slot(k, j)] = seen != 0;
        any = any || seen != 0;
      }
    }
    if (!any) {
      k_fail = k;
      break;
    }
  }

  // --- The best final state, then the profile back to the start. ---
  ws.level.assign(static_cast<std::size_t>(K) + 1, 0);
  ws.cell.assign(static_cast<std::size_t>(K) + 1, 0);
  int k_last = K;  // the step whose state is chosen; before it the profile is traced back
  int k_arrival = -1;
  // The farthest cell reachable at step k and level j, or -1.
  const auto highest_bit = [&](int k, int j) -> long {
    if (!ws.nonempty[slot(k, j)]) return -1;
    const Word* row = bits(k, j);
    int w = ws.step_words[k].second;
    while (row[w] == 0) --w;
    const long m = static_cast<long>(w) * kWordBits + (kWordBits - 1 - std::countl_zero(row[w]));
    return j + 2 * m;
  };
  SpeedPlanStatus status = SpeedPlanStatus::conflict;
  if (k_fail == 0) {
    // The earliest arrival: at rest in one of the two end cells (a profile at rest covers an even
    // number of cells, so one of any two neighbours is reachable), and free there to the horizon.
    for (int e = 0; e < 2 && k_arrival != 0; ++e) {
      const long n = f.n_end - 1 + e;
      if (n < 0 || n >= f.cells || !reachable(K, 0, n)) continue;
      int wait_from = 1;
      for (int k = K; k >= 1; --k) {
        if (!ws.end_free[k][e]) {
          wait_from = k + 1;
          break;
        }
      }
      if (n == 0 && f.v0 == 0.0 && wait_from == 1) {
        k_arrival = 0;  // already at rest at the end
        ws.cell[K] = 0;
        continue;
      }
      for (int k = wait_from; k <= K; ++k) {
        if (k_arrival >= 0 && k >= k_arrival) break;
        if (reachable(k, 0, n)) {
          k_arrival = k;
          ws.cell[K] = n;
          break;
        }
      }
    }
    if (k_arrival >= 0) {
      status = SpeedPlanStatus::reaches_end;
      k_last = std::max(k_arrival, 1);
      ws.level[k_last] = 0;
      ws.cell[k_last] = ws.cell[K];
    } else {
      status = SpeedPlanStatus::clear_to_horizon;
      long best = -1;
      for (int j = 0; j <= J; ++j) {
        const long n = highest_bit(K, j);
        if (n > best) {
          best = n;
          ws.level[K] = j;
          ws.cell[K] = n;
        }
      }
    }
  } else {
    // No conflict-free profile: the latest first conflict is at k_fail. Keep the slowest, then
    // farthest, state before it and brake from there.
    k_last = k_fail - 1;
    if (k_last >= 1) {
      for (int j = 0; j <= J; ++j) {
        const long n = highest_bit(k_last, j);
        if (n >= 0) {
          ws.level[k_last] = j;
          ws.cell[k_last] = n;
          break;
        }
      }
    }
  }
  for (int k = k_last; k >= 2; --k) {
    const int j = ws.level[k];
    const long n = ws.cell[k];
    // The predecessor nearest the same level (the smoothest), among those that reach (n, j).
    bool found = false;
    for (int d = 0; d <= std::max(g.up_levels, g.down_levels) && !found; ++d) {
      for (const int i : {j + d, j - d}) {
        if (i < 0 || i > J || i - j > g.down_levels || j - i > g.up_levels) continue;
        if (reachable(k - 1, i, n - i - j)) {
          ws.level[k - 1] = i;
          ws.cell[k - 1] = n - i - j;
          found = true;
          break;
        }
      }
    }
    if (!found) throw std::logic_error("speed plan: a chosen state has no predecessor");
  }
  if (k_last == 0) {
    // Not even the first step is conflict-free: brake at once.
    ws.level[1] = f.first_lo;
    ws.cell[1] = f.first_lo;
    k_last = 1;
  }
  for (int k = k_last + 1; k <= K; ++k) {
    // After arrival the robot stays at rest; after a conflict it brakes to rest.
    const int j = status == SpeedPlanStatus::reaches_end ? 0 : std::max(0, ws.level[k - 1] - g.down_levels);
    ws.level[k] = j;
    ws.cell[k] = ws.cell[k - 1] + ws.level[k - 1] + j;
  }

  // --- The result. ---
  out.status = conflict_now ? SpeedPlanStatus::conflict : status;
  out.dt_s = g.dt_s;
  out.s_m.resize(static_cast<std::size_t>(K) + 1);
  out.v_mps.resize(static_cast<std::size_t>(K) + 1);
  out.s_m[0] = 0.0;
  out.v_mps[0] = f.v0;
  for (int k = 1; k <= K; ++k) {
    out.s_m[k] = f.offset + static_cast<double>(ws.cell[k]) * g.cell_m;
    out.v_mps[k] = ws.level[k] * g.dv_mps;
  }
  out.arrival_s.reset();
  out.conflict_s.reset();
  if (out.status == SpeedPlanStatus::reaches_end) out.arrival_s = k_arrival * g.dt_s;
  if (conflict_now) {
    out.conflict_s = 0.0;
  } else if (status == SpeedPlanStatus::conflict) {
    out.conflict_s = k_fail * g.dt_s;
  }
  out.command_speed_mps = out.v_mps[1];

  // The time-stamped path: every grid time to the arrival or the horizon, and every path vertex
  // passed in between at the time the profile reaches it.
  TimedPath& tp = out.path;
  tp.points.clear();
  tp.times_s.clear();
  const int k_end = status == SpeedPlanStatus::reaches_end ? k_arrival : K;
  std::size_t hint = 0;
  std::size_t vertex = 1;  // the next path vertex not yet passed
  for (int k = 0; k <= k_end; ++k) {
    tp.points.push_back(point_at(ws.points, ws.dist, out.s_m[k], hint));
    tp.times_s.push_back(k * g.dt_s);
    if (k == k_end) break;
    while (vertex + 1 < ws.points.size() && ws.dist[vertex] <= out.s_m[k]) ++vertex;
    while (vertex + 1 < ws.points.size() && ws.dist[vertex] < out.s_m[k + 1]) {
      const double tau = time_into_step(ws.dist[vertex] - out.s_m[k], out.v_mps[k], out.v_mps[k + 1], g.dt_s);
      tp.points.push_back(ws.points[vertex]);
      tp.times_s.push_back(k * g.dt_s + tau);
      ++vertex;
    }
  }
  tp.length_m = out.s_m[static_cast<std::size_t>(k_end)];
  tp.duration_s = k_end * g.dt_s;
}

}  // namespace dynchan
