// SPDX-License-Identifier: MIT
// Trial results as files: trials.csv (one row per trial) and summary.json, with provenance.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/planners/planner.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::io {

/// Column names of trials.csv, in order.
const std::vector<std::string>& trial_csv_columns();

/// trials.csv: a header line and one row per trial. Numbers are finite (unknown values are empty).
std::string trials_csv(const std::vector<sim::TrialResult>& results);

/// The per-cycle trace of `dynchan sim --trace` (JSON Lines), one object per line, numbers at full
/// precision (they read back to the same doubles). One line per control cycle:
///   {"trial", "time_s" (since the trial's start), "crowd_time_s" (on the crowd's clock, not wrapped),
///    "robot": {"x", "y", "heading_rad", "speed_mps", "steering_rad"} at the cycle's start,
///    "command": {"speed_mps", "steering_rad"} sent to the robot, "status" and "ok" of the planner,
///    "path": {"points": [[x, y], ...], "times_s": [...] (from time_s)}: the path planned, also when
///    a command drives it (dc); null when the planner gave none,
///    "pedestrians": [{"id", "x", "y", "vx", "vy"}, ...] given to the planner}
/// and after a trial's cycles one line for the instant it ended:
///   {"trial", "time_s", "crowd_time_s", "end" (the outcome), "reason", "robot",
///    "pedestrians": everyone present then (a collision counts anyone, sensed or not)}.
std::string trace_cycle_line(const sim::TrialSpec& spec, const sim::StepRecord& step);
/// The last line of a trial's trace; `present` is the crowd at the instant it ended.
std::string trace_end_line(const sim::TrialResult& result, std::span<const Pedestrian> present);

/// Where and how a result was made: version, git commit, compiler, machine.
nlohmann::json provenance();

/// The simulation parameters by name.
nlohmann::json sim_config_json(const sim::SimConfig& config);

/// summary.json for one dataset and planner.
nlohmann::json summary_json(const std::string& dataset, const planners::Planner& planner, const sim::SimConfig& config,
                            const std::vector<sim::TrialResult>& results, std::uint64_t seed);

/// summary.json for one dataset and a planner (or the oracle) given by name and parameters.
nlohmann::json summary_json(const std::string& dataset, std::string_view planner, const std::vector<NamedParam>& params,
                            const sim::SimConfig& config, const std::vector<sim::TrialResult>& results, std::uint64_t seed);

}  // namespace dynchan::io
