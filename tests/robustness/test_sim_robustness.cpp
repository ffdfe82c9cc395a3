// SPDX-License-Identifier: MIT
// The simulator under misbehaving planners: no trial produces a non-finite state, the robot keeps
// its speed, acceleration, braking and steering limits whatever it is commanded, and a planner that
// throws or returns garbage ends its own trial as a recorded error while every other trial's result
// is kept (run_trials with several trials and threads).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A few pedestrians walking linearly across a 20 m square, none near the start or the goal.
class LinearCrowd final : public CrowdSource {
 public:
  [[nodiscard]] std::string name() const override { return "linear"; }
  [[nodiscard]] Workspace workspace() const override { return {{0.0, 0.0}, {20.0, 20.0}}; }
  [[nodiscard]] double t_first_s() const override { return 0.0; }
  [[nodiscard]] double t_last_s() const override { return 100.0; }
  void observe(double t_s, std::vector<Pedestrian>& out) const override {
    out.clear();
    out.push_back({PedId{1}, {10.0, 2.0 + 0.3 * std::fmod(t_s, 50.0)}, {0.0, 0.3}});
    out.push_back({PedId{2}, {16.0, 18.0 - 0.2 * std::fmod(t_s, 50.0)}, {0.0, -0.2}});
    out.push_back({PedId{3}, {5.0, 15.0}, {0.0, 0.0}});
  }
};

/// What a misbehaving planner does.
enum class Misbehaviour {
  none,             ///< Delegates to the Dynamic Channel planner.
  throws,           ///< Throws std::runtime_error on its third cycle.
  nan_path,         ///< A path with a NaN point.
  nan_times,        ///< A path whose time stamps are NaN.
  nan_command,      ///< A command with NaN speed.
  nan_steering,     ///< A command with NaN steering.
  mismatched_path,  ///< Three points, two time stamps.
  decreasing_times, ///< Time stamps that go backwards.
  count_,
};

const char* to_string(Misbehaviour m) {
  switch (m) {
    case Misbehaviour::none: return "none";
    case Misbehaviour::throws: return "throws";
    case Misbehaviour::nan_path: return "nan_path";
    case Misbehaviour::nan_times: return "nan_times";
    case Misbehaviour::nan_command: return "nan_command";
    case Misbehaviour::nan_steering: return "nan_steering";
    case Misbehaviour::mismatched_path: return "mismatched_path";
    case Misbehaviour::decreasing_times: return "decreasing_times";
    case Misbehaviour::count_: break;
  }
  return "?";
}

/// Chooses its misbehaviour from the trial's seed (reset): seed % count_.
class BadPlanner final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "bad"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t seed) override {
    mode_ = static_cast<Misbehaviour>(seed % static_cast<std::uint64_t>(Misbehaviour::count_));
    cycle_ = 0;
    dc_.reset(seed);
  }
  planners::Decision decide(const planners::Observation& obs) override {
    ++cycle_;
    planners::Decision d = dc_.decide(obs);
    if (cycle_ < 3) return d;  // behave for two cycles, so that the trial is under way
    const Vec2 p = obs.robot.position;
    switch (mode_) {
      case Misbehaviour::none:
      case Misbehaviour::count_:
        return d;
      case Misbehaviour::throws:
        throw std::runtime_error("planner exploded on purpose");
      case Misbehaviour::nan_path:
        d.kind = planners::Decision::Kind::path;
        d.path.points = {p, {kNaN, p.y}, obs.goal};
        d.path.times_s = {0.0, 1.0, 2.0};
        return d;
      case Misbehaviour::nan_times:
        d.kind = planners::Decision::Kind::path;
        d.path.points = {p, obs.goal};
        d.path.times_s = {0.0, kNaN};
        return d;
      case Misbehaviour::nan_command:
        d.kind = planners::Decision::Kind::command;
        d.command = {kNaN, 0.0};
        return d;
      case Misbehaviour::nan_steering:
        d.kind = planners::Decision::Kind::command;
        d.command = {1.0, kNaN};
        return d;
      case Misbehaviour::mismatched_path:
        d.kind = planners::Decision::Kind::path;
        d.path.points = {p, p + Vec2{1.0, 0.0}, obs.goal};
        d.path.times_s = {0.0, 1.0};
        return d;
      case Misbehaviour::decreasing_times:
        d.kind = planners::Decision::Kind::path;
        d.path.points = {p, p + Vec2{1.0, 0.0}, obs.goal};
        d.path.times_s = {0.0, 2.0, 1.0};
        return d;
    }
    return d;
  }

 private:
  Misbehaviour mode_ = Misbehaviour::none;
  int cycle_ = 0;
  planners::DynamicChannelPlanner dc_;
};

