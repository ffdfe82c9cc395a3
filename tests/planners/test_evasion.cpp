// SPDX-License-Identifier: MIT
// The evasive manoeuvre: hand-made encounters (run as real trials where the outcome matters), the
// lexicographic choice, bad input, and every candidate's time to collision and clearance against a
// brute-force check of the simulated motion, densely sampled, on seeded random crowds.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/planners/evasion.hpp"
#include "dynchan/sim/prediction.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::planners {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The prediction grid of these tests (s) and its rows: the 3 s horizon.
constexpr double kDt = 0.1;
constexpr int kSteps = 30;
/// Positions simulated along two integration paths (the grid's steps, and ten times finer) agree
/// this closely (m); distances this close to the required one may fall either side of it.
constexpr double kPathTolerance = 1e-5;

PredictedCrowd predicted(const std::vector<Pedestrian>& peds, double dt_s = kDt, int steps = kSteps) {
  return testkit::cv_predictions(peds, dt_s, steps);
}

sim::CarState car_at_origin(double speed_mps, double steering_rad = 0.0) {
  sim::CarState s;
  s.speed_mps = speed_mps;
  s.steering_rad = steering_rad;
  return s;
}

/// The default config, scoring every candidate over the whole horizon: for reading the scores of
/// candidates other than the chosen one.
EvasionConfig exhaustive_config() {
  EvasionConfig config;
  config.exhaustive = 1;
  return config;
}

/// The candidate braking straight to rest.
const Manoeuvre& straight_braking(const Evasion& evasion) {
  for (const Manoeuvre& m : evasion.candidates()) {
    if (m.command.speed_mps == 0.0 && m.command.steering_rad == 0.0) return m;
  }
  throw std::logic_error("no straight braking candidate");
}

/// The evasive manoeuvre behind the Planner interface, for trials: predicts the sensed pedestrians
/// on the test grid and answers the chosen command. `preferred` gives the planner's wish.
class EvadingPlanner final : public Planner {
 public:
  using Preference = std::function<sim::Command(const Observation&)>;
  explicit EvadingPlanner(Preference preferred) : preferred_(std::move(preferred)) {}
  [[nodiscard]] std::string_view name() const override { return "evasion"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return config_params(evasion_.config()); }
  void reset(std::uint64_t) override {}
  Decision decide(const Observation& obs) override {
    sim::predict_crowd(predictor_of(obs), obs.pedestrians, kDt, kSteps, grid_);
    const EvasionChoice choice = evasion_.choose(obs.robot, obs.limits, grid_, preferred_(obs));
    Decision d;
    d.kind = Decision::Kind::command;
    d.command = choice.manoeuvre.command;
    d.status = choice.status == EvasionStatus::free ? DecisionStatus::evade_free : DecisionStatus::evade_best_effort;
    return d;
  }

 private:
  Preference preferred_;
  Evasion evasion_;
  PredictedCrowd grid_;
};

sim::Command stand_still(const Observation&) { return {0.0, 0.0}; }

/// Full speed, steering at the goal.
sim::Command towards_goal(const Observation& obs) {
  const Vec2 to_goal = obs.goal - obs.robot.position;
  return track_velocity(obs.robot, to_goal * (obs.limits.max_speed_mps / norm(to_goal)), obs.limits, {});
}

// ---------------------------------------------------------------------------------------------
// Hand-made encounters.

class WalkerFromTheSide : public ::testing::TestWithParam<double> {};

TEST_P(WalkerFromTheSide, AStoppedRobotOnItsCourseMovesOutOfTheWay) {
  // The robot waits at the origin facing +x (its planner prefers to stand); a walker comes straight
  // at it from the side (GetParam() = -1: from -y, +1: from +y) and would hit it after about 2 s.
  const double side = GetParam();
  const std::vector<Pedestrian> walker{{PedId{1}, {0.0, 3.5 * side}, {0.0, -1.3 * side}}};
  const Workspace workspace{{-10.0, -10.0}, {10.0, 10.0}};
  const sim::TrialSpec spec = testkit::straight_task({0.0, 0.0}, {9.0, 0.0}, 8.0);
  const sim::SimConfig sim;
  const auto crowd = testkit::linear_crowd(walker, workspace);

  // Standing is hit: the walker passes through the robot's position within the trial.
  const double through_s = 3.5 / 1.3;
  ASSERT_LT(through_s, spec.time_limit_s);
  EXPECT_LT(norm(walker[0].position + walker[0].velocity * through_s), 1e-12);
  Evasion evasion(exhaustive_config());
  const EvasionChoice first = evasion.choose(car_at_origin(0.0), sim.robot, predicted(walker), {0.0, 0.0});
  EXPECT_LT(straight_braking(evasion).time_to_collision_s, kInf);
  EXPECT_EQ(first.status, EvasionStatus::free);
  EXPECT_GT(first.manoeuvre.command.speed_mps, 0.0) << "it must move";

  // The chosen manoeuvre's real outcome, replanned every cycle, is no collision.
  EvadingPlanner planner(stand_still);
  const sim::TrialResult r = sim::run_trial(*crowd, planner, spec, sim);
  EXPECT_NE(r.outcome, sim::Outcome::collision) << r.reason;
  EXPECT_GE(r.min_distance_m, sim.collision_distance_m);
  EXPECT_GT(r.path_length_m, 0.5);
}

