// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <set>
#include <vector>

#include "dynchan/triangulation/triangulation.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

std::string dump(const std::vector<Vec2>& pts) {
  std::string s = "points:";
  for (const Vec2& p : pts) s += " (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")";
  return s;
}

int distinct_vertices(const Triangulation& t) {
  std::set<int> v(t.duplicate_of().begin(), t.duplicate_of().end());
  return static_cast<int>(v.size());
}

// Checks Euler's relation, adjacency symmetry, hull edges, CCW orientation and the empty-circle
// property against brute force.
void check_invariants(const std::vector<Vec2>& pts, const std::string& context) {
  const Triangulation t(pts);
  const auto& faces = t.faces();
  SCOPED_TRACE(context + " " + dump(pts));
  ASSERT_FALSE(faces.empty());
  const int v = distinct_vertices(t);
  const int f = static_cast<int>(faces.size());
  const int h = static_cast<int>(t.hull_edges().size());
  ASSERT_EQ((3 * f + h) % 2, 0);
  const int e = (3 * f + h) / 2;
  EXPECT_EQ(v - e + (f + 1), 2) << "Euler's relation with the outer face";
  for (int fi = 0; fi < f; ++fi) {
    const Face& face = faces[static_cast<std::size_t>(fi)];
    const Vec2 a = pts[static_cast<std::size_t>(face.v[0])];
    const Vec2 b = pts[static_cast<std::size_t>(face.v[1])];
    const Vec2 c = pts[static_cast<std::size_t>(face.v[2])];
    EXPECT_GT(cross(b - a, c - a), 0.0) << "face " << fi << " is counter-clockwise";
    for (int i = 0; i < 3; ++i) {
      const int n = face.neighbor[static_cast<std::size_t>(i)];
      if (n == kOuterFace) continue;
      const Face& other = faces[static_cast<std::size_t>(n)];
      int back = 0;
      for (int j = 0; j < 3; ++j) back += other.neighbor[static_cast<std::size_t>(j)] == fi;
      EXPECT_EQ(back, 1) << "adjacency of faces " << fi << " and " << n << " is symmetric";
      // They share exactly the edge opposite v[i].
      std::set<int> mine{face.v[(i + 1) % 3], face.v[(i + 2) % 3]};
      int shared = 0;
      for (int j = 0; j < 3; ++j) shared += mine.count(other.v[static_cast<std::size_t>(j)]);
      EXPECT_EQ(shared, 2);
    }
    // Empty circumcircle (Delaunay), with a relative tolerance for cocircular points.
    // The circumcentre is computed in doubles: allow a few ulps of the coordinates.
    const Circle cc = circumcircle(t, fi);
    const double scale = std::max({std::abs(a.x), std::abs(a.y), 1.0});
    const double slack = cc.radius * 1e-9 + 16.0 * scale * std::numeric_limits<double>::epsilon();
    for (std::size_t p = 0; p < pts.size(); ++p) {
      if (t.duplicate_of()[p] != static_cast<int>(p)) continue;
      EXPECT_GE(distance(pts[p], cc.center), cc.radius - slack) << "point " << p << " in circle of face " << fi;
    }
  }
  // Every hull edge borders the outer node, and only hull edges do.
  int outer_refs = 0;
  for (const Face& face : faces) {
    for (int n : face.neighbor) outer_refs += n == kOuterFace;
  }
  EXPECT_EQ(outer_refs, h);
  for (const auto& he : t.hull_edges()) {
    EXPECT_EQ(faces[static_cast<std::size_t>(he[0])].neighbor[static_cast<std::size_t>(he[1])], kOuterFace);
  }
  EXPECT_EQ(t.outer_node(), f);
}

TEST(Triangulation, InvariantsHoldOnRandomCrowds) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(200);
  testkit::Random rng(seed);
  for (int k = 0; k < count; ++k) {
    const int n = rng.integer(3, 80);
    std::vector<Vec2> pts;
    for (int i = 0; i < n; ++i) pts.push_back({rng.uniform(-10, 10), rng.uniform(-10, 10)});
    check_invariants(pts, "seed " + std::to_string(seed) + " crowd " + std::to_string(k));
  }
}

TEST(Triangulation, InvariantsHoldOnDegenerateCrowds) {
  // A grid: many cocircular quadruples.
  std::vector<Vec2> grid;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) grid.push_back({double(i), double(j)});
  }
  check_invariants(grid, "grid");
  // Duplicates and a collinear row plus one point off the line.
  std::vector<Vec2> dup{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {1, 0}, {2, 0}, {1.5, 1.0}, {1.5, 1.0}};
  check_invariants(dup, "duplicates");
  // Points on a circle.
  std::vector<Vec2> ring;
  for (int i = 0; i < 12; ++i) ring.push_back({std::cos(i * M_PI / 6), std::sin(i * M_PI / 6)});
  check_invariants(ring, "ring");
  // Tiny separations far from the origin.
  std::vector<Vec2> far{{1e6, 1e6}, {1e6 + 1e-9, 1e6}, {1e6, 1e6 + 2e-9}, {1e6 + 3.0, 1e6 + 1.0}};
  check_invariants(far, "far and tiny");
}

