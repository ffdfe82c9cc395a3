// SPDX-License-Identifier: MIT
// Delaunay triangulation of the crowd and its dual graph, in the project's own types.
// CGAL is used inside triangulation.cpp only.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

/// Index of the outer face in face-neighbour fields.
inline constexpr int kOuterFace = -1;

/// A finite triangle, vertices counter-clockwise.
struct Face {
  std::array<int, 3> v{};         ///< Vertex indices (into the input points), counter-clockwise.
  std::array<int, 3> neighbor{};  ///< neighbor[i]: face across the edge opposite v[i], or kOuterFace.
};

/// Where a query point lies.
struct Location {
  int face = kOuterFace;  ///< A finite face containing the point (on an edge or vertex: one of them).
  bool on_boundary = false;  ///< True when the point lies on an edge or vertex of `face`.
};

/// Delaunay triangulation of a point set, exact predicates. Duplicate points are merged: one of
/// them (the one inserted first) is the vertex, duplicate_of() maps the others to it.
class Triangulation {
 public:
  /// An empty triangulation (no points, no faces).
  Triangulation();
  /// Triangulates the points. Fewer than three points, or collinear points, give no faces.
  explicit Triangulation(std::span<const Vec2> points);
  /// Triangulates a new point set, keeping this object's arrays (their capacity) for reuse: what a
  /// planner called at a high rate does, instead of allocating them anew each call.
  void assign(std::span<const Vec2> points);
  ~Triangulation();
  Triangulation(Triangulation&&) noexcept;
  Triangulation& operator=(Triangulation&&) noexcept;
  Triangulation(const Triangulation&) = delete;
  Triangulation& operator=(const Triangulation&) = delete;

  /// The finite faces. Dual graph: one node per face, plus the outer node (index faces().size()).
  [[nodiscard]] const std::vector<Face>& faces() const { return faces_; }
  /// Number of input points.
  [[nodiscard]] std::size_t num_points() const { return points_.size(); }
  /// The input points.
  [[nodiscard]] std::span<const Vec2> points() const { return points_; }
  /// For each input point: its own index if it is a vertex, else the index of the vertex it duplicates.
  [[nodiscard]] const std::vector<int>& duplicate_of() const { return duplicate_of_; }
  /// Dual-graph index of the outer face.
  [[nodiscard]] int outer_node() const { return static_cast<int>(faces_.size()); }
  /// Hull edges as (face, i): the edge of `face` opposite its vertex i borders the outer face.
  [[nodiscard]] const std::vector<std::array<int, 2>>& hull_edges() const { return hull_edges_; }
  /// Locates a point: a finite face containing it, or kOuterFace outside the convex hull.
  [[nodiscard]] Location locate(Vec2 p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Vec2> points_;
  std::vector<int> duplicate_of_;
  std::vector<Face> faces_;
  std::vector<std::array<int, 2>> hull_edges_;
};

/// Circumcircle of a face of the triangulation; a face too thin for its centre to be a finite
/// double gives radius 0 at its first vertex.
Circle circumcircle(const Triangulation& tri, int face);

}  // namespace dynchan