INSTANTIATE_TEST_SUITE_P(BothSides, WalkerFromTheSide, ::testing::Values(-1.0, 1.0),
                         [](const auto& info) { return info.param < 0 ? "from_the_right" : "from_the_left"; });

TEST(Evasion, AMovingRobotBrakesForAWalkerCrossingJustAhead) {
  // Driving at full speed along +x, the robot would reach x = 3 m as the walkers cross y = 0 there
  // (t = 2.5 s). Three walk abreast, so that turning away at speed meets one of them.
  const std::vector<Pedestrian> walkers{{PedId{1}, {2.5, -3.0}, {0.0, 1.2}},
                                        {PedId{2}, {3.5, -3.0}, {0.0, 1.2}},
                                        {PedId{3}, {4.5, -3.0}, {0.0, 1.2}}};
  const sim::RobotLimits limits;
  Evasion evasion;
  const EvasionChoice c = evasion.choose(car_at_origin(limits.max_speed_mps), limits, predicted(walkers),
                                         {limits.max_speed_mps, 0.0});
  EXPECT_LT(evasion.candidates().front().time_to_collision_s, kInf) << "driving on must be a collision course";
  EXPECT_EQ(c.status, EvasionStatus::free);
  EXPECT_EQ(c.manoeuvre.command.speed_mps, 0.0);
  EXPECT_TRUE(c.manoeuvre.ends_at_rest);
}

TEST(Evasion, ADrivingRobotLetsWalkersCrossingAheadPassAndArrives) {
  // From rest, driving on at full speed would reach x = 3 m at t = 3.1 s, as three walkers abreast
  // cross y = 0 there. Replanned every cycle towards its goal, the robot lets them pass first.
  std::vector<Pedestrian> walkers;
  for (int i = 0; i < 3; ++i) walkers.push_back({PedId{i + 1}, {2.5 + i, -3.72}, {0.0, 1.2}});
  const sim::SimConfig sim;
  const auto crowd = testkit::linear_crowd(walkers, {{-10.0, -10.0}, {20.0, 10.0}});
  EvadingPlanner planner(towards_goal);
  const sim::TrialResult r = sim::run_trial(*crowd, planner, testkit::straight_task({0.0, 0.0}, {12.0, 0.0}, 30.0), sim);
  EXPECT_EQ(r.outcome, sim::Outcome::success) << r.reason;
  EXPECT_GE(r.min_distance_m, sim.collision_distance_m);
}

TEST(Evasion, WithNobodyAroundThePreferredCommandIsTaken) {
  const sim::RobotLimits limits;
  const sim::Command preferred{0.7, -0.2};
  for (const auto& crowd : {predicted({}), predicted({{PedId{1}, {40.0, 40.0}, {0.0, 0.0}}})}) {
    const EvasionChoice c = choose_evasion(car_at_origin(0.5, 0.1), limits, crowd, preferred);
    EXPECT_EQ(c.status, EvasionStatus::free);
    EXPECT_EQ(c.manoeuvre.command.speed_mps, preferred.speed_mps);
    EXPECT_EQ(c.manoeuvre.command.steering_rad, preferred.steering_rad);
    EXPECT_EQ(c.manoeuvre.time_to_collision_s, kInf);
    EXPECT_EQ(c.manoeuvre.min_clearance_m, EvasionConfig{}.comfort_clearance_m);
  }
}

TEST(Evasion, APreferredCommandBeyondTheLimitsIsClampedToThem) {
  const sim::RobotLimits limits;
  const EvasionChoice c = choose_evasion(car_at_origin(0.0), limits, predicted({}), {kInf, -kInf});
  EXPECT_EQ(c.manoeuvre.command.speed_mps, limits.max_speed_mps);
  EXPECT_EQ(c.manoeuvre.command.steering_rad, -limits.max_steering_rad);
}

