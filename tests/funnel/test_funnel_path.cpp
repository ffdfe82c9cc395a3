// SPDX-License-Identifier: MIT
// funnel_path() on hand-computed cases: lengths, tangents of unequal circles, pinches, fans,
// waypoints and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "testkit/funnel_channels.hpp"
#include "testkit/reference_path.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using testkit::Channel;
using testkit::CorridorSpec;
using testkit::check_path_properties;
using testkit::describe;
using testkit::random_corridor;
using testkit::reference_shortest_path;
constexpr double kPi = std::numbers::pi;

TEST(FunnelPath, IsTheStraightSegmentWithNoPortals) {
  const FunnelPath path = funnel_path({1, 2}, {4, 6}, {}, {});
  ASSERT_EQ(path.pieces.size(), 1u);
  EXPECT_EQ(path.pieces[0].kind, PathPiece::Kind::segment);
  EXPECT_EQ(path.pieces[0].from, Vec2(1, 2));
  EXPECT_EQ(path.pieces[0].to, Vec2(4, 6));
  EXPECT_DOUBLE_EQ(path.length_m, 5.0);
}

TEST(FunnelPath, IsAZeroLengthSegmentWhenStartEqualsGoal) {
  const FunnelPath path = funnel_path({1, 2}, {1, 2}, {}, {});
  ASSERT_EQ(path.pieces.size(), 1u);
  EXPECT_EQ(path.length_m, 0.0);
  const std::vector<Vec2> samples = sample_path(path, 0.1);
  ASSERT_FALSE(samples.empty());
  for (const Vec2& s : samples) EXPECT_EQ(s, Vec2(1, 2));
}

TEST(FunnelPath, IsStraightWhenNothingIsInTheWay) {
  // A straight corridor whose circles keep clear of the line y = 0.
  std::vector<Circle> circles;
  std::vector<Portal> portals;
  for (int i = 0; i < 5; ++i) {
    circles.push_back({{double(i), 1.5}, 0.4});
    circles.push_back({{double(i) + 0.5, -1.5}, 0.7});
  }
  for (int i = 0; i < 5; ++i) {
    portals.push_back({2 * i, 2 * i + 1});
    if (i + 1 < 5) portals.push_back({2 * i + 2, 2 * i + 1});
  }
  make_circles_consistent({-1, 0}, {6, 0}, circles, portals);
  const FunnelPath path = funnel_path({-1, 0}, {6, 0}, circles, portals);
  ASSERT_EQ(path.pieces.size(), 1u) << describe(path);
  EXPECT_DOUBLE_EQ(path.length_m, 7.0);
}

TEST(FunnelPath, WrapsOneCircleWithTheExactLength) {
  // The left end of the only portal sits on the straight line: the path dips under it.
  const double d = 4.0;
  const double r = 1.5;
  const std::vector<Circle> circles{{{0, 0}, r}, {{0, -5}, 0.5}};
  const std::vector<Portal> portals{{0, 1}};
  const FunnelPath path = funnel_path({-d, 0}, {d, 0}, circles, portals);
  const double expected = 2 * std::sqrt(d * d - r * r) + r * (kPi - 2 * std::acos(r / d));
  EXPECT_NEAR(path.length_m, expected, 1e-12) << describe(path);
  ASSERT_EQ(path.pieces.size(), 3u) << describe(path);
  EXPECT_EQ(path.pieces[1].kind, PathPiece::Kind::arc);
  EXPECT_EQ(path.pieces[1].circle, 0);
  EXPECT_GT(path.pieces[1].sweep_rad, 0.0);  // A left circle is wrapped counter-clockwise.
  EXPECT_LT(path.pieces[1].to.y + path.pieces[1].from.y, 0.0);  // Under it.
  // The same path mirrored, with the circle as the right end: clockwise, over it.
  const std::vector<Circle> mirrored{{{0, 5}, 0.5}, {{0, 0}, r}};
  const FunnelPath over = funnel_path({-d, 0}, {d, 0}, mirrored, portals);
  EXPECT_NEAR(over.length_m, expected, 1e-12) << describe(over);
  ASSERT_EQ(over.pieces.size(), 3u) << describe(over);
  EXPECT_LT(over.pieces[1].sweep_rad, 0.0);
}

