// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/planners/registry.hpp"
#include "dynchan/planners/safe_channel_planner.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::planners {
namespace {

using testkit::LinearCrowd;

sim::TrialResult drive(std::string_view planner, const sim::CrowdSource& crowd, Vec2 start, Vec2 goal, double limit_s,
                  std::span<const NamedParam> params = {}) {
  const auto p = make_planner(planner, params);
  return sim::run_trial(crowd, *p, testkit::straight_task(start, goal, limit_s, 0), sim::SimConfig{});
}

// A walker crossing the robot's straight route from the side, timed to meet it there: the paper's
// pipeline keeps its distance from where walkers are, not where they will be.
struct Crossing {
  Vec2 from;
  double speed_mps;
};

TEST(SafeChannel, LetsAWalkerCrossingItsRouteGoFirstWhereThePapersPipelineIsHit) {
  for (const Crossing c : {Crossing{{6.0, 2.0}, 1.2}, Crossing{{8.0, 0.0}, 1.2}, Crossing{{10.0, 2.0}, 0.9},
                           Crossing{{12.0, 0.0}, 0.9}}) {
    const LinearCrowd crowd({{PedId{1}, c.from, {0.0, c.speed_mps}}}, {{0, 0}, {20, 20}});
    const sim::TrialResult paper = drive("dc-paper", crowd, {0, 10}, {20, 10}, 60);
    const sim::TrialResult dc = drive("dc", crowd, {0, 10}, {20, 10}, 60);
    const std::string scene = "walker from (" + std::to_string(c.from.x) + ", " + std::to_string(c.from.y) + ")";
    EXPECT_EQ(paper.outcome, sim::Outcome::collision) << scene << ": no longer shows the paper pipeline's failure";
    EXPECT_EQ(dc.outcome, sim::Outcome::success) << scene << ": " << dc.reason;
    EXPECT_GE(dc.min_distance_m, 1.0) << scene;
    EXPECT_LT(dc.travel_time_s, 25.0) << scene;
  }
}

TEST(SafeChannel, WithItsRoutesCirclesWhereWalkersWillBeStillLetsACrossingWalkerGoFirst) {
  const std::vector<NamedParam> params{{"time_consistent", 1}};
  SafeChannelConfig safety;
  safety.time_consistent = 1;
  EXPECT_EQ(SafeChannelPlanner(PlannerConfig{}, safety).route().config().passing_rounds, 1)
      << "the route places its circles at passing times";
  for (const Crossing c : {Crossing{{6.0, 2.0}, 1.2}, Crossing{{10.0, 2.0}, 0.9}}) {
    const LinearCrowd crowd({{PedId{1}, c.from, {0.0, c.speed_mps}}}, {{0, 0}, {20, 20}});
    const sim::TrialResult dc = drive("dc", crowd, {0, 10}, {20, 10}, 60, params);
    const std::string scene = "walker from (" + std::to_string(c.from.x) + ", " + std::to_string(c.from.y) + ")";
    EXPECT_EQ(dc.outcome, sim::Outcome::success) << scene << ": " << dc.reason;
    EXPECT_GE(dc.min_distance_m, 1.0) << scene;
  }
}

TEST(SafeChannel, GetsOutOfTheWayOfAWalkerHeadingStraightForIt) {
  // Head-on along the robot's line, faster than the robot.
  const LinearCrowd crowd({{PedId{1}, {14.0, 10.0}, {-1.3, 0.0}}}, {{0, 0}, {20, 20}});
  const sim::TrialResult dc = drive("dc", crowd, {0, 10}, {20, 10}, 60);
  EXPECT_EQ(dc.outcome, sim::Outcome::success) << dc.reason;
  EXPECT_GE(dc.min_distance_m, 1.0);
}

TEST(SafeChannel, WithEveryAdditionOffDecidesAsThePapersPipeline) {
  const std::vector<NamedParam> off{{"motion_search", 0}, {"predict_check", 0}, {"speed_planning", 0},
                                    {"evasion", 0},        {"hysteresis", 0},    {"standing_gates", 0}};
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    CrowdSpec spec;
    spec.pedestrians = 5 + static_cast<int>(seed) * 4;
    const Scene scene = random_crowd(spec, seed);
    const LinearCrowd crowd(scene.pedestrians, *scene.workspace);
    const sim::TrialResult a = drive("dc-paper", crowd, scene.robot.position, scene.goal, 30);
    const sim::TrialResult b = drive("dc", crowd, scene.robot.position, scene.goal, 30, off);
    EXPECT_EQ(a.outcome, b.outcome) << "seed " << seed;
    EXPECT_EQ(a.travel_time_s, b.travel_time_s) << "seed " << seed;
    EXPECT_EQ(a.path_length_m, b.path_length_m) << "seed " << seed;
  }
}

