// SPDX-License-Identifier: MIT
#include "dynchan/config.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dynchan {

std::span<const ParamInfo> planner_params() {
  static constexpr double inf = HUGE_VAL;
  static const std::array<ParamInfo, 14> params{{
      {"r_obs", &PlannerConfig::r_obs, "m", 0.0, true, 1e6, "pedestrian radius expanded by the robot radius"},
      {"s_safe", &PlannerConfig::s_safe, "m", 0.0, false, 1e6, "minimum safe distance to pedestrians"},
      {"v_max", &PlannerConfig::v_max, "m/s", 1e-3, false, 1e3, "robot speed limit"},
      {"a_max", &PlannerConfig::a_max, "m/s^2", 1e-3, false, 1e3, "robot acceleration"},
      {"turn_speed_floor", &PlannerConfig::turn_speed_floor, "1", 1e-3, false, 1.0,
       "lowest fraction of v_max kept through a sharp corner"},
      {"horizon_s", &PlannerConfig::horizon_s, "s", 0.0, false, inf,
       "ETAs beyond this release the gate feasibility check"},
      {"k_threat_s", &PlannerConfig::k_threat_s, "s", 0.0, false, 1e3,
       "clearance gain for pedestrians moving into the channel"},
      {"k_enlarge_s", &PlannerConfig::k_enlarge_s, "s", 0.0, false, 1e3,
       "clearance reduction for pedestrians moving away from the channel"},
      {"frame_margin_m", &PlannerConfig::frame_margin_m, "m", 0.0, true, 1e6,
       "margin of the frame of static anchors around start, goal and crowd"},
      {"max_expansions", &PlannerConfig::max_expansions, "1", 0.0, false, 1e12,
       "A* expansion limit, 0 for none"},
      {"state_expansions", &PlannerConfig::state_expansions, "1", 1.0, false, 16.0,
       "times the search may expand one state (face and entry edge)"},
      {"channel_candidates", &PlannerConfig::channel_candidates, "1", 1.0, false, 16.0,
       "channels timed through the funnel; the fastest path is kept"},
      {"candidate_slack", &PlannerConfig::candidate_slack, "1", 0.0, false, 10.0,
       "a candidate channel's search ETA is within 1 + this of the best's"},
      {"sample_step_m", &PlannerConfig::sample_step_m, "m", 1e-3, false, 1e3,
       "spacing of the time-stamped polyline"},
  }};
  return params;
}

void validate(const PlannerConfig& config) {
  for (const ParamInfo& p : planner_params()) {
    const double v = config.*(p.member);
    const bool too_low = p.min_exclusive ? !(v > p.min) : !(v >= p.min);
    if (std::isnan(v) || too_low || v > p.max || (std::isinf(v) && !std::isinf(p.max))) {
      throw std::invalid_argument("parameter " + std::string(p.name) + " = " + std::to_string(v) +
                                  " is out of range (" + (p.min_exclusive ? "> " : ">= ") +
                                  std::to_string(p.min) + ", <= " + std::to_string(p.max) + ")");
    }
  }
  if (config.max_expansions != std::floor(config.max_expansions)) {
    throw std::invalid_argument("parameter max_expansions must be a whole number");
  }
}

}  // namespace dynchan
