// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::sim {
namespace {

using testkit::LinearCrowd;

// Always stands still.
class StopPlanner final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "stop"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t) override {}
  planners::Decision decide(const planners::Observation&) override { return planners::Decision{}; }
};

// Full speed, steering straight.
class StraightPlanner final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "straight"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t) override {}
  planners::Decision decide(const planners::Observation& obs) override {
    planners::Decision d;
    d.command = {obs.limits.max_speed_mps, 0.0};
    return d;
  }
};

// Throws on the third cycle.
class ThrowingPlanner final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "throws"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t) override { calls_ = 0; }
  planners::Decision decide(const planners::Observation&) override {
    if (++calls_ == 3) throw std::runtime_error("boom");
    return planners::Decision{};
  }

 private:
  int calls_ = 0;
};

TrialSpec task(Vec2 start, Vec2 goal, double limit_s) { return testkit::straight_task(start, goal, limit_s, 0); }

TEST(Trial, RobotDrivesThroughAStaticCorridorOfPedestriansToTheGoal) {
  std::vector<Pedestrian> peds;
  int id = 0;
  for (double x = 2.0; x <= 18.0; x += 1.0) {
    peds.push_back({PedId{id++}, {x, 7.0}, {}});
    peds.push_back({PedId{id++}, {x, 13.0}, {}});
  }
  const LinearCrowd crowd(peds, {{0, 0}, {20, 20}});
  planners::DynamicChannelPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({0, 10}, {20, 10}, 60), SimConfig{});
  EXPECT_EQ(r.outcome, Outcome::success) << r.reason;
  EXPECT_GT(r.min_distance_m, 2.0);
  EXPECT_NEAR(r.path_length_m, 20.0, 1.0);
  EXPECT_GT(r.spl, 0.9);
  EXPECT_GT(r.travel_time_s, 20.0 / 1.2);
  EXPECT_LT(r.travel_time_s, 30.0);
  EXPECT_EQ(r.no_solution_cycles, 0);
  EXPECT_GT(r.peds_mean, 30.0);
}

TEST(Trial, RobotFacingAClosedWallOfPedestriansStopsWithoutColliding) {
  // A closed ring of static pedestrians 1 m apart around the goal: no channel once the gates are checked.
  std::vector<Pedestrian> peds;
  for (int i = 0; i < 25; ++i) {
    const double a = 2 * M_PI * i / 25;
    peds.push_back({PedId{i}, {15 + 4 * std::cos(a), 10 + 4 * std::sin(a)}, {}});
  }
  const LinearCrowd crowd(peds, {{0, 0}, {20, 20}});
  planners::DynamicChannelPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({0, 10}, {15, 10}, 40), SimConfig{});
  EXPECT_EQ(r.outcome, Outcome::timeout) << r.reason;
  EXPECT_GE(r.min_distance_m, 1.0);
  EXPECT_GT(r.no_solution_cycles, 0);
}

TEST(Trial, APedestrianWalkingIntoTheRobotIsACollision) {
  const LinearCrowd crowd({{PedId{1}, {10, 5}, {-1.0, 0}}}, {{0, 0}, {20, 10}});
  StopPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({3, 5}, {18, 5}, 30), SimConfig{});
  EXPECT_EQ(r.outcome, Outcome::collision);
  // Centres 1 m apart after 6 s of walking: detected at the first cycle after.
  EXPECT_NEAR(r.travel_time_s, 6.0, 0.11);
  EXPECT_LT(r.min_distance_m, 1.0);
  // The reason says who closed in: here the pedestrian alone.
  EXPECT_EQ(r.reason.rfind("pedestrian 1 within 0.9", 0), 0u) << r.reason;
  EXPECT_NE(r.reason.find("closing speed: robot 0.00 m/s, pedestrian 1.00 m/s"), std::string::npos) << r.reason;
}

TEST(Trial, ARobotDrivingIntoAStandingPedestrianSaysTheRobotClosedIn) {
  const LinearCrowd crowd({{PedId{7}, {10, 5}, {}}}, {{0, 0}, {20, 10}});
  StraightPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({3, 5}, {18, 5}, 30), SimConfig{});
  ASSERT_EQ(r.outcome, Outcome::collision);
  EXPECT_EQ(r.reason.rfind("pedestrian 7 within 0.", 0), 0u) << r.reason;
  EXPECT_NE(r.reason.find("closing speed: robot 1.20 m/s, pedestrian 0.00 m/s"), std::string::npos) << r.reason;
}

TEST(Trial, AStandingRobotTimesOutAfterTheTimeLimit) {
  const LinearCrowd crowd({}, {{0, 0}, {20, 10}});
  StopPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({3, 5}, {18, 5}, 7.5), SimConfig{});
  EXPECT_EQ(r.outcome, Outcome::timeout);
  EXPECT_NEAR(r.travel_time_s, 7.5, 1e-9);
  EXPECT_EQ(r.path_length_m, 0.0);
  EXPECT_EQ(r.spl, 0.0);
  EXPECT_EQ(r.min_distance_m, -1.0) << "nobody was ever present";
}

