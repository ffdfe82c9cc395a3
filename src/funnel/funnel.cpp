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
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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

/// Depth (m) below which a path piece counts as touching a circle, not entering it: well above
/// the rounding of tangent points at coordinates up to 1e6 m, well below tol::length_m.
constexpr double kEnterDepthM = 0.25 * tol::length_m;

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
  // A centre on the wrong side of the line, entered just where the tangent ends (its end lies on
  // o, as a goal or start that o's radius was clamped to): the path arrives with o on the wrong
  // side, so o is reached; the tie must not fall to rounding.
  if (e < 0.0) return first < distance(t.from, t.to) + kEnterDepthM;
  return first < distance(t.from, t.to);
}

/// True when tangent t, before it ends, passes the centre of o on o's wrong side: no later turn
/// can bring o back to its side without wrapping it. Not when the line leaves o's disk (or, missing
/// it, passes its centre) behind the tangent's start: a circle just behind the start, the start
/// next to it, is not passed at all.
bool passes_on_wrong_side(const Tangent& t, const Circle& o, int o_side) {
  const Vec2 rel = o.center - t.from;
  const double r = std::max(0.0, o.radius);
  const double e = o_side * cross(t.dir, rel);
  const double half_chord = std::sqrt(std::max(0.0, (r - e) * (r + e)));
  if (t.degenerate || dot(rel, t.dir) + half_chord <= 0.0) return false;
  return e < 0.0 && reaches(t, o, o_side);
}

/// True when the line of tangent t keeps the disk o on o's side (o_side: +1 left of the direction
/// of travel), touching allowed.
bool clears(const Tangent& t, const Circle& o, int o_side) {
  const double e = o_side * cross(t.dir, o.center - t.from);
  return e >= std::max(0.0, o.radius);
}

/// One side of the funnel: the chain of circles from the apex outwards. Items before `begin`
/// have been consumed by the apex, so advancing the apex costs O(1), not a copy.
class Chain {
 public:
  [[nodiscard]] bool empty() const { return begin_ == items_.size(); }
  [[nodiscard]] std::size_t size() const { return items_.size() - begin_; }
  [[nodiscard]] const Node& operator[](std::size_t i) const { return items_[begin_ + i].node; }
  [[nodiscard]] const Node& front() const { return items_[begin_].node; }
  [[nodiscard]] const Node& back() const { return items_.back().node; }
  /// The other end of the portal at which the front item was added (-1: not known).
  [[nodiscard]] int front_partner() const { return items_[begin_].partner; }
  void push_back(Node n, int partner) { items_.push_back({n, partner}); }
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
  struct Item {
    Node node;
    int partner;
  };
  std::vector<Item> items_;
  std::size_t begin_ = 0;
};

/// Angular noise below which a "negative" turn on a circle is rounding, not a real wrap (rad).
/// Decisions are made on tangent directions, sweeps on tangent points, and the two can disagree
/// by a few ulps; without this a grazing wrap would become a full turn.
constexpr double kSweepNoiseRad = 1e-7;
/// Largest wrong-way turn at a committed circle that advance_apex() takes back (rad); see there.
constexpr double kBacktrackRad = 0.5 * std::numbers::pi;

/// The turn of the path at a circle wrapped on `side`, from the direction it arrives in to the
/// direction it leaves in, in (-pi, pi]: > 0 the right way. 0 when either tangent is degenerate.
double raw_turn(const Tangent& in, const Tangent& out, int side) {
  if (in.degenerate || out.degenerate) return 0.0;
  return std::atan2(side * cross(in.dir, out.dir), dot(in.dir, out.dir));
}