TEST(FunnelPath, TakesTheInnerTangentBetweenALeftAndARightCircleOfUnequalRadii) {
  // Under A (a left circle), up between A and B, over B (a right circle): an S.
  const Circle a{{0, 0}, 1.0};
  const Circle b{{5, 0}, 0.5};
  const std::vector<Circle> circles{a, b, {{0, -4}, 0.3}, {{5, 4}, 0.3}};
  const std::vector<Portal> portals{{0, 2}, {0, 1}, {3, 1}};
  const Vec2 start{-5, 0};
  const Vec2 goal{10, 0};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  ASSERT_EQ(path.pieces.size(), 5u) << describe(path);
  // The tangent from the formula: w = cB - cA, delta = sB rB - sA rA with sA = +1, sB = -1.
  const Vec2 w = b.center - a.center;
  const double len = norm(w);
  const double delta = -b.radius - a.radius;
  const Vec2 u = w / len;
  const Vec2 n = u * (delta / len) + perp(u) * std::sqrt(1 - (delta / len) * (delta / len));
  const Vec2 p = a.center - n * a.radius;
  const Vec2 q = b.center + n * b.radius;
  const PathPiece& t = path.pieces[2];
  EXPECT_EQ(t.kind, PathPiece::Kind::segment);
  EXPECT_NEAR(distance(t.from, p), 0.0, 1e-12) << describe(path);
  EXPECT_NEAR(distance(t.to, q), 0.0, 1e-12) << describe(path);
  EXPECT_NEAR(t.length(), std::sqrt(len * len - (a.radius + b.radius) * (a.radius + b.radius)), 1e-12);
  // It is a tangent of both: perpendicular to both radii, travelling upwards (between them).
  EXPECT_NEAR(dot(t.to - t.from, t.from - a.center), 0.0, 1e-12);
  EXPECT_NEAR(dot(t.to - t.from, t.to - b.center), 0.0, 1e-12);
  EXPECT_GT(t.to.y, t.from.y);
  EXPECT_GT(path.pieces[1].sweep_rad, 0.0);
  EXPECT_LT(path.pieces[3].sweep_rad, 0.0);
  // Total length from explicit point-circle tangents and arc angles.
  const auto point_tangent = [](Vec2 from, const Circle& c, double side) {
    // The tangent point on c seen from `from`, with c on the `side` of the direction of travel.
    const double dd = distance(from, c.center);
    const double base = std::atan2(from.y - c.center.y, from.x - c.center.x);
    const double ang = base + side * std::acos(c.radius / dd);
    return c.center + Vec2{std::cos(ang), std::sin(ang)} * c.radius;
  };
  const Vec2 t1 = point_tangent(start, a, 1.0);
  const Vec2 t2 = point_tangent(goal, b, 1.0);  // Seen backwards from the goal, B is on the left.
  const auto ccw_angle = [](Vec2 from, Vec2 to) {
    double ang = std::atan2(cross(from, to), dot(from, to));
    return ang < 0 ? ang + 2 * kPi : ang;
  };
  const double arc_a = ccw_angle(t1 - a.center, p - a.center) * a.radius;
  const double arc_b = ccw_angle(t2 - b.center, q - b.center) * b.radius;  // Clockwise from q to t2.
  const double expected = distance(start, t1) + arc_a + distance(p, q) + arc_b + distance(t2, goal);
  EXPECT_NEAR(path.length_m, expected, 1e-12) << describe(path);
  EXPECT_NEAR(distance(path.pieces[0].to, t1), 0.0, 1e-12);
  EXPECT_NEAR(distance(path.pieces[4].from, t2), 0.0, 1e-12);
}