TEST(Trial, TheObserverSeesTheCommandSentAndTheResultKeepsTheRobotAsTheTrialEnded) {
  const LinearCrowd crowd({}, {{0, 0}, {20, 10}});
  StraightPlanner planner;
  std::vector<Command> sent;
  std::vector<CarState> seen;
  const TrialResult r = run_trial(crowd, planner, task({3, 5}, {18, 5}, 2.0), SimConfig{}, [&](const StepRecord& step) {
    sent.push_back(*step.command);
    seen.push_back(*step.robot);
  });
  ASSERT_EQ(sent.size(), static_cast<std::size_t>(r.cycles));
  for (const Command& c : sent) EXPECT_EQ(c.speed_mps, RobotLimits{}.max_speed_mps);
  // The final state is the last one seen moved by one more step.
  const CarState last = step(seen.back(), sent.back(), RobotLimits{}, 0.1);
  EXPECT_EQ(r.final_state.position, last.position);
  EXPECT_GT(r.final_state.position.x, 3.0);
}

TEST(Trial, APlannerThatThrowsEndsItsTrialAsAnError) {
  const LinearCrowd crowd({}, {{0, 0}, {20, 10}});
  ThrowingPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({3, 5}, {18, 5}, 10), SimConfig{});
  EXPECT_EQ(r.outcome, Outcome::error);
  EXPECT_NE(r.reason.find("boom"), std::string::npos);
}

TEST(Trial, SensorRangeLimitsWhatThePlannerSees) {
  std::vector<Pedestrian> peds{{PedId{1}, {5, 5}, {}}, {PedId{2}, {15, 5}, {}}};
  const LinearCrowd crowd(peds, {{0, 0}, {20, 10}});
  SimConfig config;
  config.sensor_range_m = 4.0;
  StopPlanner planner;
  const TrialResult r = run_trial(crowd, planner, task({2, 5}, {18, 5}, 1), config);
  EXPECT_DOUBLE_EQ(r.peds_mean, 1.0);
}

TEST(Schedule, PaperScheduleHasFourTrialsEveryIntervalFromBoundaryMidpoints) {
  const LinearCrowd crowd({}, {{0, 0}, {20, 10}}, 100.0);  // timeline 0..100 s
  const auto specs = paper_schedule(crowd, 3.0);
  ASSERT_EQ(specs.size(), 4u * 34u);  // t = 0, 3, ..., 99
  EXPECT_EQ(specs[0].start, (Vec2{0, 5}));
  EXPECT_EQ(specs[0].goal, (Vec2{20, 5}));
  EXPECT_EQ(specs[1].start, (Vec2{10, 0}));
  EXPECT_EQ(specs[2].start, (Vec2{20, 5}));
  EXPECT_EQ(specs[3].goal, (Vec2{10, 0}));
  EXPECT_EQ(specs[4].start_time_s, 3.0);
  EXPECT_DOUBLE_EQ(specs[0].time_limit_s, 100.0);
  EXPECT_THROW(paper_schedule(crowd, 0.0), std::invalid_argument);
}

TEST(Schedule, OnlyTheTrialsAskedForAreBuiltAndAnAbsurdScheduleIsRefused) {
  const LinearCrowd crowd({}, {{0, 0}, {20, 10}}, 100.0);
  EXPECT_DOUBLE_EQ(paper_schedule_size(crowd, 3.0), 4.0 * 34.0);
  const auto all = paper_schedule(crowd, 3.0, 7);
  const auto first = paper_schedule(crowd, 3.0, 7, 6);
  ASSERT_EQ(first.size(), 6u);
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].start, all[i].start);
    EXPECT_EQ(first[i].start_time_s, all[i].start_time_s);
    EXPECT_EQ(first[i].seed, all[i].seed);
  }
  // A start every microsecond over 100 s: 4e8 trials, refused before any is built; the first few
  // of it are fine.
  EXPECT_DOUBLE_EQ(paper_schedule_size(crowd, 1e-6), 4e8);
  EXPECT_THROW(paper_schedule(crowd, 1e-6), std::invalid_argument);
  EXPECT_EQ(paper_schedule(crowd, 1e-6, 1, 3).size(), 3u);
}

TEST(Schedule, ACrowdRecordedAtASingleInstantHasNoScheduleBecauseNoTrialCouldLast) {
  const LinearCrowd instant({}, {{0, 0}, {20, 10}}, 0.0);  // a single frame: a time limit of 0 s
  EXPECT_THROW(paper_schedule(instant, 3.0), std::invalid_argument);
  EXPECT_THROW(paper_schedule(instant, 3.0, 1, 1), std::invalid_argument);
}