/// The branch of a turn (raw in (-pi, pi]) that continues a tracked wrap angle: a circle wrapped
/// by more than half a turn has a raw turn below zero, and only the history tells the two apart.
double continue_wrap(double raw, double tracked) {
  if (raw >= 0.0) return raw;
  const double big = raw + 2.0 * std::numbers::pi;
  return std::abs(big - tracked) < std::abs(raw - tracked) ? big : raw;
}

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
    if (v.circle >= 0) (v.side > 0 ? last_left_ : last_right_) = v;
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
      // Keep u when the path turns around it the right way, unless the direct tangent from its
      // predecessor to v leaves it on its own side (hidden behind v), or ends before it and v
      // overlaps it (a same-side neighbour that the tightener wraps in whatever order the path
      // meets them). A tangent that ends before u and leaves it on the wrong side would change
      // the homotopy: u stays.
      if (u.side * cross(in.dir, out.dir) <= 0.0) {
        // A turn that looks the wrong way is a wrap of more than half a turn when the direct
        // tangent would pass u's centre on its wrong side before it ends (a goal on the far side
        // of a circle its radius was clamped to): u stays.
        // So is it when the direct tangent would leave a pinch backwards, through the portal
        // whose two circles touch there (u one of them, and the channel coming round it), and
        // when v is the goal and the direct tangent misses the last portal, which u ends, beyond u.
        const Tangent direct = tangent_between(pred, v);
        if (passes_on_wrong_side(direct, circle(u.circle), u.side)) break;
        if (pred.circle == kStartIndex && leaves_backwards(direct)) break;
        if (v.circle == kGoalIndex && u == (u.side > 0 ? last_left_ : last_right_) &&
            misses_last_portal(direct, u.side)) {
          break;
        }
      } else {
        const Tangent direct = tangent_between(pred, v);
        const Circle cu = circle(u.circle);
        const Circle cv = circle(v.circle);
        // From a point predecessor (start or pinch), a u behind it is no turning point: the
        // chain only seems to turn the right way at u because v's circle reaches back past the
        // predecessor (a circle clamped to reach the start, or one beside it, with a corner
        // anchor behind the start first in the chain: the "turn" is a U-turn around the anchor).
        // The line of the direct tangent says nothing about u then; u goes unless a circle of
        // the other chain lies inside the loop that dropping u would cut off.
        if (circle(pred.circle).radius == 0.0 && dot(cu.center - direct.from, direct.dir) < 0.0 &&
            !other_chain_inside(in.from, in.to, out.to, other)) {
          own.pop_back();
          continue;
        }
        if (reaches(direct, cu, u.side)) break;
        // A point u (an anchor, or a circle shrunk to nothing) that the direct tangent ends short
        // of is no obstacle between them: the path via u and the direct one bound a loop with u on
        // its edge, not inside, so dropping u keeps the homotopy unless a circle of the other
        // chain lies inside that loop. (A goal on a workspace edge, just past a circle that bulges
        // across the edge, with a corner anchor further up the same edge: keeping the corner sent
        // the path up to it and back.)
        if (cu.radius == 0.0 && dot(cu.center - direct.to, direct.dir) > 0.0 &&
            !other_chain_inside(in.from, in.to, out.to, other)) {
          own.pop_back();
          continue;
        }
        const bool overlap = distance(cu.center, cv.center) < cu.radius + cv.radius;
        if (!clears(direct, cu, u.side) && !overlap) break;
      }
      own.pop_back();
    }

    // With fat circles the tangent from the kept end of the own chain to v can swing past a
    // circle of the other chain, passing its centre on the wrong side (a big circle on the right
    // whose tangent runs outside a radius-0 anchor on the left). The path must wrap that circle
    // between the two: the own chain is committed up to its end, and v is then seen from there.
    if (!own.empty() && crosses_other_chain(own, v, other)) {
      while (!own.empty()) {
        advance_apex(own.front());
        own.pop_front();
      }
      drop_passed_front(other);
    }

    Tangent to_v;  // From the apex to v, when to_v_known (for the apex as it is).
    bool to_v_known = false;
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
          to_v_known = false;
          continue;
        }
        to_v = tangent_between(apex_, v);
        to_v_known = true;
        if (to_v.degenerate) break;
        // For v on the left, crossing means its tangent turns clockwise past o's, and does so
        // before it ends: with circles v may be reached before the line runs into o. Where the
        // directions mislead, v's tangent still crosses when it passes o's centre on its wrong
        // side (from an apex on o's circle the two tangents can point nearly opposite ways, and
        // turn either way by rounding), or when it crosses the line of the portal at which o
        // joined its chain beyond o (the channel going round o from a start on its circle).
        const bool misses_o_portal = crosses_beyond(to_v, o.circle, other.front_partner());
        if (v.side * cross(to_o.dir, to_v.dir) >= 0.0 &&
            !passes_on_wrong_side(to_v, circle(o.circle), o.side) && !misses_o_portal) {
          break;
        }
        // Not reaching o, v is still not reached before it when its tangent passes a circle
        // further along the other chain on its wrong side (o nearly inside the apex's circle: the
        // short tangent to it says little about the direction of the chain beyond), when the apex
        // sees the portal v ends from its far side (the channel winds round an end of it), when
        // the tangent misses o's portal beyond o, or when v is the goal (or the pinch a part ends
        // at) and the line to it misses the last portal beyond its end on o's side (the path
        // would end with o unpassed).
        if (!reaches(to_v, circle(o.circle), o.side) && !passes_later_circle(to_v, other) &&
            !sees_portal_from_behind(to_v.from, v, other.back()) && !misses_o_portal &&
            !(v.circle == kGoalIndex && misses_last_portal(to_v, o.side))) {
          break;
        }
        advance_apex(o);
        other.pop_front();
        to_v_known = false;
      }
      if (v == apex_) return;
    }
    own.push_back(v, (v.side > 0 ? last_right_ : last_left_).circle);
    if (own.size() == 1) track_apex_turn(to_v_known ? to_v : tangent_between(apex_, v), v);
  }

  /// After the apex moved along the other chain's opposite (see add()), the front of `chain` may
  /// lie behind the new apex: seen from there, it is no turning point on the way to the next
  /// circle of the chain (the path would turn the wrong way at it). Such a front is dropped, as
  /// add() drops a chain's outer end, so that what the next ends are tested against is ahead of
  /// the apex. (Left in place, a circle the apex had passed answered the crossing test for a
  /// later end, and the channel's turn round the circles beyond it was lost.)
  void drop_passed_front(Chain& chain) const {
    while (chain.size() >= 2) {
      const Node o = chain.front();
      const Tangent in = tangent_between(apex_, o);
      const Tangent out = tangent_between(o, chain[1]);
      if (!in.degenerate && !out.degenerate && o.side * cross(in.dir, out.dir) > 0.0) break;
      chain.pop_front();
    }
  }

  /// Whether tangent t crosses the line through the centres of a portal's ends beyond the end
  /// `end`, rather than between the two (`other`: the portal's other end; -1: not known).
  [[nodiscard]] bool crosses_beyond(const Tangent& t, int end, int other) const {
    if (end < 0 || other < 0 || end == other) return false;
    const Vec2 e = circle(end).center;
    const Vec2 f = circle(other).center;
    const double a = cross(e - f, t.from - f);
    const double b = cross(e - f, t.to - f);
    if (!((a < 0.0 && b > 0.0) || (a > 0.0 && b < 0.0))) return false;  // Does not cross its line.
    const Vec2 x = t.from + (t.to - t.from) * (a / (a - b));
    return dot(x - f, e - f) > norm_sq(e - f);
  }

  /// Whether tangent t misses the last portal added beyond its end on side `side` (+1 left).
  [[nodiscard]] bool misses_last_portal(const Tangent& t, int side) const {
    return side > 0 ? crosses_beyond(t, last_left_.circle, last_right_.circle)
                    : crosses_beyond(t, last_right_.circle, last_left_.circle);
  }

  /// The funnel starts at a pinch, the touching point of the circles of the portal from l to r
  /// (centres): paths leave it forwards, to the side the channel goes on to.
  void start_at_pinch(Vec2 l, Vec2 r) {
    pinch_portal_ = r - l;
    from_pinch_ = true;
  }

  /// Whether tangent t, from the start, leaves a pinch start backwards (see start_at_pinch).
  [[nodiscard]] bool leaves_backwards(const Tangent& t) const {
    return from_pinch_ && !t.degenerate && cross(pinch_portal_, t.dir) < 0.0;
  }

  /// Whether the point p lies on the side of the portal between v and its other end `o` that the
  /// path leaves it to (the portal's left end on the left of the direction of travel), beyond the
  /// line through their centres by more than rounding (a pinch on that line is on neither side).
  /// The goal closes the channel as an end of no portal: never.
  [[nodiscard]] bool sees_portal_from_behind(Vec2 p, Node v, Node o) const {
    if (v.circle == kGoalIndex || o.circle == kGoalIndex) return false;
    const Vec2 l = circle(v.side > 0 ? v.circle : o.circle).center;
    const Vec2 r = circle(v.side > 0 ? o.circle : v.circle).center;
    return cross(r - l, p - l) > tol::length_m * norm(r - l);
  }

  /// Whether tangent t passes the centre of a circle of `other` after its first on that circle's
  /// wrong side, before t ends.
  [[nodiscard]] bool passes_later_circle(const Tangent& t, const Chain& other) const {
    for (std::size_t i = 1; i < other.size(); ++i) {
      if (passes_on_wrong_side(t, circle(other[i].circle), other[i].side)) return true;
    }
    return false;
  }

  /// Whether the centre of a circle of `other` lies inside the triangle a, b, c.
  [[nodiscard]] bool other_chain_inside(Vec2 a, Vec2 b, Vec2 c, const Chain& other) const {
    const double orientation = cross(b - a, c - a);
    if (orientation == 0.0) return false;
    const double s = orientation > 0.0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < other.size(); ++i) {
      const Vec2 p = circle(other[i].circle).center;
      if (s * cross(b - a, p - a) > 0.0 && s * cross(c - b, p - b) > 0.0 && s * cross(a - c, p - c) > 0.0) {
        return true;
      }
    }
    return false;
  }

  /// Whether the tangent from the end u of chain `own` to v passes the centre of a circle of
  /// `other` on that circle's wrong side, abreast of the tangent. Not a circle that the path from
  /// the apex along `own` to u already passes abreast, on its own side and nearer than the
  /// tangent's line: the path goes by it there, and only the line of the tangent, far off, has it
  /// on the wrong side (a v just outside a fat u, whose short tangent turns back across the
  /// channel, has a circle of the other side that the path passed long before "abreast").
  [[nodiscard]] bool crosses_other_chain(const Chain& own, Node v, const Chain& other) const {
    const Tangent t = tangent_between(own.back(), v);
    if (t.degenerate) return false;
    const double len = distance(t.from, t.to);
    for (std::size_t i = 0; i < other.size(); ++i) {
      const Node o = other[i];
      const Vec2 c = circle(o.circle).center;
      const Vec2 rel = c - t.from;
      const double along = dot(rel, t.dir);
      if (along <= 0.0 || along >= len) continue;
      const double offset = o.side * cross(t.dir, rel);
      if (offset < -kEnterDepthM && !passed_before(own, o.side, c, -offset)) return true;
    }
    return false;
  }

  /// Whether a tangent of the path from the apex along `own` passes the point c abreast, on side
  /// c_side (+1: c to its left), nearer than `nearer_than` (m).
  [[nodiscard]] bool passed_before(const Chain& own, int c_side, Vec2 c, double nearer_than) const {
    Node from = apex_;
    for (std::size_t k = 0; k < own.size(); ++k) {
      const Tangent s = tangent_between(from, own[k]);
      from = own[k];
      if (s.degenerate) continue;
      const Vec2 rel = c - s.from;
      const double along = dot(rel, s.dir);
      if (along < 0.0 || along > distance(s.from, s.to)) continue;
      const double offset = c_side * cross(s.dir, rel);
      if (offset >= 0.0 && offset < nearer_than) return true;
    }
    return false;
  }

  /// Walks the apex to the end of the left chain (after the goal was added there) and returns
  /// the committed circles: start, the wrapped circles in order, goal.
  std::vector<Node> finish() {
    while (!left_.empty()) {
      advance_apex(left_.front());
      left_.pop_front();
    }
    if (apex_.circle != kGoalIndex) advance_apex({kGoalIndex, 1});
    return committed_;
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
    bool at_apex = true;
    while (committed_.size() >= 2) {
      const Node at = committed_.back();
      const Tangent in = tangent_between(committed_[committed_.size() - 2], at);
      const Tangent out = tangent_between(at, next);
      if (in.degenerate || out.degenerate) break;
      double turn = raw_turn(in, out, at.side);
      // At the apex, the turn tracked over the portals seen from it tells a wrap of more than
      // half a turn (a channel fanning round the apex's circle, its raw turn looking the wrong
      // way) from a wrong-way turn.
      if (at_apex && turn < 0.0 && past_half_turn(out.dir, next)) turn += 2.0 * std::numbers::pi;
      if (turn >= -kSweepNoiseRad || turn <= -kBacktrackRad) break;
      committed_.pop_back();
      at_apex = false;
    }
    committed_.push_back(next);
    apex_ = next;
    apex_turn_known_ = false;
    apex_in_known_ = false;
  }

  /// The turn at the apex (rad, towards its side, from the tangent arriving at it) to a tangent
  /// leaving it in direction `dir` towards `to`, continuing the turn tracked over the ends seen
  /// from it (requires apex_turn_known_). The step from the last tracked tangent is taken on the
  /// branch nearest the step between the directions from the apex's centre to the two ends'
  /// centres: those turn by less than half a turn from one portal of a fan to the next (each is
  /// a triangle's angle), while the tangents to an end near the apex's circle (a goal its radius
  /// was clamped to) swing by up to a quarter turn more, so that their step alone can look like
  /// one back rather than on.
  [[nodiscard]] double tracked_turn(Vec2 dir, Node to) const {
    constexpr double kPi = std::numbers::pi;
    double step = std::atan2(apex_.side * cross(apex_out_dir_, dir), dot(apex_out_dir_, dir));
    const Vec2 ref = circle(to.circle).center - circle(apex_.circle).center;
    if (norm_sq(ref) > 0.0 && norm_sq(apex_out_ref_) > 0.0) {
      const double by_centres = std::atan2(apex_.side * cross(apex_out_ref_, ref), dot(apex_out_ref_, ref));
      if (step - by_centres > kPi) {
        step -= 2.0 * kPi;
      } else if (by_centres - step > kPi) {
        step += 2.0 * kPi;
      }
    }
    return apex_turn_rad_ + step;
  }

  /// Whether the turn at the apex towards `to`, leaving in direction `dir`, is one of more than half
  /// a turn, as tracked over the portals seen from the apex (see tracked_turn).
  [[nodiscard]] bool past_half_turn(Vec2 dir, Node to) const {
    return apex_turn_known_ && tracked_turn(dir, to) > std::numbers::pi;
  }

  /// Follows the turn at the apex towards the tangent `out` to a new end v seen directly from it
  /// (the first of its chain): portals that fan round the apex turn the tangent out of it step by
  /// step, and so the turn is known past half a turn.
  void track_apex_turn(const Tangent& out, Node v) {
    if (committed_.size() < 2) return;
    if (!apex_in_known_) {
      apex_in_ = tangent_between(committed_[committed_.size() - 2], apex_);
      apex_in_known_ = true;
    }
    if (apex_in_.degenerate || out.degenerate) return;
    if (apex_turn_known_) {
      apex_turn_rad_ = tracked_turn(out.dir, v);
    } else {
      // The first end seen: a turn looking the wrong way by more than advance_apex() takes back
      // is a wrap of more than half a turn (a start on the apex's circle, the channel fanning
      // round it from there), as advance_apex() reads it.
      const double raw = raw_turn(apex_in_, out, apex_.side);
      apex_turn_rad_ = raw <= -kBacktrackRad ? raw + 2.0 * std::numbers::pi : raw;
    }
    apex_out_dir_ = out.dir;
    apex_out_ref_ = circle(v.circle).center - circle(apex_.circle).center;
    apex_turn_known_ = true;
  }

  Vec2 start_;
  Vec2 goal_;
  std::span<const Circle> circles_;
  Node last_left_{-1, 1};    // The ends of the last portal added (circle -1: none yet).
  Node last_right_{-1, -1};
  bool from_pinch_ = false;  // See start_at_pinch().
  Vec2 pinch_portal_;        // From the left to the right centre of the pinch's portal.
  Node apex_{kStartIndex, 1};
  std::vector<Node> committed_{Node{kStartIndex, 1}};  // The path so far: start, ..., apex.
  // The turn at the apex towards the last end seen directly from it, when known (rad, see
  // tracked_turn), the direction the tangent to that end leaves in, and the direction from the
  // apex's centre to that end's.
  bool apex_turn_known_ = false;
  double apex_turn_rad_ = 0.0;
  Vec2 apex_out_dir_;
  Vec2 apex_out_ref_;
  Tangent apex_in_;  // The tangent arriving at the apex, when apex_in_known_.
  bool apex_in_known_ = false;
  Chain left_;
  Chain right_;
};

