// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "dynchan/gates/gates.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

constexpr double kD = 2.2;

TEST(Gates, EqualVelocitiesWideGateIsAlwaysFeasible) {
  const FeasibleSet s = gate_feasible_set({3.0, 0.0}, {0.0, 0.0}, kD);
  ASSERT_EQ(s.intervals.size(), 1u);
  EXPECT_EQ(s.intervals[0].lo, 0.0);
  EXPECT_TRUE(std::isinf(s.intervals[0].hi));
}

TEST(Gates, EqualVelocitiesNarrowGateIsNeverFeasible) {
  EXPECT_TRUE(gate_feasible_set({1.0, 0.0}, {0.0, 0.0}, kD).empty());
  // Moving together (same velocity) is the same as standing still.
  EXPECT_TRUE(gate_feasible_set({1.0, 0.5}, {0.0, 0.0}, kD).empty());
}

TEST(Gates, GateThatNeverNarrowsEnoughIsAlwaysFeasible) {
  // Passing each other at 3 m lateral distance: closest approach 3 m > 2.2 m.
  const FeasibleSet s = gate_feasible_set({-5.0, 3.0}, {1.0, 0.0}, kD);
  ASSERT_EQ(s.intervals.size(), 1u);
  EXPECT_EQ(s.intervals[0], (Interval{0.0, kInfinity}));
}

TEST(Gates, NarrowNowAndOpeningHasOneIntervalStartingLater) {
  // 1 m apart, separating at 1 m/s along the gate: wide enough at t = 1.2 s.
  const FeasibleSet s = gate_feasible_set({1.0, 0.0}, {1.0, 0.0}, kD);
  ASSERT_EQ(s.intervals.size(), 1u);
  EXPECT_NEAR(s.intervals[0].lo, 1.2, 1e-12);
  EXPECT_TRUE(std::isinf(s.intervals[0].hi));
  EXPECT_FALSE(s.contains(0.5));
  EXPECT_TRUE(s.contains(1.3));
}

TEST(Gates, ClosingThenReopeningHasTwoIntervals) {
  // 10 m apart, approaching head-on at 2 m/s: distance 10 - 2t; below 2.2 m between t = 3.9 and 6.1 s.
  const FeasibleSet s = gate_feasible_set({10.0, 0.0}, {-2.0, 0.0}, kD);
  ASSERT_EQ(s.intervals.size(), 2u);
  EXPECT_NEAR(s.intervals[0].lo, 0.0, 0.0);
  EXPECT_NEAR(s.intervals[0].hi, 3.9, 1e-12);
  EXPECT_NEAR(s.intervals[1].lo, 6.1, 1e-12);
  EXPECT_TRUE(std::isinf(s.intervals[1].hi));
}

TEST(Gates, NarrowSpellInThePastIsAlwaysFeasible) {
  // Moving apart already and wide: the narrow spell was in the past.
  const FeasibleSet s = gate_feasible_set({3.0, 0.0}, {1.0, 0.0}, kD);
  EXPECT_EQ(s.intervals.size(), 1u);
  EXPECT_EQ(s.intervals[0].lo, 0.0);
}

TEST(Gates, TouchingExactlyOnceCountsAsFeasible) {
  // Closest approach exactly kD: the parabola touches the threshold.
  const FeasibleSet s = gate_feasible_set({-5.0, kD}, {1.0, 0.0}, kD);
  ASSERT_EQ(s.intervals.size(), 1u);
  EXPECT_TRUE(s.contains(5.0));
}

TEST(Gates, NonPositiveThresholdIsAlwaysFeasible) {
  EXPECT_EQ(gate_feasible_set({0.0, 0.0}, {0.0, 0.0}, 0.0).intervals.size(), 1u);
}

TEST(Gates, ToStringShowsIntervals) {
  EXPECT_EQ(to_string(gate_feasible_set({10.0, 0.0}, {-2.0, 0.0}, kD)), "[0, 3.9] u [6.1, inf)");
  EXPECT_EQ(to_string(FeasibleSet{}), "{}");
}

// The closed form agrees with dense sampling of the distance on thousands of random pairs.
TEST(Gates, IntervalsAgreeWithDenseSamplingOnRandomPairs) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(5000);
  testkit::Random rng(seed);
  const double t_max = 30.0;
  const int samples = 3000;
  for (int k = 0; k < count; ++k) {
    const Vec2 dp{rng.uniform(-8, 8), rng.uniform(-8, 8)};
    // A few pairs with (almost) equal velocities.
    const double scale = k % 10 == 0 ? 1e-10 : 2.0;
    const Vec2 dv{rng.uniform(-scale, scale), rng.uniform(-scale, scale)};
    const double d = rng.uniform(0.5, 4.0);
    const FeasibleSet set = gate_feasible_set(dp, dv, d);
    // Sorted, disjoint, inside [0, inf).
    for (std::size_t i = 0; i < set.intervals.size(); ++i) {
      ASSERT_GE(set.intervals[i].lo, 0.0);
      ASSERT_LE(set.intervals[i].lo, set.intervals[i].hi);
      if (i > 0) {
        ASSERT_LT(set.intervals[i - 1].hi, set.intervals[i].lo);
      }
    }
    for (int s = 0; s <= samples; ++s) {
      const double t = t_max * s / samples;
      const double dist = norm(dp + dv * t);
      // Away from the boundary (where rounding decides), membership must match the sampled distance.
      if (std::abs(dist - d) < 1e-7) continue;
      ASSERT_EQ(set.contains(t), dist >= d)
          << "seed " << seed << " pair " << k << ": dp=(" << dp.x << ", " << dp.y << ") dv=(" << dv.x << ", "
          << dv.y << ") d=" << d << " t=" << t << " dist=" << dist << " set=" << to_string(set);
    }
  }
}

}  // namespace
}  // namespace dynchan