TEST(Triangulation, FewerThanThreeOrCollinearPointsGiveNoFaces) {
  for (const std::vector<Vec2>& pts : std::vector<std::vector<Vec2>>{
           {}, {{1, 1}}, {{0, 0}, {1, 0}}, {{0, 0}, {1, 1}, {2, 2}, {3, 3}}, {{2, 2}, {2, 2}, {2, 2}}}) {
    const Triangulation t(pts);
    EXPECT_TRUE(t.faces().empty()) << dump(pts);
    EXPECT_EQ(t.locate({0.5, 0.5}).face, kOuterFace);
    EXPECT_EQ(t.outer_node(), 0);
  }
}

TEST(Triangulation, DuplicatePointsMapToOneVertex) {
  const std::vector<Vec2> pts{{0, 0}, {4, 0}, {0, 4}, {4, 0}, {0, 0}};
  const Triangulation t(pts);
  ASSERT_EQ(t.faces().size(), 1u);
  EXPECT_EQ(t.duplicate_of()[3], t.duplicate_of()[1]);
  EXPECT_EQ(t.duplicate_of()[4], t.duplicate_of()[0]);
  EXPECT_EQ(distinct_vertices(t), 3);
}

TEST(Triangulation, AssignGivesWhatAFreshTriangulationGives) {
  // One object reused across point sets of every kind (larger, smaller, degenerate, duplicates)
  // must answer exactly as a new one built on the same points.
  const std::uint64_t seed = testkit::test_seed();
  testkit::Random rng(seed + 7);
  Triangulation reused;
  EXPECT_TRUE(reused.faces().empty());
  for (int k = 0; k < testkit::test_count(100); ++k) {
    std::vector<Vec2> pts;
    const int n = rng.integer(0, 200);
    const bool collinear = k % 7 == 3;
    for (int i = 0; i < n; ++i) {
      const double x = rng.uniform(0, 30);
      pts.push_back({x, collinear ? 2.0 * x : rng.uniform(0, 30)});
      if (k % 5 == 1 && i % 4 == 0) pts.push_back(pts.back());  // duplicates
    }
    reused.assign(pts);
    const Triangulation fresh(pts);
    SCOPED_TRACE("case " + std::to_string(k) + " seed " + std::to_string(seed) + " " + dump(pts));
    ASSERT_EQ(reused.faces().size(), fresh.faces().size());
    for (std::size_t f = 0; f < fresh.faces().size(); ++f) {
      EXPECT_EQ(reused.faces()[f].v, fresh.faces()[f].v);
      EXPECT_EQ(reused.faces()[f].neighbor, fresh.faces()[f].neighbor);
    }
    EXPECT_EQ(reused.duplicate_of(), fresh.duplicate_of());
    EXPECT_EQ(reused.hull_edges(), fresh.hull_edges());
    EXPECT_EQ(reused.num_points(), fresh.num_points());
    const Vec2 q{rng.uniform(0, 30), rng.uniform(0, 30)};
    EXPECT_EQ(reused.locate(q).face, fresh.locate(q).face);
    if (testing::Test::HasFailure()) return;
  }
}

TEST(Triangulation, LocateAgreesWithBruteForce) {
  const std::uint64_t seed = testkit::test_seed();
  testkit::Random rng(seed + 1);
  std::vector<Vec2> pts;
  for (int i = 0; i < 60; ++i) pts.push_back({rng.uniform(0, 20), rng.uniform(0, 20)});
  const Triangulation t(pts);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 q{rng.uniform(-2, 22), rng.uniform(-2, 22)};
    const Location loc = t.locate(q);
    int brute = kOuterFace;
    for (std::size_t f = 0; f < t.faces().size(); ++f) {
      const Face& face = t.faces()[f];
      bool inside = true;
      for (int i = 0; i < 3; ++i) {
        const Vec2 a = pts[static_cast<std::size_t>(face.v[static_cast<std::size_t>(i)])];
        const Vec2 b = pts[static_cast<std::size_t>(face.v[static_cast<std::size_t>((i + 1) % 3)])];
        inside = inside && cross(b - a, q - a) >= 0.0;
      }
      if (inside) brute = static_cast<int>(f);
    }
    ASSERT_EQ(loc.face, brute) << "seed " << seed << " query (" << q.x << ", " << q.y << ")";
  }
}

TEST(Triangulation, LocateOnAVertexOrEdgeReturnsAnIncidentFace) {
  const std::vector<Vec2> pts{{0, 0}, {4, 0}, {0, 4}, {4, 4}};
  const Triangulation t(pts);
  const Location on_vertex = t.locate({0, 0});
  ASSERT_NE(on_vertex.face, kOuterFace);
  EXPECT_TRUE(on_vertex.on_boundary);
  const Location on_hull_edge = t.locate({2, 0});
  ASSERT_NE(on_hull_edge.face, kOuterFace);
  EXPECT_TRUE(on_hull_edge.on_boundary);
  EXPECT_EQ(t.locate({5, 5}).face, kOuterFace);
}

TEST(Triangulation, CircumcircleOfARightTriangleHasItsCentreOnTheHypotenuse) {
  const std::vector<Vec2> pts{{0, 0}, {4, 0}, {0, 3}};
  const Triangulation t(pts);
  const Circle c = circumcircle(t, 0);
  EXPECT_NEAR(c.center.x, 2.0, 1e-12);
  EXPECT_NEAR(c.center.y, 1.5, 1e-12);
  EXPECT_NEAR(c.radius, 2.5, 1e-12);
}

TEST(Triangulation, RejectsNonFinitePoints) {
  const std::vector<Vec2> pts{{0, 0}, {NAN, 0}, {0, 1}};
  EXPECT_THROW(Triangulation{pts}, std::invalid_argument);
}

}  // namespace
}  // namespace dynchan