/// Relative tolerance for "two circles touch" (make_circles_consistent shrinks overlapping
/// portal ends, and same-side neighbours that swallow one another, to exactly touching).
constexpr double kPinchRelative = 1e-9;

/// A circle the path wraps, with the angle it turns through there (rad, >= 0 on a valid path).
struct Wrapped {
  Node node;
  double wrap = 0.0;
  bool fresh = false;  // Inserted by the last pass of the tightener (it was entered).
  // The portals the path passes the circle at: those from `lo` to `hi` (indices into the portals;
  // the start is at 0 and the goal at the last, a pinch at its own). The pieces between two nodes
  // run from the one's `hi` to the other's `lo`.
  int lo = 0;
  int hi = 0;
};

/// Uniform grid over the circles of positive radius, for "which circles might this piece enter".
/// About one cell per circle; a circle covering many cells is kept in a short list checked
/// always, so that one huge circle does not fill the grid.
class CircleGrid {
 public:
  explicit CircleGrid(std::span<const Circle> circles) : stamp_(circles.size(), 0) {
    std::vector<int> ids;
    for (std::size_t i = 0; i < circles.size(); ++i) {
      if (circles[i].radius > kEnterDepthM) ids.push_back(static_cast<int>(i));
    }
    if (ids.empty()) return;
    lo_ = hi_ = circles[static_cast<std::size_t>(ids.front())].center;
    for (const int i : ids) {
      const Circle& c = circles[static_cast<std::size_t>(i)];
      lo_ = {std::min(lo_.x, c.center.x - c.radius), std::min(lo_.y, c.center.y - c.radius)};
      hi_ = {std::max(hi_.x, c.center.x + c.radius), std::max(hi_.y, c.center.y + c.radius)};
    }
    const double w = hi_.x - lo_.x;
    const double h = hi_.y - lo_.y;
    constexpr double kMaxCellsPerSide = 1024.0;
    cell_ = std::max({std::sqrt(w * h / static_cast<double>(ids.size())), std::max(w, h) / kMaxCellsPerSide,
                      tol::length_m});
    nx_ = static_cast<int>(std::min(kMaxCellsPerSide, std::floor(w / cell_) + 1.0));
    ny_ = static_cast<int>(std::min(kMaxCellsPerSide, std::floor(h / cell_) + 1.0));
    constexpr int kMaxCellsPerCircle = 64;
    std::vector<std::size_t> count(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
    std::vector<int> gridded;
    for (const int i : ids) {
      const Circle& c = circles[static_cast<std::size_t>(i)];
      const auto [x0, y0] = cell_of(c.center - Vec2{c.radius, c.radius});
      const auto [x1, y1] = cell_of(c.center + Vec2{c.radius, c.radius});
      if ((x1 - x0 + 1) * (y1 - y0 + 1) > kMaxCellsPerCircle) {
        big_.push_back(i);
        continue;
      }
      gridded.push_back(i);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) ++count[index(x, y) + 1];
      }
    }
    for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
    start_ = count;
    items_.resize(count.back());
    for (const int i : gridded) {
      const Circle& c = circles[static_cast<std::size_t>(i)];
      const auto [x0, y0] = cell_of(c.center - Vec2{c.radius, c.radius});
      const auto [x1, y1] = cell_of(c.center + Vec2{c.radius, c.radius});
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) items_[count[index(x, y)]++] = i;
      }
    }
  }

  /// Starts a query: each circle is reported at most once until the next begin().
  void begin() { ++query_; }

  /// Calls f(index) for every circle, not yet reported in this query, whose bounding box may
  /// meet the box [lo, hi].
  template <class F>
  void visit(Vec2 lo, Vec2 hi, F&& f) {
    const auto report = [&](int i) {
      std::size_t& s = stamp_[static_cast<std::size_t>(i)];
      if (s == query_) return;
      s = query_;
      f(i);
    };
    for (const int i : big_) report(i);
    if (items_.empty() || hi.x < lo_.x || hi.y < lo_.y || lo.x > hi_.x || lo.y > hi_.y) return;
    const auto [x0, y0] = cell_of(lo);
    const auto [x1, y1] = cell_of(hi);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        for (std::size_t k = start_[index(x, y)]; k < start_[index(x, y) + 1]; ++k) report(items_[k]);
      }
    }
  }

  /// The same along a segment, cell by cell rather than over its whole bounding box.
  template <class F>
  void visit_segment(Vec2 a, Vec2 b, F&& f) {
    const double len = distance(a, b);
    const double chunks = std::clamp(std::ceil(len / cell_), 1.0, 2.0 * (nx_ + ny_) + 1.0);
    const auto n = static_cast<int>(chunks);
    for (int k = 0; k < n; ++k) {
      const Vec2 p = lerp(a, b, static_cast<double>(k) / n);
      const Vec2 q = lerp(a, b, static_cast<double>(k + 1) / n);
      visit({std::min(p.x, q.x), std::min(p.y, q.y)}, {std::max(p.x, q.x), std::max(p.y, q.y)}, f);
    }
  }

 private:
  [[nodiscard]] std::pair<int, int> cell_of(Vec2 p) const {
    const auto clamp_cell = [](double v, int n) {
      return static_cast<int>(std::clamp(std::floor(v), 0.0, static_cast<double>(n - 1)));
    };
    return {clamp_cell((p.x - lo_.x) / cell_, nx_), clamp_cell((p.y - lo_.y) / cell_, ny_)};
  }
  [[nodiscard]] std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
  }

  Vec2 lo_;
  Vec2 hi_;
  double cell_ = 1.0;
  int nx_ = 1;
  int ny_ = 1;
  std::vector<std::size_t> start_;  // Cell k holds items_[start_[k] .. start_[k + 1]).
  std::vector<int> items_;
  std::vector<int> big_;
  std::vector<std::size_t> stamp_;
  std::size_t query_ = 0;
};

/// Pulls the funnel's path taut around EVERY circle at full radius. The funnel decides from the
/// circles of the chains it holds; a circle it popped or has not met yet (a small circle tucked
/// behind a big neighbour, an overlapping neighbour on the same side, a circle from far along a
/// channel that folds back) can still reach across a tangent it committed to. This pass repeats,
/// to a fixed point: (a) drop every circle the path turns around the wrong way (its wrap, tracked
/// continuously so that a U-turn of more than half a turn is not mistaken for one, fell below
/// zero; the straight tangent past it is shorter and keeps it on its side); (b) for every piece
/// (tangent segment or arc) that enters a circle, insert the deepest such circle next to it, on
/// the side the channel gives it at the portals that piece runs past (see side_for). A path with
/// neither is locally shortest among paths around the circles in its homotopy class, hence the
/// shortest one. Each pass is linear in the number of pieces (the grid finds the candidates);
/// typical channels need a few passes.
class Tightener {
 public:
  /// Circles from index `real` on are waypoints (pinches) that the path must pass: never dropped.
  Tightener(Vec2 start, Vec2 goal, std::span<const Circle> circles, std::span<const Portal> portals, int real)
      : start_(start), goal_(goal), circles_(circles), real_(real), grid_(circles), best_gap_(circles.size(), 0),
        portal_list_(portals), pinches_(circles.size() - static_cast<std::size_t>(real)) {}

  [[nodiscard]] Circle circle(int index) const {
    if (index == kStartIndex) return {start_, 0.0};
    if (index == kGoalIndex) return {goal_, 0.0};
    return circles_[static_cast<std::size_t>(index)];
  }

