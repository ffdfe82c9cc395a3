// SPDX-License-Identifier: MIT
#include "testkit/reference_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <utility>
#include <vector>

namespace dynchan::testkit {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Graph {
  struct Edge {
    int to;
    double length;
  };
  std::vector<Vec2> points;
  std::vector<int> circle;  // Circle a node lies on, -1 for start and goal.
  std::vector<std::vector<Edge>> edges;

  int add_node(Vec2 p, int on_circle) {
    points.push_back(p);
    circle.push_back(on_circle);
    edges.emplace_back();
    return static_cast<int>(points.size()) - 1;
  }
  void add_edge(int a, int b, double length) {
    edges[static_cast<std::size_t>(a)].push_back({b, length});
    edges[static_cast<std::size_t>(b)].push_back({a, length});
  }
};

/// A common tangent of circles a and b, leaving a on side sa and reaching b on side sb (+1: the
/// circle lies to the left of the direction of travel). Written out independently of the funnel:
/// the unit normal n satisfies (cb - ca)·n = sb rb - sa ra.
bool common_tangent(const Circle& a, int sa, const Circle& b, int sb, Vec2& p, Vec2& q) {
  const Vec2 w = b.center - a.center;
  const double len = norm(w);
  const double delta = sb * b.radius - sa * a.radius;
  if (len == 0.0 || std::abs(delta) > len) return false;
  const double c = delta / len;
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const Vec2 u = w / len;
  const Vec2 n{c * u.x - s * u.y, c * u.y + s * u.x};
  p = a.center - n * (sa * a.radius);
  q = b.center - n * (sb * b.radius);
  return true;
}

}  // namespace

