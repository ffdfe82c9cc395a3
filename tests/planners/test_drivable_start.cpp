// SPDX-License-Identifier: MIT
// drivable_start(): the car's way onto a path, along its heading and no tighter than its turning
// radius, checked point by point on seeded random paths and poses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/planners/drivable_start.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::planners {
namespace {

constexpr double kStep = 0.25;

// A random polyline from `from`: straight stretches in random directions, sampled every kStep.
std::vector<Vec2> random_path(Random& rng, Vec2 from) {
  std::vector<Vec2> out{from};
  for (int leg = 0; leg < 3; ++leg) {
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double len = rng.uniform(1.0, 6.0);
    const Vec2 end = out.back() + Vec2{std::cos(a), std::sin(a)} * len;
    const Vec2 start = out.back();
    const int n = static_cast<int>(std::ceil(len / kStep));
    for (int i = 1; i <= n; ++i) out.push_back(lerp(start, end, static_cast<double>(i) / n));
  }
  return out;
}

double turn_between(Vec2 a, Vec2 b) { return std::abs(std::atan2(cross(a, b), dot(a, b))); }

std::string describe(const std::vector<Vec2>& path, double heading) {
  std::string s = "heading " + std::to_string(heading) + ", path";
  for (const Vec2& p : path) s += " (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")";
  return s;
}

// Checks that `out` leaves its first point along `heading` and that none of its first `chords`
// chords is longer than the sampling or turns sharper than an arc of radius `radius` allows: a chord
// of length c on such an arc turns asin(c / 2r) from the arc's tangent at either end, so two chords
// (or a chord and the straight after it) meet at most at the sum. `tolerance` on the steps and
// turns; with `repeats`, a step of length zero (a point repeated) is skipped, else refused.
void expect_drivable(const std::vector<Vec2>& out, double heading, double radius, std::size_t chords,
                     double tolerance, bool repeats) {
  Vec2 dir{std::cos(heading), std::sin(heading)};
  double half_before = 0.0;  // the turn of the chord before from its arc's tangent (0: the heading)
  for (std::size_t i = 1; i <= chords; ++i) {
    const Vec2 seg = out[i] - out[i - 1];
    ASSERT_LE(norm(seg), kStep + tolerance) << "step " << i;
    if (repeats && !(norm(seg) > 1e-9)) continue;
    ASSERT_GT(norm(seg), 0.0) << "step " << i;
    const double half = std::asin(std::min(1.0, norm(seg) / (2.0 * radius)));
    ASSERT_LE(turn_between(dir, seg), half_before + half + tolerance) << "step " << i;
    dir = seg;
    half_before = half;
  }
}

TEST(DrivableStart, LeavesAlongTheHeadingTurnsNoTighterThanTheRadiusAndJoinsThePath) {
  const std::uint64_t seed = testkit::test_seed();
  Random rng(seed);
  const int count = testkit::test_count(500);
  int changed = 0;
  for (int k = 0; k < count; ++k) {
    const double radius = rng.uniform(0.5, 3.0);
    const double heading = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const std::vector<Vec2> path = random_path(rng, {rng.uniform(-5, 5), rng.uniform(-5, 5)});
    const std::vector<Vec2> out = drivable_start(path, path.front(), heading, radius, kStep);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": radius " + std::to_string(radius) +
                 ", " + describe(path, heading));
    ASSERT_GE(out.size(), 2u);
    ASSERT_EQ(out.front(), path.front());
    ASSERT_EQ(out.back(), path.back());
    if (out == path) continue;
    ++changed;
    // The join: the first point of the path 2 r from the start; from there on, the path itself.
    std::size_t join = 0;
    while (distance(path[join], path.front()) < 2.0 * radius) ++join;
    const std::size_t rest = path.size() - join;
    ASSERT_GE(out.size(), rest);
    for (std::size_t i = 0; i < rest; ++i) ASSERT_EQ(out[out.size() - rest + i], path[join + i]);
    // Before it: along the heading at first, no step longer than the sampling, and no corner
    // sharper than an arc of the radius turns over the step before it.
    expect_drivable(out, heading, radius, out.size() - rest, 1e-9, /*repeats=*/false);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(changed, count / 3) << "most random paths start where the car cannot go";
}

TEST(DrivableStart, KeepsAPathThatStaysOutsideBothTurningCircles) {
  // Straight ahead, and a gentle bend that stays outside both turning circles.
  std::vector<Vec2> ahead;
  for (int i = 0; i <= 40; ++i) ahead.push_back({0.25 * i, 0.0});
  EXPECT_EQ(drivable_start(ahead, {0, 0}, 0.0, 1.5, kStep), ahead);
  std::vector<Vec2> bend;
  for (int i = 0; i <= 40; ++i) bend.push_back({0.25 * i, 0.02 * i * i * 0.0625});
  EXPECT_EQ(drivable_start(bend, {0, 0}, 0.0, 1.5, kStep), bend);
}