  /// Initial wraps of the funnel's nodes: a raw turn below the noise is a U-turn of more than
  /// half a turn (the funnel has taken back the wrong-way turns; see advance_apex).
  void wrap(std::vector<Wrapped>& path) const {
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      const double raw = turn_at(path, i);
      path[i].wrap = raw < -kSweepNoiseRad ? raw + 2.0 * std::numbers::pi : std::max(raw, 0.0);
    }
  }

  /// Tightens to a fixed point. Returns false when it gave up: the path grew beyond what any
  /// channel over these portals needs (every node is a gate end or a pinch, each passed at most
  /// twice), or the passes' total work beyond a generous multiple of that, as happens when
  /// drops and insertions cycle (seen on 10,000 collinear pedestrians with the start and goal on
  /// their line: 31,000 nodes for 6,000 circles after 200 passes, minutes of work). The path is
  /// finite either way.
  bool tighten(std::vector<Wrapped>& path) {
    // A channel of P portals has at most P + 1 distinct gate ends (consecutive portals share one).
    const std::size_t most_nodes = 2 * (portal_list_.size() + pinches_) + 64;
    const std::size_t most_work = 16 * most_nodes;
    std::size_t work = 0;
    // A big circle between two smaller same-side ones it overlaps, each of which the path enters
    // when the other is wrapped, has the rule "drop the smaller neighbour instead" drop them in
    // turn, pass after pass: when a pass begins with a path seen before, the rule is off from
    // then on, and the big circle goes.
    bool or_its_neighbour = true;
    std::vector<std::uint64_t> seen;  // From the third pass on (most paths settle in one or two).
    for (int pass = 0;; ++pass) {
      drop_wrong_way(path, or_its_neighbour);
      for (Wrapped& w : path) w.fresh = false;
      if (or_its_neighbour && pass >= 2) {
        const std::uint64_t h = signature(path);
        if (std::find(seen.begin(), seen.end(), h) != seen.end()) or_its_neighbour = false;
        seen.push_back(h);
      }
      work += path.size();
      if (path.size() > most_nodes || work > most_work) return false;
      if (!insert_entered(path)) return true;
    }
  }

  /// A hash of the circles of the path and their sides (FNV-1a).
  [[nodiscard]] static std::uint64_t signature(const std::vector<Wrapped>& path) {
    std::uint64_t h = 14695981039346656037ULL;
    for (const Wrapped& w : path) {
      h = (h ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(w.node.circle))) * 1099511628211ULL;
      h = (h ^ static_cast<std::uint64_t>(w.node.side > 0 ? 1 : 2)) * 1099511628211ULL;
    }
    return h;
  }

  /// The pieces of the path: on every circle but the first and last, the arc from where the
  /// path arrives to where it leaves, and the tangent segments between.
  [[nodiscard]] FunnelPath emit(const std::vector<Wrapped>& nodes) const {
    FunnelPath path;
    Vec2 cursor = start_;
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      const Tangent t = tangent_between(nodes[i - 1].node, nodes[i].node);
      if (i >= 2) emit_arc(path, cursor, nodes[i - 1], t.from);
      const bool last = i + 1 == nodes.size();
      if (last || distance(cursor, t.to) > tol::length_m) {
        PathPiece seg;
        seg.kind = PathPiece::Kind::segment;
        seg.from = cursor;
        seg.to = last ? goal_ : t.to;
        path.pieces.push_back(seg);
        cursor = seg.to;
      } else if (!path.pieces.empty() && circle(nodes[i].node.circle).radius == 0.0) {
        // A point reached at the end of an arc (a pinch at a radius-0 gate end, or an anchor on
        // the circle before it): the path passes through the point itself, not a rounding away,
        // so that it crosses the gates that end there rather than missing them by an ulp.
        path.pieces.back().to = t.to;
        cursor = t.to;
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

 private:
  [[nodiscard]] Tangent tangent_between(Node a, Node b) const {
    return tangent(circle(a.circle), a.side, circle(b.circle), b.side);
  }

  [[nodiscard]] double turn_at(const std::vector<Wrapped>& path, std::size_t i) const {
    return raw_turn(tangent_between(path[i - 1].node, path[i].node), tangent_between(path[i].node, path[i + 1].node),
                    path[i].node.side);
  }

  void refresh(std::vector<Wrapped>& path, std::size_t i) const {
    if (i == 0 || i + 1 >= path.size()) return;
    path[i].wrap = continue_wrap(turn_at(path, i), path[i].wrap);
  }

  /// Whether the tangent from a to b exists: same-side circles do not contain one another,
  /// opposite-side ones do not overlap (with a relative slack for rounding).
  [[nodiscard]] bool tangent_exists(Node a, Node b) const {
    const Circle ca = circle(a.circle);
    const Circle cb = circle(b.circle);
    const double len = distance(ca.center, cb.center);
    return std::abs(b.side * cb.radius - a.side * ca.radius) <= len * (1.0 + 1e-12) + kEnterDepthM;
  }

  /// Whether one of two same-side circles contains the other, or touches it from inside (then
  /// their tangent is degenerate and the smaller adds nothing).
  [[nodiscard]] bool nearly_nested(Node a, Node b) const {
    const Circle ca = circle(a.circle);
    const Circle cb = circle(b.circle);
    const double len = distance(ca.center, cb.center);
    return std::abs(ca.radius - cb.radius) >= len - std::max(kEnterDepthM, kPinchRelative * len);
  }

  /// Drops the circles the path turns around the wrong way, and a circle that a same-side
  /// neighbour contains (it adds nothing), until there are none. With `or_its_neighbour`, a
  /// circle that turns the wrong way because of a smaller same-side neighbour it overlaps has the
  /// neighbour dropped instead (see below).
  void drop_wrong_way(std::vector<Wrapped>& path, bool or_its_neighbour) const {
    std::size_t i = 1;
    while (i + 1 < path.size()) {
      std::size_t drop = 0;  // 0: keep.
      for (const std::size_t j : {i - 1, i + 1}) {
        const Node a = path[i].node;
        const Node b = path[j].node;
        if (a.side != b.side) continue;
        // The same circle twice in a row, or concentric same-side circles: one is enough.
        const bool repeated = a.circle == b.circle || circle(a.circle).center == circle(b.circle).center;
        if (!repeated && !nearly_nested(a, b)) continue;
        const bool i_smaller = circle(a.circle).radius <= circle(b.circle).radius;
        const bool j_free = j > 0 && j + 1 < path.size() && !pinned(path[j]);
        drop = i_smaller ? (pinned(path[i]) ? 0 : i) : (j_free ? j : 0);
        if (drop != 0) break;
      }
      if (drop == 0 && path[i].wrap < -kSweepNoiseRad && !pinned(path[i])) {
        drop = i;
        // Turned the wrong way only because of a smaller same-side neighbour that it overlaps
        // (a big circle inserted next to the one it was entered beside, which pokes out of it on
        // the far side): the neighbour goes instead, and comes back where the path still enters
        // it. Dropping the big one again would only have it entered, and inserted, once more.
        // Not when the smaller one is the one just inserted: it was entered, and the big one
        // turns the wrong way because the smaller one takes over its turn (the smaller one pokes
        // out of it where the path runs); dropping the smaller one would have it entered, and
        // inserted, once more.
        for (const std::size_t j : {i - 1, i + 1}) {
          if (!or_its_neighbour) break;
          if (j == 0 || j + 1 >= path.size() || pinned(path[j]) || path[j].fresh ||
              path[j].node.side != path[i].node.side) {
            continue;
          }
          const Circle ci = circle(path[i].node.circle);
          const Circle cj = circle(path[j].node.circle);
          if (cj.radius < ci.radius && distance(ci.center, cj.center) < ci.radius + cj.radius) {
            drop = j;
            break;
          }
        }
      }
      if (drop == 0) {
        ++i;
        continue;
      }
      path.erase(path.begin() + static_cast<std::ptrdiff_t>(drop));
      refresh(path, drop - 1);
      refresh(path, drop);
      i = std::max<std::size_t>(1, drop - 1);
    }
  }

  struct Hit {
    int circle = -1;
    int side = 1;
    double depth = 0.0;
    int lo = 0;  // Its portals (see Wrapped).
    int hi = 0;
  };

  /// What estimate_wrap() says about a circle inserted between two nodes.
  struct WrapEstimate {
    bool valid = false;
    double wrap = 0.0;           // Its wrap (rad).
    double change_before = 0.0;  // Change of the wrap of the node before it.
    double change_after = 0.0;   // Change of the wrap of the node after it.
  };

  /// The side to wrap circle c on where the path enters it, seen from a point `at` of the piece
  /// there moving in direction `dir`, and the portals it is passed at, in `hit`. The piece runs
  /// past the portals from `first` to `last`: a circle that is an end of some of them on one side
  /// only has that side there. Not the side it has elsewhere in the channel: a channel that winds
  /// round a circle (a gate end that the path passes on its left before the channel comes round
  /// to it from the other side, where it is a right end) passes its neighbours on both sides, at
  /// different portals. A circle that is an end of none of them (or of some on either side) is
  /// kept on the side of the piece its centre lies on, and passed at all of them.
  void side_for(Hit& hit, Vec2 at, Vec2 dir, int first, int last, Node a, Node b) {
    if (ends_.empty()) find_ends();
    const int c = hit.circle;
    first = std::max(first, 0);
    last = std::min(last, static_cast<int>(portal_list_.size()) - 1);
    // Its portals among these: only those from its first to its last portal need a look.
    const End& e = ends_[static_cast<std::size_t>(c)];
    int sides = 0;  // Bit 0 left, bit 1 right.
    int lo = -1;
    int hi = -1;
    for (int k = std::max(first, e.first); k <= std::min(last, e.last); ++k) {
      const Portal& p = portal_list_[static_cast<std::size_t>(k)];
      const int here = (p.left == c ? 1 : 0) | (p.right == c ? 2 : 0);
      if (here == 0) continue;
      sides |= here;
      if (lo < 0) lo = k;
      hi = k;
    }
    if (sides == 1 || sides == 2) {
      hit.side = sides == 1 ? 1 : -1;
      hit.lo = lo;
      hit.hi = hi;
      return;
    }
    hit.side = cross(dir, circle(c).center - at) >= 0.0 ? 1 : -1;
    // Overlapping a neighbour, it is one obstacle with it, kept on the neighbour's side.
    const Circle cc = circle(c);
    for (const Node m : {a, b}) {
      if (m.circle < 0 || m.circle >= real_) continue;
      const Circle cm = circle(m.circle);
      if (cm.radius > 0.0 && distance(cm.center, cc.center) < cm.radius + cc.radius) {
        hit.side = m.side;
        break;
      }
    }
    hit.lo = first;
    hit.hi = std::max(first, last);
  }

  /// Fills ends_ (on the first circle entered: most paths enter none).
  void find_ends() {
    ends_.resize(circles_.size());
    const auto mark = [&](int c, int side, std::size_t k) {
      End& e = ends_[static_cast<std::size_t>(c)];
      if (e.sides == 0) e.first = static_cast<int>(k);
      e.last = static_cast<int>(k);
      e.sides |= side;
    };
    for (std::size_t k = 0; k < portal_list_.size(); ++k) {
      mark(portal_list_[k].left, 1, k);
      mark(portal_list_[k].right, 2, k);
    }
  }

  /// Whether the path at point p of w's circle, wrapping it, has the gate of portal k (one of
  /// w's) ahead, within half a turn: the gate runs from w's centre to the portal's other end.
  [[nodiscard]] bool gate_ahead(const Wrapped& w, Vec2 p, int k) const {
    const Portal& q = portal_list_[static_cast<std::size_t>(k)];
    if ((w.node.side > 0 ? q.left : q.right) != w.node.circle) return false;
    const Circle cw = circle(w.node.circle);
    const Vec2 g = circle(w.node.side > 0 ? q.right : q.left).center - cw.center;
    return w.node.side * cross(p - cw.center, g) > 0.0;
  }

  [[nodiscard]] bool wraps_gates(const Wrapped& w) const {
    return w.node.circle >= 0 && w.node.circle < real_ && circle(w.node.circle).radius > 0.0 && w.lo < w.hi;
  }

  /// The portal of w (a node of the path) at which the path arrives on it at point p: the first
  /// of its portals whose gate lies ahead of p (the segment arriving crossed those before it).
  [[nodiscard]] int arrival_portal(const Wrapped& w, Vec2 p) const {
    if (!wraps_gates(w)) return w.lo;
    for (int k = w.lo; k < w.hi; ++k) {
      if (gate_ahead(w, p, k)) return k;
    }
    return w.hi;
  }

  /// The portal of w at which the path leaves it at point p: the first of the portals whose
  /// gates, to the last of w's, lie ahead of p (the segment leaving crosses them).
  [[nodiscard]] int departure_portal(const Wrapped& w, Vec2 p) const {
    if (!wraps_gates(w)) return w.hi;
    int k = w.hi;
    while (k > w.lo && gate_ahead(w, p, k) && gate_ahead(w, p, k - 1)) --k;
    return k;
  }

  /// Considers circle c, which the piece between nodes a and b (the new neighbours of c once it is
  /// inserted there, the piece running past portals first to last) enters by `depth` at the point
  /// `at`, where the piece runs in direction `dir`, for the best hit.
  void consider(Hit& best, int c, Vec2 at, Vec2 dir, double depth, Node a, Node b, int first, int last) {
    if (!(depth > kEnterDepthM) || depth <= best.depth) return;
    if (c == a.circle || c == b.circle) return;
    Hit hit{c, 1, depth};
    side_for(hit, at, dir, first, last, a, b);
    const Node n{c, hit.side};
    // A circle overlapping a neighbour on the other side cannot be kept by any path here.
    for (const Node m : {a, b}) {
      if (m.side != n.side && !tangent_exists(m, n)) return;
    }
    best = hit;
  }

  /// Inserts, for every piece that enters a circle, the deepest one. Returns whether it did.
  bool insert_entered(std::vector<Wrapped>& path) {
    // hits[k]: the circle to insert before node k (between k - 1 and k).
    std::vector<Hit> hits(path.size());
    bool any = false;
    Vec2 cursor = start_;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const Tangent t = tangent_between(path[i - 1].node, path[i].node);
      if (i >= 2) any |= check_arc(path, i - 1, cursor, t.from, hits);
      const Vec2 from = i == 1 ? start_ : t.from;
      const Vec2 to = i + 1 == path.size() ? goal_ : t.to;
      any |= check_segment(path, i, from, to, hits);
      cursor = to;
    }
    if (!any) return false;
    // One insertion per circle and pass, where it is entered deepest: a circle entered by two
    // neighbouring pieces goes next to one of them, and the next pass sees whether the other
    // still enters it (inserting it on both sides of a node would wrap that node in a loop).
    for (std::size_t k = 1; k < hits.size(); ++k) {
      const int c = hits[k].circle;
      if (c < 0) continue;
      std::size_t& g = best_gap_[static_cast<std::size_t>(c)];
      if (g == 0 || hits[k].depth > hits[g].depth) {
        if (g != 0) hits[g].circle = -1;
        g = k;
      } else {
        hits[k].circle = -1;
      }
    }
    for (std::size_t k = 1; k < hits.size(); ++k) {
      if (hits[k].circle >= 0) best_gap_[static_cast<std::size_t>(hits[k].circle)] = 0;
    }
    for (std::size_t k = path.size(); k-- > 1;) {
      const Hit& h = hits[k];
      if (h.circle < 0) continue;
      path.insert(path.begin() + static_cast<std::ptrdiff_t>(k), Wrapped{{h.circle, h.side}, 0.0, true, h.lo, h.hi});
    }
    // New circles start from their raw turn (just entered: a small positive one), the others
    // continue their tracked wrap; except a new circle whose raw turn looks the wrong way while the
    // headings around it say that it is wrapped by more than half a turn (see estimate_wrap). Each
    // new circle lies between two old nodes (one insertion per gap); the estimates read their
    // tracked wraps before any is changed.
    std::vector<std::pair<std::size_t, WrapEstimate>> big;  // Rarely any.
    for (std::size_t j = 1; j + 1 < path.size(); ++j) {
      if (!path[j].fresh) continue;
      const double raw = turn_at(path, j);
      if (raw >= -kSweepNoiseRad) continue;
      WrapEstimate e = estimate_wrap(path, j);
      const double wrap = raw + 2.0 * std::numbers::pi;
      if (!e.valid || std::abs(e.wrap - wrap) >= std::abs(e.wrap - raw)) continue;
      e.wrap = wrap;
      big.emplace_back(j, e);
    }
    for (const auto& [j, e] : big) {
      path[j].wrap = e.wrap;
      path[j - 1].wrap += e.change_before;
      path[j + 1].wrap += e.change_after;
    }
    for (std::size_t i = 1; i + 1 < path.size(); ++i) refresh(path, i);
    return true;
  }

  /// The wrap of circle n = path[j], just inserted between nodes a = path[j - 1] and b =
  /// path[j + 1], as the turn of the path's heading from the new tangent a -> n to the new tangent
  /// n -> b, and the change that this brings to a's and b's wraps (0 at the start and the goal). A raw turn says this only modulo a full turn:
  /// a circle entered by the arc around a nearly concentric neighbour that was wrapped by almost
  /// half a turn takes that wrap over and can be wrapped by more than half a turn (its raw turn
  /// then looks the wrong way), while the neighbour's wrap falls to about zero. Headings are
  /// measured from the old tangent a -> b: on a circle (of radius > 0, not the start or goal) by
  /// where the new tangent touches it along its old arc, taken within half a turn of the arc's
  /// middle; at a point by the principal angle between the directions.
  [[nodiscard]] WrapEstimate estimate_wrap(const std::vector<Wrapped>& path, std::size_t j) const {
    const Node a = path[j - 1].node;
    const Node n = path[j].node;
    const Node b = path[j + 1].node;
    const bool a_inner = j - 1 > 0;
    const bool b_inner = j + 2 < path.size();
    const Tangent old = tangent_between(a, b);
    const Tangent in = tangent_between(a, n);
    const Tangent out = tangent_between(n, b);
    if (old.degenerate || in.degenerate || out.degenerate) return {};
    const auto principal = [&](Vec2 d) { return std::atan2(cross(old.dir, d), dot(old.dir, d)); };
    // The angle around circle c (turning side s) from point p to point q, within half a turn of
    // `middle`.
    const auto around = [](const Circle& c, int s, Vec2 p, Vec2 q, double middle) {
      const Vec2 u = p - c.center;
      const Vec2 v = q - c.center;
      const double angle = std::atan2(s * cross(u, v), dot(u, v));
      return middle + std::remainder(angle - middle, 2.0 * std::numbers::pi);
    };
    // Heading change of the tangent leaving a, and of the one reaching b.
    double leave = principal(in.dir);
    if (a_inner && circle(a.circle).radius > tol::length_m) {
      // The new tangent leaves a `back` before the old one did.
      leave = -a.side * around(circle(a.circle), a.side, in.from, old.from, 0.5 * path[j - 1].wrap);
    }
    double reach = principal(out.dir);
    if (b_inner && circle(b.circle).radius > tol::length_m) {
      // The new tangent reaches b `on` after the old one did.
      reach = b.side * around(circle(b.circle), b.side, old.to, out.to, 0.5 * path[j + 1].wrap);
    }
    return {true, n.side * (reach - leave), a_inner ? a.side * leave : 0.0, b_inner ? -b.side * reach : 0.0};
  }

  /// The segment from `a` to `b` that runs from node k - 1 to node k.
  bool check_segment(const std::vector<Wrapped>& path, std::size_t k, Vec2 a, Vec2 b, std::vector<Hit>& hits) {
    Hit best;
    const Vec2 dir = b - a;
    int x = -1;  // The portals the segment runs past, from x to y, once a circle is entered.
    int y = -1;
    grid_.begin();
    grid_.visit_segment(a, b, [&](int c) {
      const Circle& o = circles_[static_cast<std::size_t>(c)];
      const double depth = o.radius - distance_to_segment(o.center, a, b);
      if (!(depth > kEnterDepthM)) return;
      if (x < 0) {
        const int from = departure_portal(path[k - 1], a);
        const int to = arrival_portal(path[k], b);
        x = std::min(from, to);
        y = std::max(from, to);
      }
      consider(best, c, a, dir, depth, path[k - 1].node, path[k].node, x, y);
    });
    if (best.circle < 0 || best.depth <= hits[k].depth) return false;
    hits[k] = best;
    return true;
  }

  /// The arc around node i from `from` to `to`.
  bool check_arc(const std::vector<Wrapped>& path, std::size_t i, Vec2 from, Vec2 to, std::vector<Hit>& hits) {
    const Node node = path[i].node;
    const Circle own = circle(node.circle);
    if (!(own.radius > kEnterDepthM)) return false;
    const Vec2 a = from - own.center;
    const Vec2 b = to - own.center;
    double sweep = std::atan2(node.side * cross(a, b), dot(a, b));
    sweep = std::max(0.0, continue_wrap(sweep, path[i].wrap));
    if (!(sweep * own.radius > kEnterDepthM)) return false;
    Hit best_before;
    Hit best_after;
    grid_.begin();
    grid_.visit(own.center - Vec2{own.radius, own.radius}, own.center + Vec2{own.radius, own.radius}, [&](int c) {
      if (c == node.circle) return;
      const Circle& o = circles_[static_cast<std::size_t>(c)];
      // The point of the arc nearest o's centre: the radial projection if the arc covers it,
      // else the nearer end.
      const Vec2 rel = o.center - own.center;
      double phi = std::atan2(node.side * cross(a, rel), dot(a, rel));
      if (phi < 0.0) phi += 2.0 * std::numbers::pi;
      double at_angle = 0.0;
      double gap = 0.0;
      if (norm_sq(rel) > 0.0 && phi <= sweep) {
        at_angle = phi;
        gap = std::abs(norm(rel) - own.radius);
      } else {
        const double d_from = distance(o.center, from);
        const double d_to = distance(o.center, to);
        at_angle = d_from <= d_to ? 0.0 : sweep;
        gap = std::min(d_from, d_to);
      }
      const double depth = o.radius - gap;
      if (!(depth > kEnterDepthM)) return;
      const double c_ang = std::cos(node.side * at_angle);
      const double s_ang = std::sin(node.side * at_angle);
      const Vec2 radial = Vec2{c_ang * a.x - s_ang * a.y, s_ang * a.x + c_ang * a.y} / own.radius;
      const Vec2 at = own.center + radial * own.radius;
      const Vec2 dir = perp(radial) * static_cast<double>(node.side);
      // Entered in the second half of the arc: o comes after this circle, else before it. The
      // arc runs past the circle's portals and, on that half, on to the piece beyond.
      if (2.0 * at_angle >= sweep) {
        consider(best_after, c, at, dir, depth, node, path[i + 1].node, std::min(path[i].lo, path[i + 1].lo),
                 std::max(path[i].hi, path[i + 1].lo));
      } else {
        consider(best_before, c, at, dir, depth, path[i - 1].node, node, std::min(path[i - 1].hi, path[i].lo),
                 std::max(path[i - 1].hi, path[i].hi));
      }
    });
    bool any = false;
    if (best_before.circle >= 0 && best_before.depth > hits[i].depth) {
      hits[i] = best_before;
      any = true;
    }
    if (best_after.circle >= 0 && best_after.depth > hits[i + 1].depth) {
      hits[i + 1] = best_after;
      any = true;
    }
    return any;
  }

  void emit_arc(FunnelPath& path, Vec2& cursor, const Wrapped& w, Vec2 depart) const {
    const Node node = w.node;
    const Circle c = circle(node.circle);
    if (!(c.radius > tol::length_m)) return;
    const Vec2 a = cursor - c.center;
    const Vec2 b = depart - c.center;
    if (norm_sq(a) == 0.0 || norm_sq(b) == 0.0) return;
    // Turn from arrival to departure in the circle's turning direction, on the branch of the
    // tracked wrap: [0, 2 pi).
    const double turn = std::max(0.0, continue_wrap(std::atan2(node.side * cross(a, b), dot(a, b)), w.wrap));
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

  [[nodiscard]] bool pinned(const Wrapped& w) const { return w.node.circle >= real_; }

  Vec2 start_;
  Vec2 goal_;
  std::span<const Circle> circles_;
  int real_ = 0;
  CircleGrid grid_;
  /// The portals a circle is an end of: the first and last of them, and its sides there (bit 0
  /// left, bit 1 right; 0: none).
  struct End {
    int first = 0;
    int last = -1;
    int sides = 0;
  };
  std::vector<End> ends_;  // Empty until find_ends().
  std::vector<std::size_t> best_gap_;  // Scratch for insert_entered(): 0 = none.
  std::span<const Portal> portal_list_;  // The channel's portals.
  // Number of pinch waypoints (the circles from real_ on): with the portals, they bound the nodes a
  // path needs (see tighten()).
  std::size_t pinches_ = 0;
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

/// Shrinks a left and a right circle that overlap to touching, both in proportion (as a gate's
/// two ends): each keeps the same share of its clearance, so neither pedestrian's clearance is
/// sacrificed for the other's, and a radius-0 end (an anchor) gives up nothing while the other
/// shrinks to touch it. Returns whether it shrank.
bool fix_opposite_sides(Circle& l, Circle& r) {
  const double len = distance(l.center, r.center);
  const double sum = l.radius + r.radius;
  if (!(sum > len * (1.0 + kConsistencySlack)) || !(sum > 0.0)) return false;
  const double scale = len / sum;
  l.radius *= scale;
  r.radius = std::min(r.radius * scale, std::max(0.0, len - l.radius));
  return true;
}

/// How far (m) a circle that would close a gate's gap out of order is kept from that gap, so that
/// the path passes it rather than touching the gate there: far above the rounding of tangent
/// points, negligible against any clearance.
constexpr double kOutOfOrderClearanceM = 1e-6;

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

/// Each gate end's sides, and whether the channel may come back to it after leaving it, from the
/// runs of portals that share an end (a fan repeats one end over many portals), sorted by circle.
/// The overlapping left/right pairs: beyond a few dozen ends from a sweep, O(m log m + pairs) for
/// m portals rather than all pairs of ends. The closers need the portals of the (rare) ends met in
/// more than one stretch of portals. No array over all circles: plan() passes one circle per
/// vertex of the triangulation, and few of them are gate ends.
OtherConflicts other_conflicts(std::span<const Circle> circles, std::span<const Portal> portals) {
  OtherConflicts out;
  struct End {
    double from;  // Interval of its circle on the sweep axis.
    double to;
    int circle;
    int sides;  // Bit 0 left, bit 1 right.
  };
  // First one entry per run of portals with the same end on the same side, sorted by circle, then
  // merged into one per end.
  std::vector<End> ends;
  ends.reserve(portals.size() + 2);
  for (std::size_t k = 0; k < portals.size(); ++k) {
    if (k == 0 || portals[k].left != portals[k - 1].left) ends.push_back({0.0, 0.0, portals[k].left, 1});
    if (k == 0 || portals[k].right != portals[k - 1].right) ends.push_back({0.0, 0.0, portals[k].right, 2});
  }
  std::sort(ends.begin(), ends.end(), [](const End& a, const End& b) { return a.circle < b.circle; });
  std::vector<int> again;  // Ends in more than one run: the channel may come back to them.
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
  if (ends.size() < 2) return out;

  // (2b) A left end and a right end whose circles overlap.
  const auto check = [&](const End& a, const End& b) {
    const bool a_left = (a.sides & 1) != 0 && (b.sides & 2) != 0;
    if (!a_left && !((a.sides & 2) != 0 && (b.sides & 1) != 0)) return;
    const Circle& ca = circles[static_cast<std::size_t>(a.circle)];
    const Circle& cb = circles[static_cast<std::size_t>(b.circle)];
    const double sum = ca.radius + cb.radius;
    if (!(sum * sum > norm_sq(ca.center - cb.center) * (1.0 + 2.0 * kConsistencySlack))) return;
    out.opposite.emplace_back(a_left ? a.circle : b.circle, a_left ? b.circle : a.circle);
  };
  // A few dozen ends (a channel through a thousand pedestrians has about twenty): every pair is
  // cheaper than sorting them. More: a sweep along the longer axis of their bounding box, the
  // ends ordered by where their circle's interval on the axis begins (an end whose interval ended
  // before the next one begins can meet none of the rest).
  constexpr std::size_t kAllPairsEnds = 32;
  if (ends.size() <= kAllPairsEnds) {
    for (std::size_t i = 0; i < ends.size(); ++i) {
      for (std::size_t j = i + 1; j < ends.size(); ++j) check(ends[i], ends[j]);
    }
  } else {
    Vec2 lo = circles[static_cast<std::size_t>(ends.front().circle)].center;
    Vec2 hi = lo;
    for (const End& e : ends) {
      const Vec2 p = circles[static_cast<std::size_t>(e.circle)].center;
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    const bool along_x = hi.x - lo.x >= hi.y - lo.y;
    for (End& e : ends) {
      const Circle& x = circles[static_cast<std::size_t>(e.circle)];
      const double at = along_x ? x.center.x : x.center.y;
      e.from = at - x.radius;
      e.to = at + x.radius;
    }
    std::sort(ends.begin(), ends.end(), [](const End& a, const End& b) {
      return a.from != b.from ? a.from < b.from : a.circle < b.circle;
    });
    std::vector<std::size_t> active;
    for (std::size_t k = 0; k < ends.size(); ++k) {
      std::size_t kept = 0;
      for (const std::size_t a : active) {
        if (ends[a].to < ends[k].from) continue;
        active[kept++] = a;
        check(ends[a], ends[k]);
      }
      active.resize(kept);
      active.push_back(k);
    }
  }
  // In index order, so that the result does not depend on the order the pairs were found in.
  std::sort(out.opposite.begin(), out.opposite.end());

  // (4) For every end v in more than one run: its portals, in stretches of consecutive ones;
  // portals g before h of different stretches, the other end of each against the other's segment.
  const auto comes_near = [&](int c, std::size_t k) {
    const Circle& x = circles[static_cast<std::size_t>(c)];
    const Portal& p = portals[k];
    if (c == p.left || c == p.right) return false;
    // Within the clearance that (4) keeps: a circle touching the segment counts.
    return distance_to_segment(x.center, circles[static_cast<std::size_t>(p.left)].center,
                               circles[static_cast<std::size_t>(p.right)].center) <
           x.radius + kOutOfOrderClearanceM;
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
        if (comes_near(other_end(g), h)) out.closers.push_back({other_end(g), h});
        if (comes_near(other_end(h), g)) out.closers.push_back({other_end(h), g});
      }
    }
  }
  return out;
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
  // (2) The two circles of a portal do not overlap: shrink both in proportion.
  const auto fix_portals = [&] {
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
  };
  // The conflicts of (2b) and (4) below, found once, after a first round of (2) so that the
  // portals' own pairs are no longer among them (radii only shrink from here).
  bool changed = fix_portals();
  const OtherConflicts other = other_conflicts(circles, portals);
  // Each pass only shrinks radii, and a shrink happens only when a condition is violated by more
  // than the slack, so the loop ends; the bound is a safety net for pathological input (the
  // tangent code clamps whatever is left).
  constexpr int kMaxPasses = 200;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    if (pass > 0) changed = fix_portals();
    // (2b) No left circle overlaps a right circle, whether or not they are the ends of one portal:
    // the path runs between such a pair (it has the one on its left, the other on its right), so
    // overlapping, no path could keep both. Same rule as (2). (A pair whose centres' segment runs
    // round the start or the goal, outside the channel, need not shrink; it does, which costs
    // only clearance that no path uses.)
    for (const auto& [l, r] : other.opposite) {
      changed |= fix_opposite_sides(circles[static_cast<std::size_t>(l)], circles[static_cast<std::size_t>(r)]);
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
    // (4) A circle does not close the gap of a portal it is not an end of, where the channel
    // comes back to that portal's other end: with portals g = (x, v) and, later, h = (b, v), and
    // the channel going elsewhere in between (round a vertex, through a triangle on the far side
    // of one it already crossed), x's circle reaching h's gap closes off the corner between g's
    // gap, x and h's gap, and a path through g's gap has to cross h right there, before the
    // portals in between; likewise b's circle reaching g's gap, for the path leaving through h.
    // The circle shrinks to keep just off the gap (a circle reaching the gap far from v, past
    // the part the channel goes round, would not close the corner; it shrinks all the same).
    //
    // Where the gap is nearest x's centre decides how: inside the gap, the distance is to the line
    // through the portal's centres, which the ends' shrinking does not move, and x alone shrinks
    // to keep off it. At an end of the gap, keeping off the gap is keeping off that end's circle
    // (a circle clear of it is at least as far from the gap), and the two shrink in proportion,
    // as opposite ends do: shrinking x alone there let the gap grow towards x whenever that end
    // shrank, and two circles each closing the other's portal chased each other by a micrometre
    // a pass, never settling.
    for (const KeepOff& k : other.closers) {
      Vec2 a;
      Vec2 b;
      const Portal& p = portals[k.portal];
      if (!free_gap(circles, p, a, b)) continue;
      Circle& x = circles[static_cast<std::size_t>(k.circle)];
      const double len_sq = norm_sq(b - a);
      const double t = len_sq > 0.0 ? dot(x.center - a, b - a) / len_sq : 0.0;
      if (!(t > 0.0 && t < 1.0)) {
        Circle& end = circles[static_cast<std::size_t>(t <= 0.0 ? p.left : p.right)];
        changed |= keep_apart(x, end, kOutOfOrderClearanceM);
        continue;
      }
      const double d = distance_to_segment(x.center, a, b);
      if (x.radius > d - 0.5 * kOutOfOrderClearanceM) {
        x.radius = std::max(0.0, d - kOutOfOrderClearanceM);
        changed = true;
      }
    }
    if (!changed) break;
  }
}

namespace {

/// The committed circles of the funnel over portals[first, last) from `from` to `to`, with the
/// pseudo-indices of its ends replaced by from_index and to_index.
std::vector<Node> funnel_nodes(Vec2 from, Vec2 to, std::span<const Circle> circles, std::span<const Portal> portals,
                               int from_index, int to_index) {
  Funnel funnel(from, to, circles);
  // After a pinch, the first portal is the pinch's own.
  if (from_index != kStartIndex && !portals.empty()) {
    funnel.start_at_pinch(circles[static_cast<std::size_t>(portals.front().left)].center,
                          circles[static_cast<std::size_t>(portals.front().right)].center);
  }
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
  std::vector<Node> nodes = funnel.finish();
  for (Node& n : nodes) {
    if (n.circle == kStartIndex) n.circle = from_index;
    if (n.circle == kGoalIndex) n.circle = to_index;
  }
  return nodes;
}

/// Appends the committed nodes of the funnel over portals[first, last] to `path` (without the
/// first node unless the path is empty), each with the portals it is passed at: a gate end from
/// the first portal, from where the previous node is passed on, that has it on its side, through
/// the run of portals that keep it there; the start at 0, a pinch (the pseudo-index to_index of the
/// part's end) at `last`, the goal at the last portal.
void append_part(std::vector<Wrapped>& path, const std::vector<Node>& part, std::span<const Portal> portals,
                 int first, int last, int pinch_index) {
  const int end = static_cast<int>(portals.size()) - 1;
  int cursor = first;
  for (std::size_t i = path.empty() ? 0 : 1; i < part.size(); ++i) {
    const Node n = part[i];
    Wrapped w{n, 0.0, false, cursor, cursor};
    if (n.circle == kGoalIndex) {
      w.lo = w.hi = std::max(end, 0);
    } else if (n.circle == pinch_index) {
      w.lo = w.hi = last;
    } else if (n.circle >= 0) {
      const auto on_side = [&](int k) {
        const Portal& p = portals[static_cast<std::size_t>(k)];
        return (n.side > 0 ? p.left : p.right) == n.circle;
      };
      int k = cursor;
      while (k <= last && !on_side(k)) ++k;
      if (k <= last) {
        w.lo = w.hi = k;
        while (w.hi < end && on_side(w.hi + 1)) ++w.hi;
        cursor = k;
      }
    }
    path.push_back(w);
  }
}

}  // namespace

FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals) {
  return funnel_path(start, goal, circles, portals, {});
}

FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals, std::span<const PortalWaypoint> through) {
  check_inputs(start, goal, circles, portals, /*allow_negative_radius=*/false);
  for (std::size_t i = 0; i < through.size(); ++i) {
    check_finite(through[i].point, "waypoint");
    if (through[i].portal >= portals.size() || (i > 0 && through[i].portal <= through[i - 1].portal)) {
      throw std::invalid_argument("funnel: waypoint " + std::to_string(i) + " names portal " +
                                  std::to_string(through[i].portal) + " (out of range or out of order)");
    }
  }
  std::size_t next_waypoint = 0;
  // A portal whose two circles touch leaves one way through: the touching point, a pinch. The
  // path passes every pinch, so the funnel runs from pinch to pinch (each a radius-0 waypoint
  // appended to the circles, that the tightener keeps). Without this the funnel would have to
  // tell a pinch from a tangent that ends before it is abreast of the other side's circle.
  std::vector<Circle> all(circles.begin(), circles.end());
  const auto real = static_cast<int>(circles.size());
  std::vector<Wrapped> path;
  Vec2 from = start;
  int from_index = kStartIndex;
  std::size_t first = 0;
  for (std::size_t k = 0; k < portals.size(); ++k) {
    const Circle& l = circles[static_cast<std::size_t>(portals[k].left)];
    const Circle& r = circles[static_cast<std::size_t>(portals[k].right)];
    const double len = distance(l.center, r.center);
    const double sum = l.radius + r.radius;
    Vec2 pinch;
    if (next_waypoint < through.size() && through[next_waypoint].portal == k) {
      pinch = through[next_waypoint++].point;  // A waypoint is passed as a pinch is.
    } else {
      if (!(len > tol::length_m) || !(sum > 0.0) || sum < len * (1.0 - kPinchRelative)) continue;
      pinch = l.center + (r.center - l.center) * std::min(1.0, l.radius / sum);
    }
    if (distance(pinch, from) <= tol::length_m) continue;  // The same pinch again (a repeated portal).
    const int index = static_cast<int>(all.size());
    all.push_back({pinch, 0.0});
    const std::vector<Node> part =
        funnel_nodes(from, pinch, all, portals.subspan(first, k + 1 - first), from_index, index);
    append_part(path, part, portals, static_cast<int>(first), static_cast<int>(k), index);
    from = pinch;
    from_index = index;
    first = k;
  }
  const std::vector<Node> part = funnel_nodes(from, goal, all, portals.subspan(first), from_index, kGoalIndex);
  append_part(path, part, portals, static_cast<int>(first), static_cast<int>(portals.size()) - 1, kGoalIndex);

  Tightener tightener(start, goal, all, portals, real);
  tightener.wrap(path);
  const bool settled = tightener.tighten(path);
  FunnelPath out = tightener.emit(path);
  out.settled = settled;
  return out;
}

