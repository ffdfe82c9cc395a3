// SPDX-License-Identifier: MIT
// Every parameter of the Dynamic Channel planner, with its unit and default.
#pragma once

#include <cstdint>
#include <span>

#include "dynchan/config/config_fields.hpp"

namespace dynchan {

/// The time-consistent channel (PlannerConfig::passing_rounds) stops once no passing time moved by
/// more than this between two rounds (s): a pedestrian walks under 0.1 m in it.
inline constexpr double kPassingTimeToleranceS = 0.05;

/// Parameters of the Dynamic Channel planner. Defaults follow the paper's experiments where it
/// gives a value, and physical reasoning otherwise; none is tuned to a dataset.
struct PlannerConfig {
  /// Pedestrian radius expanded by the robot radius (m): the paper's r_obs. The evaluation counts a
  /// collision when centres come within 1 m, so 1 m is the combined radius. [Limit: 0 < x <= 1e6]
  double r_obs = 1.0;
  /// Minimum safe distance between robot and pedestrians (m): the paper's S_safe, which it does not
  /// give. 0.5 m makes the clearance circle r_obs + S_safe = 1.5 m at least the car's minimum turning
  /// radius (wheelbase / tan(max steering) = 1 / tan(0.6) = 1.46 m), so that the arcs the funnel puts
  /// around pedestrians can be driven. [Limit: 0 <= x <= 1e6]
  double s_safe = 0.5;
  /// Robot speed limit used for ETAs and timing (m/s). [Limit: 0.001 <= x <= 1e3: slower makes times overflow]
  double v_max = 1.2;
  /// Robot acceleration used for ETAs and timing (m/s^2). [Limit: 0.001 <= x <= 1e3]
  double a_max = 1.0;
  /// Slowdown for turning: the robot passes a corner of turning angle phi at no more than
  /// v_max * max(turn_speed_floor, cos(phi / 2)) (dimensionless). [Limit: 0.001 <= x <= 1]
  double turn_speed_floor = 0.25;
  /// Beyond this ETA the gate feasibility check is released, as in the paper: the ETA no longer has
  /// to fall in the gate's feasible set, but a gate that is never wide enough stays closed (s).
  /// [Limit: 0 <= x <= 1e6, or +inf: never released]
  double horizon_s = 8.0;
  /// Clearance gain k: a channel vertex's circle has radius r_base + k * |v'|, where v' is the
  /// pedestrian's velocity projected on its gate, towards the channel (s). [Limit: 0 <= x <= 1e3]
  double k_threat_s = 0.4;
  /// Same gain for pedestrians moving away from the channel ("enlarging"): the circle shrinks
  /// to r_base - k_enlarge * |v'|, never below r_obs (s). [Limit: 0 <= x <= 1e3]
  double k_enlarge_s = 0.2;
  /// Margin of the rectangular frame of static anchors put around start, goal and crowd so that
  /// the robot can always go around the crowd (m). [Limit: 0 < x <= 1e6]
  double frame_margin_m = 5.0;
  /// Maximum number of A* expansions before giving up; 0 means unlimited (a count).
  /// [Limit: 0 <= x <= 1e12]
  std::int64_t max_expansions = 0;
  /// Times the search may expand one state (a face and the edge it was entered through); a count.
  /// A state's cost depends on the path that reached it (the crossing
  /// point, the direction and the speed), so the first arrival does not always lead on best; 1 is
  /// classic A*. [Limit: 1 <= x <= 16]
  int state_expansions = 3;
  /// Channels the search hands to the funnel; the one whose path arrives first is kept (a count).
  /// The search ranks channels by its crossing points, the funnel by the
  /// path the robot drives, and the two orders can differ. 1: the search's best only. [Limit: 1 <= x <= 16]
  int channel_candidates = 4;
  /// A channel is a candidate only if the search's ETA at the goal through it is at most
  /// (1 + candidate_slack) times the best channel's (dimensionless). [Limit: 0 <= x <= 10]
  double candidate_slack = 0.1;
  /// The time-consistent channel: rounds of placing the circles of the channel's pedestrians where
  /// each will be (constant velocity) when the time-stamped path passes it, from the search's ETAs
  /// in the first round and from the funnel path's own time stamps after, until the passing times
  /// change by less than kPassingTimeToleranceS; capped at horizon_s. 0: the circles sit at the
  /// present positions, as in the paper (a count). [Limit: 0 <= x <= 10]
  int passing_rounds = 0;
  /// No clearance ratchet: when the robot is inside a circle of its channel, the path first leaves
  /// it straight away from the pedestrian and the circle keeps its radius (1); or the circle
  /// shrinks to the robot's distance, as in the paper (0), and the next plan keeps that smaller
  /// clearance. [Limit: 0 or 1]
  int exit_circles = 0;
  /// Report the other candidate channels' paths too (PlanResult::alternatives), for a caller that
  /// judges them by more than the funnel's arrival (dc times each against the predictions) (1); or
  /// only the chosen one (0). Either way the chosen path is the same. [Limit: 0 or 1]
  int alternatives = 0;
  /// A gate narrower now than its two ends' circles, between a standing pedestrian (slower than
  /// standing_speed_mps) and a walking one: the standing one keeps its circle, up to the gate's
  /// width, and the walker's gives way, for the standing one will still be there when the robot
  /// passes and the walker will not (m/s); 0: both shrink in proportion, as the funnel does.
  /// [Limit: >= 0, <= 10]
  double standing_speed_mps = 0.0;
  /// Spacing of the time-stamped polyline sampled along the path (m). [Limit: 0.001 <= x <= 1e3]
  double sample_step_m = 0.25;

  /// Gate width threshold D_thresh = 2 (r_obs + S_safe) (m).
  [[nodiscard]] double d_thresh() const { return 2.0 * (r_obs + s_safe); }
  /// Base clearance radius r_obs + S_safe of a pedestrian's circle (m).
  [[nodiscard]] double r_base() const { return r_obs + s_safe; }

  /// Every field by name, with unit, range and documentation, in declaration order.
  static std::span<const ConfigField<PlannerConfig>> fields();
};

/// Throws std::invalid_argument naming the first parameter out of its range ("parameter
/// channel_candidates: expected a whole number in [1, 16], got 2.9").
void validate(const PlannerConfig& config);

}  // namespace dynchan
