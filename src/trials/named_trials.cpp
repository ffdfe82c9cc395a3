// SPDX-License-Identifier: MIT
#include "dynchan/trials/named_trials.hpp"

#include <stdexcept>
#include <string>

#include "dynchan/planners/registry.hpp"
#include "dynchan/trials/oracle.hpp"

namespace dynchan::sim {

std::vector<std::string_view> planner_and_oracle_names() {
  std::vector<std::string_view> names = planners::planner_names();
  names.push_back(kOracleName);
  return names;
}

std::vector<NamedParam> named_planner_params(std::string_view planner, std::span<const NamedParam> overrides) {
  if (planner == kOracleName) return oracle_params(oracle_config(overrides));
  if (const planners::PlannerEntry* entry = planners::find_planner(planner)) return entry->make(overrides)->params();
  std::string known;
  for (std::string_view n : planner_and_oracle_names()) known += (known.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("unknown planner '" + std::string(planner) + "' (known: " + known + ")");
}

std::vector<TrialResult> run_named_trials(std::string_view planner, std::span<const NamedParam> overrides,
                                          const std::vector<TrialSpec>& specs, const CrowdFactory& crowds,
                                          const SimConfig& config, int jobs, const std::function<void(int, int)>& progress,
                                          const TrialObserverFactory& observers) {
  if (planner != kOracleName) {
    const std::string name(planner);
    const std::vector<NamedParam> params(overrides.begin(), overrides.end());
    return run_trials(specs, crowds, [&] { return planners::make_planner(name, params); }, config, jobs, progress, observers);
  }
  validate(config);
  const OracleConfig oracle = oracle_config(overrides);
  const TrialRunner run = [&](const CrowdSource& crowd, const TrialSpec& spec, std::size_t) {
    return oracle_trial(crowd, spec, config, oracle);
  };
  return run_trials_in_parallel(specs, crowds, run, jobs, progress);
}

}  // namespace dynchan::sim