std::vector<TrialSpec> specs_for(int count, double time_limit_s) {
  std::vector<TrialSpec> specs;
  for (int i = 0; i < count; ++i) {
    TrialSpec s;
    s.index = i;
    s.start_time_s = 0.5 * i;
    s.start = {1.0, 10.0};
    s.goal = {19.0, 10.0};
    s.heading_rad = 0.0;
    s.time_limit_s = time_limit_s;
    s.seed = static_cast<std::uint64_t>(i);  // BadPlanner: the misbehaviour is seed % count_
    specs.push_back(s);
  }
  return specs;
}

void expect_finite_scores(const TrialResult& r) {
  EXPECT_TRUE(std::isfinite(r.travel_time_s));
  EXPECT_TRUE(std::isfinite(r.path_length_m));
  EXPECT_TRUE(std::isfinite(r.spl));
  EXPECT_TRUE(std::isfinite(r.min_distance_m));
  EXPECT_TRUE(std::isfinite(r.personal_space_s));
  EXPECT_TRUE(std::isfinite(r.plan_time_mean_us));
  EXPECT_TRUE(std::isfinite(r.plan_time_max_us));
  EXPECT_TRUE(std::isfinite(r.peds_mean));
}

TEST(SimRobustness, AMisbehavingPlannerEndsOnlyItsOwnTrialAsARecordedError) {
  const auto crowd = std::make_shared<LinearCrowd>();
  const int n = 3 * static_cast<int>(Misbehaviour::count_);
  const std::vector<TrialSpec> specs = specs_for(n, 40.0);
  const SimConfig config;
  const auto results = run_trials(
      specs, [crowd](const TrialSpec&) { return crowd; }, [] { return std::make_unique<BadPlanner>(); }, config, 2);
  ASSERT_EQ(results.size(), specs.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto mode = static_cast<Misbehaviour>(specs[i].seed % static_cast<std::uint64_t>(Misbehaviour::count_));
    const TrialResult& r = results[i];
    SCOPED_TRACE(std::string("trial ") + std::to_string(i) + " misbehaviour " + to_string(mode) + ": " + r.reason);
    EXPECT_EQ(r.spec.index, specs[i].index);
    expect_finite_scores(r);
    if (mode == Misbehaviour::none) {
      EXPECT_NE(r.outcome, Outcome::error);
      // The good trials are exactly what they are when run alone.
      BadPlanner alone;
      const TrialResult solo = run_trial(*crowd, alone, specs[i], config);
      EXPECT_EQ(solo.outcome, r.outcome);
      EXPECT_EQ(solo.cycles, r.cycles);
      EXPECT_DOUBLE_EQ(solo.path_length_m, r.path_length_m);
    } else {
      EXPECT_EQ(r.outcome, Outcome::error);
      EXPECT_FALSE(r.reason.empty());
      // It ends on the cycle that misbehaves (a throwing cycle is not counted as run).
      EXPECT_EQ(r.cycles, mode == Misbehaviour::throws ? 2 : 3);
    }
  }
  const Summary s = summarize(results);
  EXPECT_EQ(s.trials, n);
  EXPECT_NEAR(s.error_rate, (n - 3) / static_cast<double>(n), 1e-12);
  EXPECT_TRUE(std::isfinite(s.plan_time_mean_us) && std::isfinite(s.travel_time_mean_s));
}

TEST(SimRobustness, TheReasonSaysWhatWentWrong) {
  const LinearCrowd crowd;
  const SimConfig config;
  const auto reason_for = [&](Misbehaviour m) {
    BadPlanner planner;
    TrialSpec spec = specs_for(1, 40.0).front();
    spec.seed = static_cast<std::uint64_t>(m);
    return run_trial(crowd, planner, spec, config).reason;
  };
  EXPECT_NE(reason_for(Misbehaviour::throws).find("exploded on purpose"), std::string::npos);
  EXPECT_NE(reason_for(Misbehaviour::nan_path).find("non-finite path"), std::string::npos);
  EXPECT_NE(reason_for(Misbehaviour::nan_times).find("non-finite path"), std::string::npos);
  EXPECT_NE(reason_for(Misbehaviour::nan_command).find("NaN command"), std::string::npos);
  EXPECT_NE(reason_for(Misbehaviour::nan_steering).find("NaN command"), std::string::npos);
  EXPECT_NE(reason_for(Misbehaviour::mismatched_path).find("times_s"), std::string::npos);
  EXPECT_NE(reason_for(Misbehaviour::decreasing_times).find("decreases"), std::string::npos);
}

