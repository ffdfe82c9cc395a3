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

namespace dynchan::planners {
PlannerConfig dc_config(std::string_view planner, std::span<const NamedParam> overrides) {
  for (const NamedParam& p : overrides) {
    if (p.first == "d_thresh") {
      throw std::invalid_argument("planner " + std::string(planner) +
                                  ": d_thresh is derived (2 (r_obs + s_safe)); set r_obs and s_safe instead");
    }
  }
  return config_with<PlannerConfig>(planner, overrides);
}

namespace {

/// A planner's name as a template argument, so that one factory template serves every entry.
template <std::size_t N>
struct FixedName {
  char text[N];
  constexpr FixedName(const char (&s)[N]) { std::copy_n(s, N, text); }  // NOLINT: implicit by design
  [[nodiscard]] constexpr std::string_view view() const { return {text, N - 1}; }
};

template <FixedName name, class P, class Config>
std::unique_ptr<Planner> make_baseline(std::span<const NamedParam> overrides) {
  return std::make_unique<P>(config_with<Config>(name.view(), overrides));
}

template <FixedName name, class P>
std::unique_ptr<Planner> make_route_planner(std::span<const NamedParam> overrides) {
  return std::make_unique<P>(dc_config(name.view(), overrides));
}

std::vector<FieldInfo> dc_fields() {
  std::vector<FieldInfo> out = field_infos<PlannerConfig>();
  for (const FieldInfo& f : field_infos<SafeChannelConfig>()) out.push_back(f);
  return out;
}

const std::array<PlannerEntry, 7> kPlanners{{
    {"dc", make_safe_channel_planner, dc_fields},
    {"dc-paper", make_route_planner<"dc-paper", DynamicChannelPlanner>, field_infos<PlannerConfig>},
    {"dc-static", make_route_planner<"dc-static", StaticChannelPlanner>, field_infos<PlannerConfig>},
    {"gvo", make_baseline<"gvo", GvoPlanner, GvoConfig>, field_infos<GvoConfig>},
    {"wait-and-go", make_baseline<"wait-and-go", WaitAndGoPlanner, WaitAndGoConfig>, field_infos<WaitAndGoConfig>},
    {"orca", make_baseline<"orca", OrcaPlanner, OrcaConfig>, field_infos<OrcaConfig>},
    {"social-force", make_baseline<"social-force", SocialForcePlanner, SocialForceConfig>, field_infos<SocialForceConfig>},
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

}  // namespace dynchan::planners
