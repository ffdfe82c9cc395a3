// SPDX-License-Identifier: MIT
// The one mechanism by which every config is read, checked and reported by name: each config
// struct lists its fields once (name, unit, range, integer or real, documentation) in a table
// `static std::span<const ConfigField<Config>> fields()`. The command line's --param, the scene
// file's "params", the planners' params() in every result file and the Python module's
// planner_params() all read those tables.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace dynchan {

/// A parameter's name and value: an override, or a value in use as reports list them.
using NamedParam = std::pair<std::string, double>;

/// Whether a field may also be +infinity, beyond its max: no limit at all.
enum class Infinity { refused, allowed };

/// What is wrong with `value` for a number in [min, max] (or (min, max] when min_exclusive), a
/// whole number when `integer`, +inf allowed when `infinity_allowed`: e.g. "expected a whole number
/// in [1, 16], got 2.9" or "expected a number in (0, 1000] (m), got -1" (the unit in brackets
/// unless it is "1" or empty); empty when it is valid.
[[nodiscard]] std::string range_problem(double value, double min, bool min_exclusive, double max, bool integer,
                                        bool infinity_allowed, std::string_view unit);

/// One numeric field of a config struct `Config`. Counts are int or std::int64_t members and take
/// whole numbers only; real fields are double.
template <class Config>
struct ConfigField {
  std::string_view name;  ///< Name on the command line, in scene files and in reports.
  std::variant<double Config::*, int Config::*, std::int64_t Config::*> member;  ///< The field.
  std::string_view unit;  ///< Unit, e.g. "m", "s", "m/s", "1".
  double min;             ///< Smallest valid value.
  bool min_exclusive;     ///< The value must be strictly greater than min.
  double max;             ///< Largest valid value.
  std::string_view doc;   ///< One line of documentation.
  Infinity infinity = Infinity::refused;  ///< +inf is valid too (beyond max).

  /// A count: only whole numbers are valid.
  [[nodiscard]] bool integer() const { return !std::holds_alternative<double Config::*>(member); }
  /// +inf is a valid value.
  [[nodiscard]] bool infinity_allowed() const { return infinity == Infinity::allowed; }
  /// What is wrong with `value` for this field (range_problem()); empty when it is valid.
  [[nodiscard]] std::string problem(double value) const {
    return range_problem(value, min, min_exclusive, max, integer(), infinity_allowed(), unit);
  }
  /// The field's value in `config`, as a double.
  [[nodiscard]] double get(const Config& config) const {
    return std::visit([&](auto m) { return static_cast<double>(config.*m); }, member);
  }
  /// Sets the field of `config` to `value`, which problem() has accepted.
  void set(Config& config, double value) const {
    if (const auto* d = std::get_if<double Config::*>(&member)) {
      config.**d = value;
    } else if (const auto* i = std::get_if<int Config::*>(&member)) {
      config.**i = static_cast<int>(value);
    } else {
      config.*std::get<std::int64_t Config::*>(member) = static_cast<std::int64_t>(value);
    }
  }
};

/// One field described without its struct: for tables of parameters (the planner registry, the
/// Python module's planner_params()).
struct FieldInfo {
  std::string_view name;
  std::string_view unit;
  double min = 0.0;
  bool min_exclusive = false;
  double max = 0.0;
  bool integer = false;           ///< A count: whole numbers only.
  bool infinity_allowed = false;  ///< +inf is valid too.
  std::string_view doc;
  double default_value = 0.0;     ///< The value of a default-constructed config.
};

/// Every field of `Config` described, with its default.
template <class Config>
std::vector<FieldInfo> field_infos() {
  // Static: GCC 12 warns that a local one "may be used uninitialized" when read through std::visit.
  static const Config defaults{};
  std::vector<FieldInfo> out;
  for (const auto& f : Config::fields()) {
    out.push_back({f.name, f.unit, f.min, f.min_exclusive, f.max, f.integer(), f.infinity_allowed(), f.doc,
                   f.get(defaults)});
  }
  return out;
}

/// The field of `Config` called `name`, or nullptr.
template <class Config>
const ConfigField<Config>* find_field(std::string_view name) {
  for (const auto& f : Config::fields())
    if (f.name == name) return &f;
  return nullptr;
}

/// The names of `Config`'s fields, comma-separated, for messages.
template <class Config>
std::string field_names() {
  std::string out;
  for (const auto& f : Config::fields()) out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out;
}

/// Every field of `config` by name, in the table's order.
template <class Config>
std::vector<NamedParam> config_params(const Config& config) {
  std::vector<NamedParam> out;
  for (const auto& f : Config::fields()) out.emplace_back(std::string(f.name), f.get(config));
  return out;
}

/// Throws std::invalid_argument naming the first field of `config` out of its range:
/// "OWNER.NAME: PROBLEM", e.g. "GvoConfig.samples: expected a whole number in [1, 10000], got 0",
/// or "parameter NAME: PROBLEM" when `owner` is empty.
template <class Config>
void validate_fields(const Config& config, std::string_view owner) {
  for (const auto& f : Config::fields()) {
    if (const std::string problem = f.problem(f.get(config)); !problem.empty()) {
      const std::string who = owner.empty() ? "parameter " + std::string(f.name) : std::string(owner) + "." + std::string(f.name);
      throw std::invalid_argument(who + ": " + problem);
    }
  }
}

/// Sets the field called `name` to `value`; false when `Config` has no such field. Throws
/// std::invalid_argument naming the parameter when the value is out of the field's range (or not a
/// whole number for a count): "parameter samples: expected a whole number in [1, 10000], got 2.5".
template <class Config>
bool set_config_param(Config& config, std::string_view name, double value) {
  const ConfigField<Config>* f = find_field<Config>(name);
  if (f == nullptr) return false;
  if (const std::string problem = f->problem(value); !problem.empty())
    throw std::invalid_argument("parameter " + std::string(name) + ": " + problem);
  f->set(config, value);
  return true;
}

/// `Config`'s defaults overridden by name, for the planner called `planner`; throws
/// std::invalid_argument "planner P has no parameter 'K' (known: ...)" for an unknown name and
/// "planner P: parameter K: PROBLEM" for a bad value.
template <class Config>
Config config_with(std::string_view planner, std::span<const NamedParam> overrides) {
  Config config;
  for (const auto& [key, value] : overrides) {
    try {
      if (set_config_param(config, key, value)) continue;
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("planner " + std::string(planner) + ": " + e.what());
    }
    throw std::invalid_argument("planner " + std::string(planner) + " has no parameter '" + key +
                                "' (known: " + field_names<Config>() + ")");
  }
  return config;
}

}  // namespace dynchan