TEST(FunnelPath, PassesThroughTheTouchingPointOfShrunkOverlappingPortalCircles) {
  std::vector<Circle> circles{{{0, 1}, 1.0}, {{0, -1}, 1.5}};
  const std::vector<Portal> portals{{0, 1}};
  const Vec2 start{-5, 2};
  const Vec2 goal{5, -2};
  make_circles_consistent(start, goal, circles, portals);
  EXPECT_NEAR(circles[0].radius, 0.8, 1e-15);
  EXPECT_NEAR(circles[1].radius, 1.2, 1e-15);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  const Vec2 touching{0, 0.2};
  double nearest = std::numeric_limits<double>::infinity();
  for (const PathPiece& p : path.pieces) nearest = std::min({nearest, distance(p.from, touching), distance(p.to, touching)});
  EXPECT_LT(nearest, 1e-9) << describe(path);
  const Channel ch{start, goal, circles, portals, {}};
  EXPECT_EQ(check_path_properties(ch, path), "") << describe(ch) << describe(path);
}

TEST(FunnelPath, ShrinksACircleThatContainsTheStart) {
  std::vector<Circle> circles{{{0, 0.5}, 2.0}, {{0, -3}, 0.5}};
  const std::vector<Portal> portals{{0, 1}};
  const Vec2 start{0, 0};
  const Vec2 goal{3, 0};
  make_circles_consistent(start, goal, circles, portals);
  EXPECT_DOUBLE_EQ(circles[0].radius, 0.5);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  const Channel ch{start, goal, circles, portals, {}};
  EXPECT_EQ(check_path_properties(ch, path), "") << describe(path);
  // A start on a circle's centre shrinks it to a point.
  std::vector<Circle> on_centre{{{0, 0}, 1.0}, {{0, -3}, 0.5}};
  make_circles_consistent(start, goal, on_centre, portals);
  EXPECT_EQ(on_centre[0].radius, 0.0);
  const FunnelPath path2 = funnel_path(start, goal, on_centre, portals);
  EXPECT_EQ(check_path_properties({start, goal, on_centre, portals, {}}, path2), "") << describe(path2);
  EXPECT_NEAR(path2.length_m, 3.0, 1e-12);
}

TEST(FunnelPath, PassesBetweenRadiusZeroAnchors) {
  // The portal between (0, -1) and (0, -2): the path bends at the anchor (0, -1).
  const std::vector<Circle> circles{{{0, -1}, 0.0}, {{0, -2}, 0.0}};
  const std::vector<Portal> portals{{0, 1}};
  const FunnelPath path = funnel_path({-1, 0}, {1, 0}, circles, portals);
  EXPECT_NEAR(path.length_m, 2 * std::sqrt(2.0), 1e-12) << describe(path);
  for (const PathPiece& p : path.pieces) EXPECT_EQ(p.kind, PathPiece::Kind::segment);
}

TEST(FunnelPath, WrapsAFanCircleByMoreThanHalfATurn) {
  // A U-turn around A: A is the left end of every portal, the right ends sweep around it.
  const double r = 0.5;
  std::vector<Circle> circles{{{0, 0}, r}};
  std::vector<Portal> portals;
  for (int k = 0; k <= 8; ++k) {
    const double ang = (-100.0 + 25.0 * k) * kPi / 180.0;
    circles.push_back({{3 * std::cos(ang), 3 * std::sin(ang)}, 0.3});
    portals.push_back({0, k + 1});
  }
  const Vec2 start{-3, -0.3};
  const Vec2 goal{-3, 0.3};
  make_circles_consistent(start, goal, circles, portals);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  const double d = norm(start);
  const double arrive = std::atan2(start.y, start.x) + std::acos(r / d);
  const double expected = 2 * std::sqrt(d * d - r * r) + r * (-2 * arrive);
  EXPECT_GT(-2 * arrive, kPi);
  EXPECT_NEAR(path.length_m, expected, 1e-12) << describe(path);
  ASSERT_EQ(path.pieces.size(), 3u) << describe(path);
  EXPECT_NEAR(path.pieces[1].sweep_rad, -2 * arrive, 1e-12);
  EXPECT_EQ(check_path_properties({start, goal, circles, portals, {}}, path), "") << describe(path);
  // The reference agrees once a thin wall behind A closes the short way.
  std::vector<Circle> obstacles = circles;
  // (Thin next to the start; further out thicker, and long enough that going round its far end
  // is longer than the U-turn.)
  for (double x = -0.5; x > -3.3; x -= 0.08) obstacles.push_back({{x, 0}, 0.05});
  for (double x = -3.3; x > -8.5; x -= 0.3) obstacles.push_back({{x, 0}, 0.2});
  EXPECT_NEAR(reference_shortest_path(start, goal, obstacles), expected, 1e-9);
}

