// SPDX-License-Identifier: MIT
// The shortest path through a channel that keeps a clearance circle around every gate end:
// the funnel algorithm over circles of Demyen & Buro (2006), with circles of unequal radii.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

/// One gate of the channel as the funnel sees it: indices into the circle array of its left and
/// right end, seen in the direction of travel. Consecutive portals share one end or the other.
struct Portal {
  int left = 0;
  int right = 0;
};

/// A piece of the exact path: a straight segment or an arc around one circle.
struct PathPiece {
  enum class Kind { segment, arc };
  Kind kind = Kind::segment;
  Vec2 from;               ///< Start point (m).
  Vec2 to;                 ///< End point (m).
  int circle = -1;         ///< Arc: index of the circle it wraps; -1 for segments.
  Vec2 center;             ///< Arc: centre of that circle.
  double radius = 0.0;     ///< Arc: its radius (m).
  double sweep_rad = 0.0;  ///< Arc: signed swept angle, > 0 counter-clockwise (rad).

  /// Length of the piece (m).
  [[nodiscard]] double length() const;
  /// The point at arc length s from `from`, s in [0, length()].
  [[nodiscard]] Vec2 point_at(double s) const;
};

/// The exact path: alternating segments and arcs from start to goal.
struct FunnelPath {
  std::vector<PathPiece> pieces;  ///< In order; each piece starts where the previous one ended.
  double length_m = 0.0;          ///< Sum of the pieces' lengths.
  /// False when the tightening pass gave up at its work bound (degenerate channels of thousands of
  /// gates): the pieces are finite and join start to goal, but may enter circles.
  bool settled = true;
};

/// Shrinks circles (never grows them) only as far as a funnel path needs: start and goal lie
/// outside every circle; no left circle overlaps a right circle, whether they are the two ends of
/// one portal or of different ones (the path runs between them: both shrink in proportion, to
/// touching, where it then passes); no circle swallows the next distinct one on the same side;
/// and where the channel leaves a gate end and comes back to it (portals g and, later, h share
/// an end, some portal between them does not), the other end's circle of g keeps 1 um off h's
/// gap and vice versa (else it would close the corner between them, and the path would cross h
/// there, out of order). Nothing else is shrunk: a circle reaching across a neighbouring portal
/// keeps its radius (the funnel wraps it). Radii stay >= 0. Throws std::invalid_argument for
/// non-finite input or a portal index out of range.
void make_circles_consistent(Vec2 start, Vec2 goal, std::span<Circle> circles,
                             std::span<const Portal> portals);

/// Shortest path from start to goal that crosses the portals in order, passing each portal's left
/// circle on its left and its right circle on its right, and entering no circle of `circles` at
/// its full radius (also circles it meets out of strip order: overlapping same-side neighbours,
/// a circle behind a bigger one, a circle of a channel that folds back). A portal whose circles
/// touch is passed at the touching point. A radius-0 circle (a static anchor) is a point kept on
/// its side like any other; where the path touches one (it bends there, or a pinch lies on it)
/// the path passes through the point exactly, so that gates ending there are crossed. Requires
/// consistent circles (see above): circles of opposite sides that overlap cannot both be kept,
/// and are not. With no portals the path is the straight segment. Throws std::invalid_argument for non-finite
/// input, negative radii or a portal index out of range.
FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals);

/// A point the path must pass through where it crosses portal `portal` (an index into the
/// portals), as it passes a pinch.
struct PortalWaypoint {
  std::size_t portal = 0;
  Vec2 point;
};

/// The same, through the given waypoints (sorted by portal, at most one per portal): the path is
/// the shortest one that crosses the portals in order and passes each waypoint at its portal. For
/// a channel the funnel above gets wrong (see first_uncrossed_portal): a waypoint in the gap of a
/// portal it missed brings the path back through that portal. Throws as above, and for a waypoint
/// that is not finite or names a portal out of range or out of order.
FunnelPath funnel_path(Vec2 start, Vec2 goal, std::span<const Circle> circles,
                       std::span<const Portal> portals, std::span<const PortalWaypoint> through);

/// The first portal that the polyline does not cross, in order: walking along it, the first
/// portal whose segment between its two circles' centres is not met at or after where the
/// polyline met the one before (ends included). None when every portal is crossed in order.
std::optional<std::size_t> first_uncrossed_portal(std::span<const Vec2> polyline, std::span<const Circle> circles,
                                                  std::span<const Portal> portals);

/// True when the polyline crosses every portal (its segment between its two circles' centres)
/// and each portal's first crossing comes at or after the one before's first crossing. Stricter
/// than first_uncrossed_portal, which looks for each crossing only after the one before: a path
/// that leaves the channel round a circle reaching across a later portal, and comes back, crosses
/// that portal early and fails here.
bool crosses_portals_in_order(std::span<const Vec2> polyline, std::span<const Circle> circles,
                              std::span<const Portal> portals);

/// True when no point of the polyline lies more than tolerance_m inside a circle (of those
/// circles with radius > tolerance_m).
bool keeps_circles(std::span<const Vec2> polyline, std::span<const Circle> circles, double tolerance_m);

/// The indices, ascending, of the circles that keeps_circles() would find the polyline inside (of
/// those with radius > tolerance_m): one pass over the polyline for all of them.
void cut_circles(std::span<const Vec2> polyline, std::span<const Circle> circles, double tolerance_m,
                 std::vector<std::size_t>& cut);

/// One waypoint for each portal whose segment has a stretch that no circle of radius > 0 covers
/// (any circle, not only the portal's own two): the middle of its longest such stretch, in
/// portal order. A path through them all crosses every portal in order at those points (it may
/// still cross one earlier, elsewhere: crosses_portals_in_order tells): what plan() falls back to
/// where the funnel's own path strays (see above). A portal covered end to end gets none.
void free_waypoints(std::span<const Circle> circles, std::span<const Portal> portals,
                    std::vector<PortalWaypoint>& out);

/// Points along the path at most step_m apart (and at most a quarter turn apart along an arc, so
/// that the polyline keeps every wrapped circle's centre on its side), including both ends and
/// every piece's ends.
/// Throws std::invalid_argument unless step_m > 0 (and the samples would number at most 5e7).
std::vector<Vec2> sample_path(const FunnelPath& path, double step_m);

/// The number of equal stretches (of arc length) sample_path splits piece p into: at least one, at
/// most step_m long, and along an arc at most a quarter turn each. step_m > 0.
double sample_stretches(const PathPiece& p, double step_m);

}  // namespace dynchan
