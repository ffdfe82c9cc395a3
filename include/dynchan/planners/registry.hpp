// SPDX-License-Identifier: MIT
// Every planner by name: the registry the CLI, the benchmark and the Python module create planners from.
#pragma once

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/planners/planner.hpp"

namespace dynchan::sim {

/// Names accepted by make_planner().
std::vector<std::string_view> planner_names();

/// A fresh planner by name, with its default config overridden by `overrides` (name, value).
/// Throws std::invalid_argument for an unknown planner or parameter, or a value out of range.
std::unique_ptr<Planner> make_planner(std::string_view name, std::span<const NamedParam> overrides = {});

}  // namespace dynchan::sim
