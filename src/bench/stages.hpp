// SPDX-License-Identifier: MIT
// What the bench's units hand one another (internal, not installed): the three experiments, the
// parts their cells share, and the cell files' completeness check that resuming and merging use.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/bench/experiment.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::bench {

/// The experiments (comparison.cpp, observability.cpp, scaling.cpp).
const Experiment& comparison_experiment();
const Experiment& observability_experiment();
const Experiment& scaling_experiment();

/// A finite number as JSON, else null (+infinity is an unlimited sensor range).
nlohmann::json number_or_null(double v);

/// Throws std::invalid_argument("bench parameter " + what) unless ok.
void check(bool ok, const std::string& what);

/// At least one planner, each known (with every override of `params`) and listed once; `where`
/// names the experiment in the message.
void check_planners(const std::vector<std::string>& names, std::span<const NamedParam> params, const std::string& where);

/// A planner's parameters with the config's overrides, as JSON.
nlohmann::json planner_params_json(const BenchConfig& config, const std::string& planner);

/// What a trial cell runs: its trials, their crowds and the simulator's config.
struct TrialCell {
  std::vector<sim::TrialSpec> specs;
  sim::CrowdFactory crowds;
  sim::SimConfig sim;
  std::string crowd_name;   ///< The summary's data set: the set's name, or "synthetic".
  std::uint64_t seed = 0;
  int protocol_trials = 0;  ///< Trials of the whole protocol, before any stride or cap.
};

/// Runs the trials of a comparison or observability cell: its summary (io::summary_json, the cell's
/// names, the protocol's trial count, planning time by pedestrians given) and its trial CSV.
CellOutput run_trial_cell(const BenchConfig& config, const Cell& cell, const TrialCell& trials, int jobs,
                          const CellProgress& progress);

/// The summary JSON of a cell file when it exists and parses; else null.
nlohmann::json read_summary(const fs::path& path);

/// True when `summary` was made with `params` and `csv` is the CSV it records (size and checksum).
bool complete_with(const nlohmann::json& summary, const nlohmann::json& params, const fs::path& csv);

}  // namespace dynchan::bench