TEST(SafeChannel, EveryAdditionSwitchedOnAloneStillReachesAnEmptyGoal) {
  const LinearCrowd crowd({}, {{0, 0}, {20, 20}});
  for (const char* name : {"motion_search", "predict_check", "speed_planning", "evasion", "hysteresis"}) {
    std::vector<NamedParam> only{
        {"motion_search", 0}, {"predict_check", 0}, {"speed_planning", 0}, {"evasion", 0}, {"hysteresis", 0}};
    for (NamedParam& p : only) p.second = p.first == name ? 1.0 : 0.0;
    const sim::TrialResult r = drive("dc", crowd, {0, 10}, {20, 10}, 60, only);
    EXPECT_EQ(r.outcome, sim::Outcome::success) << name << ": " << r.reason;
    EXPECT_LT(r.travel_time_s, 20.0 / 1.2 + 3.0) << name;
  }
}

TEST(SafeChannel, PlansItsRouteAmongThePedestriansWithinReachOfTheRoutesHorizon) {
  // Pedestrians at 3, 9 and 12 m from the robot, the route's reach being 1.2 m/s x 8 s = 9.6 m:
  // the route sees the first two; every one of them is still predicted for the timing and evasion.
  const std::vector<Pedestrian> peds{{PedId{1}, {3.0, 2.0}, {0.0, 0.0}},
                                     {PedId{2}, {9.0, -2.0}, {0.0, 0.0}},
                                     {PedId{3}, {12.0, 2.0}, {0.0, 0.0}}};
  Observation obs;
  obs.robot.position = {0.0, 0.0};
  obs.goal = {20.0, 0.0};
  obs.workspace = {{-5.0, -10.0}, {25.0, 10.0}};
  obs.pedestrians = peds;
  for (const int range : {1, 0}) {
    SafeChannelConfig safety;
    safety.route_range = range;
    SafeChannelPlanner dc(PlannerConfig{}, safety);
    EXPECT_DOUBLE_EQ(dc.route_range_m(), 9.6);
    dc.reset(1);
    dc.decide(obs);
    std::vector<std::int64_t> seen;
    for (const Pedestrian& p : dc.route().last_scene().pedestrians) seen.push_back(p.id.value);
    const std::vector<std::int64_t> expected = range ? std::vector<std::int64_t>{1, 2} : std::vector<std::int64_t>{1, 2, 3};
    EXPECT_EQ(seen, expected) << "route_range " << range;
  }
}

TEST(SafeChannel, StartsItsRouteAlongTheCarsHeadingWhenTheGoalIsBehindIt) {
  // The car faces away from its goal: the route as planned starts backwards, the drivable one
  // forwards, turning round no tighter than the car can (the route as pursued: no motion search).
  Observation obs;
  obs.robot.position = {0.0, 0.0};
  obs.robot.heading_rad = M_PI;
  obs.goal = {20.0, 0.0};
  obs.workspace = {{-10.0, -10.0}, {25.0, 10.0}};
  for (const int drivable : {0, 1}) {
    SafeChannelConfig safety;
    safety.motion_search = 0;
    safety.drivable_start = drivable;
    SafeChannelPlanner dc(PlannerConfig{}, safety);
    dc.reset(1);
    const Decision d = dc.decide(obs);
    ASSERT_GE(d.path.points.size(), 2u);
    const Vec2 first = d.path.points[1] - d.path.points[0];
    const Vec2 heading{std::cos(obs.robot.heading_rad), std::sin(obs.robot.heading_rad)};
    if (drivable) {
      EXPECT_GT(dot(first, heading), 0.99 * norm(first)) << "the drivable route leaves along the heading";
    } else {
      EXPECT_LT(dot(first, heading), 0.0) << "the route as planned leaves backwards";
    }
  }
}

