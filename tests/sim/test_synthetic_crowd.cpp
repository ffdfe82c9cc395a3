// SPDX-License-Identifier: MIT
// The synthetic crowd of the observability experiment: determinism, spawning, speeds, re-draws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "dynchan/sim/synthetic_crowd.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::sim {
namespace {

using testkit::test_count;
using testkit::test_seed;

/// Slack for positions reconstructed from a track (m): rounding of a few multiply-adds.
constexpr double position_slack_m = 1e-9;

SyntheticCrowdConfig short_config(double duration_s = 60.0) {
  SyntheticCrowdConfig c;
  c.duration_s = duration_s;
  return c;
}

bool same(const std::vector<Pedestrian>& a, const std::vector<Pedestrian>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].position != b[i].position || a[i].velocity != b[i].velocity) return false;
  }
  return true;
}

TEST(SyntheticCrowd, IsDeterministicForASeedAndAnyQueryOrder) {
  const std::uint64_t seed = test_seed();
  const SyntheticCrowd a(short_config(), seed);
  const SyntheticCrowd b(short_config(), seed);
  std::vector<double> times;
  for (double t = 0.0; t <= 60.0; t += 0.37) times.push_back(t);
  std::vector<std::vector<Pedestrian>> forward;
  for (double t : times) forward.push_back(a.observe(t));
  for (std::size_t i = times.size(); i-- > 0;) {
    ASSERT_TRUE(same(b.observe(times[i]), forward[i])) << "seed " << seed << " t " << times[i];
    ASSERT_TRUE(same(a.observe(times[i]), forward[i])) << "seed " << seed << " t " << times[i];
  }
}

TEST(SyntheticCrowd, TracksDoNotDependOnTheDuration) {
  const SyntheticCrowd shorter(short_config(20.0), test_seed());
  const SyntheticCrowd longer(short_config(100.0), test_seed());
  for (double t = 0.0; t <= 20.0; t += 0.5) ASSERT_TRUE(same(shorter.observe(t), longer.observe(t))) << "t " << t;
}

TEST(SyntheticCrowd, DiffersAcrossSeeds) {
  const SyntheticCrowd a(short_config(), test_seed());
  const SyntheticCrowd b(short_config(), test_seed() + 1);
  int differing = 0;
  for (double t = 0.0; t <= 60.0; t += 1.0) differing += same(a.observe(t), b.observe(t)) ? 0 : 1;
  EXPECT_EQ(differing, 61) << "seeds " << test_seed() << " and " << test_seed() + 1;
}

TEST(SyntheticCrowd, SpawnsOnePedestrianAtEachSideEvery5s) {
  const SyntheticCrowdConfig config = short_config(62.0);
  const SyntheticCrowd crowd(config, test_seed());
  const auto& tracks = crowd.tracks();
  ASSERT_EQ(tracks.size(), 2u * 13u);  // t = 0, 5, ..., 60
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    SCOPED_TRACE("seed " + std::to_string(test_seed()) + " pedestrian " + std::to_string(k));
    EXPECT_EQ(tracks[k].id, PedId{static_cast<std::int64_t>(k)});
    EXPECT_DOUBLE_EQ(tracks[k].spawn_s(), 5.0 * static_cast<double>(k / 2));
    EXPECT_EQ(tracks[k].from_left, k % 2 == 0);
    EXPECT_DOUBLE_EQ(tracks[k].points.front().x, tracks[k].from_left ? 0.0 : config.width_m);
  }
  // Observed: ids 2i and 2i+1 appear exactly at t = 5i, on their edges.
  for (int i = 0; i <= 12; ++i) {
    const double t = 5.0 * i;
    std::set<std::int64_t> before;
    if (i > 0) {
      for (const Pedestrian& p : crowd.observe(std::nextafter(t, 0.0))) before.insert(p.id.value);
    }
    std::set<std::int64_t> now;
    for (const Pedestrian& p : crowd.observe(t)) {
      now.insert(p.id.value);
      if (p.id.value / 2 == i) {
        EXPECT_DOUBLE_EQ(p.position.x, p.id.value % 2 == 0 ? 0.0 : config.width_m);
      }
    }
    EXPECT_FALSE(before.contains(2 * i) || before.contains(2 * i + 1)) << "t " << t;
    EXPECT_TRUE(now.contains(2 * i) && now.contains(2 * i + 1)) << "t " << t;
  }
}

