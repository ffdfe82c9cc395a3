// SPDX-License-Identifier: MIT
// Trials as in the paper: the robot drives through a replayed crowd, replanning every control
// cycle, until it reaches the goal, collides, or runs out of time; every trial is scored.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dynchan/planners/planner.hpp"
#include "dynchan/sim/crowd_source.hpp"
#include "dynchan/sim/pure_pursuit.hpp"
#include "dynchan/sim/robot.hpp"
#include "dynchan/sim/synthetic_crowd.hpp"
#include "dynchan/trials/collision_class.hpp"

namespace dynchan::sim {

/// One navigation task.
struct TrialSpec {
  int index = 0;              ///< Position in the schedule.
  double start_time_s = 0.0;  ///< Crowd time at which the robot starts (s).
  Vec2 start;                 ///< Start position (m).
  Vec2 goal;                  ///< Goal position (m).
  double heading_rad = 0.0;   ///< Initial heading (rad): towards the goal.
  double time_limit_s = 0.0;  ///< The trial times out after this long (s).
  std::uint64_t seed = 0;     ///< Seed for randomised planners (and the synthetic crowd).
};

/// Most trials a schedule may hold: paper_schedule() and synthetic_schedule() refuse to build more.
/// A trial's result keeps per-cycle records (about 14 kB for a two-minute trial at 10 Hz), so this
/// bounds a run's results to about 1.5 GB; the paper's schedules have about 1,000 trials a set.
inline constexpr std::size_t kMaxScheduleTrials = 100'000;

/// Most control cycles one trial may run (its time limit times the control rate): run_trial()
/// refuses a longer trial.
inline constexpr double kMaxTrialCycles = 1e9;

/// The paper's schedule: start times every interval_s over the crowd's timeline, and at each four
/// trials, from the four midpoints of the workspace boundary to the antipodal midpoint. The time
/// limit is one whole cycle of the timeline. Only the first `max_trials` trials are built; throws
/// std::invalid_argument for a bad interval, for a crowd whose timeline spans zero seconds (every
/// observation at one time: no trial could last), or when more than kMaxScheduleTrials would be
/// built (a tiny interval or a timeline of years).
std::vector<TrialSpec> paper_schedule(const CrowdSource& crowd, double interval_s = 3.0, std::uint64_t seed = 1,
                                      std::size_t max_trials = std::numeric_limits<std::size_t>::max());

/// How many trials the whole paper schedule of `crowd` has (4 per start time), computed without
/// building it: a double, since an absurd one can exceed every integer type.
double paper_schedule_size(const CrowdSource& crowd, double interval_s = 3.0);

/// Simulation parameters, shared by every planner.
struct SimConfig {
  double control_hz = 10.0;           ///< Replanning and control rate (Hz). [Limit: >= 1e-4 (a step of at most 10,000 s), <= 1000]
  double goal_tolerance_m = 0.5;      ///< Success when the robot is this close to the goal (m). [Limit: > 0]
  double collision_distance_m = 1.0;  ///< Collision when a pedestrian centre is closer (m), as in the paper. [Limit: > 0]
  double personal_space_m = 1.2;      ///< Time spent closer than this to someone is reported (m). [Limit: > 0]
  double sensor_range_m = std::numeric_limits<double>::infinity();  ///< Pedestrians beyond are not given to the planner (m). [Limit: > 0]
  Prediction prediction = Prediction::constant_velocity;  ///< What the planner is told of the future.
  RobotLimits robot;                  ///< The car-like robot.
  PurePursuitConfig pursuit;          ///< Its path tracker.
};

/// Throws std::invalid_argument naming the first field out of range.
void validate(const SimConfig& config);

/// How a trial ended.
enum class Outcome { success, collision, timeout, error };
/// "success", "collision", "timeout" or "error".
std::string_view to_string(Outcome outcome);

/// Scores of one trial.
struct TrialResult {
  TrialSpec spec;
  Outcome outcome = Outcome::timeout;
  std::string reason;               ///< For collision and error: what happened.
  double travel_time_s = 0.0;       ///< Time until the trial ended (s).
  double path_length_m = 0.0;       ///< Distance driven (m).
  double spl = 0.0;                 ///< Success weighted by straight-line / driven length.
  double min_distance_m = std::numeric_limits<double>::infinity();  ///< Closest pedestrian centre (m).
  double personal_space_s = 0.0;    ///< Time within personal_space_m of someone (s).
  double plan_time_mean_us = 0.0;   ///< Planner time per cycle, mean (us).
  double plan_time_max_us = 0.0;    ///< Planner time per cycle, max (us).
  double peds_mean = 0.0;           ///< Pedestrians given to the planner per cycle, mean.
  int cycles = 0;                   ///< Control cycles run.
  int no_solution_cycles = 0;       ///< Cycles where the planner found no solution.
  std::string planner_status;       ///< The planner's status word in the last cycle ("" when none ran).
  std::optional<CollisionAnalysis> collision;  ///< For Outcome::collision: its class and circumstances.
  CarState final_state;             ///< The robot when the trial ended (at the hit, for a collision).
  std::vector<double> plan_times_us;  ///< Every cycle's planner time (for percentiles).
  std::vector<int> peds_per_cycle;    ///< Pedestrians given to the planner, every cycle.
};

/// One control cycle as it happened, for replays and renders.
struct StepRecord {
  double time_s;                            ///< Since the trial start (s).
  const CarState* robot;                    ///< Robot state at the cycle's start.
  std::span<const Pedestrian> pedestrians;  ///< Every pedestrian present.
  std::span<const Pedestrian> sensed;       ///< Those given to the planner.
  const planners::Decision* decision;       ///< The planner's answer.
  const planners::Planner* planner;         ///< The planner (for planner-specific detail).
  const Command* command;                   ///< The command sent to the robot: the planner's, or pure pursuit's on its path.
};
using StepObserver = std::function<void(const StepRecord&)>;

/// Control cycles a trial may run (its time limit times the control rate, rounded up); throws
/// std::invalid_argument beyond kMaxTrialCycles.
int trial_cycles(const TrialSpec& spec, const SimConfig& config);

/// Runs one trial. The planner is reset with spec.seed first. A planner that throws ends the trial
/// with Outcome::error and the exception's message as reason. Throws std::invalid_argument for a
/// bad config, or a trial longer than kMaxTrialCycles control cycles.
TrialResult run_trial(const CrowdSource& crowd, planners::Planner& planner, const TrialSpec& spec, const SimConfig& config,
                      const StepObserver& observer = {});

/// Makes a fresh planner for each trial.
using PlannerFactory = std::function<std::unique_ptr<planners::Planner>()>;
/// Makes the crowd for a trial (one shared crowd for data sets; one per trial for synthetic crowds).
using CrowdFactory = std::function<std::shared_ptr<const CrowdSource>(const TrialSpec&)>;

/// The observer of trial `index` of a run (it may be empty); called from the worker thread that
/// runs that trial, so one trial's observer only ever runs on one thread.
using TrialObserverFactory = std::function<StepObserver(std::size_t index)>;

/// One trial's whole result from its crowd, its spec and its position in the run (a planner
/// driving the robot, or the oracle).
using TrialRunner = std::function<TrialResult(const CrowdSource&, const TrialSpec&, std::size_t index)>;

/// Runs `run` on every spec over `jobs` threads; results are in spec order and identical to a
/// serial run. A trial whose crowd or runner throws is recorded as an error with the message.
/// `progress(done, total)` is called from worker threads, serialised.
std::vector<TrialResult> run_trials_in_parallel(const std::vector<TrialSpec>& specs, const CrowdFactory& crowds,
                                                const TrialRunner& run, int jobs,
                                                const std::function<void(int, int)>& progress = {});

/// Runs trials over `jobs` threads; results are in spec order and identical to a serial run.
/// `progress(done, total)` is called from worker threads, serialised; `observers`, when given,
/// makes each trial's step observer.
std::vector<TrialResult> run_trials(const std::vector<TrialSpec>& specs, const CrowdFactory& crowds,
                                    const PlannerFactory& planners, const SimConfig& config, int jobs,
                                    const std::function<void(int, int)>& progress = {},
                                    const TrialObserverFactory& observers = {});

/// Aggregate scores over trials.
struct Summary {
  int trials = 0;
  double success_rate = 0.0;
  double collision_rate = 0.0;
  double timeout_rate = 0.0;
  double error_rate = 0.0;
  double travel_time_mean_s = 0.0;  ///< Over successful trials.
  double travel_time_std_s = 0.0;   ///< Over successful trials (population std).
  double spl_mean = 0.0;
  double min_distance_mean_m = 0.0;  ///< Over trials that saw someone; NaN when none did.
  double personal_space_mean_s = 0.0;
  double plan_time_mean_us = 0.0;   ///< Over all cycles of all trials.
  double plan_time_std_us = 0.0;
  double plan_time_p99_us = 0.0;
  double peds_per_frame_mean = 0.0; ///< Over all cycles.
  double peds_per_frame_std = 0.0;
  std::array<int, kCollisionClasses.size()> collision_classes{};  ///< Collisions per class, in kCollisionClasses' order.
  /// Successes over the trials that are not start_blocked (those are lost before any planner
  /// acts); NaN when every trial is.
  double success_rate_not_start_blocked = std::numeric_limits<double>::quiet_NaN();
};

/// Summarises trial results.
Summary summarize(const std::vector<TrialResult>& results);

/// Synthetic-crowd trials for the observability experiment: `count` seeded trials alternating the
/// two diagonals, each in its own crowd (seed + index), starting after `warmup_s` so the scene is
/// populated, with time limit `time_limit_s`. Throws std::invalid_argument unless 0 <= count <=
/// kMaxScheduleTrials.
std::vector<TrialSpec> synthetic_schedule(const SyntheticCrowdConfig& config, int count, std::uint64_t seed,
                                          double warmup_s = 30.0, double time_limit_s = 120.0);

/// Trial `index` of synthetic_schedule(config, index + 1, seed, ...), built alone.
TrialSpec synthetic_trial(const SyntheticCrowdConfig& config, int index, std::uint64_t seed, double warmup_s = 30.0,
                          double time_limit_s = 120.0);

}  // namespace dynchan::sim