namespace {

/// Where segment [p, q] meets segment [a, b] (ends included), as a fraction along [p, q].
std::optional<double> meets(Vec2 p, Vec2 q, Vec2 a, Vec2 b) {
  const double d1 = cross(b - a, p - a);
  const double d2 = cross(b - a, q - a);
  const double d3 = cross(q - p, a - p);
  const double d4 = cross(q - p, b - p);
  const auto straddles = [](double u, double v) { return (u <= 0.0 && v >= 0.0) || (u >= 0.0 && v <= 0.0); };
  if (!straddles(d1, d2) || !straddles(d3, d4) || (d1 == 0.0 && d2 == 0.0)) return std::nullopt;
  const double s = d1 / (d1 - d2);
  return std::isfinite(s) ? s : 0.0;
}

}  // namespace

std::optional<std::size_t> first_uncrossed_portal(std::span<const Vec2> polyline, std::span<const Circle> circles,
                                                  std::span<const Portal> portals) {
  std::size_t segment = 0;  // The polyline's segment where the portal before was met,
  double at = 0.0;          // and how far along it.
  for (std::size_t k = 0; k < portals.size(); ++k) {
    const Vec2 a = circles[static_cast<std::size_t>(portals[k].left)].center;
    const Vec2 b = circles[static_cast<std::size_t>(portals[k].right)].center;
    bool found = false;
    for (std::size_t i = segment; i + 1 < polyline.size() && !found; ++i) {
      const std::optional<double> s = meets(polyline[i], polyline[i + 1], a, b);
      if (s && (i > segment || *s >= at)) {
        segment = i;
        at = *s;
        found = true;
      }
    }
    if (!found) return k;
  }
  return std::nullopt;
}

