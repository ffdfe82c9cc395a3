// SPDX-License-Identifier: MIT
// The funnel algorithm over circles (Demyen & Buro 2006), generalised to unequal radii.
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
#include "dynchan/funnel.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dynchan/tolerances.hpp"

namespace dynchan {

double PathPiece::length() const {
  if (kind == Kind::segment) return distance(from, to);
  return std::abs(sweep_rad) * radius;
}

Vec2 PathPiece::point_at(double s) const {
  const double len = length();
  if (!(len > 0.0)) return from;
  s = std::clamp(s, 0.0, len);
  if (s >= len) return to;
  if (kind == Kind::segment) return lerp(from, to, s / len);
  const double angle = (sweep_rad > 0.0 ? 1.0 : -1.0) * s / radius;
  const double c = std::cos(angle);
  const double sn = std::sin(angle);
  const Vec2 a = from - center;
  return center + Vec2{c * a.x - sn * a.y, sn * a.x + c * a.y};
}

namespace {

/// A circle in the funnel: its index (or one of the two pseudo-indices below) and its side.
struct Node {
  int circle = 0;
  int side = 1;  // +1 left (wrapped counter-clockwise), -1 right (clockwise).
  bool operator==(const Node&) const = default;
};

constexpr int kStartIndex = -1;
constexpr int kGoalIndex = -2;

struct Tangent {
  Vec2 from;                // Tangent point on the first circle.
  Vec2 to;                  // Tangent point on the second circle.
  Vec2 dir;                 // Unit direction of travel.
  bool degenerate = false;  // The centres coincide: no direction of its own.
};

/// The tangent from circle a (side sa) to circle b (side sb); see the header comment. Radii are
/// clamped to >= 0 and the discriminant to >= 0; coincident centres give a degenerate tangent.
Tangent tangent(const Circle& a, int sa, const Circle& b, int sb) {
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
bool reaches(const Tangent& t, const Circle& o, int o_side) {
  const Vec2 rel = o.center - t.from;
  const double along = dot(rel, t.dir);
  const double e = o_side * cross(t.dir, rel);  // Offset of o's centre towards its own side.
  const double r = std::max(0.0, o.radius);
  if (e >= r) return false;
  const double first = along - std::sqrt(std::max(0.0, (r - e) * (r + e)));
  return first < distance(t.from, t.to);
}

/// One side of the funnel: the chain of circles from the apex outwards. Items before `begin`
/// have been consumed by the apex, so advancing the apex costs O(1), not a copy.
class Chain {
 public:
  [[nodiscard]] bool empty() const { return begin_ == items_.size(); }
  [[nodiscard]] std::size_t size() const { return items_.size() - begin_; }
  [[nodiscard]] const Node& operator[](std::size_t i) const { return items_[begin_ + i]; }
  [[nodiscard]] const Node& front() const { return items_[begin_]; }
  [[nodiscard]] const Node& back() const { return items_.back(); }
  void push_back(Node n) { items_.push_back(n); }
  void pop_back() {
    items_.pop_back();
    if (empty()) clear();
  }
  void pop_front() {
    ++begin_;
    if (empty()) clear();
  }
  void clear() {
    items_.clear();
    begin_ = 0;
  }

 private:
  std::vector<Node> items_;
  std::size_t begin_ = 0;
};

/// Angular noise below which a "negative" turn on a circle is rounding, not a real wrap (rad).
/// Decisions are made on tangent directions, sweeps on tangent points, and the two can disagree
/// by a few ulps; without this a grazing wrap would become a full turn.
constexpr double kSweepNoiseRad = 1e-7;
/// Largest wrong-way turn at a committed circle that advance_apex() takes back (rad); see there.
constexpr double kBacktrackRad = 0.5 * std::numbers::pi;

class Funnel {
 public:
  Funnel(Vec2 start, Vec2 goal, std::span<const Circle> circles)
      : start_(start), goal_(goal), circles_(circles) {}

  [[nodiscard]] Circle circle(int index) const {
    if (index == kStartIndex) return {start_, 0.0};
    if (index == kGoalIndex) return {goal_, 0.0};
    return circles_[static_cast<std::size_t>(index)];
  }

  [[nodiscard]] Tangent tangent_between(Node a, Node b) const {
    return tangent(circle(a.circle), a.side, circle(b.circle), b.side);
  }

  /// Adds a new portal end on side v.side: tightens that side of the funnel, or, when it crosses
  /// the other side, advances the apex along the other side first.
  void add(Node v) {
    if (v == apex_) return;
    Chain& own = v.side > 0 ? left_ : right_;
    Chain& other = v.side > 0 ? right_ : left_;
    if (!own.empty() && own.back() == v) return;

    // Pop the outer end of the own chain while it would not be wrapped in its own turning
    // direction on the way to v (the chain must stay convex, as in the point funnel).
    while (!own.empty()) {
      const Node u = own.back();
      const Node pred = own.size() > 1 ? own[own.size() - 2] : apex_;
      const Tangent in = tangent_between(pred, u);
      const Tangent out = tangent_between(u, v);
      // u coincides with its predecessor or with v: it adds nothing, drop it.
      if (in.degenerate || out.degenerate) {
        own.pop_back();
        continue;
      }
      // Keep u when the path turns around it the right way and the direct tangent from its
      // predecessor to v would really run into it (it may end first: fat circles, near v).
      if (u.side * cross(in.dir, out.dir) > 0.0 &&
          reaches(tangent_between(pred, v), circle(u.circle), u.side)) {
        break;
      }
      own.pop_back();
    }

    if (own.empty()) {
      // v is seen directly from the apex. If its tangent passes beyond the first circle of the
      // other side, the path must wrap that circle: the apex advances to it (and on, as far as v
      // crosses the other chain).
      while (!other.empty()) {
        const Node o = other.front();
        const Tangent to_o = tangent_between(apex_, o);
        if (to_o.degenerate) {  // o sits on the apex: moving there costs nothing.
          advance_apex(o);
          other.pop_front();
          continue;
        }
        const Tangent to_v = tangent_between(apex_, v);
        if (to_v.degenerate) break;
        // For v on the left, crossing means its tangent turns clockwise past o's, and does so
        // before it ends: with circles v may be reached before the line runs into o.
        if (v.side * cross(to_o.dir, to_v.dir) >= 0.0) break;
        if (!reaches(to_v, circle(o.circle), o.side)) break;
        advance_apex(o);
        other.pop_front();
      }
      if (v == apex_) return;
    }
    own.push_back(v);
  }

  /// Walks the apex to the end of the left chain (after the goal was added there) and returns
  /// the path.
  FunnelPath finish() {
    while (!left_.empty()) {
      advance_apex(left_.front());
      left_.pop_front();
    }
    if (apex_.circle != kGoalIndex) advance_apex({kGoalIndex, 1});
    return emit();
  }

 private:
  /// Moves the apex to `next`. The path so far (`committed_`) must turn the right way at every
  /// circle it wraps. With points that is automatic; with fat circles a circle can be committed
  /// to because the tangent to a big circle further on passed it, and the path that is finally
  /// taken from there turns slightly the wrong way: then that circle is taken back off the path
  /// (the straight tangent from its predecessor keeps it on its own side), and so on backwards.
  /// A wrong-way turn is told from a real wrap of more than half a turn (a U-turn around one
  /// circle) by its size: wrong-way turns are taken back up to kBacktrackRad.
  void advance_apex(Node next) {
    while (committed_.size() >= 2) {
      const Node at = committed_.back();
      const Tangent in = tangent_between(committed_[committed_.size() - 2], at);
      const Tangent out = tangent_between(at, next);
      if (in.degenerate || out.degenerate) break;
      const double turn = std::atan2(at.side * cross(in.dir, out.dir), dot(in.dir, out.dir));
      if (turn >= -kSweepNoiseRad || turn <= -kBacktrackRad) break;
      committed_.pop_back();
    }
    committed_.push_back(next);
    apex_ = next;
  }

  /// The pieces of the committed path: on every circle but the first and last, the arc from
  /// where the path arrives to where it leaves, and the tangent segments between.
  FunnelPath emit() {
    FunnelPath path;
    Vec2 cursor = start_;
    for (std::size_t i = 1; i < committed_.size(); ++i) {
      const Tangent t = tangent_between(committed_[i - 1], committed_[i]);
      if (i >= 2) emit_arc(path, cursor, committed_[i - 1], t.from);
      const bool last = i + 1 == committed_.size();
      if (last || distance(cursor, t.to) > tol::length_m) {
        PathPiece seg;
        seg.kind = PathPiece::Kind::segment;
        seg.from = cursor;
        seg.to = last ? goal_ : t.to;
        path.pieces.push_back(seg);
        cursor = seg.to;
      }
    }
    if (path.pieces.empty()) {
      PathPiece seg;
      seg.from = start_;
      seg.to = goal_;
      path.pieces.push_back(seg);
    }
    for (const PathPiece& p : path.pieces) path.length_m += p.length();
    return path;
  }

  void emit_arc(FunnelPath& path, Vec2& cursor, Node node, Vec2 depart) const {
    const Circle c = circle(node.circle);
    if (!(c.radius > tol::length_m)) return;
    const Vec2 a = cursor - c.center;
    const Vec2 b = depart - c.center;
    if (norm_sq(a) == 0.0 || norm_sq(b) == 0.0) return;
    // Turn from arrival to departure in the circle's turning direction, in [0, 2 pi).
    double turn = std::atan2(node.side * cross(a, b), dot(a, b));
    if (turn < -kSweepNoiseRad) {
      turn += 2.0 * std::numbers::pi;
    } else if (turn < 0.0) {
      turn = 0.0;
    }
    if (!(turn * c.radius > tol::length_m)) return;
    PathPiece arc;
    arc.kind = PathPiece::Kind::arc;
    arc.from = cursor;
    arc.to = depart;
    arc.circle = node.circle >= 0 ? node.circle : -1;
    arc.center = c.center;
    arc.radius = c.radius;
    arc.sweep_rad = node.side * turn;
    path.pieces.push_back(arc);
    cursor = depart;
  }

  Vec2 start_;
  Vec2 goal_;
  std::span<const Circle> circles_;
  Node apex_{kStartIndex, 1};
  std::vector<Node> committed_{Node{kStartIndex, 1}};  // The path so far: start, ..., apex.
  Chain left_;
  Chain right_;
};

void check_finite(Vec2 p, const char* what) {
  if (!is_finite(p)) throw std::invalid_argument(std::string("funnel: ") + what + " is not finite");
}

void check_inputs(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                  std::span<const Portal> portals, bool allow_negative_radius) {
  check_finite(start, "start");
  check_finite(goal, "goal");
  for (std::size_t i = 0; i < circles.size(); ++i) {
    if (!is_finite(circles[i].center) || !std::isfinite(circles[i].radius)) {
      throw std::invalid_argument("funnel: circle " + std::to_string(i) + " is not finite");
    }
    if (!allow_negative_radius && circles[i].radius < 0.0) {
      throw std::invalid_argument("funnel: circle " + std::to_string(i) + " has a negative radius");
    }
  }
  const auto n = static_cast<long long>(circles.size());
  for (std::size_t k = 0; k < portals.size(); ++k) {
    const Portal& p = portals[k];
    if (p.left < 0 || p.left >= n || p.right < 0 || p.right >= n) {
      throw std::invalid_argument("funnel: portal " + std::to_string(k) + " refers to circle " +
                                  std::to_string(p.left < 0 || p.left >= n ? p.left : p.right) +
                                  ", but there are " + std::to_string(n) + " circles");
    }
  }
}

/// Relative slack when testing the consistency conditions, so that rounding after a shrink does
/// not trigger another one.
constexpr double kConsistencySlack = 1e-12;

/// Same-side neighbours a, b at centre distance len: the larger may exceed the smaller by len.
bool fix_same_side(Circle& a, Circle& b) {
  const double len = distance(a.center, b.center);
  const double limit = len * (1.0 + kConsistencySlack);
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

/// Circle v, the third vertex of a triangle of the strip, keeps out of the free part of the
/// opposite portal (l, r): the stretch between the two end circles that the path must cross.
bool keep_out_of_portal(Circle& v, const Circle& l, const Circle& r) {
  const double len = distance(l.center, r.center);
  if (!(len > 0.0)) return false;
  const Vec2 u = (r.center - l.center) / len;
  const double rl = std::max(0.0, l.radius);
  const double rr = std::max(0.0, r.radius);
  Vec2 a = l.center + u * rl;
  Vec2 b = r.center - u * rr;
  if (rl + rr >= len) a = b = l.center + u * (len * (rl + rr > 0.0 ? rl / (rl + rr) : 0.5));
  const double limit = distance_to_segment(v.center, a, b);
  if (v.radius > limit * (1.0 + kConsistencySlack)) {
    v.radius = limit;
    return true;
  }
  return false;
}

}  // namespace

void make_circles_consistent(Vec2 start, Vec2 goal, std::span<Circle> circles,
                             std::span<const Portal> portals) {
  check_inputs(start, goal, circles, portals, /*allow_negative_radius=*/true);
  for (Circle& c : circles) {
    // (1) Start and goal outside or on every circle; radii >= 0. Later steps only shrink, so
    // this holds from here on.
    c.radius = std::clamp(c.radius, 0.0,
                          std::min(distance(c.center, start), distance(c.center, goal)));
  }
  // Each pass only shrinks radii, and a shrink happens only when a condition is violated by more
  // than the slack, so the loop ends; the bound is a safety net for pathological input (the
  // tangent code clamps whatever is left).
  constexpr int kMaxPasses = 200;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    bool changed = false;
    // (2) The two circles of a portal do not overlap: shrink both in proportion.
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
      const double len = distance(l.center, r.center);
      const double sum = l.radius + r.radius;
      if (sum > len * (1.0 + kConsistencySlack) && sum > 0.0) {
        const double scale = len / sum;
        l.radius *= scale;
        r.radius = std::min(r.radius * scale, std::max(0.0, len - l.radius));
        changed = true;
      }
    }
    // (4) Each triangle of the strip, between portals k and k + 1: the end that k + 1 adds keeps
    // out of the free part of portal k, and the end that k drops keeps out of portal k + 1.
    // Otherwise a circle the funnel has not met yet could cover a stretch of the path that it
    // has already committed to (a small circle recessed behind a big neighbour).
    for (std::size_t k = 0; k + 1 < portals.size(); ++k) {
      const Portal& a = portals[k];
      const Portal& b = portals[k + 1];
      int added = -1;
      int dropped = -1;
      if (b.left != a.left && b.right == a.right) {
        added = b.left;
        dropped = a.left;
      } else if (b.right != a.right && b.left == a.left) {
        added = b.right;
        dropped = a.right;
      } else {
        continue;  // A repeated portal, or not a strip step: no triangle.
      }
      const auto at = [&](int i) -> Circle& { return circles[static_cast<std::size_t>(i)]; };
      if (added != a.left && added != a.right) changed |= keep_out_of_portal(at(added), at(a.left), at(a.right));
      if (dropped != b.left && dropped != b.right) changed |= keep_out_of_portal(at(dropped), at(b.left), at(b.right));
    }
    // (3) Consecutive distinct ends on the same side do not swallow one another: shrink the
    // larger. Forward and backward, so that a shrink propagates along a wall in one pass.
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
    if (!changed) break;
  }
}

FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals) {
  check_inputs(start, goal, circles, portals, /*allow_negative_radius=*/false);
  Funnel funnel(start, goal, circles);
  int last_left = -1;
  int last_right = -1;
  for (const Portal& p : portals) {
    // A fan repeats one end over many portals: only a changed end is news to the funnel.
    if (p.left != last_left) {
      funnel.add({p.left, 1});
      last_left = p.left;
    }
    if (p.right != last_right) {
      funnel.add({p.right, -1});
      last_right = p.right;
    }
  }
  // The goal closes the channel as a last portal of two radius-0 circles; for a point it is
  // enough to add it on one side (the crossing test handles the other).
  funnel.add({kGoalIndex, 1});
  return funnel.finish();
}

std::vector<Vec2> sample_path(const FunnelPath& path, double step_m) {
  if (!(step_m > 0.0) || !std::isfinite(step_m)) {
    throw std::invalid_argument("sample_path: step_m must be a positive finite number, got " +
                                std::to_string(step_m));
  }
  constexpr double kMaxSamples = 5e7;
  double count = 1.0;
  for (const PathPiece& p : path.pieces) count += std::ceil(p.length() / step_m) + 1.0;
  if (!(count <= kMaxSamples)) {
    throw std::invalid_argument("sample_path: step_m = " + std::to_string(step_m) +
                                " m would give more than 5e7 samples");
  }
  std::vector<Vec2> out;
  if (path.pieces.empty()) return out;
  out.reserve(static_cast<std::size_t>(count));
  out.push_back(path.pieces.front().from);
  for (const PathPiece& p : path.pieces) {
    const double len = p.length();
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(len / step_m)));
    for (std::size_t k = 1; k < n; ++k) {
      out.push_back(p.point_at(len * static_cast<double>(k) / static_cast<double>(n)));
    }
    out.push_back(p.to);
  }
  return out;
}

}  // namespace dynchan