double reference_shortest_path(Vec2 start, Vec2 goal, std::span<const Circle> obstacles) {
  if (!is_finite(start) || !is_finite(goal)) {
    throw std::invalid_argument("reference_shortest_path: start or goal is not finite");
  }
  double scale = std::max({std::abs(start.x), std::abs(start.y), std::abs(goal.x), std::abs(goal.y)});
  for (const Circle& c : obstacles) {
    if (!is_finite(c.center) || !std::isfinite(c.radius) || c.radius < 0.0) {
      throw std::invalid_argument("reference_shortest_path: an obstacle is not finite or has a negative radius");
    }
    scale = std::max({scale, std::abs(c.center.x) + c.radius, std::abs(c.center.y) + c.radius});
  }
  // Touching a disk is allowed: a point is "inside" only when deeper than this (rounding of
  // tangent points at the scale of the coordinates).
  const double eps = 1e-10 + 1e-14 * scale;
  const double inf = std::numeric_limits<double>::infinity();
  const auto n = static_cast<int>(obstacles.size());

  const auto strictly_inside = [&](Vec2 p) {
    for (const Circle& c : obstacles) {
      if (distance(p, c.center) < c.radius - eps) return true;
    }
    return false;
  };
  if (strictly_inside(start) || strictly_inside(goal)) return inf;

  const auto segment_clear = [&](Vec2 a, Vec2 b) {
    const double lo_x = std::min(a.x, b.x);
    const double hi_x = std::max(a.x, b.x);
    const double lo_y = std::min(a.y, b.y);
    const double hi_y = std::max(a.y, b.y);
    for (const Circle& c : obstacles) {
      if (c.radius <= eps) continue;
      if (c.center.x + c.radius < lo_x || c.center.x - c.radius > hi_x ||
          c.center.y + c.radius < lo_y || c.center.y - c.radius > hi_y) {
        continue;
      }
      if (distance_to_segment(c.center, a, b) < c.radius - eps) return false;
    }
    return true;
  };

  Graph g;
  const int s_node = g.add_node(start, -1);
  const int g_node = g.add_node(goal, -1);
  if (segment_clear(start, goal)) g.add_edge(s_node, g_node, distance(start, goal));

  std::vector<std::vector<int>> on_circle(static_cast<std::size_t>(n));
  const auto add_tangent = [&](Vec2 p, int cp, int np, Vec2 q, int cq, int nq) {
    if (!segment_clear(p, q)) return;
    const int a = np >= 0 ? np : g.add_node(p, cp);
    const int b = nq >= 0 ? nq : g.add_node(q, cq);
    if (cp >= 0 && np < 0) on_circle[static_cast<std::size_t>(cp)].push_back(a);
    if (cq >= 0 && nq < 0) on_circle[static_cast<std::size_t>(cq)].push_back(b);
    g.add_edge(a, b, distance(p, q));
  };

  for (int i = 0; i < n; ++i) {
    const Circle& ci = obstacles[static_cast<std::size_t>(i)];
    for (int side : {-1, 1}) {
      Vec2 p;
      Vec2 q;
      // From the start (a circle of radius 0) to circle i, and from circle i to the goal.
      if (common_tangent({start, 0.0}, 1, ci, side, p, q)) add_tangent(start, -1, s_node, q, i, -1);
      if (common_tangent(ci, side, {goal, 0.0}, 1, p, q)) add_tangent(p, i, -1, goal, -1, g_node);
    }
    for (int j = i + 1; j < n; ++j) {
      const Circle& cj = obstacles[static_cast<std::size_t>(j)];
      for (int si : {-1, 1}) {
        for (int sj : {-1, 1}) {
          Vec2 p;
          Vec2 q;
          if (common_tangent(ci, si, cj, sj, p, q)) add_tangent(p, i, -1, q, j, -1);
        }
      }
    }
  }

  // Arcs between consecutive tangent points on each circle, unless another disk covers part of
  // the arc.
  struct Blocked {
    double center_rad;
    double half_width_rad;
  };
  std::vector<Blocked> blocked;
  for (int i = 0; i < n; ++i) {
    std::vector<int>& nodes = on_circle[static_cast<std::size_t>(i)];
    if (nodes.size() < 2) continue;
    const Circle& ci = obstacles[static_cast<std::size_t>(i)];
    if (ci.radius <= eps) {
      // A point: all its tangent points coincide.
      for (std::size_t k = 1; k < nodes.size(); ++k) g.add_edge(nodes[k - 1], nodes[k], 0.0);
      continue;
    }
    bool all_blocked = false;
    blocked.clear();
    for (int k = 0; k < n && !all_blocked; ++k) {
      if (k == i) continue;
      const Circle& ck = obstacles[static_cast<std::size_t>(k)];
      const double len = distance(ci.center, ck.center);
      if (len >= ci.radius + ck.radius - eps) continue;        // Apart or touching.
      if (len + ck.radius <= ci.radius + eps) continue;        // Disk k lies inside circle i.
      if (len + ci.radius <= ck.radius - eps) {                // Circle i lies inside disk k.
        all_blocked = true;
        break;
      }
      const double c = (ci.radius * ci.radius + len * len - ck.radius * ck.radius) / (2.0 * ci.radius * len);
      const Vec2 w = ck.center - ci.center;
      blocked.push_back({std::atan2(w.y, w.x), std::acos(std::clamp(c, -1.0, 1.0))});
    }
    if (all_blocked) continue;
    std::vector<std::pair<double, int>> by_angle;
    by_angle.reserve(nodes.size());
    for (int node : nodes) {
      const Vec2 r = g.points[static_cast<std::size_t>(node)] - ci.center;
      by_angle.emplace_back(std::atan2(r.y, r.x), node);
    }
    std::sort(by_angle.begin(), by_angle.end());
    const double angle_eps = eps / ci.radius;
    for (std::size_t k = 0; k < by_angle.size(); ++k) {
      const std::size_t next = (k + 1) % by_angle.size();
      const double from = by_angle[k].first;
      double sweep = by_angle[next].first - from;
      if (next == 0) sweep += kTwoPi;
      bool clear = true;
      for (const Blocked& b : blocked) {
        double rel = std::fmod(b.center_rad - from, kTwoPi);
        if (rel < 0.0) rel += kTwoPi;
        // The open interval (rel - hw, rel + hw), and its copies a turn either side, against the
        // open arc (0, sweep).
        for (double copy : {rel - kTwoPi, rel, rel + kTwoPi}) {
          if (copy - b.half_width_rad < sweep - angle_eps && copy + b.half_width_rad > angle_eps) {
            clear = false;
          }
        }
        if (!clear) break;
      }
      if (clear) g.add_edge(by_angle[k].second, by_angle[next].second, sweep * ci.radius);
    }
  }

  // Dijkstra.
  std::vector<double> dist(g.points.size(), inf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[static_cast<std::size_t>(s_node)] = 0.0;
  queue.emplace(0.0, s_node);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[static_cast<std::size_t>(u)]) continue;
    if (u == g_node) return d;
    for (const Graph::Edge& e : g.edges[static_cast<std::size_t>(u)]) {
      const double nd = d + e.length;
      if (nd < dist[static_cast<std::size_t>(e.to)]) {
        dist[static_cast<std::size_t>(e.to)] = nd;
        queue.emplace(nd, e.to);
      }
    }
  }
  return inf;
}

}  // namespace dynchan::testkit
