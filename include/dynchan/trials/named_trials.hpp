// SPDX-License-Identifier: MIT
// Trials by the planner's name, the oracle's among them: the names, parameters and runs that the
// CLI, the bench and the Python module ask for, made from the registry (planners/registry.hpp) or
// the oracle (oracle.hpp).
#pragma once

#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::sim {

/// Every planner name make_planner() accepts, then the oracle's.
std::vector<std::string_view> planner_and_oracle_names();

/// The parameters of a planner or of the oracle, by name, with `overrides` applied; throws
/// std::invalid_argument for an unknown name, parameter or value.
std::vector<NamedParam> named_planner_params(std::string_view planner, std::span<const NamedParam> overrides = {});

/// Runs the trials of a planner (a fresh make_planner(planner, overrides) each, observed by
/// `observers` as run_trials() does) or of the oracle (which has no control cycles to observe),
/// over `jobs` threads, results in spec order and identical to one thread.
std::vector<TrialResult> run_named_trials(std::string_view planner, std::span<const NamedParam> overrides,
                                          const std::vector<TrialSpec>& specs, const CrowdFactory& crowds,
                                          const SimConfig& config, int jobs,
                                          const std::function<void(int, int)>& progress = {},
                                          const TrialObserverFactory& observers = {});

}  // namespace dynchan::sim
