// SPDX-License-Identifier: MIT
// sampled_arrival_s (the arrival plan() ranks candidate channels by) against the slow reference it
// stands for: the last time stamp of the sampled path, time_stamps(sample_path(path)).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "dynchan/planner/path_timing.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

double reference_arrival_s(const SpeedProfile& profile, const FunnelPath& path, double step_m, double v0, Vec2 heading) {
  const std::vector<double> t = time_stamps(profile, sample_path(path, step_m), v0, heading);
  return t.empty() ? 0.0 : t.back();
}

void expect_close(double fast, double slow, const std::string& what) {
  ASSERT_TRUE(std::isfinite(fast)) << what;
  EXPECT_NEAR(fast, slow, 1e-9 * std::max(1.0, slow)) << what;
}

PathPiece segment(Vec2 a, Vec2 b) {
  PathPiece p;
  p.from = a;
  p.to = b;
  return p;
}

// An arc round centre c of radius r from angle a0, sweeping `sweep` (signed).
PathPiece arc(Vec2 c, double r, double a0, double sweep) {
  PathPiece p;
  p.kind = PathPiece::Kind::arc;
  p.center = c;
  p.radius = r;
  p.sweep_rad = sweep;
  p.from = c + Vec2{std::cos(a0), std::sin(a0)} * r;
  p.to = c + Vec2{std::cos(a0 + sweep), std::sin(a0 + sweep)} * r;
  return p;
}

TEST(SampledArrival, EqualsTheTimeStampedSamplesOnHandMadePaths) {
  const SpeedProfile profile{1.2, 1.0, 0.25};
  // A segment tangent to an arc (counter-clockwise, then clockwise), a zero-radius corner, a U-turn.
  const PathPiece left = arc({2.0, 1.5}, 1.5, -0.5 * std::numbers::pi, 1.2);
  const PathPiece right = arc({2.0, -1.5}, 1.5, 0.5 * std::numbers::pi, -2.9);
  std::vector<FunnelPath> paths;
  paths.push_back({{segment({0.0, 0.0}, {10.0, 0.0})}, 10.0});
  paths.push_back({{segment({0.0, 0.0}, {2.0, 0.0}), left, segment(left.to, left.to + Vec2{3.0, 4.0})}, 0.0});
  paths.push_back({{segment({0.0, 0.0}, {2.0, 0.0}), right, segment(right.to, right.to + Vec2{-1.0, 2.0})}, 0.0});
  PathPiece corner = arc({3.0, 0.0}, 0.0, 0.0, 1.0);
  corner.from = corner.to = {3.0, 0.0};
  paths.push_back({{segment({0.0, 0.0}, {3.0, 0.0}), corner, segment({3.0, 0.0}, {3.0, 5.0})}, 0.0});
  paths.push_back({{arc({0.0, 0.2}, 0.2, -0.5 * std::numbers::pi, std::numbers::pi)}, 0.0});  // tight U-turn
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for (const double v0 : {0.0, 0.3, 1.2, 5.0}) {
      for (const Vec2 heading : {Vec2{}, Vec2{1.0, 0.0}, Vec2{-1.0, 0.5}}) {
        for (const double step : {0.05, 0.25, 3.0}) {
          const std::string what = "path " + std::to_string(i) + ", v0 " + std::to_string(v0) + ", heading (" +
                                   std::to_string(heading.x) + ", " + std::to_string(heading.y) + "), step " +
                                   std::to_string(step);
          expect_close(sampled_arrival_s(profile, paths[i], step, v0, heading),
                       reference_arrival_s(profile, paths[i], step, v0, heading), what);
        }
      }
    }
  }
  EXPECT_EQ(sampled_arrival_s(profile, FunnelPath{}, 0.25, 0.0, {}), 0.0);
}

// The funnel paths of seeded random plans (DYNCHAN_TEST_SEED, DYNCHAN_TEST_COUNT), with random
// speed limits, accelerations, corner floors, start speeds and headings.
TEST(SampledArrival, EqualsTheTimeStampedSamplesOnRandomPlans) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(300);
  int compared = 0;
  for (int k = 0; k < count; ++k) {
    Random rng(seed + 7919u * static_cast<std::uint64_t>(k));
    CrowdSpec spec;
    spec.pedestrians = rng.integer(2, 80);
    spec.density_per_m2 = rng.uniform(0.05, 0.6);
    spec.speed_mps = rng.integer(0, 3) == 0 ? 0.0 : rng.uniform(0.3, 2.0);
    Scene scene = random_crowd(spec, seed + 104729u * static_cast<std::uint64_t>(k));
    scene.robot.speed_mps = rng.uniform(0.0, 1.5);
    scene.robot.heading_rad = rng.uniform(-M_PI, M_PI);
    const PlanResult r = plan(scene);
    if (r.status != PlanStatus::ok) continue;
    const SpeedProfile profile{rng.uniform(0.3, 3.0), rng.uniform(0.2, 3.0), rng.uniform(0.05, 1.0)};
    const Vec2 heading{std::cos(scene.robot.heading_rad), std::sin(scene.robot.heading_rad)};
    const double step = rng.uniform(0.05, 1.0);
    expect_close(sampled_arrival_s(profile, r.funnel, step, scene.robot.speed_mps, heading),
                 reference_arrival_s(profile, r.funnel, step, scene.robot.speed_mps, heading),
                 "seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    ++compared;
  }
  EXPECT_GE(compared, count / 2);
}

}  // namespace
}  // namespace dynchan
