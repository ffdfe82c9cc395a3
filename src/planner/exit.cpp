// SPDX-License-Identifier: MIT
// No clearance ratchet: a robot inside a channel circle leaves it, rather than the circle shrinking
// to the robot's distance.
#include <cmath>

#include "stages.hpp"

namespace dynchan::planner_detail {

std::optional<Vec2> exit_point(Vec2 start, Vec2 heading, std::span<const Circle> circles) {
  Vec2 p = start;
  for (std::size_t step = 0; step < kMaxExitSteps; ++step) {
    // The circle the point is deepest inside.
    const Circle* deepest = nullptr;
    double depth = 0.0;
    for (const Circle& c : circles) {
      const double d = c.radius - distance(p, c.center);
      if (d > depth) {
        depth = d;
        deepest = &c;
      }
    }
    if (deepest == nullptr) return p == start ? std::nullopt : std::optional<Vec2>(p);
    // Straight out of it, away from its centre (along the heading from a point on the centre).
    const Vec2 off = p - deepest->center;
    const double d = norm(off);
    const Vec2 out = d > 0.0 ? off / d : (heading == Vec2{} ? Vec2{1.0, 0.0} : normalized(heading));
    p = deepest->center + out * (deepest->radius + kExitMarginM);
  }
  return std::nullopt;
}

void prepend_exit(Vec2 start, Vec2 exit, double step_m, PlanResult& result) {
  const double len = distance(start, exit);
  const auto pieces = static_cast<std::size_t>(std::ceil(len / step_m));
  std::vector<Vec2>& pts = result.path.points;
  std::vector<Vec2> lead;
  lead.reserve(pieces + pts.size());
  for (std::size_t i = 0; i < pieces; ++i) lead.push_back(lerp(start, exit, static_cast<double>(i) / pieces));
  pts.insert(pts.begin(), lead.begin(), lead.end());
  PathPiece seg;
  seg.from = start;
  seg.to = exit;
  result.funnel.pieces.insert(result.funnel.pieces.begin(), seg);
  result.funnel.length_m += len;
}

}  // namespace dynchan::planner_detail
