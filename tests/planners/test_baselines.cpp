// SPDX-License-Identifier: MIT
// The baseline planners: head-on avoidance, wait-and-go's stop and resume, ORCA against
// hand-computed velocities and a brute-force linear program, GVO's choice rule, the social force,
// velocity tracking and dc-static.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/dc_static.hpp"
#include "dynchan/planners/gvo.hpp"
#include "dynchan/planners/orca.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/planners/social_force.hpp"
#include "dynchan/planners/velocity_tracking.hpp"
#include "dynchan/planners/wait_and_go.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::planners::baseline_test {

using testkit::linear_crowd;

namespace {

sim::TrialSpec task(Vec2 start, Vec2 goal, double limit_s) { return testkit::straight_task(start, goal, limit_s); }

// ---------------------------------------------------------------------------------------------
// Head-on: one pedestrian walking straight at the robot along its line to the goal.

class HeadOn : public ::testing::TestWithParam<std::string> {};

TEST_P(HeadOn, APedestrianWalkingStraightAtTheRobotIsAvoided) {
  const auto crowd = linear_crowd({{PedId{1}, {14.0, 0.0}, {-1.0, 0.0}}}, {{-2.0, -8.0}, {26.0, 8.0}});
  const auto planner = make_planner(GetParam());
  const sim::TrialResult r = sim::run_trial(*crowd, *planner, task({0.0, 0.0}, {24.0, 0.0}, 60.0), sim::SimConfig{});
  EXPECT_NE(r.outcome, sim::Outcome::collision) << r.reason << " (closest " << r.min_distance_m << " m)";
  EXPECT_EQ(r.outcome, sim::Outcome::success) << r.reason;
  EXPECT_GE(r.min_distance_m, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Avoiders, HeadOn, ::testing::Values("gvo", "orca", "social-force", "dc"),
                         [](const auto& info) {
                           std::string s = info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

// ---------------------------------------------------------------------------------------------
// wait-and-go

TEST(WaitAndGo, StopsBeforeACrossingPedestrianAndResumesAfterIt) {
  // The pedestrian walks up the line x = 8 and crosses the robot's line y = 0 at t = 7 s, just when
  // the robot, driving on at full speed, would get there (t = 7.27 s).
  const auto crowd = linear_crowd({{PedId{1}, {8.0, -7.0}, {0.0, 1.0}}}, {{-2.0, -8.0}, {22.0, 8.0}});
  const sim::TrialSpec spec = task({0.0, 0.0}, {20.0, 0.0}, 60.0);
  struct Sample {
    double t, speed, x;
    DecisionStatus status;
  };
  std::vector<Sample> log;
  WaitAndGoPlanner planner;
  const sim::TrialResult r = sim::run_trial(*crowd, planner, spec, sim::SimConfig{}, [&](const sim::StepRecord& rec) {
    log.push_back({rec.time_s, rec.robot->speed_mps, rec.robot->position.x, rec.decision->status});
  });
  ASSERT_EQ(r.outcome, sim::Outcome::success) << r.reason;
  EXPECT_GE(r.min_distance_m, 1.0);
  const auto first_wait = std::find_if(log.begin(), log.end(), [](const Sample& s) { return s.status == DecisionStatus::wait; });
  ASSERT_NE(first_wait, log.end()) << "never waited";
  // Full speed before the wait.
  EXPECT_TRUE(std::any_of(log.begin(), first_wait, [](const Sample& s) { return s.speed > 1.1; }));
  // Then at rest, short of the pedestrian's line by more than the collision distance, before it crosses.
  const auto rest = std::find_if(first_wait, log.end(), [](const Sample& s) { return s.speed < 1e-9; });
  ASSERT_NE(rest, log.end()) << "never came to rest";
  EXPECT_EQ(rest->status, DecisionStatus::wait);
  EXPECT_LT(rest->x, 8.0 - 1.0);
  EXPECT_LT(rest->t, 7.0);
  // Then going again, back to full speed, and reaching x = 8 only after the pedestrian (y = t - 7).
  const auto resume = std::find_if(rest, log.end(), [](const Sample& s) { return s.status == DecisionStatus::go; });
  ASSERT_NE(resume, log.end()) << "never went again";
  EXPECT_TRUE(std::any_of(resume, log.end(), [](const Sample& s) { return s.speed > 1.1; }));
  const auto at_line = std::find_if(log.begin(), log.end(), [](const Sample& s) { return s.x >= 8.0; });
  ASSERT_NE(at_line, log.end());
  EXPECT_GT(at_line->t - 7.0, 1.0) << "the pedestrian should be past the robot's line";

  // Without waiting (no stop distance, no horizon) the same trial is a collision.
  const NamedParam never[] = {{"stop_distance_m", 1e-6}, {"horizon_s", 0.0}};
  const auto reckless = make_planner("wait-and-go", never);
  EXPECT_EQ(sim::run_trial(*crowd, *reckless, spec, sim::SimConfig{}).outcome, sim::Outcome::collision);
}

TEST(WaitAndGo, DrivesStraightAtTheGoalAtFullSpeedWhenNobodyIsNear) {
  WaitAndGoPlanner planner;
  sim::CarState robot;
  robot.heading_rad = 0.3;
  const std::vector<Pedestrian> far{{PedId{1}, {-30.0, 0.0}, {0.0, 0.0}}};
  const Decision d = planner.decide({0.0, robot, sim::RobotLimits{}, {10.0, 0.0}, far, {{-40, -10}, {20, 10}}});
  EXPECT_EQ(d.status, DecisionStatus::go);
  EXPECT_NEAR(d.command.speed_mps, 1.2 * std::cos(0.3), 1e-12);
  EXPECT_NEAR(d.command.steering_rad, -0.3, 1e-12);  // gain 1 times the heading error
}

TEST(WaitAndGo, DoesNotStopForSomeoneWalkingIntoItFromBehind) {
  // Standing still would be hit sooner than going: waiting cannot help.
  WaitAndGoPlanner planner;
  sim::CarState robot;
  const std::vector<Pedestrian> behind{{PedId{1}, {-3.0, 0.0}, {2.0, 0.0}}};
  const Decision d = planner.decide({0.0, robot, sim::RobotLimits{}, {10.0, 0.0}, behind, {{-10, -10}, {20, 10}}});
  EXPECT_EQ(d.status, DecisionStatus::go);
}

// ---------------------------------------------------------------------------------------------
// ORCA, against velocities computed by hand.
//
// Robot at the origin with velocity v = (1.2, 0), speed limit 1.2 m/s, combined radius R = 1 m
// (margin 0), horizon tau = 8 s; pedestrians standing, so the relative velocity is v.
//
// Pedestrian A at p = (4, 1): w = v - p / tau = (0.7, -0.125), w . p = 2.675 > 0, so v is nearest
// a leg; cross(p, w) = -1.2 < 0: the right leg. With leg = sqrt(|p|^2 - R^2) = 4 its direction is
// -(p.x leg + p.y R, -p.x R + p.y leg) / |p|^2 = -(17, 0) / 17 = (-1, 0) (the tangent from the
// origin to the unit circle at (4, 1) touches it at (4, 0): the x axis), and
// u = (v . d) d - v = 0. Half-plane: y <= 0 through v + u = (1.2, 0).
//
// Pedestrian B at p = (10, 0): w = (1.2 - 1.25, 0) = (-0.05, 0), w . p = -0.5 < 0 and
// (w . p)^2 = 0.25 > R^2 |w|^2 = 0.0025, so v is nearest the cut-off disc (centre p / tau =
// (1.25, 0), radius R / tau = 0.125); u = unit(w) (R / tau - |w|) = (-0.075, 0). Full
// responsibility: the line passes through v + u = (1.125, 0) (reciprocal ORCA would use v + u/2 =
// (1.1625, 0)), direction (0, 1): the half-plane x <= 1.125.
//
// Preferred velocity (1.15, 0.3), inside the speed disc (|.|^2 = 1.4125 < 1.44):
//   A only:  nearest point of y <= 0             -> (1.15, 0)
//   B only:  nearest point of x <= 1.125         -> (1.125, 0.3)  (|.|^2 = 1.3556 < 1.44)
//   A and B: it violates both, each projection violates the other: the corner (1.125, 0).

OrcaConfig hand_config() {
  OrcaConfig c;
  c.time_horizon_s = 8.0;
  c.radius_m = 1.0;
  c.margin_m = 0.0;
  c.neighbor_dist_m = 20.0;
  return c;
}

constexpr double orca_tol = 1e-12;
const Vec2 hand_velocity{1.2, 0.0};
const Vec2 hand_preferred{1.15, 0.3};
const Pedestrian ped_a{PedId{1}, {4.0, 1.0}, {0.0, 0.0}};
const Pedestrian ped_b{PedId{2}, {10.0, 0.0}, {0.0, 0.0}};

TEST(Orca, LineOfAPedestrianBesideTheCourseIsTheRightLegThroughTheOrigin) {
  const OrcaLine l = orca_line(hand_velocity, ped_a.position, hand_velocity, 1.0, 8.0, 0.1);
  EXPECT_NEAR(l.direction.x, -1.0, orca_tol);
  EXPECT_NEAR(l.direction.y, 0.0, orca_tol);
  EXPECT_NEAR(l.point.x, 1.2, orca_tol);
  EXPECT_NEAR(l.point.y, 0.0, orca_tol);
}

TEST(Orca, LineOfAPedestrianAheadIsOnTheCutOffDiscShiftedByTheWholeU) {
  const OrcaLine l = orca_line(hand_velocity, ped_b.position, hand_velocity, 1.0, 8.0, 0.1);
  EXPECT_NEAR(l.direction.x, 0.0, orca_tol);
  EXPECT_NEAR(l.direction.y, 1.0, orca_tol);
  EXPECT_NEAR(l.point.x, 1.125, orca_tol);
  EXPECT_NEAR(l.point.y, 0.0, orca_tol);
}

TEST(Orca, LineOfAPedestrianAlreadyTooCloseLeavesItsDiscInOneTimeStep) {
  // p = (0.5, 0), v = 0, time step 0.1 s: w = v - p / 0.1 = (-5, 0); u = unit(w) (R / 0.1 - |w|) =
  // (-5, 0): the half-plane x <= -5 (0.5 m to go in 0.1 s).
  const OrcaLine l = orca_line({0.0, 0.0}, {0.5, 0.0}, {0.0, 0.0}, 1.0, 8.0, 0.1);
  EXPECT_NEAR(l.point.x, -5.0, 1e-12);
  EXPECT_NEAR(l.point.y, 0.0, 1e-12);
  EXPECT_NEAR(l.direction.x, 0.0, 1e-12);
  EXPECT_NEAR(l.direction.y, 1.0, 1e-12);
}

TEST(Orca, VelocityForOneNeighbourEqualsTheHandComputedValue) {
  const std::vector<Pedestrian> a{ped_a};
  const OrcaSolution s = orca_velocity({0, 0}, hand_velocity, hand_preferred, a, 1.2, hand_config());
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.velocity.x, 1.15, orca_tol);
  EXPECT_NEAR(s.velocity.y, 0.0, orca_tol);
  const std::vector<Pedestrian> b{ped_b};
  const OrcaSolution sb = orca_velocity({0, 0}, hand_velocity, hand_preferred, b, 1.2, hand_config());
  EXPECT_NEAR(sb.velocity.x, 1.125, orca_tol);
  EXPECT_NEAR(sb.velocity.y, 0.3, orca_tol);
}

TEST(Orca, VelocityForTwoNeighboursEqualsTheHandComputedCorner) {
  for (const auto& peds : {std::vector<Pedestrian>{ped_a, ped_b}, std::vector<Pedestrian>{ped_b, ped_a}}) {
    const OrcaSolution s = orca_velocity({0, 0}, hand_velocity, hand_preferred, peds, 1.2, hand_config());
    EXPECT_TRUE(s.feasible);
    EXPECT_NEAR(s.velocity.x, 1.125, orca_tol);
    EXPECT_NEAR(s.velocity.y, 0.0, orca_tol);
  }
  // Translation invariance: the same scene around another robot position.
  const Vec2 o{-3.5, 7.25};
  const std::vector<Pedestrian> moved{{PedId{1}, o + ped_a.position, {}}, {PedId{2}, o + ped_b.position, {}}};
  const OrcaSolution s = orca_velocity(o, hand_velocity, hand_preferred, moved, 1.2, hand_config());
  EXPECT_NEAR(s.velocity.x, 1.125, 1e-9);
  EXPECT_NEAR(s.velocity.y, 0.0, 1e-9);
}

TEST(Orca, NeighboursBeyondTheNeighbourDistanceAreIgnored) {
  OrcaConfig c = hand_config();
  c.neighbor_dist_m = 5.0;  // A at 4.12 m counts, B at 10 m does not
  const std::vector<Pedestrian> peds{ped_a, ped_b};
  const OrcaSolution s = orca_velocity({0, 0}, hand_velocity, hand_preferred, peds, 1.2, c);
  EXPECT_NEAR(s.velocity.x, 1.15, orca_tol);
  c.neighbor_dist_m = 20.0;
  c.max_neighbors = 1;  // only the nearest, A
  const OrcaSolution s1 = orca_velocity({0, 0}, hand_velocity, hand_preferred, peds, 1.2, c);
  EXPECT_NEAR(s1.velocity.x, 1.15, orca_tol);
}

TEST(Orca, InfeasibleHalfPlanesFallBackToTheSmallestLargestViolation) {
  // y <= 0 and y >= 0.2 have no common point: the 3-D program settles half-way, y = 0.1, where
  // both are violated by 0.1 and no point does better.
  const std::vector<OrcaLine> lines{{{0.0, 0.0}, {-1.0, 0.0}}, {{0.0, 0.2}, {1.0, 0.0}}};
  const OrcaSolution s = solve_orca(lines, 1.2, {1.0, 0.5});
  EXPECT_FALSE(s.feasible);
  EXPECT_NEAR(s.velocity.y, 0.1, 1e-12);
  EXPECT_LE(norm(s.velocity), 1.2 + 1e-12);
}

// Brute force: the best point of a fine grid over the speed disc, for the 2-D program (nearest
// the preferred velocity among feasible points) and the 3-D one (least largest violation).
struct GridBest {
  bool any_feasible = false;
  double nearest = std::numeric_limits<double>::infinity();
  double least_violation = std::numeric_limits<double>::infinity();
};

double max_violation(std::span<const OrcaLine> lines, Vec2 v) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const OrcaLine& l : lines) worst = std::max(worst, -cross(l.direction, v - l.point));
  return worst;
}

GridBest grid_best(std::span<const OrcaLine> lines, double r, Vec2 pref, int n) {
  GridBest g;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const Vec2 v{-r + 2 * r * i / n, -r + 2 * r * j / n};
      if (norm(v) > r) continue;
      const double viol = max_violation(lines, v);
      g.least_violation = std::min(g.least_violation, viol);
      if (viol <= 0.0) {
        g.any_feasible = true;
        g.nearest = std::min(g.nearest, distance(v, pref));
      }
    }
  }
  return g;
}

