// SPDX-License-Identifier: MIT
// Trial results as files: trials.csv (one row per trial) and summary.json, with provenance.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/sim/planner.hpp"
#include "dynchan/sim/trial.hpp"

namespace dynchan::io {

/// Column names of trials.csv, in order.
const std::vector<std::string>& trial_csv_columns();

/// trials.csv: a header line and one row per trial. Numbers are finite (unknown values are empty).
std::string trials_csv(const std::vector<sim::TrialResult>& results);

/// Where and how a result was made: version, git commit, compiler, machine.
nlohmann::json provenance();

/// The simulation parameters by name.
nlohmann::json sim_config_json(const sim::SimConfig& config);

/// summary.json for one dataset and planner.
nlohmann::json summary_json(const std::string& dataset, const sim::Planner& planner, const sim::SimConfig& config,
                            const std::vector<sim::TrialResult>& results, std::uint64_t seed);

}  // namespace dynchan::io
