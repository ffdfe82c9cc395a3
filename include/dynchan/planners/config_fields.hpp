// SPDX-License-Identifier: MIT
// Config fields by name: every baseline config lists its fields once, with unit and range; the
// registry reads overrides through the list, params() reports it and validate() checks it.
#pragma once

#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dynchan/config.hpp"
#include "dynchan/planners/planner.hpp"

namespace dynchan::sim {

/// One numeric field of a config struct `Config`.
template <class Config>
struct ConfigField {
  std::string_view name;                                  ///< Name on the command line and in reports.
  std::variant<double Config::*, int Config::*> member;   ///< The field; int fields take whole numbers.
  std::string_view unit;                                  ///< Unit, e.g. "m", "s", "1".
  double min;                                             ///< Smallest valid value.
  bool min_exclusive;                                     ///< The value must be strictly greater than min.
  double max;                                             ///< Largest valid value (may be +infinity).
  std::string_view doc;                                   ///< One line of documentation.
};

/// Value of one field as a double.
template <class Config>
double field_value(const Config& config, const ConfigField<Config>& f) {
  return std::visit([&](auto member) { return static_cast<double>(config.*member); }, f.member);
}

/// Every field of `config` by name, in declaration order.
template <class Config>
std::vector<NamedParam> config_params(const Config& config) {
  std::vector<NamedParam> out;
  for (const auto& f : Config::fields()) out.emplace_back(std::string(f.name), field_value(config, f));
  return out;
}

/// What is wrong with `value` for field `f` (range_problem(): its range, whole numbers for an int
/// field); empty when it is valid.
template <class Config>
std::string field_problem(const ConfigField<Config>& f, double value) {
  const bool integer = std::holds_alternative<int Config::*>(f.member);
  return range_problem(value, f.min, f.min_exclusive, f.max, integer, std::isinf(f.max), f.unit);
}

/// Throws std::invalid_argument naming the first field of `config` out of its range, e.g.
/// "GvoConfig.samples: expected a whole number in [1, 10000], got 0".
template <class Config>
void validate_fields(const Config& config, std::string_view config_name) {
  for (const auto& f : Config::fields()) {
    if (const std::string problem = field_problem(f, field_value(config, f)); !problem.empty())
      throw std::invalid_argument(std::string(config_name) + "." + std::string(f.name) + ": " + problem);
  }
}

/// Sets the field called `name` to `value`; false when there is no such field. Throws
/// std::invalid_argument naming the parameter when the value is out of the field's range (or not a
/// whole number for an int field): "parameter samples: expected a whole number in [1, 10000], got 2.5".
template <class Config>
bool set_config_param(Config& config, std::string_view name, double value) {
  for (const auto& f : Config::fields()) {
    if (f.name != name) continue;
    if (const std::string problem = field_problem(f, value); !problem.empty())
      throw std::invalid_argument("parameter " + std::string(name) + ": " + problem);
    if (const auto* dm = std::get_if<double Config::*>(&f.member)) {
      config.*(*dm) = value;
    } else {
      config.*(std::get<int Config::*>(f.member)) = static_cast<int>(value);
    }
    return true;
  }
  return false;
}

}  // namespace dynchan::sim