TEST(Evasion, AWalkerComingHeadOnAtAStandingRobotIsDodgedNotAwaited) {
  // A walker comes straight at the robot, which stands facing it; too close to get clear of the
  // margin in time, so no manoeuvre is free. Standing is walked into; the least likely to collide
  // turns away, and keeps more distance from the walker than standing does.
  const std::vector<Pedestrian> walker{{PedId{1}, {3.0, 0.0}, {-1.3, 0.0}}};
  const sim::RobotLimits limits;
  Evasion evasion(exhaustive_config());
  const EvasionChoice c = evasion.choose(car_at_origin(0.0), limits, predicted(walker), {0.0, 0.0});
  ASSERT_EQ(c.status, EvasionStatus::best_effort);
  EXPECT_FALSE(c.manoeuvre.ends_at_rest);
  EXPECT_NE(c.manoeuvre.command.steering_rad, 0.0);
  EXPECT_LT(straight_braking(evasion).normalized_clearance, 0.0) << "standing is walked into";
  EXPECT_GT(c.manoeuvre.normalized_clearance, straight_braking(evasion).normalized_clearance);
  for (const Manoeuvre& m : evasion.candidates()) EXPECT_LE(m.normalized_clearance, c.manoeuvre.normalized_clearance);
}

TEST(Evasion, WhenNoConstantManoeuvreIsFreeOneThatSwitchesOnceIs) {
  // Driving at full speed along +x between a walker closing in from behind on the right and one
  // crossing ahead from the right: every constant arc or braking meets one of them, but veering
  // left and then turning back right at 1 s keeps clear of both.
  const std::vector<Pedestrian> walkers{{PedId{1}, {-2.5, -1.5}, {1.5, 0.9}}, {PedId{2}, {3.5, -2.0}, {-1.1, 0.6}}};
  const sim::RobotLimits limits;
  Evasion evasion(exhaustive_config());
  ASSERT_EQ(evasion.config().switch_s, 1.0);
  const EvasionChoice c = evasion.choose(car_at_origin(1.2), limits, predicted(walkers), {1.2, 0.0});
  EXPECT_EQ(c.status, EvasionStatus::free);
  EXPECT_EQ(c.manoeuvre.switch_s, 1.0);
  EXPECT_GT(c.manoeuvre.command.steering_rad, 0.0) << "veers left";
  EXPECT_LT(c.manoeuvre.then.steering_rad, 0.0) << "then turns back right";
  for (const Manoeuvre& m : evasion.candidates()) {
    if (!std::isfinite(m.switch_s)) {
      EXPECT_LT(m.time_to_collision_s, kInf) << "a constant manoeuvre is free";
    }
  }
  // Without switching the same encounter has only a best effort.
  EvasionConfig constant;
  constant.switch_s = 0.0;
  Evasion held(constant);
  EXPECT_EQ(held.choose(car_at_origin(1.2), limits, predicted(walkers), {1.2, 0.0}).status, EvasionStatus::best_effort);
  EXPECT_LT(held.candidates().size(), evasion.candidates().size());
}

TEST(Evasion, WithPassiveSafetyAWallOfWalkersComingHeadOnIsMetStanding) {
  // Walkers 1 m apart across the whole sampled reach walk at the robot: every motion meets one
  // sooner than standing does, so with passive safety it stops rather than creeping forward.
  std::vector<Pedestrian> wall;
  for (int i = -8; i <= 8; ++i) wall.push_back({PedId{i + 9}, {4.5, 1.0 * i}, {-1.0, 0.0}});
  const sim::RobotLimits limits;
  EvasionConfig passive;
  passive.passive_safety = 1;
  Evasion evasion(passive);
  const EvasionChoice c = evasion.choose(car_at_origin(0.3), limits, predicted(wall), {0.3, 0.0});
  EXPECT_EQ(c.status, EvasionStatus::best_effort);
  EXPECT_TRUE(c.manoeuvre.ends_at_rest);
  double latest = 0.0;
  for (const Manoeuvre& m : evasion.candidates()) latest = std::max(latest, m.time_to_collision_s);
  EXPECT_GE(c.manoeuvre.time_to_collision_s, latest - kDt * (1.0 + 1e-9));
}