TEST(FunnelPath, GrazesCollinearCirclesWithoutWrappingThem) {
  // Equal circles in a row, all tangent to the straight line y = 0.2 from above.
  std::vector<Circle> circles;
  std::vector<Portal> portals;
  for (int i = 0; i < 6; ++i) {
    circles.push_back({{double(i), 0.5}, 0.3});
    circles.push_back({{double(i), -1.5}, 0.0});
    portals.push_back({2 * i, 2 * i + 1});
    if (i + 1 < 6) portals.push_back({2 * i + 2, 2 * i + 1});
  }
  const Vec2 start{-1, 0.2};
  const Vec2 goal{7, 0.2};
  make_circles_consistent(start, goal, circles, portals);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  EXPECT_NEAR(path.length_m, 8.0, 1e-12) << describe(path);
  EXPECT_EQ(check_path_properties({start, goal, circles, portals, {}}, path), "") << describe(path);
}

TEST(FunnelPath, HandlesAThousandPortals) {
  // A long zigzag strip along y = 0 whose circles vary in size but keep clear of the line.
  std::vector<Circle> circles;
  std::vector<Portal> portals;
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    circles.push_back({{0.5 * i, 1.0}, i % 2 == 0 ? 0.2 : 0.4});
    circles.push_back({{0.5 * i + 0.25, -1.0}, i % 3 == 0 ? 0.1 : 0.3});
  }
  for (int i = 0; i < n; ++i) {
    portals.push_back({2 * i, 2 * i + 1});
    if (i + 1 < n) portals.push_back({2 * i + 2, 2 * i + 1});
  }
  ASSERT_GE(portals.size(), 999u);
  const Vec2 start{-0.5, 0};
  const Vec2 goal{0.5 * n + 0.5, 0};
  make_circles_consistent(start, goal, circles, portals);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  EXPECT_NEAR(path.length_m, distance(start, goal), 1e-9);
  EXPECT_EQ(check_path_properties({start, goal, circles, portals, {}}, path), "");
  // And a long bent corridor (about a thousand portals) whose path wraps many circles.
  CorridorSpec spec;
  spec.closed = false;
  spec.min_steps = 480;
  spec.max_steps = 500;
  spec.max_turn_rad = 1.2;  // A long corridor that wanders more would fold onto itself.
  for (std::uint64_t s = 0; s < 3; ++s) {
    const Channel ch = random_corridor(testkit::test_seed() + s, spec);
    ASSERT_GT(ch.portals.size(), 950u);
    const FunnelPath long_path = funnel_path(ch.start, ch.goal, ch.circles, ch.portals);
    EXPECT_EQ(check_path_properties(ch, long_path), "") << describe(ch);
  }
}