TEST(SimRobustness, AFactoryThatThrowsIsRecordedAndTheOtherTrialsRun) {
  const auto crowd = std::make_shared<LinearCrowd>();
  const std::vector<TrialSpec> specs = specs_for(4, 10.0);
  const auto results = run_trials(
      specs,
      [crowd](const TrialSpec& s) -> std::shared_ptr<const CrowdSource> {
        if (s.index == 1) throw std::runtime_error("no crowd for trial 1");
        return crowd;
      },
      [] { return planners::make_planner("dc"); }, SimConfig{}, 2);
  ASSERT_EQ(results.size(), 4u);
  EXPECT_EQ(results[1].outcome, Outcome::error);
  EXPECT_EQ(results[1].reason, "no crowd for trial 1");
  for (const int i : {0, 2, 3}) EXPECT_NE(results[static_cast<std::size_t>(i)].outcome, Outcome::error) << i;
}

/// Commands anything at all, seeded: finite, huge, infinite, alternating.
class WildCommander final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "wild"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t seed) override { rng_ = std::make_unique<Random>(seed); }
  planners::Decision decide(const planners::Observation&) override {
    const auto pick = [&]() {
      switch (rng_->integer(0, 5)) {
        case 0: return kInf;
        case 1: return -kInf;
        case 2: return rng_->uniform(-1e300, 1e300);
        case 3: return 0.0;
        default: return rng_->uniform(-3.0, 3.0);
      }
    };
    planners::Decision d;
    d.kind = planners::Decision::Kind::command;
    d.command = {pick(), pick()};
    return d;
  }

 private:
  std::unique_ptr<Random> rng_ = std::make_unique<Random>(0);
};

/// Checks every cycle's state against the limits and against the previous cycle's state.
struct LimitChecker {
  const RobotLimits& limits;
  double dt;
  std::string context;
  bool have_previous = false;
  CarState previous;
  int cycles = 0;

  void operator()(const StepRecord& step) {
    const CarState& s = *step.robot;
    ++cycles;
    ASSERT_TRUE(is_finite(s.position) && std::isfinite(s.heading_rad) && std::isfinite(s.speed_mps) &&
                std::isfinite(s.steering_rad))
        << context << " at t = " << step.time_s;
    const double eps = 1e-9;
    ASSERT_GE(s.speed_mps, -eps) << context;
    ASSERT_LE(s.speed_mps, limits.max_speed_mps + eps) << context;
    ASSERT_LE(std::abs(s.steering_rad), limits.max_steering_rad + eps) << context;
    if (have_previous) {
      const double dv = s.speed_mps - previous.speed_mps;
      ASSERT_LE(dv, limits.max_accel_mps2 * dt + eps) << context << " at t = " << step.time_s;
      ASSERT_GE(dv, -limits.max_brake_mps2 * dt - eps) << context << " at t = " << step.time_s;
      ASSERT_LE(std::abs(s.steering_rad - previous.steering_rad), limits.max_steering_rate_radps * dt + eps)
          << context << " at t = " << step.time_s;
      // Never further than the top speed allows.
      ASSERT_LE(distance(s.position, previous.position), limits.max_speed_mps * dt + eps) << context;
    }
    previous = s;
    have_previous = true;
  }
};

TEST(SimRobustness, TheRobotKeepsItsLimitsUnderEveryPlannerAndWildCommands) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = std::max(1, testkit::test_count(40) / 10);
  SyntheticCrowdConfig cc;
  cc.duration_s = 60.0;
  SimConfig config;
  const double dt = 1.0 / config.control_hz;
  std::vector<std::string> names;
  for (const std::string_view n : planners::planner_names()) names.emplace_back(n);
  names.emplace_back("wild");
  for (int k = 0; k < count; ++k) {
    const SyntheticCrowdSource crowd(cc, seed + static_cast<std::uint64_t>(k));
    const auto specs = synthetic_schedule(cc, 2, seed + static_cast<std::uint64_t>(k), 5.0, 20.0);
    for (const std::string& name : names) {
      for (const TrialSpec& spec : specs) {
        std::unique_ptr<planners::Planner> planner =
            name == "wild" ? std::unique_ptr<planners::Planner>(std::make_unique<WildCommander>()) : planners::make_planner(name);
        LimitChecker check{config.robot, dt,
                           "planner " + name + " seed " + std::to_string(seed) + " case " + std::to_string(k) +
                               " trial " + std::to_string(spec.index),
                           false, CarState{}, 0};
        const TrialResult r = run_trial(crowd, *planner, spec, config, std::ref(check));
        if (HasFatalFailure()) return;
        EXPECT_NE(r.outcome, Outcome::error) << check.context << ": " << r.reason;
        EXPECT_GT(check.cycles, 0);
        expect_finite_scores(r);
      }
    }
  }
}

}  // namespace
}  // namespace dynchan::sim
