// SPDX-License-Identifier: MIT
// Every planner by name: one table of name, factory and parameters.
#include <algorithm>
#include <array>
#include <cstddef>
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

/// A planner's name as a template argument, so that one factory template serves every entry.
template <std::size_t N>
struct FixedName {
  char text[N];
  constexpr FixedName(const char (&s)[N]) { std::copy_n(s, N, text); }  // NOLINT: implicit by design
  [[nodiscard]] constexpr std::string_view view() const { return {text, N - 1}; }
};

template <FixedName name, class P, class Config>
std::unique_ptr<Planner> make_baseline(std::span<const NamedParam> overrides) {
  return std::make_unique<P>(baseline_config<Config>(name.view(), overrides));
}

template <FixedName name, class P>
std::unique_ptr<Planner> make_route_planner(std::span<const NamedParam> overrides) {
  return std::make_unique<P>(dc_config(name.view(), overrides));
}

template <class Config>
std::vector<NamedParam> defaults() {
  return config_params(Config{});
}

std::vector<NamedParam> route_defaults() { return planner_config_params(PlannerConfig{}); }

std::vector<NamedParam> dc_defaults() {
  std::vector<NamedParam> out = route_defaults();
  for (const NamedParam& p : config_params(SafeChannelConfig{})) out.push_back(p);
  return out;
}

const std::array<PlannerEntry, 7> kPlanners{{
    {"dc", make_safe_channel_planner, dc_defaults},
    {"dc-paper", make_route_planner<"dc-paper", DynamicChannelPlanner>, route_defaults},
    {"dc-static", make_route_planner<"dc-static", StaticChannelPlanner>, route_defaults},
    {"gvo", make_baseline<"gvo", GvoPlanner, GvoConfig>, defaults<GvoConfig>},
    {"wait-and-go", make_baseline<"wait-and-go", WaitAndGoPlanner, WaitAndGoConfig>, defaults<WaitAndGoConfig>},
    {"orca", make_baseline<"orca", OrcaPlanner, OrcaConfig>, defaults<OrcaConfig>},
    {"social-force", make_baseline<"social-force", SocialForcePlanner, SocialForceConfig>, defaults<SocialForceConfig>},
}};

}  // namespace

std::span<const PlannerEntry> planner_registry() { return kPlanners; }

const PlannerEntry* find_planner(std::string_view name) {
  for (const PlannerEntry& e : kPlanners)
    if (e.name == name) return &e;
  return nullptr;
}

std::vector<std::string_view> planner_names() {
  std::vector<std::string_view> out;
  for (const PlannerEntry& e : kPlanners) out.push_back(e.name);
  return out;
}

std::unique_ptr<Planner> make_planner(std::string_view name, std::span<const NamedParam> overrides) {
  if (const PlannerEntry* entry = find_planner(name)) return entry->make(overrides);
  std::string known;
  for (const PlannerEntry& e : kPlanners) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw std::invalid_argument("unknown planner '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace dynchan::sim
