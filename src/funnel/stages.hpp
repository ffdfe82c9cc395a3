// SPDX-License-Identifier: MIT
// What the stages of the funnel (src/funnel/) hand one another. funnel_path() (path_assembly.cpp)
// runs them: the funnel from pinch to pinch (funnel_chain.cpp), the tightener (tightener.cpp),
// then the pieces of the path. Internal: not installed.
#pragma once

#include <span>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "dynchan/geometry.hpp"
#include "tangents.hpp"

namespace dynchan::funnel_detail {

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

/// Throws std::invalid_argument for a start, goal or circle that is not finite, a negative radius
/// (unless allowed) or a portal index out of range (path_assembly.cpp).
void check_inputs(Vec2 start, Vec2 goal, std::span<const Circle> circles, std::span<const Portal> portals,
                  bool allow_negative_radius);

/// The committed circles of the funnel over `portals` from `from` to `to`, with the pseudo-indices
/// of its ends replaced by from_index and to_index (funnel_chain.cpp).
std::vector<Node> funnel_nodes(Vec2 from, Vec2 to, std::span<const Circle> circles, std::span<const Portal> portals,
                               int from_index, int to_index);

/// Sets the wraps of the funnel's nodes and pulls the path taut around every circle at full radius
/// (tightener.cpp). Circles from index `real` on are pinches the path must pass. Returns false when
/// it gave up at its work bound (the path is finite either way).
bool tighten_path(Vec2 start, Vec2 goal, std::span<const Circle> circles, std::span<const Portal> portals, int real,
                  std::vector<Wrapped>& path);

}  // namespace dynchan::funnel_detail
