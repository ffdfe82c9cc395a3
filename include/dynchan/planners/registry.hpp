// SPDX-License-Identifier: MIT
// Every planner by name: the registry the CLI, the benchmark and the Python module create planners from.
#pragma once

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planners/planner.hpp"

namespace dynchan::planners {

/// One registered planner.
struct PlannerEntry {
  std::string_view name;  ///< The name on the command line and in results, e.g. "dc".
  /// A fresh planner with its defaults overridden by name; throws std::invalid_argument for an
  /// unknown parameter (listing the planner's) or a value out of range.
  std::unique_ptr<Planner> (*make)(std::span<const NamedParam> overrides);
  /// The planner's parameter table: every field it reads by name, with unit, range and default, in
  /// the order its params() reports them (which may add derived values such as d_thresh).
  std::vector<FieldInfo> (*fields)();
};

/// Every planner, in the order the CLI and the benchmark list them.
std::span<const PlannerEntry> planner_registry();

/// The registry's entry called `name`, or nullptr.
const PlannerEntry* find_planner(std::string_view name);

/// The registry's names, in its order.
std::vector<std::string_view> planner_names();

/// A fresh planner by name (the registry entry's make), with its default config overridden by `overrides` (name, value).
/// Throws std::invalid_argument for an unknown planner or parameter, or a value out of range.
std::unique_ptr<Planner> make_planner(std::string_view name, std::span<const NamedParam> overrides = {});

}  // namespace dynchan::planners
