// SPDX-License-Identifier: MIT
// The brute-force reference for shortest paths among disks (testkit/reference_path.hpp) on
// hand-computed cases and random crowds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "testkit/reference_path.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using testkit::reference_shortest_path;
constexpr double kPi = std::numbers::pi;

TEST(ReferenceShortestPath, IsTheStraightLineWithoutObstacles) {
  EXPECT_DOUBLE_EQ(reference_shortest_path({0, 0}, {3, 4}, {}), 5.0);
  const std::vector<Circle> aside{{{1, 3}, 1.0}, {{2, -2}, 0.5}};
  EXPECT_DOUBLE_EQ(reference_shortest_path({0, 0}, {4, 0}, aside), 4.0);
}

TEST(ReferenceShortestPath, WrapsOneDiskBetweenStartAndGoal) {
  const double d = 4.0;
  const double r = 1.5;
  const std::vector<Circle> disk{{{0, 0}, r}};
  const double expected = 2 * std::sqrt(d * d - r * r) + r * (kPi - 2 * std::acos(r / d));
  EXPECT_NEAR(reference_shortest_path({-d, 0}, {d, 0}, disk), expected, 1e-12);
}

TEST(ReferenceShortestPath, PassesBetweenTouchingDisksAndAroundOverlappingOnes) {
  const std::vector<Circle> touching{{{0, 1}, 1.0}, {{0, -1}, 1.0}};
  EXPECT_NEAR(reference_shortest_path({-5, 0}, {5, 0}, touching), 10.0, 1e-12);
  // Overlapping: the way through is closed, so the path goes over the upper disk.
  const std::vector<Circle> overlapping{{{0, 0.9}, 1.0}, {{0, -0.9}, 1.0}};
  const double d = std::hypot(5.0, 0.9);
  const double beta = std::acos(1.0 / d);
  const double expected = 2 * std::sqrt(d * d - 1) + (kPi + 2 * std::atan(0.9 / 5.0) - 2 * beta);
  EXPECT_NEAR(reference_shortest_path({-5, 0}, {5, 0}, overlapping), expected, 1e-12);
}

TEST(ReferenceShortestPath, IsInfiniteWhenTheGoalIsWalledIn) {
  std::vector<Circle> ring;
  for (int k = 0; k < 12; ++k) ring.push_back({{2 * std::cos(k * kPi / 6), 2 * std::sin(k * kPi / 6)}, 0.6});
  EXPECT_TRUE(std::isinf(reference_shortest_path({0, 0}, {5, 0}, ring)));
  EXPECT_TRUE(std::isinf(reference_shortest_path({5, 0}, {0, 0}, ring)));
  EXPECT_TRUE(std::isinf(reference_shortest_path({2, 0}, {5, 0}, ring)));  // Start inside a disk.
}

TEST(ReferenceShortestPath, IsSymmetricAndNoShorterThanTheLineOnRandomCrowds) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = std::max(1, testkit::test_count(20) / 10);
  for (int k = 0; k < count; ++k) {
    testkit::Random rng(seed + static_cast<std::uint64_t>(k));
    std::vector<Circle> disks;
    for (int i = 0; i < 30; ++i) disks.push_back({{rng.uniform(0, 10), rng.uniform(0, 10)}, rng.uniform(0.1, 0.6)});
    const Vec2 a{-1, rng.uniform(0, 10)};
    const Vec2 b{11, rng.uniform(0, 10)};
    const double ab = reference_shortest_path(a, b, disks);
    const double ba = reference_shortest_path(b, a, disks);
    ASSERT_TRUE(std::isfinite(ab)) << "seed " << seed + static_cast<std::uint64_t>(k);
    EXPECT_NEAR(ab, ba, 1e-9 * ab) << "seed " << seed + static_cast<std::uint64_t>(k);
    EXPECT_GE(ab, distance(a, b) - 1e-12);
  }
}

}  // namespace
}  // namespace dynchan
