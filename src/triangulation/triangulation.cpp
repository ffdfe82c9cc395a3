// SPDX-License-Identifier: MIT
// The only translation unit that sees CGAL: Delaunay triangulation with exact predicates,
// copied into the project's own face arrays.
#include "dynchan/triangulation/triangulation.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace dynchan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using Point = Kernel::Point_2;

}  // namespace

struct Triangulation::Impl {
  Delaunay dt;
  std::vector<std::pair<Point, int>> input;  // the points with their indices, in insertion order
  std::vector<Delaunay::Face_handle> finite;  // the finite faces, in the order they are numbered

  /// The points into `input`, with their indices, in the order they are inserted: the extremes
  /// first, the rest along a Hilbert curve.
  void order_input(std::span<const Vec2> points) {
    // Sort the points along a Hilbert curve, carrying their indices with them (no indirection), then
    // insert each with the previous vertex as the location hint: CGAL's fast path for range insertion.
    input.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
      input.emplace_back(Point(points[i].x, points[i].y), static_cast<int>(i));
    }
    // The points extreme in x and y go first: then the hull is (nearly) final from the start and
    // the others land inside it, which CGAL inserts faster than points outside the hull. With a
    // planner's anchors (the workspace corners around the crowd) these are the anchors.
    std::size_t front = 0;
    if (input.size() > 8) {
      const auto extreme = [&](auto better) {
        std::size_t best = front;
        for (std::size_t i = front + 1; i < input.size(); ++i) {
          if (better(input[i].first, input[best].first)) best = i;
        }
        std::swap(input[front], input[best]);
        ++front;
      };
      extreme([](const Point& a, const Point& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
      extreme([](const Point& a, const Point& b) { return a.x() > b.x() || (a.x() == b.x() && a.y() > b.y()); });
      extreme([](const Point& a, const Point& b) { return a.y() < b.y() || (a.y() == b.y() && a.x() > b.x()); });
      extreme([](const Point& a, const Point& b) { return a.y() > b.y() || (a.y() == b.y() && a.x() < b.x()); });
    }
    using PointOf = CGAL::First_of_pair_property_map<std::pair<Point, int>>;
    CGAL::spatial_sort(input.begin() + static_cast<std::ptrdiff_t>(front), input.end(),
                       CGAL::Spatial_sort_traits_adapter_2<Kernel, PointOf>());
  }

  /// Inserts `input` into dt, each point with the previous vertex as the hint; duplicate_of[i]
  /// gets the index of the vertex at point i (i itself unless an earlier point is there).
  void insert_input(std::vector<int>& duplicate_of) {
    Delaunay::Vertex_handle hint;
    for (const auto& [point, index] : input) {
      const std::size_t before = dt.number_of_vertices();
      const Delaunay::Face_handle near = hint == Delaunay::Vertex_handle() ? Delaunay::Face_handle() : hint->face();
      const Delaunay::Vertex_handle v = dt.insert(point, near);
      if (dt.number_of_vertices() > before) v->info() = index;  // a new vertex
      duplicate_of[static_cast<std::size_t>(index)] = v->info();
      hint = v;
    }
  }

  /// The finite faces numbered and copied into the project's arrays, with the edges on the hull.
  void copy_faces(std::vector<Face>& faces, std::vector<std::array<int, 2>>& hull_edges) {
    faces.reserve(dt.number_of_faces());
    // Number the finite faces; infinite ones get kOuterFace, so that a neighbour's number needs no
    // infiniteness test. The finite ones are kept in that order, so that copying them needs no
    // second walk through CGAL's face container.
    finite.clear();
    for (auto f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) {
      if (dt.is_infinite(f)) {
        f->info() = kOuterFace;
      } else {
        f->info() = static_cast<int>(finite.size());
        finite.push_back(f);
      }
    }
    for (const Delaunay::Face_handle f : finite) {
      Face face;
      for (int i = 0; i < 3; ++i) {
        face.v[static_cast<std::size_t>(i)] = f->vertex(i)->info();
        const int n = f->neighbor(i)->info();
        face.neighbor[static_cast<std::size_t>(i)] = n;
        if (n == kOuterFace) hull_edges.push_back({f->info(), i});
      }
      faces.push_back(face);
    }
  }
};

Triangulation::Triangulation() : impl_(std::make_unique<Impl>()) {}

Triangulation::Triangulation(std::span<const Vec2> points) : Triangulation() { assign(points); }

void Triangulation::assign(std::span<const Vec2> points) {
  for (const Vec2& p : points) {
    if (!is_finite(p)) throw std::invalid_argument("triangulation: non-finite point");
  }
  points_.assign(points.begin(), points.end());
  faces_.clear();
  hull_edges_.clear();
  impl_->dt.clear();
  impl_->order_input(points_);
  duplicate_of_.assign(points_.size(), -1);
  impl_->insert_input(duplicate_of_);
  if (impl_->dt.dimension() < 2) return;
  impl_->copy_faces(faces_, hull_edges_);
}

Triangulation::~Triangulation() = default;
Triangulation::Triangulation(Triangulation&&) noexcept = default;
Triangulation& Triangulation::operator=(Triangulation&&) noexcept = default;

Location Triangulation::locate(Vec2 p) const {
  const Delaunay& dt = impl_->dt;
  if (dt.dimension() < 2 || !is_finite(p)) return {};
  Delaunay::Locate_type type{};
  int li = 0;
  auto f = dt.locate(Point(p.x, p.y), type, li);
  switch (type) {
    case Delaunay::FACE:
      return {f->info(), false};
    case Delaunay::EDGE:
    case Delaunay::VERTEX: {
      // On an edge or a vertex: any finite incident face will do.
      if (!dt.is_infinite(f)) return {f->info(), true};
      if (type == Delaunay::EDGE) {
        const auto n = f->neighbor(li);
        if (!dt.is_infinite(n)) return {n->info(), true};
      } else {
        auto circ = dt.incident_faces(f->vertex(li));
        const auto done = circ;
        do {
          if (!dt.is_infinite(circ)) return {circ->info(), true};
        } while (++circ != done);
      }
      return {};
    }
    case Delaunay::OUTSIDE_CONVEX_HULL:
    case Delaunay::OUTSIDE_AFFINE_HULL:
      return {};
  }
  return {};
}

Circle circumcircle(const Triangulation& tri, int face) {
  const Face& f = tri.faces().at(static_cast<std::size_t>(face));
  const Vec2 a = tri.points()[static_cast<std::size_t>(f.v[0])];
  const Vec2 b = tri.points()[static_cast<std::size_t>(f.v[1])];
  const Vec2 c = tri.points()[static_cast<std::size_t>(f.v[2])];
  // Centre relative to a, from the perpendicular bisectors (exact enough for reporting), with the
  // edges scaled to about unit length first so that subnormal or huge offsets neither underflow
  // nor overflow. A face too thin for doubles (centre beyond range) reports radius 0 at a.
  const Vec2 ab_raw = b - a;
  const Vec2 ac_raw = c - a;
  const double scale = std::max({std::abs(ab_raw.x), std::abs(ab_raw.y), std::abs(ac_raw.x), std::abs(ac_raw.y)});
  if (!(scale > 0.0) || !std::isfinite(scale)) return {a, 0.0};
  const Vec2 ab = ab_raw / scale;
  const Vec2 ac = ac_raw / scale;
  const double d = 2.0 * cross(ab, ac);
  if (d == 0.0) return {a, 0.0};
  const double ab2 = norm_sq(ab);
  const double ac2 = norm_sq(ac);
  const Vec2 rel{(ac.y * ab2 - ab.y * ac2) / d, (ab.x * ac2 - ac.x * ab2) / d};  // in units of scale
  const Circle circle{a + rel * scale, norm(rel) * scale};
  if (!is_finite(circle.center) || !std::isfinite(circle.radius)) return {a, 0.0};
  return circle;
}

}  // namespace dynchan
