// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dynchan/search/speed_profile.hpp"

namespace dynchan {
namespace {

const SpeedProfile kProfile{1.2, 1.0, 0.25};

TEST(SpeedProfile, CruisingAtTheLimitTakesLengthOverSpeed) {
  const StretchTime st = drive_stretch(kProfile, 12.0, 1.2);
  EXPECT_NEAR(st.time_s, 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(st.v_out, 1.2);
}

TEST(SpeedProfile, StartingFromRestAddsTheAccelerationTime) {
  // Accelerating 0 -> 1.2 m/s at 1 m/s^2 takes 1.2 s over 0.72 m; the rest at 1.2 m/s.
  const StretchTime st = drive_stretch(kProfile, 12.0, 0.0);
  EXPECT_NEAR(st.time_s, 1.2 + (12.0 - 0.72) / 1.2, 1e-12);
}

TEST(SpeedProfile, ShortStretchNeverReachesTheLimit) {
  const StretchTime st = drive_stretch(kProfile, 0.5, 0.0);
  EXPECT_NEAR(st.v_out, 1.0, 1e-12);  // sqrt(2 * 1 * 0.5)
  EXPECT_NEAR(st.time_s, 1.0, 1e-12);
}

TEST(SpeedProfile, CornerSpeedFallsWithTheTurningAngle) {
  EXPECT_DOUBLE_EQ(kProfile.corner_speed(0.0), 1.2);
  EXPECT_NEAR(kProfile.corner_speed(M_PI / 2), 1.2 * std::cos(M_PI / 4), 1e-12);
  EXPECT_DOUBLE_EQ(kProfile.corner_speed(M_PI), 1.2 * 0.25);
  EXPECT_GT(kProfile.corner_speed(0.3), kProfile.corner_speed(0.6));
}

TEST(SpeedProfile, CornerSpeedOfUnitVectorsEqualsTheGeneralFormula) {
  // The unnormalised fast path against the general one, over every turning angle.
  for (int k = 0; k <= 3600; ++k) {
    const double a = 2.0 * M_PI * k / 3600.0;
    const Vec2 u{std::cos(0.7), std::sin(0.7)};
    const Vec2 w{std::cos(0.7 + a), std::sin(0.7 + a)};
    EXPECT_NEAR(kProfile.corner_speed_between_units(u, w), kProfile.corner_speed_between(u * 3.0, w * 0.5), 1e-9)
        << "turn " << a << " rad";
  }
  EXPECT_DOUBLE_EQ(kProfile.corner_speed_between_units({}, {1, 0}), 1.2);
  EXPECT_DOUBLE_EQ(kProfile.corner_speed_between_units({1, 0}, {}), 1.2);
}

TEST(SpeedProfile, TimeStampsAreNonDecreasingAndSlowAtCorners) {
  const std::vector<Vec2> straight{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<Vec2> zigzag{{0, 0}, {1, 0}, {1, 1}, {2, 1}};
  const auto ts = time_stamps(kProfile, straight, 1.2, {1, 0});
  const auto tz = time_stamps(kProfile, zigzag, 1.2, {1, 0});
  ASSERT_EQ(ts.size(), 4u);
  EXPECT_EQ(ts[0], 0.0);
  for (std::size_t i = 1; i < ts.size(); ++i) EXPECT_GE(ts[i], ts[i - 1]);
  EXPECT_NEAR(ts.back(), 2.5, 1e-12);
  EXPECT_GT(tz.back(), ts.back()) << "same length, two right-angle corners";
  // An initial heading away from the path costs time too.
  EXPECT_GT(time_stamps(kProfile, straight, 1.2, {-1, 0}).back(), ts.back());
}

TEST(SpeedProfile, RepeatedPointsKeepTheSameTime) {
  const std::vector<Vec2> pts{{0, 0}, {0, 0}, {1, 0}};
  const auto t = time_stamps(kProfile, pts, 0.0, {});
  EXPECT_EQ(t[1], 0.0);
  EXPECT_GT(t[2], 0.0);
}

}  // namespace
}  // namespace dynchan