TEST(Orca, LinearProgramAgreesWithABruteForceGridOnRandomHalfPlanes) {
  const std::uint64_t seed = testkit::test_seed() + 303;
  const int count = testkit::test_count(150);
  const double r = 1.2;
  const int n = 240;
  const double cell = 2 * r / n;  // a grid point lies within cell of every point of the disc
  for (int k = 0; k < count; ++k) {
    testkit::Random rng(seed + static_cast<std::uint64_t>(k));
    std::vector<OrcaLine> lines;
    const int m = rng.integer(1, 6);
    for (int i = 0; i < m; ++i) {
      const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
      lines.push_back({{rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)}, {std::cos(a), std::sin(a)}});
    }
    const Vec2 pref{rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)};
    std::ostringstream input;
    input.precision(17);
    input << "seed " << seed + k << ", preferred (" << pref.x << ", " << pref.y << "), lines";
    for (const OrcaLine& l : lines) {
      input << " [(" << l.point.x << ", " << l.point.y << ") dir (" << l.direction.x << ", " << l.direction.y << ")]";
    }
    const OrcaSolution s = solve_orca(lines, r, pref);
    const GridBest g = grid_best(lines, r, pref, n);
    ASSERT_LE(norm(s.velocity), r + 1e-9) << input.str();
    if (s.feasible) {
      ASSERT_LE(max_violation(lines, s.velocity), 1e-9) << input.str();
      ASSERT_LE(distance(s.velocity, pref), g.nearest + 1e-9) << "a grid point is nearer: " << input.str();
    } else {
      ASSERT_FALSE(g.any_feasible) << "the program said infeasible, the grid found a point: " << input.str();
      ASSERT_LE(max_violation(lines, s.velocity), g.least_violation + 1e-9) << input.str();
      // And the grid comes within one cell of it (the violation is 1-Lipschitz).
      ASSERT_GE(max_violation(lines, s.velocity), g.least_violation - cell * std::numbers::sqrt2) << input.str();
    }
  }
}