namespace {

/// Bounding boxes of runs of consecutive points of a polyline, each run ending on the point the
/// next one begins with (so that every segment lies in one run): most runs are far from a given
/// portal or circle, and one box test skips them. At most kMax runs, on the stack.
class PolylineRuns {
 public:
  explicit PolylineRuns(std::span<const Vec2> polyline) : points_(polyline) {
    const std::size_t segments = polyline.size() > 1 ? polyline.size() - 1 : 0;
    step_ = std::max<std::size_t>(kMinStep, (segments + kMax - 1) / kMax);
    count_ = polyline.empty() ? 0 : std::max<std::size_t>(1, (segments + step_ - 1) / step_);  // one point: one run
    for (std::size_t r = 0; r < count_; ++r) {
      Box& b = boxes_[r];
      b = {polyline[first(r)], polyline[first(r)]};
      for (std::size_t i = first(r) + 1; i <= last(r); ++i) {
        b.lo = {std::min(b.lo.x, polyline[i].x), std::min(b.lo.y, polyline[i].y)};
        b.hi = {std::max(b.hi.x, polyline[i].x), std::max(b.hi.y, polyline[i].y)};
      }
    }
  }
  [[nodiscard]] std::size_t count() const { return count_; }
  /// The first and last point of run r (indices into the polyline).
  [[nodiscard]] std::size_t first(std::size_t r) const { return r * step_; }
  [[nodiscard]] std::size_t last(std::size_t r) const { return std::min((r + 1) * step_, points_.size() - 1); }
  /// Whether run r's box meets the box [lo, hi] grown by `margin`.
  [[nodiscard]] bool near(std::size_t r, Vec2 lo, Vec2 hi, double margin) const {
    const Box& b = boxes_[r];
    return b.hi.x >= lo.x - margin && b.lo.x <= hi.x + margin && b.hi.y >= lo.y - margin && b.lo.y <= hi.y + margin;
  }

