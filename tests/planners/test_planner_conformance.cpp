// SPDX-License-Identifier: MIT
// One conformance suite run for every registered planner (planner_names()): finite decisions on
// random crowds, the robot's limits kept over a trial, determinism under a seed, clear errors for
// bad parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::planners::baseline_test {

using testkit::linear_crowd;
using testkit::LinearCrowd;

namespace {

/// A random crowd crossing as random_crowd() makes it, without the pedestrians that stand within
/// 3 m of the start or would walk within 2 m of it in the first 2 s (so that trials last).
Scene clear_start_crowd(const testkit::CrowdSpec& spec, std::uint64_t seed) {
  Scene scene = testkit::random_crowd(spec, seed);
  const Vec2 start = scene.robot.position;
  std::erase_if(scene.pedestrians, [&](const Pedestrian& p) {
    return distance(p.position, start) < 3.0 || distance(p.position + p.velocity * 2.0, start) < 2.0;
  });
  return scene;
}

sim::TrialSpec crossing_task(const Scene& scene, double limit_s, std::uint64_t seed) {
  sim::TrialSpec s;
  s.start = scene.robot.position;
  s.goal = scene.goal;
  s.heading_rad = std::atan2(s.goal.y - s.start.y, s.goal.x - s.start.x);
  s.time_limit_s = limit_s;
  s.seed = seed;
  return s;
}

bool finite_decision(const Decision& d) {
  if (d.kind == Decision::Kind::command) return std::isfinite(d.command.speed_mps) && std::isfinite(d.command.steering_rad);
  const auto& p = d.path;
  return std::all_of(p.points.begin(), p.points.end(), [](Vec2 v) { return is_finite(v); }) &&
         std::all_of(p.times_s.begin(), p.times_s.end(), [](double t) { return std::isfinite(t); }) &&
         std::isfinite(p.length_m) && std::isfinite(p.duration_s);
}

std::string describe(const Decision& d) {
  std::ostringstream out;
  out << "status " << to_string(d.status) << ", ";
  if (d.kind == Decision::Kind::command) {
    out << "command (" << d.command.speed_mps << " m/s, " << d.command.steering_rad << " rad)";
  } else {
    out << "path of " << d.path.points.size() << " points";
  }
  return out.str();
}

class PlannerConformance : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerConformance, MakePlannerGivesAPlannerOfThatName) {
  const auto planner = make_planner(GetParam());
  EXPECT_EQ(planner->name(), GetParam());
  EXPECT_FALSE(planner->params().empty());
}

TEST_P(PlannerConformance, TheRegistrysParameterTableIsWhatAFreshPlannerReports) {
  const PlannerEntry* entry = find_planner(GetParam());
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->name, GetParam());
  // params() reports every field at its default, in the table's order; besides, only derived values.
  std::vector<NamedParam> reported = make_planner(GetParam())->params();
  std::erase_if(reported, [](const NamedParam& p) { return p.first == "d_thresh"; });
  const std::vector<FieldInfo> fields = entry->fields();
  ASSERT_EQ(fields.size(), reported.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    EXPECT_EQ(reported[i].first, fields[i].name);
    EXPECT_EQ(reported[i].second, fields[i].default_value) << fields[i].name;
    EXPECT_FALSE(fields[i].doc.empty()) << fields[i].name;
    EXPECT_TRUE(fields[i].min < fields[i].max) << fields[i].name;
  }
}

TEST_P(PlannerConformance, EveryCountRefusesAFractionAndEveryFieldItsBoundsNamingTheParameter) {
  for (const FieldInfo& f : find_planner(GetParam())->fields()) {
    std::vector<NamedParam> bad{{std::string(f.name), f.max + 1.0}};
    if (f.integer) bad.emplace_back(std::string(f.name), f.default_value + 0.5);
    if (!f.infinity_allowed) bad.emplace_back(std::string(f.name), std::numeric_limits<double>::infinity());
    bad.emplace_back(std::string(f.name), std::nan(""));
    for (const NamedParam& p : bad) {
      try {
        (void)make_planner(GetParam(), std::span<const NamedParam>(&p, 1));
        ADD_FAILURE() << GetParam() << " accepted " << p.first << " = " << p.second;
      } catch (const std::invalid_argument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("parameter " + p.first + ": expected "), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      }
    }
  }
}