TEST(FunnelPath, GivesTheSameLengthAroundOneMillionMetres) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = std::max(1, testkit::test_count(1000) / 10);
  for (int k = 0; k < count; ++k) {
    Channel ch = random_corridor(seed + static_cast<std::uint64_t>(k), {});
    const FunnelPath near_origin = funnel_path(ch.start, ch.goal, ch.circles, ch.portals);
    const Vec2 shift{1e6, -1e6};
    Channel far = ch;
    far.start += shift;
    far.goal += shift;
    for (Circle& c : far.circles) c.center += shift;
    make_circles_consistent(far.start, far.goal, far.circles, far.portals);
    const FunnelPath path = funnel_path(far.start, far.goal, far.circles, far.portals);
    ASSERT_NEAR(path.length_m, near_origin.length_m, 1e-7 * near_origin.length_m)
        << "seed " << seed + static_cast<std::uint64_t>(k) << "\n" << describe(ch);
    ASSERT_EQ(check_path_properties(far, path), "") << describe(far) << describe(path);
  }
}

TEST(FunnelPath, RejectsBadInput) {
  const std::vector<Circle> circles{{{0, 1}, 0.5}, {{0, -1}, 0.5}};
  const std::vector<Portal> bad_index{{0, 2}};
  EXPECT_THROW(funnel_path({-1, 0}, {1, 0}, circles, bad_index), std::invalid_argument);
  const std::vector<Portal> portals{{0, 1}};
  EXPECT_THROW(funnel_path({std::nan(""), 0}, {1, 0}, circles, portals), std::invalid_argument);
  const std::vector<Circle> negative{{{0, 1}, -0.5}, {{0, -1}, 0.5}};
  EXPECT_THROW(funnel_path({-1, 0}, {1, 0}, negative, portals), std::invalid_argument);
  std::vector<Circle> nan_radius{{{0, 1}, std::nan("")}, {{0, -1}, 0.5}};
  EXPECT_THROW(make_circles_consistent({-1, 0}, {1, 0}, nan_radius, portals), std::invalid_argument);
  const FunnelPath path = funnel_path({-1, 0}, {1, 0}, circles, portals);
  EXPECT_THROW(sample_path(path, 0.0), std::invalid_argument);
  EXPECT_THROW(sample_path(path, -1.0), std::invalid_argument);
  EXPECT_THROW(sample_path(path, 1e-12), std::invalid_argument);
}

TEST(FunnelPath, PassesThroughWaypointsAtTheirPortals) {
  // Three gates across a straight corridor: the shortest path runs along y = 0; a waypoint at
  // (4, 0.6) in the middle gate's gap bends it through that point, and it still keeps its circles.
  const std::vector<Circle> circles{{{2, 1}, 0.3}, {{2, -1}, 0.3}, {{4, 1}, 0.3},
                                    {{4, -1}, 0.3}, {{6, 1}, 0.3}, {{6, -1}, 0.3}};
  const std::vector<Portal> portals{{0, 1}, {2, 3}, {4, 5}};
  const Vec2 start{0, 0};
  const Vec2 goal{8, 0};
  const FunnelPath straight = funnel_path(start, goal, circles, portals);
  EXPECT_NEAR(straight.length_m, 8.0, 1e-12);
  const std::vector<PortalWaypoint> through{{1, {4, 0.6}}};
  const FunnelPath bent = funnel_path(start, goal, circles, portals, through);
  EXPECT_NEAR(bent.length_m, 2.0 * std::hypot(4.0, 0.6), 1e-9) << describe(bent);
  bool passes = false;
  for (const PathPiece& p : bent.pieces) passes = passes || distance(p.to, {4, 0.6}) < 1e-12;
  EXPECT_TRUE(passes) << describe(bent);
  EXPECT_THROW(funnel_path(start, goal, circles, portals, std::vector<PortalWaypoint>{{3, {4, 0}}}),
               std::invalid_argument);
  EXPECT_THROW(funnel_path(start, goal, circles, portals, std::vector<PortalWaypoint>{{2, {6, 0}}, {1, {4, 0}}}),
               std::invalid_argument);
  EXPECT_THROW(funnel_path(start, goal, circles, portals, std::vector<PortalWaypoint>{{1, {std::nan(""), 0}}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace dynchan
