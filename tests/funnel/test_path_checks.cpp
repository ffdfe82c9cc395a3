// SPDX-License-Identifier: MIT
// The checks of a path against a channel (src/funnel/path_checks.cpp) against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "testkit/funnel_channels.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {


TEST(FirstUncrossedPortal, FindsTheFirstPortalAPolylineMissesInOrder) {
  const std::vector<Circle> circles{{{2, 1}, 0.3}, {{2, -1}, 0.3}, {{4, 1}, 0.3},
                                    {{4, -1}, 0.3}, {{6, 1}, 0.3}, {{6, -1}, 0.3}};
  const std::vector<Portal> portals{{0, 1}, {2, 3}, {4, 5}};
  const std::vector<Vec2> straight{{0, 0}, {3, 0}, {8, 0}};
  EXPECT_EQ(first_uncrossed_portal(straight, circles, portals), std::nullopt);
  // Round the middle gate's upper end: crosses its line beyond (4, 1), not the gate.
  const std::vector<Vec2> around{{0, 0}, {3, 0}, {3.5, 2}, {4.5, 2}, {5, 0}, {8, 0}};
  EXPECT_EQ(first_uncrossed_portal(around, circles, portals), std::optional<std::size_t>{1});
  // Through an end point counts (a path through a pinch at an anchor).
  const std::vector<Vec2> via_end{{0, 0}, {4, 1}, {8, 0}};
  EXPECT_EQ(first_uncrossed_portal(via_end, circles, portals), std::nullopt);
  // The last gate crossed first (round the others above and back west through it), then the
  // others, then not again: the last is missed.
  const std::vector<Vec2> back{{0, 0}, {0, 3}, {7, 3}, {7, 0}, {5, 0}, {5, -3}, {1, -3}, {1, 0}, {4.5, 0}, {4.5, 3}, {8, 3}};
  EXPECT_EQ(first_uncrossed_portal(back, circles, portals), std::optional<std::size_t>{2});
  EXPECT_EQ(first_uncrossed_portal(straight, circles, {}), std::nullopt);
}

TEST(CrossesPortalsInOrder, AsksThatEachPortalIsFirstCrossedAfterTheOneBefore) {
  const std::vector<Circle> circles{{{2, 1}, 0.3}, {{2, -1}, 0.3}, {{4, 1}, 0.3},
                                    {{4, -1}, 0.3}, {{6, 1}, 0.3}, {{6, -1}, 0.3}};
  const std::vector<Portal> portals{{0, 1}, {2, 3}, {4, 5}};
  const std::vector<Vec2> straight{{0, 0}, {3, 0}, {8, 0}};
  EXPECT_TRUE(crosses_portals_in_order(straight, circles, portals));
  EXPECT_TRUE(crosses_portals_in_order(straight, circles, {}));
  // Round the others below, west through the last gate, back above and through all three: each is
  // crossed in order on the last leg (first_uncrossed_portal finds none missed), but the last gate
  // was crossed first.
  const std::vector<Vec2> early{{0, 0}, {0, -3}, {7, -3}, {7, 0}, {5, 0}, {5, 3}, {1, 3}, {1, 0}, {8, 0}};
  EXPECT_EQ(first_uncrossed_portal(early, circles, portals), std::nullopt);
  EXPECT_FALSE(crosses_portals_in_order(early, circles, portals));
  // A gate not crossed at all.
  const std::vector<Vec2> around{{0, 0}, {3, 0}, {3.5, 2}, {4.5, 2}, {5, 0}, {8, 0}};
  EXPECT_FALSE(crosses_portals_in_order(around, circles, portals));
  // Through a shared end point, and along a polyline of thousands of points (many runs of boxes):
  // the same answers as point by point.
  const std::vector<Vec2> via_end{{0, 0}, {4, 1}, {8, 0}};
  EXPECT_TRUE(crosses_portals_in_order(via_end, circles, portals));
  std::vector<Vec2> fine;
  for (int i = 0; i <= 4000; ++i) fine.push_back({8.0 * i / 4000.0, 0.0});
  EXPECT_TRUE(crosses_portals_in_order(fine, circles, portals));
  std::vector<Vec2> fine_early;
  for (std::size_t i = 0; i + 1 < early.size(); ++i) {
    for (int j = 0; j < 500; ++j) fine_early.push_back(early[i] + (early[i + 1] - early[i]) * (j / 500.0));
  }
  fine_early.push_back(early.back());
  EXPECT_FALSE(crosses_portals_in_order(fine_early, circles, portals));
  EXPECT_FALSE(crosses_portals_in_order(std::vector<Vec2>{{0, 0}}, circles, portals));
}

