// SPDX-License-Identifier: MIT
// The funnel proper (Demyen & Buro 2006, over circles of unequal radii): the two chains of circles
// from the apex outwards, fed one portal end at a time; what it commits to is the path's first
// guess, which the tightener then pulls taut (tightener.cpp).
#include <cstddef>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

#include "stages.hpp"

namespace dynchan::funnel_detail {

namespace {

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

class Funnel : public FunnelCircles {
 public:
  using FunnelCircles::FunnelCircles;

  /// Adds a new portal end on side v.side: tightens that side of the funnel, or, when it crosses
  /// the other side, advances the apex along the other side first.
  void add(Node v) {
    if (v.circle >= 0) (v.side > 0 ? last_left_ : last_right_) = v;
    if (v == apex_) return;
    Chain& own = v.side > 0 ? left_ : right_;
    Chain& other = v.side > 0 ? right_ : left_;
    if (!own.empty() && own.back() == v) return;
    drop_outer_ends(own, other, v);
    commit_if_crossing(own, other, v);
    std::optional<Tangent> to_v;  // From the apex to v, for the apex as it is.
    if (own.empty()) {
      to_v = advance_apex_towards(v, other);
      if (v == apex_) return;
    }
    own.push_back(v, (v.side > 0 ? last_right_ : last_left_).circle);
    if (own.size() == 1) track_apex_turn(to_v ? *to_v : tangent_between(apex_, v), v);
  }

  /// Pops the outer end of the own chain while it would not be wrapped in its own turning
  /// direction on the way to v (the chain must stay convex, as in the point funnel).
  void drop_outer_ends(Chain& own, const Chain& other, Node v) const {
    while (!own.empty() && !keeps_outer_end(own.back(), own.size() > 1 ? own[own.size() - 2] : apex_, v, other)) {
      own.pop_back();
    }
  }

  /// Whether the own chain's outer end u, after pred, stays a turning point on the way to v.
  [[nodiscard]] bool keeps_outer_end(Node u, Node pred, Node v, const Chain& other) const {
    const Tangent in = tangent_between(pred, u);
    const Tangent out = tangent_between(u, v);
    // u coincides with its predecessor or with v: it adds nothing, drop it.
    if (in.degenerate || out.degenerate) return false;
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
      if (passes_on_wrong_side(direct, circle(u.circle), u.side)) return true;
      if (pred.circle == kStartIndex && leaves_backwards(direct)) return true;
      if (v.circle == kGoalIndex && u == (u.side > 0 ? last_left_ : last_right_) &&
          misses_last_portal(direct, u.side)) {
        return true;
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
        return false;
      }
      if (reaches(direct, cu, u.side)) return true;
      // A point u (an anchor, or a circle shrunk to nothing) that the direct tangent ends short
      // of is no obstacle between them: the path via u and the direct one bound a loop with u on
      // its edge, not inside, so dropping u keeps the homotopy unless a circle of the other
      // chain lies inside that loop. (A goal on a workspace edge, just past a circle that bulges
      // across the edge, with a corner anchor further up the same edge: keeping the corner sent
      // the path up to it and back.)
      if (cu.radius == 0.0 && dot(cu.center - direct.to, direct.dir) > 0.0 &&
          !other_chain_inside(in.from, in.to, out.to, other)) {
        return false;
      }
      const bool overlap = distance(cu.center, cv.center) < cu.radius + cv.radius;
      if (!clears(direct, cu, u.side) && !overlap) return true;
    }
    return false;
  }

  /// With fat circles the tangent from the kept end of the own chain to v can swing past a
  /// circle of the other chain, passing its centre on the wrong side (a big circle on the right
  /// whose tangent runs outside a radius-0 anchor on the left). The path must wrap that circle
  /// between the two: the own chain is committed up to its end, and v is then seen from there.
  void commit_if_crossing(Chain& own, Chain& other, Node v) {
    if (own.empty() || !crosses_other_chain(own, v, other)) return;
    while (!own.empty()) {
      advance_apex(own.front());
      own.pop_front();
    }
    drop_passed_front(other);
  }

  /// v is seen directly from the apex. If its tangent passes beyond the first circle of the
  /// other side, the path must wrap that circle: the apex advances to it (and on, as far as v
  /// crosses the other chain). Returns the tangent from the apex to v when it was found for the
  /// apex as it ends.
  std::optional<Tangent> advance_apex_towards(Node v, Chain& other) {
    while (!other.empty()) {
      const Node o = other.front();
      const Tangent to_o = tangent_between(apex_, o);
      if (to_o.degenerate) {  // o sits on the apex: moving there costs nothing.
        advance_apex(o);
        other.pop_front();
        continue;
      }
      const Tangent to_v = tangent_between(apex_, v);
      if (to_v.degenerate) return to_v;
      // For v on the left, crossing means its tangent turns clockwise past o's, and does so
      // before it ends: with circles v may be reached before the line runs into o. Where the
      // directions mislead, v's tangent still crosses when it passes o's centre on its wrong
      // side (from an apex on o's circle the two tangents can point nearly opposite ways, and
      // turn either way by rounding), or when it crosses the line of the portal at which o
      // joined its chain beyond o (the channel going round o from a start on its circle).
      const bool misses_o_portal = crosses_beyond(to_v, o.circle, other.front_partner());
      if (v.side * cross(to_o.dir, to_v.dir) >= 0.0 &&
          !passes_on_wrong_side(to_v, circle(o.circle), o.side) && !misses_o_portal) {
        return to_v;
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
        return to_v;
      }
      advance_apex(o);
      other.pop_front();
    }
    return std::nullopt;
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
      if (offset < -tol::enter_depth_m && !passed_before(own, o.side, c, -offset)) return true;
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
      if (turn >= -tol::sweep_noise_rad || turn <= -kBacktrackRad) break;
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

}  // namespace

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

}  // namespace dynchan::funnel_detail
