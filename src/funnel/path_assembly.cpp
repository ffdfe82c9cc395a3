// SPDX-License-Identifier: MIT
// funnel_path(): the path from start to goal, assembled from the funnel's parts between pinches,
// tightened, and emitted as segments and arcs.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "stages.hpp"

namespace dynchan {

namespace funnel_detail {

namespace {

void check_finite(Vec2 p, const char* what) {
  if (!is_finite(p)) throw std::invalid_argument(std::string("funnel: ") + what + " is not finite");
}

}  // namespace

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

namespace {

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

/// Appends the arc of w from `cursor` to `depart`, if it is longer than rounding, and moves the cursor there.
void emit_arc(const FunnelCircles& circles, FunnelPath& path, Vec2& cursor, const Wrapped& w, Vec2 depart) {
  const Node node = w.node;
  const Circle c = circles.circle(node.circle);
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

/// The pieces of the path: on every circle but the first and last, the arc from where the
/// path arrives to where it leaves, and the tangent segments between.
FunnelPath emit_pieces(const FunnelCircles& circles, const std::vector<Wrapped>& nodes) {
  FunnelPath path;
  Vec2 cursor = circles.start();
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    const Tangent t = circles.tangent_between(nodes[i - 1].node, nodes[i].node);
    if (i >= 2) emit_arc(circles, path, cursor, nodes[i - 1], t.from);
    const bool last = i + 1 == nodes.size();
    if (last || distance(cursor, t.to) > tol::length_m) {
      PathPiece seg;
      seg.kind = PathPiece::Kind::segment;
      seg.from = cursor;
      seg.to = last ? circles.goal() : t.to;
      path.pieces.push_back(seg);
      cursor = seg.to;
    } else if (!path.pieces.empty() && circles.circle(nodes[i].node.circle).radius == 0.0) {
      // A point reached at the end of an arc (a pinch at a radius-0 gate end, or an anchor on
      // the circle before it): the path passes through the point itself, not a rounding away,
      // so that it crosses the gates that end there rather than missing them by an ulp.
      path.pieces.back().to = t.to;
      cursor = t.to;
    }
  }
  if (path.pieces.empty()) {
    PathPiece seg;
    seg.from = circles.start();
    seg.to = circles.goal();
    path.pieces.push_back(seg);
  }
  for (const PathPiece& p : path.pieces) path.length_m += p.length();
  return path;
}

}  // namespace

}  // namespace funnel_detail

FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals) {
  return funnel_path(start, goal, circles, portals, {});
}

FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals, std::span<const PortalWaypoint> through) {
  using namespace funnel_detail;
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
      if (!(len > tol::length_m) || !(sum > 0.0) || sum < len * (1.0 - tol::touch_relative)) continue;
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

  const bool settled = tighten_path(start, goal, all, portals, real, path);
  FunnelPath out = emit_pieces(FunnelCircles(start, goal, all), path);
  out.settled = settled;
  return out;
}

}  // namespace dynchan
