// SPDX-License-Identifier: MIT
// The clearance circles of a channel's gate ends, and the circles as PlanResult reports them.
#include <algorithm>

#include "stages.hpp"

namespace dynchan::planner_detail {

void channel_circles(std::span<const SearchGate> gates, std::span<const SearchVertex> vertices,
                     const ClearanceModel& clearance, ChannelCircles& out) {
  out.vertex.clear();
  for (const SearchGate& g : gates) {
    out.vertex.push_back(g.left);
    out.vertex.push_back(g.right);
  }
  std::sort(out.vertex.begin(), out.vertex.end());
  out.vertex.erase(std::unique(out.vertex.begin(), out.vertex.end()), out.vertex.end());
  out.circles.assign(out.vertex.size(), Circle{});
  out.portals.clear();
  for (const SearchGate& g : gates) {
    const SearchVertex& l = vertices[static_cast<std::size_t>(g.left)];
    const SearchVertex& r = vertices[static_cast<std::size_t>(g.right)];
    const Portal portal{out.of(g.left), out.of(g.right)};
    Circle& cl = out.circles[static_cast<std::size_t>(portal.left)];
    Circle& cr = out.circles[static_cast<std::size_t>(portal.right)];
    cl = {l.position, std::max(cl.radius, clearance_radius(l, r, clearance))};
    cr = {r.position, std::max(cr.radius, clearance_radius(r, l, clearance))};
    out.portals.push_back(portal);
  }
}

void report_circles(const ChannelCircles& cc, std::size_t vertices, std::vector<Circle>& out, FunnelPath& funnel) {
  out.assign(vertices, Circle{});
  for (std::size_t i = 0; i < cc.vertex.size(); ++i) out[static_cast<std::size_t>(cc.vertex[i])] = cc.circles[i];
  const auto m = static_cast<int>(cc.vertex.size());
  for (PathPiece& p : funnel.pieces) {
    if (p.circle < 0) continue;
    p.circle = p.circle < m ? cc.vertex[static_cast<std::size_t>(p.circle)] : p.circle - m + static_cast<int>(vertices);
  }
}

}  // namespace dynchan::planner_detail
