// SPDX-License-Identifier: MIT
// make_circles_consistent(): shrinks circles only as far as a funnel path needs.
#include <algorithm>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "stages.hpp"

namespace dynchan {

namespace {

/// Same-side neighbours a, b at centre distance len: the larger may exceed the smaller by len.
bool fix_same_side(Circle& a, Circle& b) {
  const double len = distance(a.center, b.center);
  const double limit = len * (1.0 + tol::consistency_relative);
  if (a.radius > b.radius + limit) {
    a.radius = b.radius + len;
    return true;
  }
  if (b.radius > a.radius + limit) {
    b.radius = a.radius + len;
    return true;
  }
  return false;
}

/// Shrinks a left and a right circle that overlap to touching, both in proportion (as a gate's
/// two ends): each keeps the same share of its clearance, so neither pedestrian's clearance is
/// sacrificed for the other's, and a radius-0 end (an anchor) gives up nothing while the other
/// shrinks to touch it. Returns whether it shrank.
bool fix_opposite_sides(Circle& l, Circle& r) {
  const double len = distance(l.center, r.center);
  const double sum = l.radius + r.radius;
  if (!(sum > len * (1.0 + tol::consistency_relative)) || !(sum > 0.0)) return false;
  const double scale = len / sum;
  l.radius *= scale;
  r.radius = std::min(r.radius * scale, std::max(0.0, len - l.radius));
  return true;
}

/// Shrinks circles x and y in proportion so that they keep `margin` apart, when they come closer
/// than half of it (a radius-0 one gives up nothing). Returns whether it shrank.
bool keep_apart(Circle& x, Circle& y, double margin) {
  const double room = distance(x.center, y.center) - margin;
  const double sum = x.radius + y.radius;
  if (!(sum > room + 0.5 * margin) || !(sum > 0.0)) return false;
  if (!(room > 0.0)) {
    x.radius = 0.0;
    y.radius = 0.0;
    return true;
  }
  const double scale = room / sum;
  x.radius *= scale;
  y.radius = std::min(y.radius * scale, std::max(0.0, room - x.radius));
  return true;
}

/// A circle that must keep off the free gap of a portal it is not an end of (see (4) below).
struct KeepOff {
  int circle = 0;
  std::size_t portal = 0;
};

/// The free gap of portal p: the part of the segment between its centres outside both circles,
/// or false when they touch or overlap.
bool free_gap(std::span<const Circle> circles, const Portal& p, Vec2& from, Vec2& to) {
  const Circle& l = circles[static_cast<std::size_t>(p.left)];
  const Circle& r = circles[static_cast<std::size_t>(p.right)];
  const double len = distance(l.center, r.center);
  if (!(len > l.radius + r.radius)) return false;
  const Vec2 u = (r.center - l.center) / len;
  from = l.center + u * l.radius;
  to = r.center - u * r.radius;
  return true;
}

/// What make_circles_consistent() checks beyond each portal's own two ends and the same-side
/// neighbours, found once: radii only shrink afterwards, so no other pair can come to overlap
/// and no other circle to reach a gap.
struct OtherConflicts {
  /// (2b): (left, right) ends of different portals whose circles overlap.
  std::vector<std::pair<int, int>> opposite;
  /// (4): circles reaching the gap of a portal that the channel comes back to an end of.
  std::vector<KeepOff> closers;
};

/// A gate end: its circle, the sides it is an end on, and its circle's interval on a sweep axis.
struct GateEnd {
  double from;  // Interval of its circle on the sweep axis.
  double to;
  int circle;
  int sides;  // Bit 0 left, bit 1 right.
};

/// Each gate end once, sorted by circle, with its sides; `again` gets the ends the channel may
/// come back to after leaving them (in more than one run of portals that share an end: a fan
/// repeats one end over many portals), in circle order.
std::vector<GateEnd> gate_ends(std::span<const Portal> portals, std::vector<int>& again) {
  // First one entry per run of portals with the same end on the same side, sorted by circle, then
  // merged into one per end.
  std::vector<GateEnd> ends;
  ends.reserve(portals.size() + 2);
  for (std::size_t k = 0; k < portals.size(); ++k) {
    if (k == 0 || portals[k].left != portals[k - 1].left) ends.push_back({0.0, 0.0, portals[k].left, 1});
    if (k == 0 || portals[k].right != portals[k - 1].right) ends.push_back({0.0, 0.0, portals[k].right, 2});
  }
  std::sort(ends.begin(), ends.end(), [](const GateEnd& a, const GateEnd& b) { return a.circle < b.circle; });
  std::size_t merged = 0;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (merged > 0 && ends[merged - 1].circle == ends[i].circle) {
      ends[merged - 1].sides |= ends[i].sides;
      if (again.empty() || again.back() != ends[i].circle) again.push_back(ends[i].circle);
    } else {
      ends[merged++] = ends[i];
    }
  }
  ends.resize(merged);
  return ends;
}

/// Calls pair(a, b) for every two ends whose circles' intervals overlap along the longer axis of
/// their centres' bounding box: a sweep, the ends ordered by where their interval begins (an end
/// whose interval ended before the next one begins can meet none of the rest). Reorders `ends`.
template <class Pair>
void sweep_pairs(std::span<const Circle> circles, std::vector<GateEnd>& ends, const Pair& pair) {
  Vec2 lo = circles[static_cast<std::size_t>(ends.front().circle)].center;
  Vec2 hi = lo;
  for (const GateEnd& e : ends) {
    const Vec2 p = circles[static_cast<std::size_t>(e.circle)].center;
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  const bool along_x = hi.x - lo.x >= hi.y - lo.y;
  for (GateEnd& e : ends) {
    const Circle& x = circles[static_cast<std::size_t>(e.circle)];
    const double at = along_x ? x.center.x : x.center.y;
    e.from = at - x.radius;
    e.to = at + x.radius;
  }
  std::sort(ends.begin(), ends.end(), [](const GateEnd& a, const GateEnd& b) {
    return a.from != b.from ? a.from < b.from : a.circle < b.circle;
  });
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    std::size_t kept = 0;
    for (const std::size_t a : active) {
      if (ends[a].to < ends[k].from) continue;
      active[kept++] = a;
      pair(ends[a], ends[k]);
    }
    active.resize(kept);
    active.push_back(k);
  }
}

/// (2b) The (left, right) ends of different portals whose circles overlap, in index order (so
/// that the result does not depend on the order the pairs were found in).
std::vector<std::pair<int, int>> overlapping_ends(std::span<const Circle> circles, std::vector<GateEnd>& ends) {
  std::vector<std::pair<int, int>> out;
  const auto check = [&](const GateEnd& a, const GateEnd& b) {
    const bool a_left = (a.sides & 1) != 0 && (b.sides & 2) != 0;
    if (!a_left && !((a.sides & 2) != 0 && (b.sides & 1) != 0)) return;
    const Circle& ca = circles[static_cast<std::size_t>(a.circle)];
    const Circle& cb = circles[static_cast<std::size_t>(b.circle)];
    const double sum = ca.radius + cb.radius;
    if (!(sum * sum > norm_sq(ca.center - cb.center) * (1.0 + 2.0 * tol::consistency_relative))) return;
    out.emplace_back(a_left ? a.circle : b.circle, a_left ? b.circle : a.circle);
  };
  // A few dozen ends (a channel through a thousand pedestrians has about twenty): every pair is
  // cheaper than sorting them. More: the sweep.
  constexpr std::size_t kAllPairsEnds = 32;
  if (ends.size() <= kAllPairsEnds) {
    for (std::size_t i = 0; i < ends.size(); ++i) {
      for (std::size_t j = i + 1; j < ends.size(); ++j) check(ends[i], ends[j]);
    }
  } else {
    sweep_pairs(circles, ends, check);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// (4) For every end v in `again`: its portals, in stretches of consecutive ones; portals g before
/// h of different stretches, the other end of each against the other's segment.
std::vector<KeepOff> closers(std::span<const Circle> circles, std::span<const Portal> portals, const std::vector<int>& again) {
  std::vector<KeepOff> out;
  const auto comes_near = [&](int c, std::size_t k) {
    const Circle& x = circles[static_cast<std::size_t>(c)];
    const Portal& p = portals[k];
    if (c == p.left || c == p.right) return false;
    // Within the clearance that (4) keeps: a circle touching the segment counts.
    return distance_to_segment(x.center, circles[static_cast<std::size_t>(p.left)].center,
                               circles[static_cast<std::size_t>(p.right)].center) <
           x.radius + tol::out_of_order_clearance_m;
  };
  std::vector<std::pair<std::size_t, int>> uses;  // (portal index, stretch) of v.
  for (const int v : again) {
    uses.clear();
    for (std::size_t k = 0; k < portals.size(); ++k) {
      if (portals[k].left != v && portals[k].right != v) continue;
      const int stretch = uses.empty() ? 0 : uses.back().second + (uses.back().first + 1 != k ? 1 : 0);
      uses.emplace_back(k, stretch);
    }
    if (uses.back().second == 0) continue;  // One stretch: a fan, crossed in order.
    const auto other_end = [&](std::size_t k) { return portals[k].left == v ? portals[k].right : portals[k].left; };
    for (std::size_t i = 0; i < uses.size(); ++i) {
      for (std::size_t j = i + 1; j < uses.size(); ++j) {
        if (uses[j].second == uses[i].second) continue;
        const std::size_t g = uses[i].first;
        const std::size_t h = uses[j].first;
        if (comes_near(other_end(g), h)) out.push_back({other_end(g), h});
        if (comes_near(other_end(h), g)) out.push_back({other_end(h), g});
      }
    }
  }
  return out;
}

/// The overlapping left/right pairs: beyond a few dozen ends from a sweep, O(m log m + pairs) for
/// m portals rather than all pairs of ends. The closers need the portals of the (rare) ends met in
/// more than one stretch of portals. No array over all circles: plan() passes one circle per
/// vertex of the triangulation, and few of them are gate ends.
OtherConflicts other_conflicts(std::span<const Circle> circles, std::span<const Portal> portals) {
  std::vector<int> again;
  std::vector<GateEnd> ends = gate_ends(portals, again);
  if (ends.size() < 2) return {};
  OtherConflicts out;
  out.opposite = overlapping_ends(circles, ends);
  out.closers = closers(circles, portals, again);
  return out;
}

/// (2) The two circles of each portal do not overlap: both shrink in proportion (a portal with
/// one circle at both ends takes it to radius 0). Returns whether any shrank.
bool fix_portals(std::span<Circle> circles, std::span<const Portal> portals) {
  bool changed = false;
  for (const Portal& p : portals) {
    Circle& l = circles[static_cast<std::size_t>(p.left)];
    Circle& r = circles[static_cast<std::size_t>(p.right)];
    if (p.left == p.right) {
      if (l.radius > 0.0) {
        l.radius = 0.0;
        changed = true;
      }
      continue;
    }
    changed |= fix_opposite_sides(l, r);
  }
  return changed;
}

/// (3) Consecutive distinct ends on the same side do not swallow one another: shrink the
/// larger. Forward and backward, so that a shrink propagates along a wall in one pass.
bool fix_walls(std::span<Circle> circles, std::span<const Portal> portals) {
  bool changed = false;
  for (int dir = 0; dir < 2; ++dir) {
    int last_left = -1;
    int last_right = -1;
    for (std::size_t i = 0; i < portals.size(); ++i) {
      const Portal& p = portals[dir == 0 ? i : portals.size() - 1 - i];
      if (p.left != last_left) {
        if (last_left >= 0) {
          changed |= fix_same_side(circles[static_cast<std::size_t>(last_left)],
                                   circles[static_cast<std::size_t>(p.left)]);
        }
        last_left = p.left;
      }
      if (p.right != last_right) {
        if (last_right >= 0) {
          changed |= fix_same_side(circles[static_cast<std::size_t>(last_right)],
                                   circles[static_cast<std::size_t>(p.right)]);
        }
        last_right = p.right;
      }
    }
  }
  return changed;
}

/// (4) A circle does not close the gap of a portal it is not an end of, where the channel
/// comes back to that portal's other end: with portals g = (x, v) and, later, h = (b, v), and
/// the channel going elsewhere in between (round a vertex, through a triangle on the far side
/// of one it already crossed), x's circle reaching h's gap closes off the corner between g's
/// gap, x and h's gap, and a path through g's gap has to cross h right there, before the
/// portals in between; likewise b's circle reaching g's gap, for the path leaving through h.
/// The circle shrinks to keep just off the gap (a circle reaching the gap far from v, past
/// the part the channel goes round, would not close the corner; it shrinks all the same).
///
/// Where the gap is nearest x's centre decides how: inside the gap, the distance is to the line
/// through the portal's centres, which the ends' shrinking does not move, and x alone shrinks
/// to keep off it. At an end of the gap, keeping off the gap is keeping off that end's circle
/// (a circle clear of it is at least as far from the gap), and the two shrink in proportion,
/// as opposite ends do: shrinking x alone there let the gap grow towards x whenever that end
/// shrank, and two circles each closing the other's portal chased each other by a micrometre
/// a pass, never settling.
bool keep_gaps_open(std::span<Circle> circles, std::span<const Portal> portals, const std::vector<KeepOff>& closers) {
  bool changed = false;
  for (const KeepOff& k : closers) {
    Vec2 a;
    Vec2 b;
    const Portal& p = portals[k.portal];
    if (!free_gap(circles, p, a, b)) continue;
    Circle& x = circles[static_cast<std::size_t>(k.circle)];
    const double len_sq = norm_sq(b - a);
    const double t = len_sq > 0.0 ? dot(x.center - a, b - a) / len_sq : 0.0;
    if (!(t > 0.0 && t < 1.0)) {
      Circle& end = circles[static_cast<std::size_t>(t <= 0.0 ? p.left : p.right)];
      changed |= keep_apart(x, end, tol::out_of_order_clearance_m);
      continue;
    }
    const double d = distance_to_segment(x.center, a, b);
    if (x.radius > d - 0.5 * tol::out_of_order_clearance_m) {
      x.radius = std::max(0.0, d - tol::out_of_order_clearance_m);
      changed = true;
    }
  }
  return changed;
}

}  // namespace

void make_circles_consistent(Vec2 start, Vec2 goal, std::span<Circle> circles,
                             std::span<const Portal> portals) {
  funnel_detail::check_inputs(start, goal, circles, portals, /*allow_negative_radius=*/true);
  for (Circle& c : circles) {
    // (1) Start and goal outside or on every circle; radii >= 0. Later steps only shrink, so
    // this holds from here on.
    c.radius = std::clamp(c.radius, 0.0,
                          std::min(distance(c.center, start), distance(c.center, goal)));
  }
  // The conflicts of (2b) and (4) below, found once, after a first round of (2) so that the
  // portals' own pairs are no longer among them (radii only shrink from here).
  bool changed = fix_portals(circles, portals);
  const OtherConflicts other = other_conflicts(circles, portals);
  // Each pass only shrinks radii, and a shrink happens only when a condition is violated by more
  // than the slack, so the loop ends; the bound is a safety net for pathological input (the
  // tangent code clamps whatever is left).
  constexpr int kMaxPasses = 200;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    if (pass > 0) changed = fix_portals(circles, portals);
    // (2b) No left circle overlaps a right circle, whether or not they are the ends of one portal:
    // the path runs between such a pair (it has the one on its left, the other on its right), so
    // overlapping, no path could keep both. Same rule as (2). (A pair whose centres' segment runs
    // round the start or the goal, outside the channel, need not shrink; it does, which costs
    // only clearance that no path uses.)
    for (const auto& [l, r] : other.opposite) {
      changed |= fix_opposite_sides(circles[static_cast<std::size_t>(l)], circles[static_cast<std::size_t>(r)]);
    }
    changed |= fix_walls(circles, portals);
    changed |= keep_gaps_open(circles, portals, other.closers);
    if (!changed) break;
  }
}

}  // namespace dynchan
