// SPDX-License-Identifier: MIT
// Sampling a path into a polyline (src/funnel/sampling.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "testkit/funnel_channels.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(SamplePath, KeepsSamplesOfAnArcWithinAQuarterTurnOfEachOther) {
  // An arc of 1.8 turns clockwise round a circle of radius 1 cm, far shorter than the step: one
  // chord from end to end would pass the centre on the wrong side.
  const Vec2 centre{2.0, 3.0};
  PathPiece arc;
  arc.kind = PathPiece::Kind::arc;
  arc.center = centre;
  arc.radius = 0.01;
  arc.sweep_rad = -0.9 * 2.0 * kPi;
  arc.from = centre + Vec2{0.01, 0.0};
  arc.to = centre + Vec2{0.01 * std::cos(arc.sweep_rad), 0.01 * std::sin(arc.sweep_rad)};
  const FunnelPath path{{arc}, arc.length()};
  const std::vector<Vec2> samples = sample_path(path, 0.25);
  ASSERT_GE(samples.size(), 2u);
  EXPECT_EQ(samples.front(), arc.from);
  EXPECT_EQ(samples.back(), arc.to);
  double turned = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const Vec2 a = samples[i - 1] - centre;
    const Vec2 b = samples[i] - centre;
    const double step = std::atan2(cross(a, b), dot(a, b));
    EXPECT_LE(step, 0.0) << "sample " << i << " turns the wrong way";
    EXPECT_GE(step, -0.5 * kPi - 1e-12) << "samples " << i - 1 << " and " << i << " more than a quarter turn apart";
    turned += step;
  }
  EXPECT_NEAR(turned, arc.sweep_rad, 1e-9);
}

}  // namespace
}  // namespace dynchan
