// SPDX-License-Identifier: MIT
// The pedestrians beside the channel: those whose circle no gate has as an end, yet can reach into
// the channel; where the funnel's path cuts one, the path is planned again with a portal of its own.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <utility>

#include "stages.hpp"

namespace dynchan::planner_detail {

void beside_channel(const Triangulation& tri, std::span<const int> faces, std::span<const SearchGate> gates,
                    std::span<const SearchVertex> vertices, const ClearanceModel& model, std::vector<Beside>& out) {
  out.clear();
  if (gates.empty()) return;
  const auto is_gate = [](const SearchGate* g, int a, int b) {
    return g != nullptr && ((g->left == a && g->right == b) || (g->left == b && g->right == a));
  };
  // Its clearance as for a gate end, with its velocity projected on the way into the channel: towards
  // the nearest point of the wall (or gate) [a, b] it is beside.
  const auto add = [&](int v, std::size_t j, int side, int a, int b) {
    const SearchVertex& self = vertices[static_cast<std::size_t>(v)];
    if (self.clearance_m <= 0.0) return;  // an anchor keeps no clearance
    const Vec2 pa = vertices[static_cast<std::size_t>(a)].position;
    const Vec2 ab = vertices[static_cast<std::size_t>(b)].position - pa;
    const double len_sq = norm_sq(ab);
    const double t = len_sq > 0.0 ? std::clamp(dot(self.position - pa, ab) / len_sq, 0.0, 1.0) : 0.0;
    out.push_back({v, j, side, clearance_radius(self, SearchVertex{pa + ab * t, Vec2{}, 0.0}, model)});
  };
  for (std::size_t j = 0; j < faces.size(); ++j) {
    if (faces[j] < 0 || static_cast<std::size_t>(faces[j]) >= tri.faces().size()) continue;
    const Face& f = tri.faces()[static_cast<std::size_t>(faces[j])];
    const SearchGate* in = j > 0 ? &gates[j - 1] : nullptr;
    const SearchGate* out_gate = j < gates.size() ? &gates[j] : nullptr;
    // The start's or the goal's face: its vertex off the face's one gate is beside the path too.
    if (const SearchGate* only = in == nullptr ? out_gate : (out_gate == nullptr ? in : nullptr)) {
      for (const int v : f.v) {
        if (v != only->left && v != only->right) add(v, j, 0, only->left, only->right);
      }
    }
    for (int i = 0; i < 3; ++i) {
      const int a = f.v[static_cast<std::size_t>((i + 1) % 3)];
      const int b = f.v[static_cast<std::size_t>((i + 2) % 3)];
      if (is_gate(in, a, b) || is_gate(out_gate, a, b)) continue;
      const int across = f.neighbor[static_cast<std::size_t>(i)];
      if (across == kOuterFace) continue;
      const Face& n = tri.faces()[static_cast<std::size_t>(across)];
      int p = -1;
      for (const int v : n.v) p = v != a && v != b ? v : p;
      if (p < 0) continue;
      // In a face between two gates the wall joins two ends of one side.
      int side = 0;
      if (in != nullptr && out_gate != nullptr) {
        side = (a == in->left || a == out_gate->left) && (b == in->left || b == out_gate->left) ? 1 : -1;
      }
      add(p, j, side, a, b);
    }
  }
}

void add_beside(std::vector<Beside>& beside, ChannelCircles& cc, ChannelCircles& scratch) {
  std::vector<int>& more = scratch.work;
  more.clear();
  for (const Beside& b : beside) more.push_back(b.vertex);
  std::sort(more.begin(), more.end());
  scratch.vertex.clear();
  std::set_union(cc.vertex.begin(), cc.vertex.end(), more.begin(), more.end(), std::back_inserter(scratch.vertex));
  scratch.vertex.erase(std::unique(scratch.vertex.begin(), scratch.vertex.end()), scratch.vertex.end());
  // Both lists ascend: one walk finds where each old circle went.
  scratch.circles.assign(scratch.vertex.size(), Circle{});
  cc.work.resize(cc.vertex.size());
  for (std::size_t i = 0, j = 0; i < cc.vertex.size(); ++i) {
    while (scratch.vertex[j] != cc.vertex[i]) ++j;
    cc.work[i] = static_cast<int>(j);
    scratch.circles[j] = cc.circles[i];
  }
  for (Portal& g : cc.portals) {  // in place: plan() holds spans of them
    g = {cc.work[static_cast<std::size_t>(g.left)], cc.work[static_cast<std::size_t>(g.right)]};
  }
  std::swap(cc.vertex, scratch.vertex);
  std::swap(cc.circles, scratch.circles);
  for (Beside& b : beside) b.slot = cc.of(b.vertex);
}

Circle ChannelPath::circle_of(const Beside& b) const {
  // Like make_circles_consistent, it keeps off the start and the goal.
  const Vec2 c = problem_.vertices[static_cast<std::size_t>(b.vertex)].position;
  if (b.had > 0.0) return Circle{c, b.had};  // a gate end: its gate's circle
  return Circle{c, std::min({b.radius, distance(c, problem_.start), distance(c, problem_.goal)})};
}

/// Gives a portal to the pedestrians whose circle the path cuts (a gate end keeps its own circle);
/// true if there is one.
bool ChannelPath::mark_cut() {
  std::vector<Beside>& beside = ws_.beside;
  ws_.beside_circles.clear();  // one pass over the path for all of them
  for (const Beside& b : beside) ws_.beside_circles.push_back(b.passed ? Circle{} : circle_of(b));
  cut_circles(result_.path.points, ws_.beside_circles, tol::circle_entry_m, ws_.cut);
  for (const std::size_t k : ws_.cut) {
    Beside& b = beside[k];
    const Circle circle = ws_.beside_circles[k];
    b.passed = true;
    Circle& own = circles_[static_cast<std::size_t>(b.slot)];
    if (own.radius <= 0.0) own = circle;
    if (b.side == 0) {  // the side of the path's nearest sample it lies on
      const std::vector<Vec2>& pts = result_.path.points;
      const Vec2 c = circle.center;
      std::size_t i = 0;
      for (std::size_t k = 1; k < pts.size(); ++k) i = norm_sq(pts[k] - c) < norm_sq(pts[i] - c) ? k : i;
      const Vec2 dir = pts[std::min(i + 1, pts.size() - 1)] - pts[i > 0 ? i - 1 : 0];
      b.side = cross(dir, c - pts[i]) > 0.0 ? 1 : -1;
    }
  }
  return !ws_.cut.empty();
}

/// The circles of the pedestrians given a portal, or the radii they had before.
void ChannelPath::show_beside(bool shown) {
  for (const Beside& b : ws_.beside) {
    if (b.passed) circles_[static_cast<std::size_t>(b.slot)].radius = shown && b.had <= 0.0 ? circle_of(b).radius : b.had;
  }
}

std::size_t ChannelPath::portals_given() const {
  return static_cast<std::size_t>(
      std::count_if(ws_.beside.begin(), ws_.beside.end(), [](const Beside& b) { return b.passed; }));
}

/// In channel order, and within the start's face the nearest to the start first, within the goal's
/// the farthest from the goal.
void ChannelPath::order_beside() {
  const auto key = [&](const Beside& b) {
    const Vec2 c = problem_.vertices[static_cast<std::size_t>(b.vertex)].position;
    return b.face == 0 ? distance(c, problem_.start) : b.face == portals_.size() ? -distance(c, problem_.goal) : 0.0;
  };
  std::stable_sort(ws_.beside.begin(), ws_.beside.end(), [&](const Beside& x, const Beside& y) {
    return x.face != y.face ? x.face < y.face : key(x) < key(y);
  });
}

/// The gates, and before the gate after its face a portal for each pedestrian given one, on the
/// side the path passes it: ws_.funnel_portals, with ws_.gate_at.
void ChannelPath::build_beside_portals() {
  const std::vector<Beside>& beside = ws_.beside;
  std::vector<Portal>& fp = ws_.funnel_portals;
  fp.clear();
  ws_.gate_at.clear();
  std::size_t next = 0;  // beside is in channel order
  for (std::size_t j = 0; j <= portals_.size(); ++j) {
    for (; next < beside.size() && beside[next].face == j; ++next) {
      const Beside& b = beside[next];
      if (!b.passed) continue;
      const Portal& g = portals_[std::min(j, portals_.size() - 1)];
      fp.push_back(b.side > 0 ? Portal{b.slot, g.right} : Portal{g.left, b.slot});
    }
    if (j < portals_.size()) {
      ws_.gate_at.push_back(fp.size());
      fp.push_back(portals_[j]);
    }
  }
}

/// Whether the path keeps the circles it must: all of them when the funnel's own path kept the
/// gate ends', else those of the pedestrians given a portal.
bool ChannelPath::keeps_beside_circles(bool kept_gate_ends) const {
  const std::vector<Vec2>& points = result_.path.points;
  if (kept_gate_ends) return keeps_circles(points, circles_, tol::circle_entry_m);
  return std::all_of(ws_.beside.begin(), ws_.beside.end(), [&](const Beside& b) {
    return !b.passed ||
           keeps_circles(points, std::span(&circles_[static_cast<std::size_t>(b.slot)], 1), tol::circle_entry_m);
  });
}

// Where the path cuts the circle of a pedestrian beside the channel, the funnel runs again with it
// as the end of a portal of its own, on the side the path passes it, before the gate after its face
// (up to 3 rounds, each adding those the last path cut); that path is kept if it keeps all their
// circles and crosses the gates in order, and the funnel runs through those portals from then on
// (waypoints are indexed by gate, and moved to them).
bool ChannelPath::pass_beside(const SearchResult& found) {
  std::vector<Beside>& beside = ws_.beside;
  beside_channel(*problem_.triangulation, found.faces, found.gates, problem_.vertices, problem_.clearance, beside);
  if (portals_.size() > kMaxBesideGates) beside.clear();
  if (!beside.empty()) add_beside(beside, ws_.channel, ws_.candidate);
  for (Beside& b : beside) b.had = circles_[static_cast<std::size_t>(b.slot)].radius;
  const bool cut = mark_cut();
  if (cut && portals_given() > kMaxBesidePortals) {
    show_beside(false);
    return true;
  }
  if (portals_given() == 0) return true;
  // Whether the funnel's own path keeps the gate ends' circles: then so must the new one.
  show_beside(false);
  const bool kept_gate_ends = keeps_circles(result_.path.points, circles_, tol::circle_entry_m);
  show_beside(true);
  FunnelPath own = std::move(result_.funnel);
  std::vector<Vec2> own_points = std::move(result_.path.points);
  bool kept = false;
  order_beside();
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds && !kept; ++round) {
    build_beside_portals();
    result_.funnel = funnel_path(problem_.start, problem_.goal, circles_, ws_.funnel_portals);
    if (!result_.funnel.settled) break;
    if (!sample()) return false;
    const bool more = mark_cut();
    if (portals_given() > kMaxBesidePortals) break;
    // Going round a circle rather than through it costs at most half its circumference: a
    // longer path went round something else too (the other way round the crowd).
    double detour = 0.0;
    for (const Beside& b : beside) detour += b.passed ? std::numbers::pi * circle_of(b).radius : 0.0;
    kept = !more && result_.funnel.length_m <= own.length_m + detour &&
           crosses_portals_in_order(result_.path.points, circles_, portals_) && keeps_beside_circles(kept_gate_ends);
    if (!more) break;
  }
  if (kept) {
    own_portals_ = true;
  } else {
    result_.funnel = std::move(own);
    result_.path.points = std::move(own_points);
    show_beside(false);
  }
  return true;
}

}  // namespace dynchan::planner_detail