TEST(SafeChannel, ChoosingAmongTheCandidateChannelsNeverTradesASafeRouteForAnUnsafeOne) {
  // Random moving crowds, the car driving through at 1 m/s: with route_choice, a route the speed
  // planner delays or finds unsafe is weighed against the other candidate channels' paths (the
  // route as pursued: no motion search).
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(150);
  int changed = 0;
  for (int k = 0; k < count; ++k) {
    const Scene scene = testkit::moving_crowd(seed, k, 10);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    Observation obs;
    obs.robot.position = scene.robot.position;
    obs.robot.heading_rad = std::atan2(scene.goal.y - scene.robot.position.y, scene.goal.x - scene.robot.position.x);
    obs.robot.speed_mps = 1.0;
    obs.goal = scene.goal;
    obs.pedestrians = scene.pedestrians;
    obs.workspace = *scene.workspace;
    Decision d[2];
    for (const int choice : {0, 1}) {
      SafeChannelConfig safety;
      safety.motion_search = 0;
      safety.route_choice = choice;
      SafeChannelPlanner dc(PlannerConfig{}, safety);
      dc.reset(1);
      d[choice] = dc.decide(obs);
    }
    if (d[0].ok()) {
      EXPECT_TRUE(d[1].ok()) << "gave up a safe route: " << to_string(d[1].status);
    }
    if (d[0].path.points != d[1].path.points) ++changed;
  }
  EXPECT_GT(changed, 0) << "in crowds like these the speed planner sometimes prefers another channel";
}

TEST(SafeChannel, NamesEveryParameterOfTheRouteAndOfItsAdditions) {
  const auto p = make_planner("dc");
  std::vector<std::string> names;
  for (const NamedParam& q : p->params()) names.push_back(q.first);
  for (const char* n : {"r_obs", "horizon_s", "channel_candidates", "clearance_m", "clearance_growth_mps",
                        "safety_horizon_s", "speed_planning", "evasion", "passive_safety", "switch_s",
                        "route_range", "hysteresis", "route_choice", "drivable_start", "standing_gates"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
}

TEST(SafeChannel, RefusesAnUnknownParameterListingEveryValidNameAndAValueOutOfRange) {
  try {
    make_planner("dc", std::vector<NamedParam>{{"clearence_m", 1.0}});
    FAIL() << "accepted a misspelt parameter";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("clearence_m"), std::string::npos) << what;
    EXPECT_NE(what.find("clearance_m"), std::string::npos) << what;
    EXPECT_NE(what.find("r_obs"), std::string::npos) << what;
  }
  EXPECT_THROW(make_planner("dc", std::vector<NamedParam>{{"clearance_m", -1.0}}), std::invalid_argument);
  EXPECT_THROW(make_planner("dc", std::vector<NamedParam>{{"evasion", 0.5}}), std::invalid_argument);
  EXPECT_THROW(make_planner("dc", std::vector<NamedParam>{{"safety_horizon_s", 0.0}}), std::invalid_argument);
  EXPECT_THROW(make_planner("dc", std::vector<NamedParam>{{"passive_safety", 2.0}}), std::invalid_argument);
  EXPECT_THROW(make_planner("dc", std::vector<NamedParam>{{"switch_s", -1.0}}), std::invalid_argument);
  EXPECT_THROW(make_planner("dc", std::vector<NamedParam>{{"r_obs", -1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace dynchan::planners
