// SPDX-License-Identifier: MIT
// funnel_path() on random channels: every property it promises, and the length of the brute-force
// shortest path in closed corridors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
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

TEST(FunnelPath, KeepsEveryPropertyOnRandomChannels) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(1000);
  CorridorSpec spec;
  spec.closed = false;
  spec.zero_radius_probability = 0.15;
  spec.oversize_probability = 0.15;
  spec.max_steps = 20;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(k);
    const Channel ch = random_corridor(s, spec);
    const FunnelPath path = funnel_path(ch.start, ch.goal, ch.circles, ch.portals);
    const std::string problem = check_path_properties(ch, path);
    ASSERT_EQ(problem, "") << "seed " << s << "\n" << describe(ch) << describe(path);
  }
}

TEST(FunnelPath, KeepsEveryPropertyOnTheRandomChannelThatOnceLooped) {
  // Seed 20194675 of the test above: the radius-0 right end 35 lies 0.011 m outside the fat right
  // circle 34, and the short tangent 34 -> 35 turns back across the channel; the line of that
  // tangent has left circle 6, which the path passed long before, "abreast" on its wrong side
  // (2.8 m off). The funnel committed the right chain across the channel and made a U-turn round
  // it (3.3 rad), which the tightener then wound round the left wall until its pass limit.
  CorridorSpec spec;
  spec.closed = false;
  spec.zero_radius_probability = 0.15;
  spec.oversize_probability = 0.15;
  spec.max_steps = 20;
  const Channel ch = random_corridor(20194675, spec);
  const FunnelPath path = funnel_path(ch.start, ch.goal, ch.circles, ch.portals);
  EXPECT_EQ(check_path_properties(ch, path), "") << describe(ch) << describe(path);
  for (const PathPiece& p : path.pieces) {
    EXPECT_LT(std::abs(p.sweep_rad), kPi) << "a U-turn round circle " << p.circle << "\n" << describe(path);
  }
}

TEST(FunnelPath, EqualsTheBruteForceShortestPathInClosedRandomCorridors) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(1000);
  int wrapped = 0;
  int switches = 0;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(k);
    const Channel ch = random_corridor(s, {});
    const FunnelPath path = funnel_path(ch.start, ch.goal, ch.circles, ch.portals);
    std::vector<Circle> obstacles = ch.circles;
    obstacles.insert(obstacles.end(), ch.caps.begin(), ch.caps.end());
    const double reference = reference_shortest_path(ch.start, ch.goal, obstacles);
    ASSERT_TRUE(std::isfinite(reference)) << "seed " << s << "\n" << describe(ch);
    ASSERT_NEAR(path.length_m, reference, 1e-6 * reference)
        << "seed " << s << "\n" << describe(ch) << describe(path);
    int arcs = 0;
    for (std::size_t i = 0; i < path.pieces.size(); ++i) {
      if (path.pieces[i].kind != PathPiece::Kind::arc) continue;
      ++arcs;
      // An inner tangent: the next arc turns the other way.
      if (i + 2 < path.pieces.size() && path.pieces[i + 2].kind == PathPiece::Kind::arc &&
          path.pieces[i].sweep_rad * path.pieces[i + 2].sweep_rad < 0) {
        ++switches;
      }
    }
    wrapped += arcs > 0 ? 1 : 0;
  }
  // The corridors bend enough that most paths really wrap circles, many on both sides.
  std::printf("%d of %d paths wrap circles; %d switch sides\n", wrapped, count, switches);
  EXPECT_GT(wrapped, count / 2);
  EXPECT_GT(switches, count / 10);
}

}  // namespace
}  // namespace dynchan
