// SPDX-License-Identifier: MIT
// make_circles_consistent() (src/funnel/consistency.cpp): random sets of circles and hand cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "testkit/funnel_channels.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using testkit::check_path_properties;
using testkit::describe;

// One random set of circles and portals (not necessarily a channel) from case_seed: after
// make_circles_consistent() every condition it promises holds.
void expect_consistent_random_case(std::uint64_t case_seed) {
  testkit::Random rng(case_seed);
  std::vector<Circle> circles;
  const int n = rng.integer(2, 12);
  for (int i = 0; i < n; ++i) {
    circles.push_back({{rng.uniform(-3, 3), rng.uniform(-3, 3)}, rng.uniform(0, 1) < 0.1 ? -1.0 : rng.uniform(0, 3)});
  }
  std::vector<Portal> portals;
  for (int i = rng.integer(0, 15); i > 0; --i) portals.push_back({rng.integer(0, n - 1), rng.integer(0, n - 1)});
  const Vec2 start{rng.uniform(-3, 3), rng.uniform(-3, 3)};
  const Vec2 goal{rng.uniform(-3, 3), rng.uniform(-3, 3)};
  std::vector<Circle> fixed = circles;
  make_circles_consistent(start, goal, fixed, portals);
  const auto fail = [&] { return "seed " + std::to_string(case_seed); };
  for (int i = 0; i < n; ++i) {
    const Circle& c = fixed[static_cast<std::size_t>(i)];
    ASSERT_GE(c.radius, 0.0) << fail();
    ASSERT_LE(c.radius, std::max(0.0, circles[static_cast<std::size_t>(i)].radius)) << fail();
    ASSERT_LE(c.radius, distance(c.center, start) * (1 + 1e-12)) << fail();
    ASSERT_LE(c.radius, distance(c.center, goal) * (1 + 1e-12)) << fail();
  }
  int last_left = -1;
  int last_right = -1;
  for (const Portal& p : portals) {
    const Circle& l = fixed[static_cast<std::size_t>(p.left)];
    const Circle& r = fixed[static_cast<std::size_t>(p.right)];
    if (p.left != p.right) {
      ASSERT_LE(l.radius + r.radius, distance(l.center, r.center) * (1 + 1e-9) + 1e-15) << fail();
    }
    for (auto [last, now] : {std::pair{last_left, p.left}, std::pair{last_right, p.right}}) {
      if (last >= 0 && last != now) {
        const Circle& a = fixed[static_cast<std::size_t>(last)];
        const Circle& b = fixed[static_cast<std::size_t>(now)];
        ASSERT_LE(std::abs(a.radius - b.radius), distance(a.center, b.center) * (1 + 1e-9) + 1e-15) << fail();
      }
    }
    last_left = p.left;
    last_right = p.right;
  }
  // No left end overlaps a right end, of any two portals.
  for (const Portal& p : portals) {
    for (const Portal& q : portals) {
      if (p.left == q.right) continue;
      const Circle& l = fixed[static_cast<std::size_t>(p.left)];
      const Circle& r = fixed[static_cast<std::size_t>(q.right)];
      ASSERT_LE(l.radius + r.radius, distance(l.center, r.center) * (1 + 1e-9) + 1e-15) << fail();
    }
  }
  // Portals g before h sharing an end v, with a portal between them that does not have v: the
  // other end of each keeps off the other's free gap.
  const auto has = [](const Portal& p, int v) { return p.left == v || p.right == v; };
  for (std::size_t g = 0; g < portals.size(); ++g) {
    for (std::size_t h = g + 2; h < portals.size(); ++h) {
      for (const int v : {portals[g].left, portals[g].right}) {
        if (!has(portals[h], v)) continue;
        bool leaves = false;
        for (std::size_t m = g + 1; m < h; ++m) leaves = leaves || !has(portals[m], v);
        if (!leaves) continue;
        for (const auto& [from, to] : {std::pair{g, h}, std::pair{h, g}}) {
          const Portal& own = portals[from];
          const Portal& other = portals[to];
          const int x = own.left == v ? own.right : own.left;
          if (has(other, x)) continue;
          const Circle& a = fixed[static_cast<std::size_t>(other.left)];
          const Circle& b = fixed[static_cast<std::size_t>(other.right)];
          const double len = distance(a.center, b.center);
          if (!(len > a.radius + b.radius)) continue;  // No free gap.
          const Vec2 u = (b.center - a.center) / len;
          const Circle& c = fixed[static_cast<std::size_t>(x)];
          ASSERT_GE(distance_to_segment(c.center, a.center + u * a.radius, b.center - u * b.radius), c.radius)
              << fail() << ": circle " << x << " closes the gap of portal " << to;
        }
      }
    }
  }
  // Whatever it left behind, the funnel gives a finite path from start to goal.
  const FunnelPath path = funnel_path(start, goal, fixed, portals);
  ASSERT_TRUE(std::isfinite(path.length_m)) << fail();
  ASSERT_EQ(path.pieces.front().from, start) << fail();
  ASSERT_EQ(path.pieces.back().to, goal) << fail();
  for (const Vec2& s : sample_path(path, 0.05)) ASSERT_TRUE(is_finite(s)) << fail();
}

TEST(MakeCirclesConsistent, OnlyShrinksAndMakesEveryConditionHold) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(1000);
  for (int k = 0; k < count; ++k) {
    expect_consistent_random_case(seed + static_cast<std::uint64_t>(k));
    if (HasFatalFailure()) return;
  }
}

