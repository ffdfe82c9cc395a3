// SPDX-License-Identifier: MIT
// Tangents of unequal circles, and the turns of a path round them: the geometry every stage of the
// funnel (src/funnel/) is built on. Inline, as the chain and the tightener call them in their
// innermost loops.
//
// Conventions. Every circle the path passes carries a side s: +1 when it lies to the LEFT of the
// path (the path wraps it counter-clockwise), -1 on the right (clockwise). Start and goal are
// circles of radius 0. The tangent leaving circle A (centre cA, radius rA, side sA) towards circle
// B (cB, rB, sB) has the unit normal n with w·n = delta, where w = cB - cA, delta = sB rB - sA rA:
//   n = (delta/L) ŵ + sqrt(1 - (delta/L)^2) perp(ŵ),   L = |w|,
// touching A at P = cA - sA rA n and B at Q = cB - sB rB n, travelled in the direction
// d = (n.y, -n.x) (so that perp(d) = n: a left circle's centre lies at P + rA n, to the left of d).
// It exists iff |delta| <= L; make_circles_consistent() shrinks radii so that it does, and the
// code below clamps so that no input gives NaN.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "dynchan/geometry.hpp"
#include "dynchan/tolerances.hpp"

namespace dynchan::funnel_detail {

/// A circle in the funnel: its index (or one of the two pseudo-indices below) and its side.
struct Node {
  int circle = 0;
  int side = 1;  // +1 left (wrapped counter-clockwise), -1 right (clockwise).
  bool operator==(const Node&) const = default;
};

inline constexpr int kStartIndex = -1;
inline constexpr int kGoalIndex = -2;

struct Tangent {
  Vec2 from;                // Tangent point on the first circle.
  Vec2 to;                  // Tangent point on the second circle.
  Vec2 dir;                 // Unit direction of travel.
  bool degenerate = false;  // The centres coincide: no direction of its own.
};

/// The tangent from circle a (side sa) to circle b (side sb); see the header comment. Radii are
/// clamped to >= 0 and the discriminant to >= 0; coincident centres give a degenerate tangent.
inline Tangent tangent(const Circle& a, int sa, const Circle& b, int sb) {
  const double ra = std::max(0.0, a.radius);
  const double rb = std::max(0.0, b.radius);
  const Vec2 w = b.center - a.center;
  const double len = norm(w);
  Tangent t;
  Vec2 n;
  if (!(len > tol::length_m)) {
    // Centres coincide: any normal will do for the points; flag it so that callers do not use
    // the direction for decisions.
    n = {0.0, 1.0};
    t.degenerate = true;
  } else {
    const Vec2 u = w / len;
    const double k = std::clamp((sb * rb - sa * ra) / len, -1.0, 1.0);
    const double h = std::sqrt(std::max(0.0, (1.0 - k) * (1.0 + k)));
    n = u * k + perp(u) * h;
  }
  t.from = a.center - n * (sa * ra);
  t.to = b.center - n * (sb * rb);
  t.dir = {n.y, -n.x};
  return t;
}

/// True when the tangent segment t, before it ends, comes closer than o's radius to o's centre
/// or passes o on its wrong side (o.side: +1 when o must stay to the left). For a point o this is
/// "o lies on the wrong side, abreast of the segment"; for a circle, the line enters the disk at
/// `along - sqrt(r^2 - e^2)`, which tends to the point case as e falls to -r.
inline bool reaches(const Tangent& t, const Circle& o, int o_side) {
  const Vec2 rel = o.center - t.from;
  const double along = dot(rel, t.dir);
  const double e = o_side * cross(t.dir, rel);  // Offset of o's centre towards its own side.
  const double r = std::max(0.0, o.radius);
  if (e >= r) return false;
  const double first = along - std::sqrt(std::max(0.0, (r - e) * (r + e)));
  // A centre on the wrong side of the line, entered just where the tangent ends (its end lies on
  // o, as a goal or start that o's radius was clamped to): the path arrives with o on the wrong
  // side, so o is reached; the tie must not fall to rounding.
  if (e < 0.0) return first < distance(t.from, t.to) + tol::enter_depth_m;
  return first < distance(t.from, t.to);
}

/// True when tangent t, before it ends, passes the centre of o on o's wrong side: no later turn
/// can bring o back to its side without wrapping it. Not when the line leaves o's disk (or, missing
/// it, passes its centre) behind the tangent's start: a circle just behind the start, the start
/// next to it, is not passed at all.
inline bool passes_on_wrong_side(const Tangent& t, const Circle& o, int o_side) {
  const Vec2 rel = o.center - t.from;
  const double r = std::max(0.0, o.radius);
  const double e = o_side * cross(t.dir, rel);
  const double half_chord = std::sqrt(std::max(0.0, (r - e) * (r + e)));
  if (t.degenerate || dot(rel, t.dir) + half_chord <= 0.0) return false;
  return e < 0.0 && reaches(t, o, o_side);
}

/// True when the line of tangent t keeps the disk o on o's side (o_side: +1 left of the direction
/// of travel), touching allowed.
inline bool clears(const Tangent& t, const Circle& o, int o_side) {
  const double e = o_side * cross(t.dir, o.center - t.from);
  return e >= std::max(0.0, o.radius);
}

/// Largest wrong-way turn at a committed circle that advance_apex() takes back (rad); see there.
inline constexpr double kBacktrackRad = 0.5 * std::numbers::pi;

/// The turn of the path at a circle wrapped on `side`, from the direction it arrives in to the
/// direction it leaves in, in (-pi, pi]: > 0 the right way. 0 when either tangent is degenerate.
inline double raw_turn(const Tangent& in, const Tangent& out, int side) {
  if (in.degenerate || out.degenerate) return 0.0;
  return std::atan2(side * cross(in.dir, out.dir), dot(in.dir, out.dir));
}

/// The branch of a turn (raw in (-pi, pi]) that continues a tracked wrap angle: a circle wrapped
/// by more than half a turn has a raw turn below zero, and only the history tells the two apart.
inline double continue_wrap(double raw, double tracked) {
  if (raw >= 0.0) return raw;
  const double big = raw + 2.0 * std::numbers::pi;
  return std::abs(big - tracked) < std::abs(raw - tracked) ? big : raw;
}

/// The circles a stage of the funnel works on, with the start and the goal as the radius-0 circles
/// of the pseudo-indices kStartIndex and kGoalIndex.
class FunnelCircles {
 public:
  FunnelCircles(Vec2 start, Vec2 goal, std::span<const Circle> circles)
      : start_(start), goal_(goal), circles_(circles) {}

  [[nodiscard]] Vec2 start() const { return start_; }
  [[nodiscard]] Vec2 goal() const { return goal_; }

  [[nodiscard]] Circle circle(int index) const {
    if (index == kStartIndex) return {start_, 0.0};
    if (index == kGoalIndex) return {goal_, 0.0};
    return circles_[static_cast<std::size_t>(index)];
  }

  [[nodiscard]] Tangent tangent_between(Node a, Node b) const {
    return tangent(circle(a.circle), a.side, circle(b.circle), b.side);
  }

 protected:
  Vec2 start_;
  Vec2 goal_;
  std::span<const Circle> circles_;
};

}  // namespace dynchan::funnel_detail