std::filesystem::path data_dir() {
  if (const char* d = std::getenv("DYNCHAN_DATA")) return d;
  const char* src = std::getenv("DYNCHAN_SOURCE_DIR");
  return std::filesystem::path(src != nullptr ? src : ".") / ".." / "shared" / "datasets";
}

TEST(Schedule, PaperScheduleCountsOnTheFiveDatasets) {
  // Four trials every 3 s over each set's span (the paper's own counts are not recoverable from
  // its text, see the datasets README). UCY spans run from the first to the last control point:
  // ucy_univ 216.16 s, ucy_zara01 360.56 s, ucy_zara02 420.48 s.
  const std::vector<std::pair<std::string, std::size_t>> expected{
      {"eth_univ", 1032}, {"eth_hotel", 964}, {"ucy_univ", 292}, {"ucy_zara01", 484}, {"ucy_zara02", 564}};
  for (const auto& [name, count] : expected) {
    const DatasetCrowd crowd(load_dataset(data_dir() / name));
    EXPECT_EQ(paper_schedule(crowd).size(), count) << name;
  }
}

TEST(Trials, ParallelRunGivesTheSameResultsAsASerialRun) {
  const auto crowd = std::make_shared<DatasetCrowd>(load_dataset(data_dir() / "ucy_zara01"));
  auto specs = paper_schedule(*crowd);
  specs.resize(8);
  for (auto& s : specs) s.time_limit_s = 40.0;
  const CrowdFactory crowds = [&](const TrialSpec&) { return crowd; };
  const PlannerFactory planners = [] { return planners::make_planner("dc"); };
  const auto serial = run_trials(specs, crowds, planners, SimConfig{}, 1);
  const auto parallel = run_trials(specs, crowds, planners, SimConfig{}, 2);
  const auto again = run_trials(specs, crowds, planners, SimConfig{}, 1);
  ASSERT_EQ(serial.size(), parallel.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    for (const auto* other : {&parallel[i], &again[i]}) {
      EXPECT_EQ(serial[i].outcome, other->outcome) << "trial " << i;
      EXPECT_EQ(serial[i].travel_time_s, other->travel_time_s) << "trial " << i;
      EXPECT_EQ(serial[i].path_length_m, other->path_length_m) << "trial " << i;
      EXPECT_EQ(serial[i].min_distance_m, other->min_distance_m) << "trial " << i;
      EXPECT_EQ(serial[i].peds_per_cycle, other->peds_per_cycle) << "trial " << i;
    }
  }
}

TEST(Trials, SyntheticTrialsAreSeededAndDeterministic) {
  SyntheticCrowdConfig cc;
  cc.duration_s = 30.0 + 60.0 + 1.0;
  const auto specs = synthetic_schedule(cc, 4, 42, 30.0, 60.0);
  ASSERT_EQ(specs.size(), 4u);
  EXPECT_NE(specs[0].start, specs[1].start) << "the two diagonals alternate";
  const CrowdFactory crowds = [&](const TrialSpec& s) { return std::make_shared<SyntheticCrowdSource>(cc, s.seed); };
  const PlannerFactory planners = [] { return planners::make_planner("dc"); };
  const auto a = run_trials(specs, crowds, planners, SimConfig{}, 2);
  const auto b = run_trials(specs, crowds, planners, SimConfig{}, 1);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].outcome, b[i].outcome);
    EXPECT_EQ(a[i].path_length_m, b[i].path_length_m);
  }
}

TEST(Trials, ASyntheticTrialBuiltAloneIsThatTrialOfTheSchedule) {
  SyntheticCrowdConfig cc;
  const auto specs = synthetic_schedule(cc, 5, 42);
  for (int i = 0; i < 5; ++i) {
    const TrialSpec one = synthetic_trial(cc, i, 42);
    EXPECT_EQ(one.index, i);
    EXPECT_EQ(one.start, specs[static_cast<std::size_t>(i)].start);
    EXPECT_EQ(one.goal, specs[static_cast<std::size_t>(i)].goal);
    EXPECT_EQ(one.seed, specs[static_cast<std::size_t>(i)].seed);
  }
  EXPECT_THROW(synthetic_trial(cc, -1, 42), std::invalid_argument);
  EXPECT_THROW(synthetic_trial(cc, static_cast<int>(kMaxScheduleTrials), 42), std::invalid_argument);
  EXPECT_THROW(synthetic_schedule(cc, static_cast<int>(kMaxScheduleTrials) + 1, 42), std::invalid_argument);
}