TEST_P(PlannerConformance, DecisionsOnRandomCrowdsAreNeverNaN) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(25);
  const sim::RobotLimits limits;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(k);
    testkit::Random rng(s);
    testkit::CrowdSpec spec;
    spec.pedestrians = rng.integer(0, 30);
    spec.speed_mps = rng.uniform(0.0, 2.0);
    Scene scene = testkit::random_crowd(spec, s);
    sim::CarState robot;
    robot.position = scene.robot.position;
    robot.heading_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
    robot.speed_mps = rng.uniform(0.0, limits.max_speed_mps);
    robot.steering_rad = rng.uniform(-limits.max_steering_rad, limits.max_steering_rad);
    // Degenerate cases too: the robot on its goal, and a pedestrian on the robot.
    if (k % 7 == 1) scene.goal = robot.position;
    if (k % 7 == 2 && !scene.pedestrians.empty()) scene.pedestrians[0].position = robot.position;
    if (k % 7 == 3 && !scene.pedestrians.empty()) scene.pedestrians[0].velocity = {};
    scene.robot = sim::to_robot_state(robot);
    const auto planner = make_planner(GetParam());
    planner->reset(s);
    for (int cycle = 0; cycle < 3; ++cycle) {
      const Observation obs{0.1 * cycle, robot, limits, scene.goal, scene.pedestrians, *scene.workspace};
      Decision d;
      ASSERT_NO_THROW(d = planner->decide(obs)) << "seed " << s << " scene " << testkit::describe(scene);
      ASSERT_TRUE(finite_decision(d)) << describe(d) << "\nseed " << s << " cycle " << cycle
                                      << " steering " << robot.steering_rad << " scene "
                                      << testkit::describe(scene);
      EXPECT_NE(to_string(d.status), "unknown");
      if (d.kind == Decision::Kind::command) robot = step(robot, d.command, limits, 0.1);
    }
  }
}

TEST_P(PlannerConformance, RobotSpeedAndSteeringStayWithinTheLimitsOverATrial) {
  const std::uint64_t seed = testkit::test_seed() + 101;
  testkit::CrowdSpec spec;
  spec.pedestrians = 20;
  spec.density_per_m2 = 0.08;
  const Scene scene = clear_start_crowd(spec, seed);
  const auto crowd = linear_crowd(scene.pedestrians, *scene.workspace);
  sim::SimConfig config;
  config.robot.max_speed_mps = 1.0;  // not the defaults, so that a planner ignoring the limits shows
  config.robot.max_steering_rad = 0.5;
  config.collision_distance_m = 1e-3;  // drive on through contacts: this is about the limits
  const auto planner = make_planner(GetParam());
  const double dt = 1.0 / config.control_hz;
  const double tol = 1e-9;
  std::optional<sim::CarState> previous;
  int steps = 0;
  const sim::TrialResult r = sim::run_trial(*crowd, *planner, crossing_task(scene, 15.0, seed), config, [&](const sim::StepRecord& rec) {
    const sim::CarState& s = *rec.robot;
    ++steps;
    ASSERT_TRUE(finite_decision(*rec.decision)) << describe(*rec.decision) << " at t = " << rec.time_s;
    ASSERT_GE(s.speed_mps, -tol) << "t = " << rec.time_s;
    ASSERT_LE(s.speed_mps, config.robot.max_speed_mps + tol) << "t = " << rec.time_s;
    ASSERT_LE(std::abs(s.steering_rad), config.robot.max_steering_rad + tol) << "t = " << rec.time_s;
    if (previous) {
      const double dv = s.speed_mps - previous->speed_mps;
      ASSERT_LE(dv, config.robot.max_accel_mps2 * dt + tol) << "t = " << rec.time_s;
      ASSERT_GE(dv, -config.robot.max_brake_mps2 * dt - tol) << "t = " << rec.time_s;
      ASSERT_LE(std::abs(s.steering_rad - previous->steering_rad), config.robot.max_steering_rate_radps * dt + tol)
          << "t = " << rec.time_s;
    }
    previous = s;
  });
  EXPECT_NE(r.outcome, sim::Outcome::error) << r.reason << "\nscene " << testkit::describe(scene);
  EXPECT_GT(steps, 50) << to_string(r.outcome) << " " << r.reason;
}

struct Recorded {
  sim::TrialResult result;
  std::vector<sim::CarState> states;
  std::vector<DecisionStatus> statuses;
};

Recorded record(const sim::CrowdSource& crowd, Planner& planner, const sim::TrialSpec& spec) {
  Recorded out;
  sim::SimConfig config;
  config.collision_distance_m = 1e-3;  // drive on through contacts, for a longer trial
  out.result = sim::run_trial(crowd, planner, spec, config, [&](const sim::StepRecord& rec) {
    out.states.push_back(*rec.robot);
    out.statuses.push_back(rec.decision->status);
  });
  return out;
}