TEST(Evasion, AmongFreeManoeuvresOneKeepingItsComfortClearanceWins) {
  // Driving on passes a standing person with 1.3 m centre to centre: free (1.1 m required at
  // first, 1.55 m at 3 s: the person is passed at about 1.5 s), but inside the comfort clearance.
  const std::vector<Pedestrian> person{{PedId{1}, {1.8, 1.55}, {0.0, 0.0}}};
  const sim::RobotLimits limits;
  EvasionConfig config;
  Evasion evasion(config);
  const EvasionChoice c = evasion.choose(car_at_origin(1.2), limits, predicted(person), {1.2, 0.0});
  const Manoeuvre& on = evasion.candidates().front();
  ASSERT_EQ(on.time_to_collision_s, kInf) << "the scene must leave driving on free";
  ASSERT_LT(on.min_clearance_m, config.comfort_clearance_m);
  EXPECT_EQ(c.status, EvasionStatus::free);
  EXPECT_GE(c.manoeuvre.min_clearance_m, config.comfort_clearance_m);

  // Without the comfort preference, progress decides: the preferred command itself.
  config.comfort_clearance_m = 0.0;
  const EvasionChoice plain = choose_evasion(car_at_origin(1.2), limits, predicted(person), {1.2, 0.0}, config);
  EXPECT_EQ(plain.manoeuvre.command.speed_mps, 1.2);
  EXPECT_EQ(plain.manoeuvre.command.steering_rad, 0.0);
}

TEST(Evasion, TheRequiredDistanceGrowsWithTheLookAhead) {
  const EvasionConfig config;  // 1 m + 0.1 m + 0.15 m/s
  EXPECT_DOUBLE_EQ(required_distance_m(config, 0.0), 1.1);
  EXPECT_DOUBLE_EQ(required_distance_m(config, 2.0), 1.4);
  EXPECT_DOUBLE_EQ(required_distance_m(config, 3.0), 1.55);
}

TEST(Evasion, StatusNamesReadAsWords) {
  EXPECT_EQ(to_string(EvasionStatus::free), "free");
  EXPECT_EQ(to_string(EvasionStatus::best_effort), "best_effort");
}

// ---------------------------------------------------------------------------------------------
// Bad input: a one-line std::invalid_argument naming the problem.

void expect_error(const std::function<void()>& call, const std::string& names) {
  try {
    call();
    ADD_FAILURE() << "no error; expected one naming " << names;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(names), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Evasion, EveryConfigFieldOutOfRangeIsRefusedByName) {
  for (const auto& f : EvasionConfig::fields()) {
    for (const double bad : {f.min - 1.0, f.max + 1.0, std::nan("")}) {
      EvasionConfig config;
      if (const auto* dm = std::get_if<double EvasionConfig::*>(&f.member)) {
        config.*(*dm) = bad;
      } else {
        if (std::isnan(bad)) continue;
        config.*std::get<int EvasionConfig::*>(f.member) = static_cast<int>(bad);
      }
      expect_error([&] { [[maybe_unused]] const Evasion e(config); }, "EvasionConfig." + std::string(f.name));
    }
  }
  EvasionConfig zero_horizon;
  zero_horizon.horizon_s = 0.0;
  expect_error([&] { [[maybe_unused]] const Evasion e(zero_horizon); }, "EvasionConfig.horizon_s");
}

TEST(Evasion, BadStatesCommandsAndPredictionsAreRefusedWithTheProblemNamed) {
  const sim::RobotLimits limits;
  const PredictedCrowd ok = predicted({{PedId{1}, {3.0, 0.0}, {0.0, 0.0}}});
  Evasion evasion;
  const auto choose = [&](const sim::CarState& s, const sim::RobotLimits& l, const PredictedCrowd& g, sim::Command u) {
    return [&evasion, s, l, g, u] { evasion.choose(s, l, g, u); };
  };
  sim::CarState nan_state = car_at_origin(0.0);
  nan_state.heading_rad = std::nan("");
  expect_error(choose(nan_state, limits, ok, {}), "finite");
  expect_error(choose(car_at_origin(2.0), limits, ok, {}), "robot.speed_mps");
  expect_error(choose(car_at_origin(-0.1), limits, ok, {}), "robot.speed_mps");
  expect_error(choose(car_at_origin(0.0, 0.9), limits, ok, {}), "robot.steering_rad");
  sim::RobotLimits bad_limits;
  bad_limits.wheelbase_m = 0.0;
  expect_error(choose(car_at_origin(0.0), bad_limits, ok, {}), "RobotLimits.wheelbase_m");
  expect_error(choose(car_at_origin(0.0), limits, ok, {std::nan(""), 0.0}), "preferred");
  expect_error(choose(car_at_origin(0.0), limits, ok, {0.0, std::nan("")}), "preferred");

  PredictedCrowd g = ok;
  g.dt_s = 0.0;
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "crowd.dt_s");
  g = ok;
  g.dt_s = std::nan("");
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "crowd.dt_s");
  g = ok;
  g.steps = -1;
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "crowd.steps");
  g = ok;
  g.positions.pop_back();
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "crowd.positions");
  g = ok;
  g.count = 0;
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "crowd.positions");
  expect_error(choose(car_at_origin(0.0), limits, predicted({}, kDt, kSteps - 1), {}), "before the horizon");
  expect_error(choose(car_at_origin(0.0), limits, predicted({}, 1e-4, 10), {}), "horizon_s / crowd.dt_s");
  g = ok;
  g.positions[5] = {std::nan(""), 0.0};
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "non-finite");
  g = ok;
  g.positions[7] = {kInf, 0.0};
  expect_error(choose(car_at_origin(0.0), limits, g, {}), "non-finite");
}

