// SPDX-License-Identifier: MIT
// The tightener: pulls the funnel's path taut around every circle at full radius, to a fixed point.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "circle_grid.hpp"
#include "stages.hpp"

namespace dynchan::funnel_detail {

namespace {

/// Bound on the rounding of the distances check_arc() compares, relative to the size of the
/// coordinates involved (1 m at the least): many times a double's rounding (2.2e-16).
constexpr double kArcGapRounding = 1e-12;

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
class Tightener : public FunnelCircles {
 public:
  /// Circles from index `real` on are waypoints (pinches) that the path must pass: never dropped.
  Tightener(Vec2 start, Vec2 goal, std::span<const Circle> circles, std::span<const Portal> portals, int real)
      : FunnelCircles(start, goal, circles), real_(real), grid_(circles), best_gap_(circles.size(), 0),
        portal_list_(portals), pinches_(circles.size() - static_cast<std::size_t>(real)) {}

  /// Initial wraps of the funnel's nodes: a raw turn below the noise is a U-turn of more than
  /// half a turn (the funnel has taken back the wrong-way turns; see advance_apex).
  void wrap(std::vector<Wrapped>& path) const {
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      const double raw = turn_at(path, i);
      path[i].wrap = raw < -tol::sweep_noise_rad ? raw + 2.0 * std::numbers::pi : std::max(raw, 0.0);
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

 private:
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
    return std::abs(b.side * cb.radius - a.side * ca.radius) <= len * (1.0 + tol::consistency_relative) + tol::enter_depth_m;
  }