TEST(Orca, PlannerSteersTheCarAwayFromAPedestrianAhead) {
  OrcaPlanner planner;
  sim::CarState robot;
  robot.speed_mps = 1.2;
  const std::vector<Pedestrian> ahead{{PedId{1}, {4.0, 0.2}, {-1.0, 0.0}}};
  const Decision d = planner.decide({0.0, robot, sim::RobotLimits{}, {20.0, 0.0}, ahead, {{-5, -5}, {25, 5}}});
  EXPECT_EQ(d.status, DecisionStatus::ok);
  EXPECT_LT(planner.last_velocity().y, 0.0) << "passes on the side away from the offset";
  EXPECT_LT(d.command.steering_rad, 0.0);
}

// ---------------------------------------------------------------------------------------------
// GVO

TEST(Gvo, ChoosesTheFreeControlNearestThePreferredOrElseTheLatestCollision) {
  const std::uint64_t seed = testkit::test_seed() + 404;
  const int count = testkit::test_count(30);
  const sim::RobotLimits limits;
  int some_free = 0, none_free = 0;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(k);
    testkit::Random rng(s);
    testkit::CrowdSpec spec;
    spec.pedestrians = rng.integer(1, 40);
    spec.density_per_m2 = rng.uniform(0.05, 1.0);
    const Scene scene = testkit::random_crowd(spec, s);
    sim::CarState robot;
    robot.position = scene.robot.position;
    robot.speed_mps = rng.uniform(0.0, 1.2);
    GvoPlanner planner;
    planner.reset(s);
    const Decision d = planner.decide({0.0, robot, limits, scene.goal, scene.pedestrians, *scene.workspace});
    const auto& cands = planner.last_candidates();
    ASSERT_EQ(cands.size(), 41u);
    const bool any_free = std::any_of(cands.begin(), cands.end(), [](const auto& c) { return std::isinf(c.first_collision_s); });
    (any_free ? some_free : none_free) += 1;
    EXPECT_EQ(d.ok(), any_free);
    for (const GvoCandidate& c : cands) {
      ASSERT_GE(c.control.speed_mps, 0.0);
      ASSERT_LE(c.control.speed_mps, limits.max_speed_mps);
      ASSERT_LE(std::abs(c.control.steering_rad), limits.max_steering_rad);
      const bool chosen_free = d.ok();
      if (chosen_free) {
        if (std::isinf(c.first_collision_s)) {
          ASSERT_GE(c.cost, 0.0);
          const auto chosen = std::find_if(cands.begin(), cands.end(), [&](const auto& x) {
            return x.control.speed_mps == d.command.speed_mps && x.control.steering_rad == d.command.steering_rad;
          });
          ASSERT_NE(chosen, cands.end());
          ASSERT_TRUE(std::isinf(chosen->first_collision_s));
          ASSERT_LE(chosen->cost, c.cost) << "seed " << s << " " << testkit::describe(scene);
        }
      } else {
        const auto chosen = std::find_if(cands.begin(), cands.end(), [&](const auto& x) {
          return x.control.speed_mps == d.command.speed_mps && x.control.steering_rad == d.command.steering_rad;
        });
        ASSERT_NE(chosen, cands.end());
        ASSERT_GE(chosen->first_collision_s, c.first_collision_s) << "seed " << s << " " << testkit::describe(scene);
      }
    }
  }
  if (count >= 20) {
    EXPECT_GT(some_free, 0) << "the random crowds should exercise both cases";
    EXPECT_GT(none_free, 0) << "the random crowds should exercise both cases";
  }
}

