// SPDX-License-Identifier: MIT
// The clearance circles of a channel's gate ends, and the circles as PlanResult reports them.
#include <algorithm>

#include "stages.hpp"

namespace dynchan::planner_detail {

void channel_circles(std::span<const SearchGate> gates, std::span<const SearchVertex> vertices,
                     const ClearanceModel& clearance, double standing_speed_mps, ChannelCircles& out) {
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
  if (!(standing_speed_mps > 0.0)) return;
  // The funnel shrinks both ends of a gate narrower than their circles in proportion; a standing
  // end keeps its circle (up to the gate's width) and a walking one gives way, as far as it must.
  for (std::size_t k = 0; k < gates.size(); ++k) {
    const SearchVertex& l = vertices[static_cast<std::size_t>(gates[k].left)];
    const SearchVertex& r = vertices[static_cast<std::size_t>(gates[k].right)];
    if (l.clearance_m == 0.0 || r.clearance_m == 0.0) continue;  // a static anchor
    const bool l_stands = norm(l.velocity) < standing_speed_mps;
    const bool r_stands = norm(r.velocity) < standing_speed_mps;
    if (l_stands == r_stands) continue;
    Circle& stands = out.circles[static_cast<std::size_t>(l_stands ? out.portals[k].left : out.portals[k].right)];
    Circle& walks = out.circles[static_cast<std::size_t>(l_stands ? out.portals[k].right : out.portals[k].left)];
    const double width = distance(l.position, r.position);
    if (!(stands.radius + walks.radius > width)) continue;
    stands.radius = std::min(stands.radius, width);
    walks.radius = std::min(walks.radius, width - stands.radius);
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
