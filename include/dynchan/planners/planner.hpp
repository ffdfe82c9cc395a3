// SPDX-License-Identifier: MIT
// The one interface every planner implements, so that the simulator and the benchmark drive the
// Dynamic Channel planner and every baseline the same way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/scene.hpp"
#include "dynchan/sim/prediction.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::planners {

/// What a planner sees each control cycle.
struct Observation {
  double time_s = 0.0;                      ///< Time since the trial started (s).
  sim::CarState robot;                      ///< The robot's full state.
  sim::RobotLimits limits;                  ///< The robot's limits.
  Vec2 goal;                                ///< Goal position (m).
  std::span<const Pedestrian> pedestrians;  ///< Pedestrians within sensor range.
  Workspace workspace;                      ///< The trial's workspace.
  const sim::Predictor* predictor = nullptr; ///< Where the pedestrians will be; nullptr: constant velocity.
  double goal_tolerance_m = 0.5;            ///< The goal counts as reached this close (m): the trial's.
};

/// The observation's predictor, or the constant-velocity one when it names none.
inline const sim::Predictor& predictor_of(const Observation& observation) {
  return observation.predictor != nullptr ? *observation.predictor : sim::constant_velocity_predictor();
}

/// What a planner says of its decision, in the words of the results (to_string). The first group
/// are solutions; from no_path on, the planner found none this cycle and still answers (solved()).
enum class DecisionStatus {
  ok,          ///< A solution: a path or command the planner stands by.
  stray_path,  ///< dc-paper, dc: a path that strays from its channel (PlanStatus::stray_path), followed.
  kept,        ///< dc: the previous cycle's route, kept.
  motion,      ///< dc: the first command of the motion search's conflict-free sequence (motion_search).
  at_goal,     ///< The robot stands on its goal and stops.
  go,          ///< wait-and-go: driving at the goal.
  wait,        ///< wait-and-go: waiting for the way to clear.
  no_path,           ///< dc-paper, dc: no channel; brake and hold.
  no_free_control,   ///< gvo: every sampled control collides; the latest collision is taken.
  infeasible,        ///< orca: the half-planes leave no velocity; the least violation is taken.
  conflict,          ///< dc: every route meets a prediction and evasion is off; brake and hold.
  evade_free,        ///< dc: no safe route; an evasive manoeuvre free of predicted collisions.
  evade_best_effort, ///< dc: no safe route; the evasive manoeuvre least likely to collide.
  no_solution,       ///< Any other planner's report of no solution (e.g. a Python planner's ok = False).
};

/// The status's word, e.g. "ok", "no_path", "evade_free".
std::string_view to_string(DecisionStatus status);

/// The status called `word`, or nullopt.
std::optional<DecisionStatus> decision_status_from(std::string_view word);

/// Every status word, comma-separated, for messages.
std::string decision_status_words();

/// False when the planner found no solution this cycle (no_path and after).
[[nodiscard]] constexpr bool solved(DecisionStatus status) { return status < DecisionStatus::no_path; }

/// What a planner answers: a time-stamped path for the pure-pursuit controller, or a command.
struct Decision {
  enum class Kind { path, command };
  Kind kind = Kind::command;
  TimedPath path;          ///< Kind::path: tracked by pure pursuit.
  sim::Command command;    ///< Kind::command: applied directly (desired speed and steering).
  DecisionStatus status = DecisionStatus::ok;  ///< What the planner says of it.
  /// False when the planner found no solution this cycle (it still answers).
  [[nodiscard]] bool ok() const { return solved(status); }
};

/// A crowd-navigation planner. One instance serves one trial at a time; reset() starts a trial.
class Planner {
 public:
  virtual ~Planner() = default;
  /// Short name used on the command line, e.g. "dc".
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Every parameter in use, by name.
  [[nodiscard]] virtual std::vector<NamedParam> params() const = 0;
  /// Starts a new trial; randomised planners seed themselves from `seed`.
  virtual void reset(std::uint64_t seed) = 0;
  /// One control cycle. Throws only on misuse; "no solution" is a Decision whose ok() is false.
  virtual Decision decide(const Observation& observation) = 0;
};

}  // namespace dynchan::planners