TEST(Summary, TheMeanClosestDistanceIsOverTrialsThatSawSomeoneAndNaNWhenNoneDid) {
  std::vector<TrialResult> rs(3);
  rs[0].min_distance_m = 2.0;
  rs[1].min_distance_m = 4.0;  // rs[2] never saw anyone: infinite
  EXPECT_DOUBLE_EQ(summarize(rs).min_distance_mean_m, 3.0);
  rs.push_back(TrialResult{});
  rs.back().min_distance_m = -1.0;  // run_trial's mark for "nobody present"
  EXPECT_DOUBLE_EQ(summarize(rs).min_distance_mean_m, 3.0);
  std::vector<TrialResult> errors(2);
  for (TrialResult& r : errors) r.outcome = Outcome::error;
  EXPECT_TRUE(std::isnan(summarize(errors).min_distance_mean_m)) << "not 0, which reads as a collision";
}

TEST(Summary, RatesAndMeansOverTrials) {
  std::vector<TrialResult> rs(4);
  rs[0].outcome = Outcome::success;
  rs[0].travel_time_s = 10;
  rs[0].spl = 0.9;
  rs[1].outcome = Outcome::success;
  rs[1].travel_time_s = 20;
  rs[1].spl = 0.7;
  rs[2].outcome = Outcome::collision;
  rs[3].outcome = Outcome::timeout;
  rs[0].plan_times_us = {1, 2, 3};
  rs[0].peds_per_cycle = {4, 6, 8};
  const Summary s = summarize(rs);
  EXPECT_EQ(s.trials, 4);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.collision_rate, 0.25);
  EXPECT_DOUBLE_EQ(s.timeout_rate, 0.25);
  EXPECT_DOUBLE_EQ(s.travel_time_mean_s, 15.0);
  EXPECT_DOUBLE_EQ(s.travel_time_std_s, 5.0);
  EXPECT_DOUBLE_EQ(s.spl_mean, 0.4);
  EXPECT_DOUBLE_EQ(s.plan_time_mean_us, 2.0);
  EXPECT_DOUBLE_EQ(s.peds_per_frame_mean, 6.0);
}

TEST(MakePlanner, RejectsUnknownNamesAndParameters) {
  EXPECT_THROW(planners::make_planner("nope"), std::invalid_argument);
  const std::vector<NamedParam> bad{{"no_such_param", 1.0}};
  EXPECT_THROW(planners::make_planner("dc", bad), std::invalid_argument);
  const std::vector<NamedParam> out_of_range{{"v_max", -1.0}};
  EXPECT_THROW(planners::make_planner("dc", out_of_range), std::invalid_argument);
  // An unknown name lists the valid ones, for dc as for every baseline.
  for (const char* planner : {"dc", "dc-static", "gvo", "orca"}) {
    try {
      (void)planners::make_planner(planner, bad);
      ADD_FAILURE() << planner << " took no_such_param";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("(known: "), std::string::npos) << e.what();
    }
  }
  const std::vector<NamedParam> ok{{"horizon_s", 5.0}};
  const auto p = planners::make_planner("dc", ok);
  bool found = false;
  for (const auto& [k, v] : p->params()) found = found || (k == "horizon_s" && v == 5.0);
  EXPECT_TRUE(found);
}

TEST(MakePlanner, CountParametersTakeWholeNumbersOnlyAndEveryParameterHasALimit) {
  // Fractions were once dropped (2.9 channels ran as 2): every count now refuses them, naming the
  // parameter, the range and the value as given.
  for (const char* planner : {"dc", "dc-static"}) {
    for (const auto& [name, value] : std::vector<NamedParam>{
             {"channel_candidates", 2.9}, {"state_expansions", 1.5}, {"max_expansions", 100.5}}) {
      const std::vector<NamedParam> fraction{{name, value}};
      try {
        (void)planners::make_planner(planner, fraction);
        ADD_FAILURE() << planner << " took " << name << " = " << value;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("parameter " + name + ": expected a whole number in ["), std::string::npos)
            << e.what();
      }
    }
    const std::vector<NamedParam> whole{{"channel_candidates", 2.0}, {"state_expansions", 1.0}, {"max_expansions", 100.0}};
    EXPECT_NO_THROW((void)planners::make_planner(planner, whole)) << planner;
    const std::vector<NamedParam> huge_horizon{{"horizon_s", 1e300}};
    EXPECT_THROW((void)planners::make_planner(planner, huge_horizon), std::invalid_argument) << planner;
  }
  const std::vector<NamedParam> fractional_samples{{"samples", 2.5}};
  try {
    (void)planners::make_planner("gvo", fractional_samples);
    ADD_FAILURE() << "gvo took samples = 2.5";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "planner gvo: parameter samples: expected a whole number in [1, 10000], got 2.5");
  }
  // The library may still ask for a horizon that never releases the check.
  PlannerConfig never;
  never.horizon_s = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(validate(never));
}

}  // namespace
}  // namespace dynchan::sim