TEST(Evasion, HugeButFiniteCoordinatesGiveFiniteAnswers) {
  // Far from the origin, and a pedestrian at the edge of the double range: no overflow into NaN.
  sim::CarState robot = car_at_origin(0.8, 0.2);
  robot.position = {1e9, -1e9};
  const std::vector<Pedestrian> peds{{PedId{1}, {1e9 + 2.0, -1e9}, {-0.5, 0.0}},
                                     {PedId{2}, {1e300, -1e300}, {0.0, 0.0}}};
  const sim::RobotLimits limits;
  Evasion evasion;
  const EvasionChoice c = evasion.choose(robot, limits, predicted(peds), {1.2, 0.0});
  for (const Manoeuvre& m : evasion.candidates()) {
    EXPECT_FALSE(std::isnan(m.time_to_collision_s));
    EXPECT_TRUE(std::isfinite(m.min_clearance_m));
  }
  EXPECT_TRUE(std::isfinite(c.manoeuvre.command.speed_mps) && std::isfinite(c.manoeuvre.command.steering_rad));
  EXPECT_LT(evasion.candidates().front().time_to_collision_s, kInf) << "driving on meets pedestrian 1";
}

TEST(Evasion, APredictionLongerOrCoarserThanTheHorizonIsRead) {
  // Rows beyond the horizon are ignored; a grid step that does not divide the horizon rounds the
  // horizon up to the next row.
  const std::vector<Pedestrian> far_later{{PedId{1}, {0.0, 9.0}, {0.0, -1.0}}};  // near only after 6 s
  const sim::RobotLimits limits;
  Evasion evasion;
  EXPECT_EQ(evasion.choose(car_at_origin(0.0), limits, predicted(far_later, kDt, 100), {}).status,
            EvasionStatus::free);
  EXPECT_EQ(evasion.choose(car_at_origin(0.0), limits, predicted(far_later, 0.7, 5), {}).status,
            EvasionStatus::free);
  expect_error([&] { evasion.choose(car_at_origin(0.0), limits, predicted(far_later, 0.7, 4), {}); },
               "before the horizon");
}

// ---------------------------------------------------------------------------------------------
// Seeded random crowds: every candidate against the brute-force reference, and the choice's rules.

struct RandomCase {
  sim::CarState robot;
  sim::Command preferred;
  std::vector<Pedestrian> peds;
  double dt_s = kDt;
};

RandomCase random_case(testkit::Random& rng, const sim::RobotLimits& limits) {
  RandomCase c;
  c.robot.position = {rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0)};
  c.robot.heading_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
  c.robot.speed_mps = rng.integer(0, 3) == 0 ? 0.0 : rng.uniform(0.0, limits.max_speed_mps);
  c.robot.steering_rad = rng.uniform(-limits.max_steering_rad, limits.max_steering_rad);
  c.preferred = {rng.uniform(-0.2, 1.5), rng.uniform(-0.8, 0.8)};
  const int n = rng.integer(0, 25);
  for (int i = 0; i < n; ++i) {
    const Vec2 offset{rng.uniform(-8.0, 8.0), rng.uniform(-8.0, 8.0)};
    const double speed = rng.uniform(0.0, 1.8);
    const double dir = rng.uniform(-std::numbers::pi, std::numbers::pi);
    c.peds.push_back({PedId{i + 1}, c.robot.position + offset, Vec2{std::cos(dir), std::sin(dir)} * speed});
  }
  c.dt_s = rng.integer(0, 1) == 0 ? 0.1 : 0.25;
  return c;
}

