// SPDX-License-Identifier: MIT
// The range check of every config field (config_fields.hpp).
#include "dynchan/config/config_fields.hpp"

#include <cmath>
#include <string>
#include <string_view>

#include "dynchan/text.hpp"

namespace dynchan {

std::string range_problem(double value, double min, bool min_exclusive, double max, bool integer, bool infinity_allowed,
                          std::string_view unit) {
  const bool infinite_ok = infinity_allowed && std::isinf(value) && value > 0;
  const bool in_range = (min_exclusive ? value > min : value >= min) && value <= max;
  const bool whole = !integer || value == std::floor(value);
  if (infinite_ok || (in_range && whole)) return {};
  std::string text = std::string("expected ") + (integer ? "a whole number" : "a number") + " in " +
                     (min_exclusive ? "(" : "[") + format_number(min) + ", " + format_number(max) + "]";
  if (infinity_allowed) text += " or inf";
  if (!unit.empty() && unit != "1") text += " (" + std::string(unit) + ")";
  return text + ", got " + format_number(value);
}

}  // namespace dynchan