TEST(DrivableStart, TurnsRoundToAPathThatStartsBehindTheCar) {
  // The car faces +x; the path leaves backwards along -x.
  std::vector<Vec2> behind;
  for (int i = 0; i <= 40; ++i) behind.push_back({-0.25 * i, 0.0});
  const double r = 1.5;
  const std::vector<Vec2> out = drivable_start(behind, {0, 0}, 0.0, r, kStep);
  ASSERT_NE(out, behind);
  EXPECT_GT(out[1].x, 0.0) << "the car first moves forward";
  // The way round lies on a turning circle or on the tangent from it, and no closer to its centre.
  double farthest_ahead = 0.0;
  for (const Vec2& p : out) farthest_ahead = std::max(farthest_ahead, p.x);
  EXPECT_NEAR(farthest_ahead, r, 0.05) << "a U-turn of the radius reaches r ahead of the car";
}

TEST(DrivableStart, DrivesToAnEndWithinTwoTurningRadiiNoTighterThanFullLockAndNeverRoundItForEver) {
  // Seeded random ends within 2 r of the car, which faces +x; full lock turns at 0.8 r.
  const std::uint64_t seed = testkit::test_seed();
  Random rng(seed);
  const int count = testkit::test_count(2000);
  const double tolerance = 0.3;
  int inside = 0;
  for (int k = 0; k < count; ++k) {
    const double r = rng.uniform(0.5, 3.0);
    const EndReach end{0.8 * r, tolerance};
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const Vec2 target = Vec2{std::cos(a), std::sin(a)} * (2.0 * r * rng.uniform(0.05, 0.99));
    const std::vector<Vec2> path{{0, 0}, target};
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": radius " + std::to_string(r) +
                 ", end (" + std::to_string(target.x) + ", " + std::to_string(target.y) + ")");
    EXPECT_EQ(drivable_start(path, {0, 0}, 0.0, r, kStep), path) << "without `end` a short path stays";
    const std::vector<Vec2> out = drivable_start(path, {0, 0}, 0.0, r, kStep, end);
    ASSERT_GE(out.size(), 2u);
    ASSERT_EQ(out.front(), Vec2{});
    ASSERT_EQ(out.back(), target);
    const double side = target.y >= 0.0 ? 1.0 : -1.0;
    const bool deep = distance(target, Vec2{0.0, side * r}) < r;
    if (out == path) {  // reached along an arc no tighter than r, turning less than half a circle
      EXPECT_TRUE(target.x >= 0.0 && !deep) << "a path left as it is must be drivable as it is";
      continue;
    }
    if (!deep) {
      expect_drivable(out, 0.0, r, out.size() - 1, 1e-6, /*repeats=*/true);
      continue;
    }
    ++inside;
    // Inside the turning circle on its side: no tighter than full lock, except a last step of at
    // most the tolerance (the full-lock arc ends there); at most two arcs long.
    const bool last_step_short = distance(out[out.size() - 2], target) <= tolerance + 1e-9;
    expect_drivable(out, 0.0, end.min_radius_m, out.size() - (last_step_short ? 2 : 1), 1e-6, /*repeats=*/true);
    double length = 0.0;
    for (std::size_t i = 1; i < out.size(); ++i) length += distance(out[i - 1], out[i]);
    EXPECT_LT(length, 4.0 * std::numbers::pi * r) << "two arcs at most, not round and round";
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(inside, count / 10) << "some ends lie inside a turning circle";
}

TEST(DrivableStart, ReachesAnEndAtTheCentreOfItsTurningCircleByTurningAwayAndBack) {
  // Where pure pursuit circles for ever: the end at the centre of the full-lock circle.
  const double r = 1.8;
  const EndReach end{1.46, 0.5};
  const Vec2 target{0.0, 1.46};
  const std::vector<Vec2> out = drivable_start(std::vector<Vec2>{{0, 0}, target}, {0, 0}, 0.0, r, kStep, end);
  ASSERT_EQ(out.back(), target);
  EXPECT_LT(out[1].y, 0.0) << "first away from the end, to the right";
  double farthest = 0.0;
  for (const Vec2& p : out) farthest = std::max(farthest, norm(p));
  EXPECT_GT(farthest, 2.0 * r) << "out of the circle, then back to its centre";
  expect_drivable(out, 0.0, r, out.size() - 1, 1e-6, /*repeats=*/true);
}

TEST(DrivableStart, RefusesANonPositiveRadiusOrStep) {
  const std::vector<Vec2> path{{0, 0}, {5, 0}};
  EXPECT_THROW(drivable_start(path, {0, 0}, 0.0, 0.0, kStep), std::invalid_argument);
  EXPECT_THROW(drivable_start(path, {0, 0}, 0.0, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(drivable_start(path, {0, 0}, 0.0, NAN, kStep), std::invalid_argument);
  EXPECT_THROW(drivable_start(path, {0, 0}, 0.0, 1.0, kStep, EndReach{2.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(drivable_start(path, {0, 0}, 0.0, 1.0, kStep, EndReach{0.5, -1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace dynchan::planners