std::string describe(const RandomCase& c) {
  std::ostringstream s;
  s.precision(17);
  s << "robot {pos (" << c.robot.position.x << ", " << c.robot.position.y << "), heading " << c.robot.heading_rad
    << ", speed " << c.robot.speed_mps << ", steering " << c.robot.steering_rad << "}, preferred {"
    << c.preferred.speed_mps << ", " << c.preferred.steering_rad << "}, dt " << c.dt_s << ", pedestrians [";
  for (const Pedestrian& p : c.peds) {
    s << "{(" << p.position.x << ", " << p.position.y << "), (" << p.velocity.x << ", " << p.velocity.y << ")} ";
  }
  s << "]";
  return s.str();
}

/// The brute-force reference for one command: the motion simulated with sim::step ten times finer
/// than the grid, every sample against every pedestrian's linear prediction p + v t.
struct Reference {
  int first_row_strict = 0;  ///< First grid row closer than required - tolerance (rows + 1: none).
  int first_row_loose = 0;   ///< First grid row closer than required + tolerance.
  double min_clearance_m = kInf;  ///< Over the grid rows, capped at the comfort clearance.
  double normalized_clearance = 1.0;  ///< Over the grid rows, capped at 1.
  /// Largest amount by which a sample between rows, before the first row in collision, comes
  /// closer than required, beyond what the motion between it and its nearest row explains.
  double unexplained_m = 0.0;
  bool ends_at_rest = false;
};

Reference reference(const RandomCase& c, const Manoeuvre& u, const sim::RobotLimits& limits, const EvasionConfig& config,
                    int rows) {
  constexpr int kFine = 10;
  const double h = c.dt_s / kFine;
  Reference ref;
  ref.first_row_strict = rows + 1;
  ref.first_row_loose = rows + 1;
  ref.min_clearance_m = config.comfort_clearance_m;
  struct Sample {
    double t;
    Vec2 p;
  };
  std::vector<Sample> samples;
  sim::CarState s = c.robot;
  for (int j = 1; j <= rows * kFine; ++j) {
    // The fine step j lies in the grid step ceil(j / kFine); `then` takes over after switch_s.
    const double grid_step_end = std::ceil(static_cast<double>(j) / kFine) * c.dt_s;
    s = step(s, grid_step_end <= u.switch_s + 1e-9 ? u.command : u.then, limits, h);
    samples.push_back({j * h, s.position});
  }
  ref.ends_at_rest = s.speed_mps == 0.0;
  for (int k = 1; k <= rows; ++k) {
    const Sample& at = samples[static_cast<std::size_t>(k * kFine - 1)];
    const double required = required_distance_m(config, k * c.dt_s);
    for (const Pedestrian& p : c.peds) {
      const double d = distance(at.p, p.position + p.velocity * (k * c.dt_s));
      const double clearance = d - required;
      ref.min_clearance_m = std::min(ref.min_clearance_m, clearance);
      ref.normalized_clearance = std::min(ref.normalized_clearance,
                                          (d - config.collision_distance_m) / margin_at_m(config, k * c.dt_s));
      if (clearance < -kPathTolerance) ref.first_row_strict = std::min(ref.first_row_strict, k);
      if (clearance < kPathTolerance) ref.first_row_loose = std::min(ref.first_row_loose, k);
    }
  }
  for (const Sample& at : samples) {
    const int k = static_cast<int>(std::lround(at.t / c.dt_s));
    if (k < 1 || k >= ref.first_row_loose) continue;
    const double gap = std::abs(at.t - k * c.dt_s);
    for (const Pedestrian& p : c.peds) {
      const double shortfall = required_distance_m(config, at.t) - distance(at.p, p.position + p.velocity * at.t);
      const double explained = (limits.max_speed_mps + norm(p.velocity) + config.margin_growth_mps) * gap;
      ref.unexplained_m = std::max(ref.unexplained_m, shortfall - explained);
    }
  }
  return ref;
}

