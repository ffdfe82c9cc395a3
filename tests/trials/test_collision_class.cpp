// SPDX-License-Identifier: MIT
// The collision taxonomy, class by class, on hand-made tracks.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dynchan/trials/collision_class.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"

namespace dynchan::sim {
namespace {

using testkit::LinearCrowd;

constexpr double kStep = 0.25;  // a control period of 4 Hz: every time below is exact in binary (s)

// A data set of hand-made tracks, replayed as the trials do.
DatasetCrowd tracks_crowd(std::vector<Track> tracks) { return DatasetCrowd(Dataset("hand-made", std::move(tracks))); }

// A track from t0 to t1 (s) sampled every 0.5 s along position(t).
template <class F>
Track sampled_track(int id, double t0, double t1, F position) {
  Track track{PedId{id}, {}};
  for (double t = t0; t <= t1; t += 0.5) track.samples.push_back({t, position(t)});
  return track;
}

// The pedestrian with `id` in `crowd` at crowd time t (it must be present).
Pedestrian at(const CrowdSource& crowd, int id, double t) {
  std::vector<Pedestrian> present;
  crowd.observe(t, present);
  for (const Pedestrian& p : present)
    if (p.id == PedId{id}) return p;
  ADD_FAILURE() << "pedestrian " << id << " is not in the crowd at " << t << " s";
  return {};
}

// A hit at trial time `time_s` of a trial starting at crowd time `crowd_start_s` from `start`, the
// robot moving at `robot_speed`, against pedestrian `id`.
CollisionEvent hit(const CrowdSource& crowd, int id, double crowd_start_s, double time_s, Vec2 start = {-50, -50},
                   double robot_speed = 0.5) {
  CollisionEvent e;
  e.crowd_start_s = crowd_start_s;
  e.start = start;
  e.time_s = time_s;
  e.step_s = kStep;
  e.pedestrian = at(crowd, id, crowd_start_s + time_s);
  e.robot.position = e.pedestrian.position + Vec2{0.9, 0.0};
  e.robot.speed_mps = robot_speed;
  return e;
}

const Workspace kArea{{-60, -60}, {60, 60}};

TEST(CollisionClass, AHitNearTheStartWithinTheReactionWindowIsStartBlocked) {
  // Someone 1.2 m from the start at t = 0; the hit 0.5 s later.
  const LinearCrowd crowd({{PedId{1}, {1.2, 0.0}, {-0.5, 0.0}}}, kArea);
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 1, 0.0, 0.5, {0, 0}));
  EXPECT_EQ(a.collision_class, CollisionClass::start_blocked);
}

TEST(CollisionClass, AHitAtTimeZeroIsStartBlockedEvenForAPedestrianWhoJustAppeared) {
  const DatasetCrowd crowd = tracks_crowd({sampled_track(3, 10.0, 20.0, [](double) { return Vec2{0.5, 0.0}; }),
                                           sampled_track(4, 0.0, 20.0, [](double) { return Vec2{30.0, 30.0}; })});
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 3, 10.0, 0.0, {0, 0}));
  EXPECT_EQ(a.collision_class, CollisionClass::start_blocked);
  EXPECT_DOUBLE_EQ(a.ped_seen_s, 0.0);
}

TEST(CollisionClass, OnlyTheCollidingPedestrianNearTheStartBlocksIt) {
  // Pedestrian 1 stands 1.4 m from the start; pedestrian 2, 6 m away at t = 0, walks into the
  // robot at 1.5 s: early, not start_blocked.
  const LinearCrowd crowd({{PedId{1}, {0.0, 1.4}, {}}, {PedId{2}, {6.0, 0.0}, {-3.0, 0.0}}}, kArea);
  EXPECT_EQ(classify_collision(crowd, hit(crowd, 2, 0.0, 1.5, {0, 0})).collision_class, CollisionClass::early);
  EXPECT_EQ(classify_collision(crowd, hit(crowd, 1, 0.0, 1.5, {0, 0})).collision_class, CollisionClass::start_blocked);
}

TEST(CollisionClass, NobodyWithinOnePointFiveMetresOfTheStartMakesAnEarlyHitEarlyNotStartBlocked) {
  const LinearCrowd crowd({{PedId{1}, {1.6, 0.0}, {-0.2, 0.0}}}, kArea);
  EXPECT_EQ(classify_collision(crowd, hit(crowd, 1, 0.0, 1.0, {0, 0})).collision_class, CollisionClass::early);
}

TEST(CollisionClass, SomeoneNearTheStartDoesNotBlockItWhenTheHitComesAfterTheWindow) {
  const LinearCrowd crowd({{PedId{1}, {1.2, 0.0}, {0.5, 0.0}}}, kArea);
  EXPECT_EQ(classify_collision(crowd, hit(crowd, 1, 0.0, 2.5, {0, 0})).collision_class, CollisionClass::avoidable);
}