TEST(SyntheticCrowd, SpeedsPositionsAndGoalsStayWithinTheirBounds) {
  const SyntheticCrowdConfig config = short_config(120.0);
  // DYNCHAN_TEST_COUNT counts random cases; one crowd, observed 481 times, counts as 1000.
  const int seeds = std::max(1, test_count(20000) / 1000);
  for (int s = 0; s < seeds; ++s) {
    const std::uint64_t seed = test_seed() + static_cast<std::uint64_t>(s);
    const SyntheticCrowd crowd(config, seed);
    for (double t = 0.0; t <= config.duration_s; t += 0.25) {
      for (const Pedestrian& p : crowd.observe(t)) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " t " + std::to_string(t) + " id " + std::to_string(p.id.value));
        const double speed = norm(p.velocity);
        ASSERT_GE(speed, config.min_speed_mps - 1e-12);
        ASSERT_LE(speed, config.max_speed_mps + 1e-12);
        ASSERT_GE(p.position.x, -position_slack_m);
        ASSERT_LE(p.position.x, config.width_m + position_slack_m);
        ASSERT_GE(p.position.y, config.edge_margin_m - position_slack_m);
        ASSERT_LE(p.position.y, config.height_m - config.edge_margin_m + position_slack_m);
        // Walking towards the far side.
        ASSERT_GT(p.id.value % 2 == 0 ? p.velocity.x : -p.velocity.x, 0.0);
      }
    }
    for (const PedestrianTrack& track : crowd.tracks()) {
      for (const Vec2& g : track.goals) {
        ASSERT_DOUBLE_EQ(g.x, track.from_left ? config.width_m : 0.0) << "seed " << seed;
        ASSERT_GE(g.y, config.edge_margin_m);
        ASSERT_LE(g.y, config.height_m - config.edge_margin_m);
      }
    }
  }
}

TEST(SyntheticCrowd, GoalsAndSpeedsAreRedrawnEvery3sUntilThePedestrianLeaves) {
  const SyntheticCrowdConfig config = short_config(100.0);
  const SyntheticCrowd crowd(config, test_seed());
  for (const PedestrianTrack& track : crowd.tracks()) {
    SCOPED_TRACE("seed " + std::to_string(test_seed()) + " id " + std::to_string(track.id.value));
    ASSERT_GE(track.times_s.size(), 2u);
    ASSERT_EQ(track.goals.size(), track.times_s.size() - 1);
    for (std::size_t i = 0; i + 2 < track.times_s.size(); ++i) {
      ASSERT_NEAR(track.times_s[i + 1] - track.times_s[i], config.redraw_period_s, 1e-9);
      // A new goal (almost surely different) at every re-draw.
      ASSERT_NE(track.goals[i + 1], track.goals[i]);
      ASSERT_NE(track.speeds_mps[i + 1], track.speeds_mps[i]);
    }
    const double last = track.times_s.back() - track.times_s[track.times_s.size() - 2];
    ASSERT_GT(last, 0.0);
    ASSERT_LE(last, config.redraw_period_s + 1e-9);
    // Leaves on reaching its far side: the last knot is on the far edge, and it is gone then.
    ASSERT_NEAR(track.points.back().x, track.from_left ? config.width_m : 0.0, 1e-9);
    if (track.exit_s() <= config.duration_s) {
      for (const Pedestrian& p : crowd.observe(track.exit_s())) ASSERT_NE(p.id, track.id);
    }
    // Between knots the observed velocity points at that stretch's goal, at its speed.
    for (std::size_t i = 0; i + 1 < track.times_s.size(); ++i) {
      const double t = 0.5 * (track.times_s[i] + track.times_s[i + 1]);
      if (t > config.duration_s) break;
      bool seen = false;
      for (const Pedestrian& p : crowd.observe(t)) {
        if (p.id != track.id) continue;
        seen = true;
        const Vec2 to_goal = track.goals[i] - p.position;
        ASSERT_NEAR(cross(normalized(to_goal), normalized(p.velocity)), 0.0, 1e-9);
        ASSERT_GT(dot(to_goal, p.velocity), 0.0);
        ASSERT_NEAR(norm(p.velocity), track.speeds_mps[i], 1e-12);
      }
      ASSERT_TRUE(seen) << "t " << t;
    }
  }
}