TEST(EvasionProperty, EveryCandidatesTimeToCollisionAndClearanceMatchDenseBruteForce) {
  const sim::RobotLimits limits;
  const EvasionConfig config = exhaustive_config();
  testkit::Random rng(testkit::test_seed() + testkit::test_first());
  const int count = testkit::test_count(150);
  Evasion evasion(config);
  int colliding = 0;
  int free = 0;
  int switching = 0;
  for (int k = 0; k < count; ++k) {
    const RandomCase c = random_case(rng, limits);
    SCOPED_TRACE("case " + std::to_string(k) + ": " + describe(c));
    const int rows = static_cast<int>(std::ceil(config.horizon_s / c.dt_s - 1e-9));
    evasion.choose(c.robot, limits, predicted(c.peds, c.dt_s, rows), c.preferred);
    for (const Manoeuvre& m : evasion.candidates()) {
      const Reference ref = reference(c, m, limits, config, rows);
      const int row = std::isinf(m.time_to_collision_s) ? rows + 1
                                                        : static_cast<int>(std::lround(m.time_to_collision_s / c.dt_s));
      const std::string which = "command {" + std::to_string(m.command.speed_mps) + ", " +
                                std::to_string(m.command.steering_rad) + "} then {" +
                                std::to_string(m.then.speed_mps) + ", " + std::to_string(m.then.steering_rad) +
                                "} from " + std::to_string(m.switch_s) + " s";
      if (std::isfinite(m.switch_s)) ++switching;
      EXPECT_GE(row, ref.first_row_loose) << which;
      EXPECT_LE(row, ref.first_row_strict) << which;
      EXPECT_NEAR(m.min_clearance_m, ref.min_clearance_m, kPathTolerance) << which;
      EXPECT_NEAR(m.normalized_clearance, ref.normalized_clearance, kPathTolerance / kMinMarginM) << which;
      EXPECT_EQ(m.normalized_clearance < 1.0, std::isfinite(m.time_to_collision_s)) << which;
      EXPECT_EQ(m.ends_at_rest, ref.ends_at_rest) << which;
      EXPECT_EQ(std::isinf(m.time_to_collision_s), m.min_clearance_m >= 0.0) << which;
      EXPECT_LE(ref.unexplained_m, kPathTolerance) << which;
      ++(std::isinf(m.time_to_collision_s) ? free : colliding);
    }
  }
  // Both kinds of candidate must be common for the comparison to mean something.
  EXPECT_GT(colliding, count);
  EXPECT_GT(free, count);
  EXPECT_GT(switching, count) << "too few cases without a free constant manoeuvre to test the switching ones";
}

class EvasionChoiceProperty : public ::testing::TestWithParam<int> {};

TEST_P(EvasionChoiceProperty, TheChoiceFollowsItsRulesAndStaysWithinTheCarsLimits) {
  const sim::RobotLimits limits;
  EvasionConfig config;
  config.passive_safety = GetParam();
  testkit::Random rng(testkit::test_seed() + 1 + testkit::test_first());
  const int count = testkit::test_count(300);
  Evasion evasion(config);
  int best_effort = 0;
  for (int k = 0; k < count; ++k) {
    RandomCase c = random_case(rng, limits);
    // Denser crowds, so that many cases have no free manoeuvre.
    for (int i = 0; i < 20; ++i) {
      const Vec2 offset{rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0)};
      c.peds.push_back({PedId{100 + i}, c.robot.position + offset, {rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)}});
    }
    SCOPED_TRACE("case " + std::to_string(k) + ": " + describe(c));
    const EvasionChoice choice = evasion.choose(c.robot, limits, predicted(c.peds, c.dt_s, 30), c.preferred);
    const Manoeuvre& m = choice.manoeuvre;
    EXPECT_GE(m.command.speed_mps, 0.0);
    EXPECT_LE(m.command.speed_mps, limits.max_speed_mps);
    EXPECT_LE(std::abs(m.command.steering_rad), limits.max_steering_rad);
    EXPECT_FALSE(std::isnan(m.time_to_collision_s) || std::isnan(m.min_clearance_m));
    const auto all = evasion.candidates();
    const bool any_free = std::any_of(all.begin(), all.end(), [](const Manoeuvre& x) {
      return std::isinf(x.time_to_collision_s);
    });
    EXPECT_EQ(choice.status == EvasionStatus::free, any_free);
    EXPECT_EQ(std::isinf(m.time_to_collision_s), any_free);
    if (any_free) continue;
    ++best_effort;
    if (config.passive_safety == 0) {
      // The least likely to collide: no candidate keeps a larger normalized clearance.
      for (const Manoeuvre& x : all) EXPECT_LE(x.normalized_clearance, m.normalized_clearance);
      continue;
    }
    double latest = 0.0;
    double latest_at_rest = -kInf;
    for (const Manoeuvre& x : all) {
      latest = std::max(latest, x.time_to_collision_s);
      if (x.ends_at_rest) latest_at_rest = std::max(latest_at_rest, x.time_to_collision_s);
    }
    const double step = c.dt_s * (1.0 + 1e-9);
    EXPECT_GE(m.time_to_collision_s, latest - step) << "not within a step of the latest time to collision";
    if (!m.ends_at_rest) {
      // Never creep into a walker's way: motion only when it meets the collision a step later
      // than every way of stopping.
      EXPECT_GT(m.time_to_collision_s, latest_at_rest + step);
    }
  }
  EXPECT_GT(best_effort, count / 10) << "too few cases without a free manoeuvre to test the best effort";
}