TEST(CollisionClass, APedestrianWhoseTrackBeganUnderTwoSecondsBeforeTheHitAppeared) {
  // The track begins at crowd time 11; the hit at 12.5 (1.5 s later), 5 s into the trial.
  const DatasetCrowd crowd = tracks_crowd({sampled_track(5, 11.0, 30.0, [](double t) { return Vec2{t, 0.0}; }),
                                           sampled_track(6, 0.0, 30.0, [](double) { return Vec2{0.0, 40.0}; })});
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 5, 7.5, 5.0));
  EXPECT_EQ(a.collision_class, CollisionClass::appeared);
  EXPECT_DOUBLE_EQ(a.ped_seen_s, 1.5);
  EXPECT_FALSE(a.prediction_error_m.has_value()) << "not in the crowd 2 s before the hit";
}

TEST(CollisionClass, APresenceOfExactlyTheWindowIsNotAppeared) {
  const DatasetCrowd crowd = tracks_crowd({sampled_track(5, 10.5, 30.0, [](double t) { return Vec2{t, 0.0}; }),
                                           sampled_track(6, 0.0, 30.0, [](double) { return Vec2{0.0, 40.0}; })});
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 5, 7.5, 5.0));
  EXPECT_DOUBLE_EQ(a.ped_seen_s, 2.0);
  EXPECT_EQ(a.collision_class, CollisionClass::avoidable);
  ASSERT_TRUE(a.prediction_error_m.has_value());
  EXPECT_NEAR(*a.prediction_error_m, 0.0, 1e-9);
}

TEST(CollisionClass, ThePresenceLookBackRunsBeforeTheTrialStarted) {
  // The hit 0.5 s into a trial, against someone present since 20 s before it started: early, and
  // seen for the whole look-back.
  const LinearCrowd crowd({{PedId{1}, {10.0, 0.0}, {-1.0, 0.0}}}, kArea);
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 1, 0.0, 0.5));
  EXPECT_EQ(a.collision_class, CollisionClass::early);
  EXPECT_DOUBLE_EQ(a.ped_seen_s, kSeenLookbackS);
}

TEST(CollisionClass, AppearedTakesPrecedenceOverEarly) {
  const DatasetCrowd crowd = tracks_crowd({sampled_track(5, 10.0, 30.0, [](double t) { return Vec2{t, 0.0}; }),
                                           sampled_track(6, 0.0, 30.0, [](double) { return Vec2{0.0, 40.0}; })});
  EXPECT_EQ(classify_collision(crowd, hit(crowd, 5, 10.0, 1.25)).collision_class, CollisionClass::appeared);
}

TEST(CollisionClass, APedestrianWhoTurnedAfterThePredictionMakesThePredictionClass) {
  // Walks +x at 1 m/s until crowd time 10, then +y: the hit at 11.5 s is 1.5 sqrt(2) m from the
  // prediction made at 9.5 s, (11.5, 0).
  const auto turn = [](double t) { return t <= 10.0 ? Vec2{t, 0.0} : Vec2{10.0, t - 10.0}; };
  const DatasetCrowd crowd = tracks_crowd({sampled_track(7, 0.0, 30.0, turn)});
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 7, 3.5, 8.0));
  const Pedestrian then = at(crowd, 7, 9.5);
  const Vec2 predicted = then.position + then.velocity * kReactionWindowS;
  EXPECT_NEAR(distance(predicted, {11.5, 0.0}), 0.0, 1e-9);
  ASSERT_TRUE(a.prediction_error_m.has_value());
  EXPECT_NEAR(*a.prediction_error_m, 1.5 * std::sqrt(2.0), 1e-9);
  EXPECT_GT(*a.prediction_error_m, kPredictionErrorM);
  EXPECT_EQ(a.collision_class, CollisionClass::prediction);
}

TEST(CollisionClass, AGentleCurveWithinOneMetreOfThePredictionIsAvoidable) {
  // Walking at 1 m/s and turning slowly (0.1 m/s^2 sideways): about 0.2 m off the line after 2 s.
  const DatasetCrowd crowd =
      tracks_crowd({sampled_track(8, 0.0, 20.0, [](double t) { return Vec2{t, 0.05 * t * t}; })});
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 8, 6.0, 4.0));
  ASSERT_TRUE(a.prediction_error_m.has_value());
  EXPECT_LT(*a.prediction_error_m, kPredictionErrorM);
  EXPECT_EQ(a.collision_class, CollisionClass::avoidable);
}

TEST(CollisionClass, EarlyTakesPrecedenceOverPrediction) {
  const auto turn = [](double t) { return t <= 10.0 ? Vec2{t, 0.0} : Vec2{10.0, t - 10.0}; };
  const DatasetCrowd crowd = tracks_crowd({sampled_track(7, 0.0, 30.0, turn)});
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 7, 10.5, 1.0));
  ASSERT_TRUE(a.prediction_error_m.has_value());
  EXPECT_GT(*a.prediction_error_m, kPredictionErrorM);
  EXPECT_EQ(a.collision_class, CollisionClass::early);
}