TEST(Gvo, InAnEmptySceneTakesThePreferredControlFullSpeedAtTheGoal) {
  GvoPlanner planner;
  planner.reset(1);
  sim::CarState robot;
  const Decision d = planner.decide({0.0, robot, sim::RobotLimits{}, {10.0, 0.0}, {}, {{-1, -1}, {11, 1}}});
  EXPECT_TRUE(d.ok());
  EXPECT_EQ(d.command.speed_mps, 1.2);
  EXPECT_EQ(d.command.steering_rad, 0.0);
}

TEST(Gvo, FirstCollisionTimesMatchTheRolloutAtTenHertz) {
  // A pedestrian standing 3 m straight ahead, radius 1 + 0.1 m: driving straight at full speed
  // from rest, the robot is within 1.1 m once it has driven 1.9 m.
  GvoConfig c;
  c.samples = 1;
  GvoPlanner planner(c);
  planner.reset(3);
  sim::CarState robot;
  const std::vector<Pedestrian> ahead{{PedId{1}, {3.0, 0.0}, {0.0, 0.0}}};
  (void)planner.decide({0.0, robot, sim::RobotLimits{}, {10.0, 0.0}, ahead, {{-1, -1}, {11, 1}}});
  const GvoCandidate& preferred = planner.last_candidates().back();
  // Distance after t (accelerating 1 m/s^2 until 1.2 s, then 1.2 m/s): 0.72 + 1.2 (t - 1.2) >= 1.9
  // gives t >= 2.183 s: the first 10 Hz check past it is 2.2 s.
  EXPECT_NEAR(preferred.first_collision_s, 2.2, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Social force, against the formula by hand.
//
// Robot at the origin moving (1.2, 0) towards (10, 0) at its 1.2 m/s limit: the relaxation term
// is zero. Defaults A = 3 m/s^2, B = 0.8 m, r = 1 + 0.2 m, lambda = 0.5, side bias 0.5,
// anticipation 3 s. Pedestrians stand still.
//
// Instantaneous (anticipation 0), pedestrian at (3, 0): d = 3, A exp((r - d) / B) = 3 exp(-2.25)
// = 0.316198..., straight ahead (cos phi = 1, w = 1), n = (-1, 0), right = (0, -1):
// force = 0.316198 ((-1, 0) + 0.5 (0, -1)).
// Instantaneous, pedestrian at (-3, 0): straight behind, w = lambda = 0.5, no sideways share:
// force = 0.5 * 0.316198 (1, 0).
// Anticipating 3 s, pedestrian at (3, 1): closest at t = 3.6 / 1.44 = 2.5 s, where the robot is at
// (3, 0): d = 1, n = (0, -1), A exp(0.2 / 0.8) = 3 e^0.25; cos phi = 3 / sqrt(10),
// w = 0.5 + 0.25 (1 + cos phi); force = 3 e^0.25 (0, -(w + 0.5 cos phi)).

TEST(SocialForce, ForceEqualsTheHandComputedValue) {
  SocialForceConfig c;
  c.anticipation_s = 0.0;
  const double m = 3.0 * std::exp(-2.25);
  const std::vector<Pedestrian> ahead{{PedId{1}, {3.0, 0.0}, {0.0, 0.0}}};
  const Vec2 f = social_force({0, 0}, {1.2, 0}, 0.0, {10, 0}, ahead, 1.2, c);
  EXPECT_NEAR(f.x, -m, 1e-12);
  EXPECT_NEAR(f.y, -0.5 * m, 1e-12);
  const std::vector<Pedestrian> behind{{PedId{1}, {-3.0, 0.0}, {0.0, 0.0}}};
  const Vec2 g = social_force({0, 0}, {1.2, 0}, 0.0, {10, 0}, behind, 1.2, c);
  EXPECT_NEAR(g.x, 0.5 * m, 1e-12);
  EXPECT_NEAR(g.y, 0.0, 1e-12);
  // Alone, from rest: (1.2 e - 0) / tau = (2.4, 0).
  const Vec2 h = social_force({0, 0}, {0, 0}, 0.0, {10, 0}, {}, 1.2, c);
  EXPECT_NEAR(h.x, 2.4, 1e-12);
  EXPECT_NEAR(h.y, 0.0, 1e-12);
}

TEST(SocialForce, AnticipatedForceEqualsTheHandComputedValue) {
  const SocialForceConfig c;  // anticipation 3 s
  const std::vector<Pedestrian> left{{PedId{1}, {3.0, 1.0}, {0.0, 0.0}}};
  const Vec2 f = social_force({0, 0}, {1.2, 0}, 0.0, {10, 0}, left, 1.2, c);
  const double cos_phi = 3.0 / std::sqrt(10.0);
  const double w = 0.5 + 0.25 * (1.0 + cos_phi);
  EXPECT_NEAR(f.x, 0.0, 1e-12);
  EXPECT_NEAR(f.y, -3.0 * std::exp(0.25) * (w + 0.5 * cos_phi), 1e-12);
}

TEST(SocialForce, DeadOnCourseTheRobotIsPushedToItsRight) {
  const SocialForceConfig c;
  const std::vector<Pedestrian> head_on{{PedId{1}, {6.0, 0.0}, {-1.0, 0.0}}};
  const Vec2 f = social_force({0, 0}, {1.2, 0}, 0.0, {10, 0}, head_on, 1.2, c);
  EXPECT_LT(f.y, 0.0);
}

TEST(SocialForce, PlannerIntegratesTheForceOverTheElapsedTime) {
  SocialForcePlanner planner;
  planner.reset(0);
  sim::CarState robot;
  const Observation o0{0.0, robot, sim::RobotLimits{}, {10, 0}, {}, {{-1, -1}, {11, 1}}};
  (void)planner.decide(o0);  // first step: time_step_s = 0.1 s of (2.4, 0)
  EXPECT_NEAR(planner.last_velocity().x, 0.24, 1e-12);
  Observation o1 = o0;
  o1.time_s = 0.3;  // 0.3 s later: + 0.3 (1.2 - 0.24) / 0.5
  (void)planner.decide(o1);
  EXPECT_NEAR(planner.last_velocity().x, 0.24 + 0.3 * 0.96 / 0.5, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Velocity tracking and the velocity obstacle

TEST(VelocityTracking, FollowsTheDesiredHeadingProportionallyAndSlowsForTheError) {
  const sim::RobotLimits lim;
  const VelocityTrackingConfig c;
  sim::CarState s;
  s.heading_rad = 0.0;
  sim::Command cmd = track_velocity(s, {1.0, 0.0}, lim, c);
  EXPECT_DOUBLE_EQ(cmd.speed_mps, 1.0);
  EXPECT_DOUBLE_EQ(cmd.steering_rad, 0.0);
  cmd = track_velocity(s, {std::cos(0.4), std::sin(0.4)}, lim, c);  // 0.4 rad to the left
  EXPECT_NEAR(cmd.steering_rad, 0.4, 1e-12);
  EXPECT_NEAR(cmd.speed_mps, std::cos(0.4), 1e-12);
  cmd = track_velocity(s, {0.0, -5.0}, lim, c);  // right angle, 5 m/s: capped, slowed to cos(pi/2)
  EXPECT_DOUBLE_EQ(cmd.steering_rad, -lim.max_steering_rad);
  EXPECT_NEAR(cmd.speed_mps, 0.0, 1e-12);
  cmd = track_velocity(s, {-1.0, 0.1}, lim, c);  // behind, a little to the left: full lock, creep
  EXPECT_DOUBLE_EQ(cmd.steering_rad, lim.max_steering_rad);
  EXPECT_DOUBLE_EQ(cmd.speed_mps, c.creep_speed_mps);
  s.steering_rad = 0.2;
  cmd = track_velocity(s, {0.0, 0.0}, lim, c);  // stand still, steering held
  EXPECT_EQ(cmd.speed_mps, 0.0);
  EXPECT_EQ(cmd.steering_rad, 0.2);
  EXPECT_THROW(track_velocity(s, {std::nan(""), 0.0}, lim, c), std::invalid_argument);
  EXPECT_THROW(track_velocity(s, {1.0, 0.0}, lim, VelocityTrackingConfig{0.0, 0.2}), std::invalid_argument);
}

TEST(VelocityObstacle, TimeToCollisionIsTheFirstTimeWithinTheRadius) {
  EXPECT_NEAR(*time_to_collision({5.0, 0.0}, {1.0, 0.0}, 1.0), 4.0, 1e-12);
  EXPECT_EQ(*time_to_collision({0.5, 0.0}, {-1.0, 0.0}, 1.0), 0.0);  // already inside
  EXPECT_FALSE(time_to_collision({5.0, 0.0}, {-1.0, 0.0}, 1.0));    // moving apart
  EXPECT_FALSE(time_to_collision({5.0, 2.0}, {1.0, 0.0}, 1.0));     // passes 2 m off
  EXPECT_FALSE(time_to_collision({5.0, 0.0}, {0.0, 0.0}, 1.0));     // no relative motion
  // Passing 0.6 m off with R = 1: |(5, 0.6) - (t, 0)| = 1 at t = 5 - 0.8.
  EXPECT_NEAR(*time_to_collision({5.0, 0.6}, {1.0, 0.0}, 1.0), 4.2, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// dc-static

TEST(DcStatic, DecidesAsTheDynamicChannelPlannerOnTheSameCrowdStandingStill) {
  const std::uint64_t seed = testkit::test_seed() + 505;
  const int count = testkit::test_count(5);
  for (int k = 0; k < count; ++k) {
    const Scene scene = testkit::random_crowd({}, seed + static_cast<std::uint64_t>(k));
    sim::CarState robot;
    robot.position = scene.robot.position;
    std::vector<Pedestrian> still = scene.pedestrians;
    for (Pedestrian& p : still) p.velocity = {};
    StaticChannelPlanner frozen;
    DynamicChannelPlanner dc;
    const Decision a = frozen.decide({0.0, robot, sim::RobotLimits{}, scene.goal, scene.pedestrians, *scene.workspace});
    const Decision b = dc.decide({0.0, robot, sim::RobotLimits{}, scene.goal, still, *scene.workspace});
    EXPECT_EQ(a.status, b.status) << testkit::describe(scene);
    EXPECT_EQ(a.path.points, b.path.points) << testkit::describe(scene);
    EXPECT_EQ(a.path.times_s, b.path.times_s) << testkit::describe(scene);
    for (const Pedestrian& p : frozen.inner().last_scene().pedestrians) EXPECT_EQ(p.velocity, (Vec2{0, 0}));
  }
}

TEST(BaselineConfigs, AWholeNumberFieldRefusesAFraction) {
  const NamedParam half{"samples", 2.5};
  try {
    (void)make_planner("gvo", std::span<const NamedParam>(&half, 1));
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos) << e.what();
  }
  GvoConfig c;
  c.samples = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  OrcaConfig o;
  o.time_horizon_s = 0.0;
  try {
    validate(o);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("OrcaConfig.time_horizon_s"), std::string::npos) << e.what();
  }
}

TEST(BaselineConfigs, GvoRefusesFieldsThatTogetherAskForMinutesPerDecision) {
  // Each within its range; together 10,000 x 60,000 rollout checks per pedestrian (about a minute
  // per decision): refused, naming the product.
  const std::vector<NamedParam> slow{{"samples", 10000}, {"horizon_s", 60}, {"check_hz", 1000}};
  try {
    (void)make_planner("gvo", slow);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("samples x horizon_s x check_hz"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("6e+08"), std::string::npos) << e.what();
  }
  // The limit itself is accepted: 10,000 samples x 10 s x 10 Hz = 1e6.
  const std::vector<NamedParam> at_limit{{"samples", 10000}, {"horizon_s", 10}, {"check_hz", 10}};
  EXPECT_NO_THROW((void)make_planner("gvo", at_limit));
  GvoConfig c;
  c.samples = 10000;
  c.horizon_s = 10.0;
  c.check_hz = 10.01;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

}  // namespace
}  // namespace dynchan::planners::baseline_test