void expect_identical(const Recorded& a, const Recorded& b, const std::string& what) {
  EXPECT_EQ(a.result.outcome, b.result.outcome) << what;
  EXPECT_EQ(a.result.travel_time_s, b.result.travel_time_s) << what;
  EXPECT_EQ(a.result.path_length_m, b.result.path_length_m) << what;
  EXPECT_EQ(a.statuses, b.statuses) << what;
  ASSERT_EQ(a.states.size(), b.states.size()) << what;
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    ASSERT_EQ(a.states[i].position, b.states[i].position) << what << ", cycle " << i;
    ASSERT_EQ(a.states[i].heading_rad, b.states[i].heading_rad) << what << ", cycle " << i;
    ASSERT_EQ(a.states[i].speed_mps, b.states[i].speed_mps) << what << ", cycle " << i;
    ASSERT_EQ(a.states[i].steering_rad, b.states[i].steering_rad) << what << ", cycle " << i;
  }
}

TEST_P(PlannerConformance, SameSeedGivesTheIdenticalTrialTwice) {
  const std::uint64_t seed = testkit::test_seed() + 202;
  testkit::CrowdSpec spec;
  spec.pedestrians = 15;
  spec.density_per_m2 = 0.08;
  const Scene scene = clear_start_crowd(spec, seed);
  const auto crowd = linear_crowd(scene.pedestrians, *scene.workspace);
  const sim::TrialSpec task = crossing_task(scene, 8.0, seed);
  const auto first = make_planner(GetParam());
  const Recorded a = record(*crowd, *first, task);
  const Recorded again = record(*crowd, *first, task);  // the same instance, reset by run_trial
  const auto second = make_planner(GetParam());
  const Recorded b = record(*crowd, *second, task);
  expect_identical(a, again, "same planner run twice");
  expect_identical(a, b, "two planners");
  EXPECT_GT(a.states.size(), 50u) << to_string(a.result.outcome) << " " << a.result.reason;
}

TEST_P(PlannerConformance, ABadParameterValueIsRejectedNamingTheParameter) {
  const auto planner = make_planner(GetParam());
  for (const auto& [name, value] : planner->params()) {
    for (const double bad : {std::numeric_limits<double>::quiet_NaN(), -1e9}) {
      const NamedParam override{name, bad};
      try {
        (void)make_planner(GetParam(), std::span<const NamedParam>(&override, 1));
        ADD_FAILURE() << GetParam() << ": " << name << " = " << bad << " was accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos)
            << "the message does not name the parameter: " << e.what();
      }
    }
  }
  const NamedParam unknown{"no_such_parameter", 1.0};
  try {
    (void)make_planner(GetParam(), std::span<const NamedParam>(&unknown, 1));
    ADD_FAILURE() << "an unknown parameter was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_parameter"), std::string::npos) << e.what();
  }
}

TEST_P(PlannerConformance, EveryReportedParameterIsAcceptedByMakePlannerAtItsValue) {
  const auto planner = make_planner(GetParam());
  const std::vector<NamedParam> params = planner->params();
  for (const NamedParam& p : params) {
    try {
      const auto again = make_planner(GetParam(), std::span<const NamedParam>(&p, 1));
      EXPECT_EQ(again->params(), params) << p.first;
    } catch (const std::invalid_argument& e) {
      // Only derived values (reported, not settable) may be refused, and the message says so.
      EXPECT_NE(std::string(e.what()).find("derived"), std::string::npos) << p.first << ": " << e.what();
    }
  }
}

std::vector<std::string> registered() {
  std::vector<std::string> out;
  for (const auto n : planner_names()) out.emplace_back(n);
  return out;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

INSTANTIATE_TEST_SUITE_P(EveryPlanner, PlannerConformance, ::testing::ValuesIn(registered()), test_name);

TEST(PlannerRegistry, ListsTheDynamicChannelPlannerAndEveryBaseline) {
  const std::vector<std::string> names = registered();
  for (const char* n : {"dc", "dc-static", "gvo", "wait-and-go", "orca", "social-force"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
}

TEST(PlannerRegistry, NamesAreTheTablesInItsOrderEachOnce) {
  const std::vector<std::string_view> names = planner_names();
  ASSERT_EQ(names.size(), planner_registry().size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(names[i], planner_registry()[i].name);
    EXPECT_EQ(std::count(names.begin(), names.end(), names[i]), 1) << names[i];
  }
  EXPECT_EQ(find_planner("teleport"), nullptr);
}

TEST(PlannerRegistry, AnUnknownPlannerNameIsRejectedListingTheKnownOnes) {
  try {
    (void)make_planner("teleport");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("teleport"), std::string::npos) << m;
    for (const PlannerEntry& e : planner_registry()) EXPECT_NE(m.find(e.name), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace dynchan::planners::baseline_test
