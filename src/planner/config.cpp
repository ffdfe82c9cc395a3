// SPDX-License-Identifier: MIT
#include "dynchan/config.hpp"

#include "dynchan/text.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dynchan {

std::span<const ParamInfo> planner_params() {
  constexpr bool real = false, count = true;  // ParamInfo::integer
  constexpr bool finite = false;              // ParamInfo::infinity_allowed
  static const std::array<ParamInfo, 14> params{{
      {"r_obs", &PlannerConfig::r_obs, "m", 0.0, true, 1e6, real, finite, "pedestrian radius expanded by the robot radius"},
      {"s_safe", &PlannerConfig::s_safe, "m", 0.0, false, 1e6, real, finite, "minimum safe distance to pedestrians"},
      {"v_max", &PlannerConfig::v_max, "m/s", 1e-3, false, 1e3, real, finite, "robot speed limit"},
      {"a_max", &PlannerConfig::a_max, "m/s^2", 1e-3, false, 1e3, real, finite, "robot acceleration"},
      {"turn_speed_floor", &PlannerConfig::turn_speed_floor, "1", 1e-3, false, 1.0, real, finite,
       "lowest fraction of v_max kept through a sharp corner"},
      {"horizon_s", &PlannerConfig::horizon_s, "s", 0.0, false, 1e6, real, true,
       "ETAs beyond this release the gate feasibility check (+inf: never)"},
      {"k_threat_s", &PlannerConfig::k_threat_s, "s", 0.0, false, 1e3, real, finite,
       "clearance gain for pedestrians moving into the channel"},
      {"k_enlarge_s", &PlannerConfig::k_enlarge_s, "s", 0.0, false, 1e3, real, finite,
       "clearance reduction for pedestrians moving away from the channel"},
      {"frame_margin_m", &PlannerConfig::frame_margin_m, "m", 0.0, true, 1e6, real, finite,
       "margin of the frame of static anchors around start, goal and crowd"},
      {"max_expansions", &PlannerConfig::max_expansions, "1", 0.0, false, 1e12, count, finite,
       "A* expansion limit, 0 for none"},
      {"state_expansions", &PlannerConfig::state_expansions, "1", 1.0, false, 16.0, count, finite,
       "times the search may expand one state (face and entry edge)"},
      {"channel_candidates", &PlannerConfig::channel_candidates, "1", 1.0, false, 16.0, count, finite,
       "channels timed through the funnel; the fastest path is kept"},
      {"candidate_slack", &PlannerConfig::candidate_slack, "1", 0.0, false, 10.0, real, finite,
       "a candidate channel's search ETA is within 1 + this of the best's"},
      {"sample_step_m", &PlannerConfig::sample_step_m, "m", 1e-3, false, 1e3, real, finite,
       "spacing of the time-stamped polyline"},
  }};
  return params;
}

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

std::string param_problem(const ParamInfo& p, double value) {
  return range_problem(value, p.min, p.min_exclusive, p.max, p.integer, p.infinity_allowed, p.unit);
}

void validate(const PlannerConfig& config) {
  for (const ParamInfo& p : planner_params()) {
    if (const std::string problem = param_problem(p, config.*(p.member)); !problem.empty())
      throw std::invalid_argument("parameter " + std::string(p.name) + ": " + problem);
  }
}

}  // namespace dynchan
