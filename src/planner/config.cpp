// SPDX-License-Identifier: MIT
#include "dynchan/planner/config.hpp"


#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dynchan {

std::span<const ConfigField<PlannerConfig>> PlannerConfig::fields() {
  using C = PlannerConfig;
  static const std::array<ConfigField<C>, 18> fields{{
      {"r_obs", &C::r_obs, "m", 0.0, true, 1e6, "pedestrian radius expanded by the robot radius"},
      {"s_safe", &C::s_safe, "m", 0.0, false, 1e6, "minimum safe distance to pedestrians"},
      {"v_max", &C::v_max, "m/s", 1e-3, false, 1e3, "robot speed limit"},
      {"a_max", &C::a_max, "m/s^2", 1e-3, false, 1e3, "robot acceleration"},
      {"turn_speed_floor", &C::turn_speed_floor, "1", 1e-3, false, 1.0,
       "lowest fraction of v_max kept through a sharp corner"},
      {"horizon_s", &C::horizon_s, "s", 0.0, false, 1e6, "ETAs beyond this release the gate feasibility check (+inf: never)",
       Infinity::allowed},
      {"k_threat_s", &C::k_threat_s, "s", 0.0, false, 1e3, "clearance gain for pedestrians moving into the channel"},
      {"k_enlarge_s", &C::k_enlarge_s, "s", 0.0, false, 1e3,
       "clearance reduction for pedestrians moving away from the channel"},
      {"frame_margin_m", &C::frame_margin_m, "m", 0.0, true, 1e6,
       "margin of the frame of static anchors around start, goal and crowd"},
      {"max_expansions", &C::max_expansions, "1", 0.0, false, 1e12, "A* expansion limit, 0 for none"},
      {"state_expansions", &C::state_expansions, "1", 1.0, false, 16.0,
       "times the search may expand one state (face and entry edge)"},
      {"channel_candidates", &C::channel_candidates, "1", 1.0, false, 16.0,
       "channels timed through the funnel; the fastest path is kept"},
      {"candidate_slack", &C::candidate_slack, "1", 0.0, false, 10.0,
       "a candidate channel's search ETA is within 1 + this of the best's"},
      {"passing_rounds", &C::passing_rounds, "1", 0.0, false, 10.0,
       "rounds placing the channel's circles where pedestrians are when the path passes (0: now)"},
      {"exit_circles", &C::exit_circles, "1", 0.0, false, 1.0,
       "a robot inside a channel circle leaves it (1), or the circle shrinks to it (0)"},
      {"alternatives", &C::alternatives, "1", 0.0, false, 1.0,
       "also report the other candidate channels' paths (PlanResult::alternatives)"},
      {"standing_speed_mps", &C::standing_speed_mps, "m/s", 0.0, false, 10.0,
       "a narrow gate's standing end (slower than this) keeps its circle and the walker's gives way (0: in proportion)"},
      {"sample_step_m", &C::sample_step_m, "m", 1e-3, false, 1e3, "spacing of the time-stamped polyline"},
  }};
  return fields;
}

void validate(const PlannerConfig& config) { validate_fields(config, ""); }

}  // namespace dynchan