 private:
  static constexpr std::size_t kMax = 64;
  static constexpr std::size_t kMinStep = 8;
  struct Box {
    Vec2 lo, hi;
  };
  std::span<const Vec2> points_;
  std::array<Box, kMax> boxes_;
  std::size_t step_ = kMinStep;
  std::size_t count_ = 0;
};

}  // namespace

bool crosses_portals_in_order(std::span<const Vec2> polyline, std::span<const Circle> circles,
                              std::span<const Portal> portals) {
  const PolylineRuns runs(polyline);
  // Where the portal before was first met: segment index, then fraction along it (compared as a
  // pair, not summed: a sum rounds a fraction near 1 up to the next segment's start).
  std::pair<std::size_t, double> last{0, 0.0};
  for (const Portal& portal : portals) {
    const Vec2 a = circles[static_cast<std::size_t>(portal.left)].center;
    const Vec2 b = circles[static_cast<std::size_t>(portal.right)].center;
    const Vec2 lo{std::min(a.x, b.x), std::min(a.y, b.y)};
    const Vec2 hi{std::max(a.x, b.x), std::max(a.y, b.y)};
    std::optional<std::pair<std::size_t, double>> first;
    for (std::size_t r = 0; r < runs.count() && !first; ++r) {
      if (!runs.near(r, lo, hi, 0.0)) continue;
      for (std::size_t i = runs.first(r); i < runs.last(r) && !first; ++i) {
        const Vec2 p = polyline[i], q = polyline[i + 1];
        if (std::max(p.x, q.x) < lo.x || std::min(p.x, q.x) > hi.x || std::max(p.y, q.y) < lo.y ||
            std::min(p.y, q.y) > hi.y) {
          continue;
        }
        if (const std::optional<double> s = meets(p, q, a, b)) first = {i, *s};
      }
    }
    if (!first || *first < last) return false;
    last = *first;
  }
  return true;
}

namespace {

/// Whether a point of the polyline (its runs given) lies more than tolerance_m inside circle c.
bool enters(const PolylineRuns& runs, std::span<const Vec2> polyline, const Circle& c, double tolerance_m) {
  const double keep = c.radius - tolerance_m;
  if (!(keep > 0.0)) return false;
  const double keep_sq = keep * keep;
  for (std::size_t r = 0; r < runs.count(); ++r) {
    if (!runs.near(r, c.center, c.center, keep)) continue;
    for (std::size_t i = runs.first(r); i <= runs.last(r); ++i) {
      if (norm_sq(polyline[i] - c.center) < keep_sq) return true;
    }
  }
  return false;
}

}  // namespace

bool keeps_circles(std::span<const Vec2> polyline, std::span<const Circle> circles, double tolerance_m) {
  const PolylineRuns runs(polyline);
  return std::none_of(circles.begin(), circles.end(),
                      [&](const Circle& c) { return enters(runs, polyline, c, tolerance_m); });
}

void cut_circles(std::span<const Vec2> polyline, std::span<const Circle> circles, double tolerance_m,
                 std::vector<std::size_t>& cut) {
  cut.clear();
  const PolylineRuns runs(polyline);
  for (std::size_t k = 0; k < circles.size(); ++k) {
    if (enters(runs, polyline, circles[k], tolerance_m)) cut.push_back(k);
  }
}

void free_waypoints(std::span<const Circle> circles, std::span<const Portal> portals,
                    std::vector<PortalWaypoint>& out) {
  out.clear();
  std::vector<std::pair<double, double>> covered;  // Stretches of the portal's segment inside a circle.
  for (std::size_t k = 0; k < portals.size(); ++k) {
    const Vec2 a = circles[static_cast<std::size_t>(portals[k].left)].center;
    const Vec2 b = circles[static_cast<std::size_t>(portals[k].right)].center;
    const double len = distance(a, b);
    if (!(len > 0.0) || !std::isfinite(len)) continue;
    const Vec2 u = (b - a) / len;
    covered.clear();
    for (const Circle& c : circles) {
      if (!(c.radius > 0.0)) continue;
      const double t = dot(c.center - a, u);
      const double h_sq = c.radius * c.radius - norm_sq(c.center - (a + u * t));
      if (!(h_sq > 0.0)) continue;
      const double h = std::sqrt(h_sq);
      covered.emplace_back(t - h, t + h);
    }
    std::sort(covered.begin(), covered.end());
    double best = 0.0, middle = 0.0, from = 0.0;  // The longest free stretch so far, and where the next begins.
    const auto free_until = [&](double to) {
      if (to - from > best) {
        best = to - from;
        middle = 0.5 * (from + to);
      }
    };
    for (const auto& [lo, hi] : covered) {
      if (from >= len) break;
      free_until(std::min(lo, len));
      from = std::max(from, hi);
    }
    if (from < len) free_until(len);
    if (best > 0.0) out.push_back({k, a + u * middle});
  }
}

double sample_stretches(const PathPiece& p, double step_m) {
  // Along an arc, samples are also at most a quarter turn apart: the chord of an arc of more than
  // half a turn (a tight U-turn round a small circle, shorter than step_m) passes the circle's
  // centre on the wrong side, and the sampled path would miss the gates that end there.
  constexpr double kMaxSampleTurnRad = 0.5 * std::numbers::pi;
  const double by_turn = p.kind == PathPiece::Kind::arc ? std::ceil(std::abs(p.sweep_rad) / kMaxSampleTurnRad) : 1.0;
  return std::max({1.0, std::ceil(p.length() / step_m), by_turn});
}

std::vector<Vec2> sample_path(const FunnelPath& path, double step_m) {
  if (!(step_m > 0.0) || !std::isfinite(step_m)) {
    throw std::invalid_argument("sample_path: step_m must be a positive finite number, got " +
                                std::to_string(step_m));
  }
  constexpr double kMaxSamples = 5e7;
  double count = 1.0;
  for (const PathPiece& p : path.pieces) count += sample_stretches(p, step_m) + 1.0;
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
    const auto n = static_cast<std::size_t>(sample_stretches(p, step_m));
    for (std::size_t k = 1; k < n; ++k) {
      out.push_back(p.point_at(len * static_cast<double>(k) / static_cast<double>(n)));
    }
    out.push_back(p.to);
  }
  return out;
}

}  // namespace dynchan
