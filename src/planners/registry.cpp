// SPDX-License-Identifier: MIT
// Every planner by name: make_planner() and planner_names().
#include <stdexcept>
#include <string>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/dc_static.hpp"
#include "dynchan/planners/gvo.hpp"
#include "dynchan/planners/orca.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/planners/safe_channel_planner.hpp"
#include "dynchan/planners/social_force.hpp"
#include "dynchan/planners/wait_and_go.hpp"

namespace dynchan::sim {
PlannerConfig dc_config(std::string_view planner, std::span<const NamedParam> overrides) {
  PlannerConfig config;
  for (const auto& [key, value] : overrides) {
    if (key == "d_thresh") {
      throw std::invalid_argument("planner " + std::string(planner) +
                                  ": d_thresh is derived (2 (r_obs + s_safe)); set r_obs and s_safe instead");
    }
    const ParamInfo* info = nullptr;
    std::string known;
    for (const ParamInfo& p : planner_params()) {
      if (p.name == key) info = &p;
      known += (known.empty() ? "" : ", ") + std::string(p.name);
    }
    if (info == nullptr) {
      throw std::invalid_argument("planner " + std::string(planner) + " has no parameter '" + key + "' (known: " + known +
                                  ")");
    }
    if (const std::string problem = param_problem(*info, value); !problem.empty())
      throw std::invalid_argument("planner " + std::string(planner) + ": parameter " + key + ": " + problem);
    config.*(info->member) = value;
  }
  return config;
}

namespace {

template <class Config>
Config baseline_config(std::string_view planner, std::span<const NamedParam> overrides) {
  Config config;
  for (const auto& [key, value] : overrides) {
    if (!set_config_param(config, key, value)) {
      std::string known;
      for (const auto& f : Config::fields()) known += (known.empty() ? "" : ", ") + std::string(f.name);
      throw std::invalid_argument("planner " + std::string(planner) + " has no parameter '" + key +
                                  "' (known: " + known + ")");
    }
  }
  return config;
}

}  // namespace

std::vector<std::string_view> planner_names() { return {"dc", "dc-paper", "dc-static", "gvo", "wait-and-go", "orca", "social-force"}; }

std::unique_ptr<Planner> make_planner(std::string_view name, std::span<const NamedParam> overrides) {
  if (name == "dc") return make_safe_channel_planner(overrides);
  if (name == "dc-paper") return std::make_unique<DynamicChannelPlanner>(dc_config(name, overrides));
  if (name == "dc-static") return std::make_unique<StaticChannelPlanner>(dc_config(name, overrides));
  if (name == "gvo") return std::make_unique<GvoPlanner>(baseline_config<GvoConfig>(name, overrides));
  if (name == "wait-and-go") return std::make_unique<WaitAndGoPlanner>(baseline_config<WaitAndGoConfig>(name, overrides));
  if (name == "orca") return std::make_unique<OrcaPlanner>(baseline_config<OrcaConfig>(name, overrides));
  if (name == "social-force") {
    return std::make_unique<SocialForcePlanner>(baseline_config<SocialForceConfig>(name, overrides));
  }
  std::string known;
  for (auto n : planner_names()) known += (known.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("unknown planner '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace dynchan::sim