TEST(KeepsCircles, FindsAPointInsideACircleBeyondTheTolerance) {
  const std::vector<Circle> circles{{{2, 1}, 0.3}, {{2, -1}, 0.3}, {{5, 0}, 0.0}};
  EXPECT_TRUE(keeps_circles(std::vector<Vec2>{{0, 0}, {5, 0}, {8, 0}}, circles, 1e-6));  // radius 0: no circle
  EXPECT_FALSE(keeps_circles(std::vector<Vec2>{{0, 0}, {2, 0.8}, {8, 0}}, circles, 1e-6));
  EXPECT_TRUE(keeps_circles(std::vector<Vec2>{{0, 0}, {2, 0.7 + 0.5e-6}, {8, 0}}, circles, 1e-6));
  EXPECT_FALSE(keeps_circles(std::vector<Vec2>{{0, 0}, {2, 0.7 + 2e-6}, {8, 0}}, circles, 1e-6));
  EXPECT_FALSE(keeps_circles(std::vector<Vec2>{{2, -0.9}}, circles, 1e-6));
  EXPECT_TRUE(keeps_circles(std::vector<Vec2>{}, circles, 1e-6));
  // Thousands of points (many runs of boxes), the one inside the circle last.
  std::vector<Vec2> fine;
  for (int i = 0; i < 3000; ++i) fine.push_back({-10.0 + 0.001 * i, 0.0});
  EXPECT_TRUE(keeps_circles(fine, circles, 1e-6));
  fine.push_back({2.0, -0.8});
  EXPECT_FALSE(keeps_circles(fine, circles, 1e-6));
}

TEST(CutCircles, NamesTheCirclesThePathEntersAsBruteForceDoes) {
  // Against every point tested against every circle, and keeps_circles(), on seeded random polylines (a few points to
  // thousands, so from one run of boxes to many) and circles (some of radius 0 or within the
  // tolerance).
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(200);
  std::vector<std::size_t> cut{99};
  for (int k = 0; k < count; ++k) {
    testkit::Random rng(seed + static_cast<std::uint64_t>(k));
    std::vector<Vec2> polyline;
    const int points = static_cast<int>(rng.uniform(0, 2000));
    Vec2 p{rng.uniform(0, 20), rng.uniform(0, 20)};
    for (int i = 0; i < points; ++i) {
      polyline.push_back(p);
      p = p + Vec2{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)};
    }
    std::vector<Circle> circles;
    const int n = static_cast<int>(rng.uniform(0, 40));
    for (int i = 0; i < n; ++i) {
      const double r = rng.uniform(0, 1) < 0.2 ? rng.uniform(0, 2e-6) : rng.uniform(0, 1.5);
      circles.push_back({{rng.uniform(-2, 22), rng.uniform(-2, 22)}, r});
    }
    std::vector<std::size_t> expected;  // by brute force: every point against every circle
    for (std::size_t i = 0; i < circles.size(); ++i) {
      const double keep = circles[i].radius - 1e-6;
      if (keep > 0.0 && std::any_of(polyline.begin(), polyline.end(), [&](Vec2 q) {
            return norm_sq(q - circles[i].center) < keep * keep;
          })) {
        expected.push_back(i);
      }
    }
    cut_circles(polyline, circles, 1e-6, cut);
    ASSERT_EQ(cut, expected) << "seed " << seed + static_cast<std::uint64_t>(k) << ": " << points << " points, "
                             << n << " circles";
    EXPECT_EQ(cut.empty(), keeps_circles(polyline, circles, 1e-6)) << "seed " << seed + static_cast<std::uint64_t>(k);
  }
}

TEST(FreeWaypoints, PutsOneInTheMiddleOfEachPortalsLongestFreeStretch) {
  // The first gate runs from (2, 1) down to (2, -1), its own circles cover 0.3 m at each end, and
  // a third circle covers y in [-0.0317, 0.6317]: the longest free stretch is y in [-0.7, -0.0317].
  // The second gate is covered end to end and gets no waypoint.
  const double h = std::sqrt(0.36 - 0.25);
  const std::vector<Circle> circles{{{2, 1}, 0.3}, {{2, -1}, 0.3}, {{2.5, 0.3}, 0.6},
                                    {{4, 1}, 1.1}, {{4, -1}, 1.1}};
  const std::vector<Portal> portals{{0, 1}, {3, 4}};
  std::vector<PortalWaypoint> out{{7, {0, 0}}};
  free_waypoints(circles, portals, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].portal, 0u);
  EXPECT_NEAR(out[0].point.x, 2.0, 1e-12);
  EXPECT_NEAR(out[0].point.y, 0.5 * ((0.3 - h) + -0.7), 1e-12);
  // Without the third circle: the middle of the gap between the portal's own circles.
  const std::vector<Circle> two{{{2, 1}, 0.3}, {{2, -1}, 0.1}};
  free_waypoints(two, std::vector<Portal>{{0, 1}}, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].point.y, 0.5 * (0.7 + -0.9), 1e-12);
}

}  // namespace
}  // namespace dynchan