TEST(SyntheticCrowd, PositionsAreContinuousAcrossRedraws) {
  const SyntheticCrowd crowd(short_config(), test_seed());
  for (const PedestrianTrack& track : crowd.tracks()) {
    for (std::size_t i = 1; i + 1 < track.times_s.size(); ++i) {
      const double t = track.times_s[i];
      if (t > 60.0) break;
      Vec2 before, at;
      for (const Pedestrian& p : crowd.observe(std::nextafter(t, 0.0)))
        if (p.id == track.id) before = p.position;
      for (const Pedestrian& p : crowd.observe(t))
        if (p.id == track.id) at = p.position;
      ASSERT_LT(distance(before, at), 1e-6) << "id " << track.id.value << " t " << t;
      ASSERT_LT(distance(at, track.points[i]), position_slack_m);
    }
  }
}

TEST(SyntheticCrowd, TheRobotTaskRunsBetweenOppositeCornersWithAnInset) {
  const SyntheticCrowdConfig config;
  const SyntheticCrowd crowd(config, 1);
  const Workspace ws = crowd.workspace();
  EXPECT_EQ(ws.min, (Vec2{0.0, 0.0}));
  EXPECT_EQ(ws.max, (Vec2{30.0, 20.0}));
  const CrowdTask there = crowd.task(CrowdTaskDirection::lower_right_to_upper_left);
  EXPECT_EQ(there.start, (Vec2{29.0, 1.0}));
  EXPECT_EQ(there.goal, (Vec2{1.0, 19.0}));
  EXPECT_NEAR(there.heading_rad, std::atan2(18.0, -28.0), 1e-15);
  const CrowdTask back = crowd.task(CrowdTaskDirection::upper_left_to_lower_right);
  EXPECT_EQ(back.start, there.goal);
  EXPECT_EQ(back.goal, there.start);
}

TEST(SyntheticCrowd, InvalidConfigsAndTimesAreRejected) {
  const auto expect_rejected = [](SyntheticCrowdConfig c, const std::string& field) {
    try {
      SyntheticCrowd crowd(c, 0);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SyntheticCrowdConfig c;
  c.width_m = 0.0;
  expect_rejected(c, "width_m");
  c = {};
  c.height_m = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(c, "height_m");
  c = {};
  c.spawn_period_s = -1.0;
  expect_rejected(c, "spawn_period_s");
  c = {};
  c.redraw_period_s = 0.0;
  expect_rejected(c, "redraw_period_s");
  c = {};
  c.max_speed_mps = 0.5;  // below min
  expect_rejected(c, "max_speed_mps");
  c = {};
  c.edge_margin_m = 10.0;
  expect_rejected(c, "edge_margin_m");
  c = {};
  c.duration_s = 1e12;
  expect_rejected(c, "duration_s");
  c = {};
  c.robot_inset_m = 15.0;
  expect_rejected(c, "robot_inset_m");

  const SyntheticCrowd crowd(short_config(10.0), 3);
  EXPECT_THROW((void)crowd.observe(-0.1), std::invalid_argument);
  EXPECT_THROW((void)crowd.observe(10.5), std::invalid_argument);
  EXPECT_THROW((void)crowd.observe(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_NO_THROW((void)crowd.observe(10.0));
}

}  // namespace
}  // namespace dynchan::sim