TEST(CollisionClass, AStraightWalkerSeenLongEnoughIsAvoidable) {
  const LinearCrowd crowd({{PedId{1}, {20.0, 0.0}, {-1.2, 0.0}}}, kArea);
  const CollisionAnalysis a = classify_collision(crowd, hit(crowd, 1, 0.0, 6.0));
  EXPECT_EQ(a.collision_class, CollisionClass::avoidable);
  ASSERT_TRUE(a.prediction_error_m.has_value());
  EXPECT_NEAR(*a.prediction_error_m, 0.0, 1e-9);
  EXPECT_NEAR(a.ped_speed_mps, 1.2, 1e-12);
}

TEST(CollisionClass, ARobotSlowerThanTheThresholdIsPassive) {
  const LinearCrowd crowd({{PedId{1}, {20.0, 0.0}, {-1.2, 0.0}}}, kArea);
  const CollisionAnalysis still = classify_collision(crowd, hit(crowd, 1, 0.0, 6.0, {-50, -50}, 0.05));
  EXPECT_TRUE(still.passive);
  EXPECT_DOUBLE_EQ(still.robot_speed_mps, 0.05);
  EXPECT_FALSE(classify_collision(crowd, hit(crowd, 1, 0.0, 6.0, {-50, -50}, kPassiveSpeedMps)).passive);
}

TEST(CollisionClass, BadTimesAreRefused) {
  const LinearCrowd crowd({{PedId{1}, {20.0, 0.0}, {-1.2, 0.0}}}, kArea);
  CollisionEvent e = hit(crowd, 1, 0.0, 6.0);
  e.time_s = -1.0;
  EXPECT_THROW(classify_collision(crowd, e), std::invalid_argument);
  e.time_s = 6.0;
  e.step_s = 0.0;
  EXPECT_THROW(classify_collision(crowd, e), std::invalid_argument);
}

TEST(CollisionClass, NamesAndIndicesFollowThePrecedence) {
  EXPECT_EQ(to_string(CollisionClass::none), "");
  for (std::size_t k = 0; k < kCollisionClasses.size(); ++k) EXPECT_EQ(class_index(kCollisionClasses[k]), k);
  EXPECT_EQ(to_string(kCollisionClasses.front()), "start_blocked");
  EXPECT_EQ(to_string(kCollisionClasses.back()), "avoidable");
  EXPECT_THROW(class_index(CollisionClass::none), std::invalid_argument);
}

// Stands still at the start.
class StandStill final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "stand"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t) override {}
  planners::Decision decide(const planners::Observation&) override {
    planners::Decision d;
    d.status = planners::DecisionStatus::wait;
    return d;
  }
};

TEST(CollisionClass, ATrialRecordsTheClassOfItsCollisionAndTheSummaryCountsThem) {
  // Walks into the standing robot after 5 s: avoidable and passive.
  const LinearCrowd walker({{PedId{1}, {16.0, 5.0}, {-1.2, 0.0}}}, {{0, 0}, {20, 10}});
  StandStill planner;
  const TrialResult hit_late = run_trial(walker, planner, testkit::straight_task({10, 5}, {19, 5}, 30.0), SimConfig{});
  ASSERT_EQ(hit_late.outcome, Outcome::collision);
  ASSERT_TRUE(hit_late.collision.has_value());
  EXPECT_EQ(hit_late.collision->collision_class, CollisionClass::avoidable);
  EXPECT_TRUE(hit_late.collision->passive);
  EXPECT_EQ(hit_late.collision->pedestrian, PedId{1});
  EXPECT_EQ(hit_late.planner_status, "wait");
  // Someone standing 1.2 m from the start: start_blocked.
  const LinearCrowd blocker({{PedId{2}, {11.2, 5.0}, {-0.3, 0.0}}}, {{0, 0}, {20, 10}});
  const TrialResult blocked = run_trial(blocker, planner, testkit::straight_task({10, 5}, {19, 5}, 30.0), SimConfig{});
  ASSERT_TRUE(blocked.collision.has_value());
  EXPECT_EQ(blocked.collision->collision_class, CollisionClass::start_blocked);
  // Nobody: a timeout without a class.
  const LinearCrowd empty({}, {{0, 0}, {20, 10}});
  const TrialResult timeout = run_trial(empty, planner, testkit::straight_task({10, 5}, {19, 5}, 3.0), SimConfig{});
  EXPECT_EQ(timeout.outcome, Outcome::timeout);
  EXPECT_FALSE(timeout.collision.has_value());

  TrialResult success = timeout;
  success.outcome = Outcome::success;
  const Summary s = summarize({hit_late, blocked, timeout, success});
  EXPECT_EQ(s.collision_classes[class_index(CollisionClass::avoidable)], 1);
  EXPECT_EQ(s.collision_classes[class_index(CollisionClass::start_blocked)], 1);
  EXPECT_EQ(s.collision_classes[class_index(CollisionClass::appeared)], 0);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.25);
  EXPECT_DOUBLE_EQ(s.success_rate_not_start_blocked, 1.0 / 3.0);
  EXPECT_TRUE(std::isnan(summarize({blocked}).success_rate_not_start_blocked));
}

}  // namespace
}  // namespace dynchan::sim