  /// Whether one of two same-side circles contains the other, or touches it from inside (then
  /// their tangent is degenerate and the smaller adds nothing).
  [[nodiscard]] bool nearly_nested(Node a, Node b) const {
    const Circle ca = circle(a.circle);
    const Circle cb = circle(b.circle);
    const double len = distance(ca.center, cb.center);
    return std::abs(ca.radius - cb.radius) >= len - std::max(tol::enter_depth_m, tol::touch_relative * len);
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
      if (drop == 0 && path[i].wrap < -tol::sweep_noise_rad && !pinned(path[i])) {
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
    if (!(depth > tol::enter_depth_m) || depth <= best.depth) return;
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
      if (raw >= -tol::sweep_noise_rad) continue;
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
    const PieceKey key = segment_key(path, k);
    const auto [at, fresh] = segment_hits_.try_emplace(key);
    if (fresh) at->second = segment_hit(path, k, a, b);
    const Hit& best = at->second;
    if (best.circle < 0 || best.depth <= hits[k].depth) return false;
    hits[k] = best;
    return true;
  }

  /// The deepest circle the segment from a to b, between nodes k - 1 and k, enters (circle -1: none).
  [[nodiscard]] Hit segment_hit(const std::vector<Wrapped>& path, std::size_t k, Vec2 a, Vec2 b) {
    Hit best;
    const Vec2 dir = b - a;
    int x = -1;  // The portals the segment runs past, from x to y, once a circle is entered.
    int y = -1;
    grid_.begin();
    grid_.visit_segment(a, b, [&](int c) {
      const Circle& o = circles_[static_cast<std::size_t>(c)];
      const double depth = o.radius - distance_to_segment(o.center, a, b);
      if (!(depth > tol::enter_depth_m)) return;
      if (x < 0) {
        const int from = departure_portal(path[k - 1], a);
        const int to = arrival_portal(path[k], b);
        x = std::min(from, to);
        y = std::max(from, to);
      }
      consider(best, c, a, dir, depth, path[k - 1].node, path[k].node, x, y);
    });
    return best;
  }

  /// The arc around node i from `from` to `to`.
  bool check_arc(const std::vector<Wrapped>& path, std::size_t i, Vec2 from, Vec2 to, std::vector<Hit>& hits) {
    const PieceKey key = arc_key(path, i);
    const auto [at, fresh] = arc_hits_.try_emplace(key);
    if (fresh) at->second = arc_hits(path, i, from, to);
    const auto& [best_before, best_after] = at->second;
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

  /// The deepest circles the arc around node i from `from` to `to` enters in its first half and in
  /// its second (circle -1: none).
  [[nodiscard]] std::pair<Hit, Hit> arc_hits(const std::vector<Wrapped>& path, std::size_t i, Vec2 from, Vec2 to) {
    Hit best_before;
    Hit best_after;
    const Node node = path[i].node;
    const Circle own = circle(node.circle);
    if (!(own.radius > tol::enter_depth_m)) return {best_before, best_after};
    const Vec2 a = from - own.center;
    const Vec2 b = to - own.center;
    double sweep = std::atan2(node.side * cross(a, b), dot(a, b));
    sweep = std::max(0.0, continue_wrap(sweep, path[i].wrap));
    if (!(sweep * own.radius > tol::enter_depth_m)) return {best_before, best_after};
    // The arc's ends lie on the circle up to rounding: no point of the arc is nearer o's centre
    // than the circle's radius and the ends' distances from the centre allow (the triangle
    // inequality, less a bound on the rounding).
    const double r_from = norm(a);
    const double r_to = norm(b);
    const double scale = 1.0 + std::abs(own.center.x) + std::abs(own.center.y) + r_from + r_to + own.radius;
    grid_.begin();
    grid_.visit(own.center - Vec2{own.radius, own.radius}, own.center + Vec2{own.radius, own.radius}, [&](int c) {
      if (c == node.circle) return;
      const Circle& o = circles_[static_cast<std::size_t>(c)];
      const Vec2 rel = o.center - own.center;
      // A circle that cannot reach the arc by enter_depth_m is out before the angles are measured.
      const double d = norm(rel);
      const double least_gap = std::min({std::abs(d - own.radius), std::abs(d - r_from), std::abs(d - r_to)}) -
                               kArcGapRounding * (scale + d);
      if (!(o.radius - least_gap > tol::enter_depth_m)) return;
      // The point of the arc nearest o's centre: the radial projection if the arc covers it,
      // else the nearer end.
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
      if (!(depth > tol::enter_depth_m)) return;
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
    return {best_before, best_after};
  }

  [[nodiscard]] bool pinned(const Wrapped& w) const { return w.node.circle >= real_; }

  /// What a piece's check reads of the path: the nodes around it, the portals they are passed at,
  /// whether it starts at the start or ends at the goal, and for an arc its circle's tracked wrap
  /// (by its bits). A pass finds the same circles as the pass before along every piece whose key
  /// it had then: most pieces, as a pass changes the path only where it inserts or drops a circle.
  struct PieceKey {
    std::array<int, 10> v{};
    std::uint64_t wrap = 0;
    bool operator==(const PieceKey&) const = default;
  };
  struct PieceKeyHash {
    std::size_t operator()(const PieceKey& k) const {
      std::uint64_t h = 14695981039346656037ULL;  // FNV-1a
      for (const int x : k.v) h = (h ^ static_cast<std::uint32_t>(x)) * 1099511628211ULL;
      return static_cast<std::size_t>((h ^ k.wrap) * 1099511628211ULL);
    }
  };

  /// The segment between nodes k - 1 and k.
  [[nodiscard]] static PieceKey segment_key(const std::vector<Wrapped>& path, std::size_t k) {
    const Wrapped& a = path[k - 1];
    const Wrapped& b = path[k];
    return {{a.node.circle, a.node.side, a.lo, a.hi, b.node.circle, b.node.side, b.lo, b.hi, k == 1 ? 1 : 0,
             k + 1 == path.size() ? 1 : 0},
            0};
  }

  /// The arc around node i.
  [[nodiscard]] static PieceKey arc_key(const std::vector<Wrapped>& path, std::size_t i) {
    const Wrapped& p = path[i - 1];
    const Wrapped& n = path[i];
    const Wrapped& q = path[i + 1];
    return {{p.node.circle, p.node.side, p.hi, n.node.circle, n.node.side, n.lo, n.hi, q.node.circle, q.node.side,
             q.lo},
            std::bit_cast<std::uint64_t>(n.wrap)};
  }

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
  // What the checks of the pieces found, by their keys, for the passes to come.
  std::unordered_map<PieceKey, Hit, PieceKeyHash> segment_hits_;
  std::unordered_map<PieceKey, std::pair<Hit, Hit>, PieceKeyHash> arc_hits_;
  std::span<const Portal> portal_list_;  // The channel's portals.
  // Number of pinch waypoints (the circles from real_ on): with the portals, they bound the nodes a
  // path needs (see tighten()).
  std::size_t pinches_ = 0;
};

}  // namespace

bool tighten_path(Vec2 start, Vec2 goal, std::span<const Circle> circles, std::span<const Portal> portals, int real,
                  std::vector<Wrapped>& path) {
  Tightener tightener(start, goal, circles, portals, real);
  tightener.wrap(path);
  return tightener.tighten(path);
}

}  // namespace dynchan::funnel_detail