TEST(MakeCirclesConsistent, TwoCirclesClosingEachOthersGapSettle) {
  // Case seed 141: circles 3 and 6 each reach the gap of a portal the other is an end of, near
  // that end. Shrinking each alone to keep off the gap let the other's gap grow towards it: they
  // chased each other by a micrometre a pass and were still 0.5 um into a gap after 200 passes.
  expect_consistent_random_case(141);
}

TEST(MakeCirclesConsistent, SeparatesEveryLeftAndRightEndAmongManyGateEnds) {
  // Enough gate ends (more than a few dozen) that the overlapping left/right pairs are found by
  // the sweep, not by trying every pair: none may be missed.
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(300);
  for (int k = 0; k < count; ++k) {
    testkit::Random rng(seed + 7919u * static_cast<std::uint64_t>(k));
    std::vector<Circle> circles;
    const int n = rng.integer(40, 160);
    const double side = rng.uniform(5, 40);
    for (int i = 0; i < n; ++i) {
      circles.push_back({{rng.uniform(0, side), rng.uniform(0, side * rng.uniform(0.05, 1))}, rng.uniform(0, 2.5)});
    }
    std::vector<Portal> portals;
    for (int i = rng.integer(40, 200); i > 0; --i) portals.push_back({rng.integer(0, n - 1), rng.integer(0, n - 1)});
    std::vector<Circle> fixed = circles;
    make_circles_consistent({-1, -1}, {side + 1, -1}, fixed, portals);
    std::vector<int> sides(static_cast<std::size_t>(n), 0);
    for (const Portal& p : portals) {
      sides[static_cast<std::size_t>(p.left)] |= 1;
      sides[static_cast<std::size_t>(p.right)] |= 2;
    }
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        if (a == b || (sides[static_cast<std::size_t>(a)] & 1) == 0 || (sides[static_cast<std::size_t>(b)] & 2) == 0) continue;
        const Circle& l = fixed[static_cast<std::size_t>(a)];
        const Circle& r = fixed[static_cast<std::size_t>(b)];
        ASSERT_LE(l.radius + r.radius, distance(l.center, r.center) * (1 + 1e-9) + 1e-15)
            << "case " << k << " (seed " << seed << "): left " << a << ", right " << b;
      }
    }
  }
}

TEST(MakeCirclesConsistent, LeavesConsistentCirclesAlone) {
  std::vector<Circle> circles{{{0, 1}, 0.5}, {{0, -1}, 0.5}, {{1, 1}, 0.7}};
  const std::vector<Circle> before = circles;
  make_circles_consistent({-1, 0}, {2, 0}, circles, std::vector<Portal>{{0, 1}, {2, 1}});
  for (std::size_t i = 0; i < circles.size(); ++i) EXPECT_EQ(circles[i].radius, before[i].radius);
}

TEST(MakeCirclesConsistent, KeepsACircleThatReachesAcrossTheNeighbouringPortal) {
  // Circle 2, the third vertex of the first triangle, reaches within 1.118 m of the gap of portal
  // (0, 1) with radius 1.2: the circles are consistent (no start/goal inside, no portal overlap,
  // no swallowing), so none is shrunk, and the funnel must wrap circle 2 at its full radius.
  std::vector<Circle> circles{{{0, 1}, 0.5}, {{0, -1}, 0.5}, {{1, 1}, 1.2}, {{2, -1}, 0.3}};
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}};
  const std::vector<Circle> before = circles;
  const Vec2 start{-2, 0.4};
  const Vec2 goal{3.5, 0.2};
  make_circles_consistent(start, goal, circles, portals);
  for (std::size_t i = 0; i < circles.size(); ++i) EXPECT_EQ(circles[i].radius, before[i].radius) << i;
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  EXPECT_EQ(check_path_properties({start, goal, circles, portals, {}}, path), "") << describe(path);
  bool wraps_two = false;
  for (const PathPiece& p : path.pieces) wraps_two |= p.kind == PathPiece::Kind::arc && p.circle == 2;
  EXPECT_TRUE(wraps_two) << describe(path);
}

TEST(MakeCirclesConsistent, ShrinksALeftAndARightCircleOfDifferentPortalsToTouchingInProportion) {
  // A corridor heading east: left circle 0 and right circle 3 (the far vertex of the second
  // triangle) are the ends of no common portal, yet the path runs between them, and they overlap
  // by 0.027 m. Both shrink by the same factor, as a portal's two ends do, to touching, and the
  // path passes through the point where they touch.
  std::vector<Circle> circles{{{0, 1}, 1.0}, {{0, -1.5}, 0.3}, {{3, 1.2}, 0.2}, {{2.2, -1}, 2.0}};
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}};
  const Vec2 start{-1.5, -0.3};
  const Vec2 goal{4.5, 0.3};
  make_circles_consistent(start, goal, circles, portals);
  const double len = distance(circles[0].center, circles[3].center);
  EXPECT_NEAR(circles[0].radius, 1.0 * len / 3.0, 1e-12);
  EXPECT_NEAR(circles[3].radius, 2.0 * len / 3.0, 1e-12);
  EXPECT_EQ(circles[1].radius, 0.3);
  EXPECT_EQ(circles[2].radius, 0.2);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  EXPECT_EQ(check_path_properties({start, goal, circles, portals, {}}, path), "") << describe(path);
  const Vec2 touch = lerp(circles[0].center, circles[3].center, 1.0 / 3.0);
  bool through = false;
  for (const PathPiece& p : path.pieces) through = through || distance(p.to, touch) < 1e-9;
  EXPECT_TRUE(through) << describe(path);
}

}  // namespace
}  // namespace dynchan