/// Manoeuvre fields as text, for failure messages.
std::string describe(const Manoeuvre& m) {
  std::ostringstream s;
  s.precision(17);
  s << "{command {" << m.command.speed_mps << ", " << m.command.steering_rad << "} then {" << m.then.speed_mps << ", "
    << m.then.steering_rad << "} from " << m.switch_s << " s, ttc " << m.time_to_collision_s << ", min clearance "
    << m.min_clearance_m << ", normalized " << m.normalized_clearance << ", at rest " << m.ends_at_rest << "}";
  return s.str();
}

class EvasionPruningProperty : public ::testing::TestWithParam<int> {};

TEST_P(EvasionPruningProperty, GivingUpOnCandidatesThatCannotBeChosenChoosesWhatScoringEveryOneChooses) {
  // The branch and bound against scoring every candidate over the whole horizon, on seeded crowds
  // from empty to dense, with the default horizon and dc's, switching at 1 s, 0.5 s or never.
  const sim::RobotLimits limits;
  testkit::Random rng(testkit::test_seed() + 2 + testkit::test_first());
  const int count = testkit::test_count(400);
  int pruned = 0;
  int pruned_best_effort = 0;
  int pruned_free = 0;
  for (int k = 0; k < count; ++k) {
    RandomCase c = random_case(rng, limits);
    const int extra = rng.integer(0, 40);
    for (int i = 0; i < extra; ++i) {
      const Vec2 offset{rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)};
      c.peds.push_back({PedId{100 + i}, c.robot.position + offset, {rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3)}});
    }
    EvasionConfig config;
    config.passive_safety = GetParam();
    config.horizon_s = rng.integer(0, 1) == 0 ? 3.0 : 4.0;
    config.switch_s = std::array{1.0, 0.5, 0.0}[static_cast<std::size_t>(rng.integer(0, 2))];
    SCOPED_TRACE("case " + std::to_string(k) + ": horizon " + std::to_string(config.horizon_s) + " s, switch " +
                 std::to_string(config.switch_s) + " s, " + describe(c));
    const int rows = static_cast<int>(std::ceil(config.horizon_s / c.dt_s - 1e-9));
    const PredictedCrowd crowd = predicted(c.peds, c.dt_s, rows);
    Evasion bounded(config);
    const EvasionChoice got = bounded.choose(c.robot, limits, crowd, c.preferred);
    config.exhaustive = 1;
    Evasion every(config);
    const EvasionChoice want = every.choose(c.robot, limits, crowd, c.preferred);

    EXPECT_EQ(got.status, want.status);
    EXPECT_EQ(describe(got.manoeuvre), describe(want.manoeuvre));
    ASSERT_EQ(bounded.candidates().size(), every.candidates().size());
    int given_up = 0;
    for (std::size_t i = 0; i < every.candidates().size(); ++i) {
      const Manoeuvre& b = bounded.candidates()[i];
      const Manoeuvre& e = every.candidates()[i];
      SCOPED_TRACE("candidate " + std::to_string(i) + ": " + describe(b) + " against " + describe(e));
      EXPECT_FALSE(e.pruned);
      if (!b.pruned) {
        EXPECT_EQ(describe(b), describe(e));
        continue;
      }
      // Fewer rows checked: the scores so far are bounds of the whole horizon's.
      ++given_up;
      EXPECT_GE(b.time_to_collision_s, e.time_to_collision_s);
      EXPECT_GE(b.min_clearance_m, e.min_clearance_m);
      EXPECT_GE(b.normalized_clearance, e.normalized_clearance);
      EXPECT_NE(i, 0U) << "the preferred command's candidate is the route";
    }
    pruned += given_up;
    if (given_up > 0) ++(got.status == EvasionStatus::free ? pruned_free : pruned_best_effort);
  }
  // The comparison must cover calls that give candidates up, with and without a free one.
  EXPECT_GT(pruned, count);
  EXPECT_GT(pruned_free, count / 20);
  EXPECT_GT(pruned_best_effort, count / 20);
}

INSTANTIATE_TEST_SUITE_P(BothRules, EvasionPruningProperty, ::testing::Values(0, 1),
                         [](const auto& info) { return info.param == 0 ? "least_risk" : "passive_safety"; });

INSTANTIATE_TEST_SUITE_P(BothRules, EvasionChoiceProperty, ::testing::Values(0, 1),
                         [](const auto& info) { return info.param == 0 ? "least_risk" : "passive_safety"; });

}  // namespace
}  // namespace dynchan::planners
