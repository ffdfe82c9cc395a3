// SPDX-License-Identifier: MIT
// The speed planner's problem on its grid: the path cleaned and cut to the horizon's reach, the
// distances reachable at each step, and the cells each step leaves free of every pedestrian's
// clearance (docs/design.md, "Speed planning").
#include "speed_plan_stages.hpp"

#include <stdexcept>

#include "dynchan/tolerances.hpp"

namespace dynchan {

using namespace speed_plan_detail;

namespace {

/// Squared distance from p to the box (0 inside).
double box_distance_sq(Vec2 p, Vec2 lo, Vec2 hi) {
  const double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
  const double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
  return dx * dx + dy * dy;
}

Vec2 crowd_at(const PredictedCrowd& crowd, RowTime rt, std::size_t i) {
  const Vec2 p = crowd.at(rt.i0, i);
  return rt.f == 0.0 ? p : lerp(p, crowd.at(rt.i0 + 1, i), rt.f);
}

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

}  // namespace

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

}  // namespace dynchan
