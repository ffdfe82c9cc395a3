// SPDX-License-Identifier: MIT
// Brute-force reference for shortest paths among disks: the tangent (visibility) graph.
#pragma once

#include <span>

#include "dynchan/geometry.hpp"

namespace dynchan::testkit {

/// Length of the globally shortest path from start to goal that enters no obstacle disk's
/// interior (touching a disk is allowed), or +infinity when there is none (also when start or
/// goal lies strictly inside a disk). Built as the classic tangent graph: nodes are start, goal
/// and the tangent points on the circles (the four common tangents of every pair, the two from
/// start and from goal to every circle); edges are the tangent segments that cut no disk and the
/// arcs between consecutive tangent points on a circle that run through no other disk; Dijkstra.
/// O(n^3) for n disks: a few milliseconds for 50 disks. Throws std::invalid_argument for
/// non-finite input or negative radii.
double reference_shortest_path(Vec2 start, Vec2 goal, std::span<const Circle> obstacles);

}  // namespace dynchan::testkit
