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

#include "dynchan/plan.hpp"
#include "dynchan/scene.hpp"
#include "dynchan/sim/prediction.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::sim {

/// What a planner sees each control cycle.
struct Observation {
  double time_s = 0.0;                      ///< Time since the trial started (s).
  CarState robot;                           ///< The robot's full state.
  RobotLimits limits;                       ///< The robot's limits.
  Vec2 goal;                                ///< Goal position (m).
  std::span<const Pedestrian> pedestrians;  ///< Pedestrians within sensor range.
  Workspace workspace;                      ///< The trial's workspace.
  const Predictor* predictor = nullptr;     ///< Where the pedestrians will be; nullptr: constant velocity.
};

/// The observation's predictor, or the constant-velocity one when it names none.
inline const Predictor& predictor_of(const Observation& observation) {
  return observation.predictor != nullptr ? *observation.predictor : constant_velocity_predictor();
}

/// What a planner answers: a time-stamped path for the pure-pursuit controller, or a command.
struct Decision {
  enum class Kind { path, command };
  Kind kind = Kind::command;
  TimedPath path;          ///< Kind::path: tracked by pure pursuit.
  Command command;         ///< Kind::command: applied directly (desired speed and steering).
  bool ok = true;          ///< False when the planner found no solution this cycle (it still answers).
  std::string status;      ///< Planner-specific status word, e.g. "ok", "no_path", "wait".
};

/// A named numeric parameter, for reports.
using NamedParam = std::pair<std::string, double>;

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
  /// One control cycle. Throws only on misuse; "no solution" is a Decision with ok = false.
  virtual Decision decide(const Observation& observation) = 0;
};

}  // namespace dynchan::sim
