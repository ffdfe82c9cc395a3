// SPDX-License-Identifier: MIT
// The Dynamic Channel planner that keeps its distance from where people will be ("dc"). The
// paper's pipeline (dc-paper: triangulation, gates, Timed A*, funnel) gives the route each cycle,
// its narrow gates keeping a standing pedestrian's room, started the way the car drives onto it
// (along its heading, no tighter than its turning radius) and ending the way the car can reach the
// goal; dc then times the route against every sensed pedestrian's prediction up to a horizon, with a
// clearance that grows with the look-ahead (the speed planner: slow down, wait or speed up so that a
// walker crossing the route passes first), times the other candidate channels too when that one is
// delayed or unsafe and follows the first to arrive safely, and, when no timing is safe, chooses an
// evasive manoeuvre of the car (forward arcs and braking: the car has no reverse). Pure pursuit of the
// route steers; the planned profile gives the speed. Every addition can be switched off by a
// parameter, and with all of them off dc decides as dc-paper (the ablation of docs/ablation.md).
#pragma once

#include <optional>
#include <string>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/evasion.hpp"
#include "dynchan/planners/motion_search.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/sim/pure_pursuit.hpp"
#include "dynchan/search/speed_plan.hpp"

namespace dynchan::planners {

/// A drivable start turns at this fraction of the car's full-lock curvature, leaving pure pursuit
/// room to correct while the steering ramps.
inline constexpr double kDrivableTurnFraction = 0.8;

/// Below this speed a pedestrian stands (m/s): the constant-velocity prediction of one slower than
/// this hardly errs (on the five shared sets its error after 2 s has a median of 0 m and a 90th
/// percentile of 0.17 m, against 0.30 m and 0.79 m above 0.6 m/s; docs/design.md section 11 gives
/// the command).
inline constexpr double kStandingSpeedMps = 0.1;

/// The parameters dc adds to the paper's pipeline (PlannerConfig).
struct SafeChannelConfig {
  /// Without speed planning: check the route at its own timing against the predictions, and treat a
  /// route that comes too close as no safe continuation (1); or trust the route (0). [Limit: 0 or 1]
  int predict_check = 1;
  /// Time the route against the predictions with the speed planner (1), or keep the route's own
  /// timing (0); a route with no conflict-free timing is no safe continuation. [Limit: 0 or 1]
  int speed_planning = 1;
  /// Without a safe continuation: an evasive manoeuvre (1), or brake and hold as dc-paper does
  /// without a path (0). [Limit: 0 or 1]
  int evasion = 1;
  /// Keep the previous cycle's route (the side of each pedestrian) unless the new one arrives
  /// hysteresis_s earlier or the previous one is no longer safe (1), or always take the new (0).
  /// Off by default: on the five shared data sets it lowered success (docs/ablation.md). [Limit: 0 or 1]
  int hysteresis = 0;
  /// Plan the route among the pedestrians within route_range_m() of the robot (1), or among every
  /// sensed one (0). Where a pedestrian farther than the robot drives in the route's horizon will be
  /// when the robot gets there is not known, and a circle at its present position only lengthens the
  /// route; the speed planner and the evasion still see every sensed pedestrian. [Limit: 0 or 1]
  int route_range = 1;
  /// The time-consistent channel: the route's circles are placed where each pedestrian will be
  /// when the robot passes it, along the timing it planned to drive the cycle before (the speed
  /// planner's; PlannerConfig::passing_rounds is then at least 1), or at the present positions (0).
  /// [Limit: 0 or 1]
  /// Off by default: on the five shared data sets and the synthetic crowd it lowered success
  /// (docs/ablation.md).
  int time_consistent = 0;
  /// A drivable start: the route begins with the car's own way onto it, along its heading and no
  /// tighter than its turning radius (drivable_start(), at kDrivableTurnFraction of full lock), and
  /// a route that ends close by is the car's way to the goal (no tighter than full lock, two arcs
  /// for a goal inside a turning circle); that is what is timed, checked and pursued (1); or the
  /// route as planned, which can start sideways or behind the car (0). [Limit: 0 or 1]
  int drivable_start = 1;
  /// Route choice by the speed planner: when the route the funnel chose cannot be driven at its own
  /// pace (the speed planner delays it or finds no safe timing), the other candidate channels'
  /// paths (PlannerConfig::alternatives) are timed against the predictions too, and the one that
  /// reaches the goal first safely is followed (1); or only the funnel's choice is timed (0).
  /// [Limit: 0 or 1]
  int route_choice = 1;
  /// Narrow gates between a standing and a walking pedestrian: the route keeps the standing one's
  /// circle and takes the room the gate lacks now from the walker's, who will have moved on when the
  /// robot passes (PlannerConfig::standing_speed_mps at kStandingSpeedMps, unless that is set) (1);
  /// or both circles shrink in proportion, as the paper's funnel does (0). Without it a route can
  /// squeeze past a standing pedestrian closer than the speed planner's clearance, and the robot
  /// waits in front of a gap that never opens. [Limit: 0 or 1]
  int standing_gates = 1;
  /// Arcs at the planned speed: pure pursuit slows the car for its heading error to the route
  /// (PurePursuitConfig::slow_for_goal_angle false), so that a drivable arc is driven at the speed
  /// the speed planner timed (1); or for the angle to its goal point, as the trials' tracker does,
  /// which slows every tight arc (a full-lock circle to about 0.94 m/s), below the timing the
  /// predictions were checked at (0). [Limit: 0 or 1]
  int arc_speed = 0;
  /// The motion search: every cycle the route is planned, search the car's own motions in space
  /// and time along it (MotionSearch: sequences of held commands stepped with the car model and
  /// checked against the predictions) and drive the first command of the best conflict-free
  /// sequence; the route is timed, pursued or evaded on only when the search finds none (1). Or
  /// pursue the route as the speed planner times it (0). [Limit: 0 or 1]
  int motion_search = 1;
  /// The motion search's centre-to-centre distance from where a pedestrian is now (m), growing by
  /// clearance_growth_mps per second of look-ahead: it checks the car's own motion, with no tracking
  /// error, so it keeps less than the route's timing does (clearance_m). [Limit: >= 0, <= 100]
  double motion_clearance_m = 1.2;
  /// Control cycles between two full motion searches; in between, the last one's sequence is
  /// followed while it stays conflict-free. [Limit: 1..100]
  int motion_period = 2;
  /// Sequences the motion search keeps after each hold (MotionSearchConfig::beam_width). [Limit: 1..1000]
  int motion_beam_width = 6;
  /// How long the motion search holds each command (s); a whole number of safety_dt_s (validate()
  /// checks). [Limit: > 0, <= 10]
  double motion_hold_s = 1.0;
  /// Forward speeds the motion search samples besides braking (MotionSearchConfig::speed_levels).
  /// [Limit: 1..20]
  int motion_speed_levels = 2;
  /// Control cycles between two plans of the route; in between, the previous route is followed
  /// while it stays safe (its speed planned afresh every cycle). 1 (every cycle) by default: a
  /// longer period lowered success (docs/ablation.md). [Limit: 1..100]
  int route_period = 1;
  /// Evasion without a free manoeuvre: the least likely to collide (0), or stand whenever standing
  /// is no sooner to collide (1, passive safety); EvasionConfig::passive_safety. [Limit: 0 or 1]
  int passive_safety = 0;
  /// Evasion without a free constant manoeuvre: also try switching to another command at this
  /// time (s); 0: never; EvasionConfig::switch_s. [Limit: >= 0, <= 60]
  double switch_s = 1.0;
  /// Look-ahead of the check, the speed planner and the evasion (s). [Limit: > 0, <= 60]
  double horizon_s = 4.0;
  /// Time step of the predictions and the check (s). [Limit: > 0, <= 1]
  double dt_s = 0.1;
  /// Centre-to-centre distance kept from where a pedestrian is now (m); the trial's collision distance is 1 m. [Limit: >= 0, <= 100]
  double clearance_m = 1.3;
  /// Clearance added per second of look-ahead, as the prediction's error grows (m/s). [Limit: >= 0, <= 10]
  double clearance_growth_mps = 0.1;
  /// A new route replaces the previous one only when it arrives this much earlier (s). [Limit: >= 0, <= 60]
  double hysteresis_s = 1.0;

  static std::span<const ConfigField<SafeChannelConfig>> fields();
  [[nodiscard]] GrowingClearance clearance() const { return {clearance_m, clearance_growth_mps}; }
};

/// Throws std::invalid_argument naming the first field out of range.
void validate(const SafeChannelConfig& config);

/// The Dynamic Channel planner with the safety additions ("dc").
class SafeChannelPlanner final : public Planner {
 public:
  SafeChannelPlanner(PlannerConfig route, SafeChannelConfig safety);
  [[nodiscard]] std::string_view name() const override { return "dc"; }
  /// The route's parameters as given and dc's own (what the route runs may differ where an addition
  /// needs it: time_consistent runs at least one passing round, route_choice reports alternatives,
  /// standing_gates sets standing_speed_mps).
  [[nodiscard]] std::vector<NamedParam> params() const override;
  void reset(std::uint64_t seed) override;
  Decision decide(const Observation& observation) override;
  /// The route planner (the paper's pipeline), with its last scene and result (for replays).
  [[nodiscard]] const DynamicChannelPlanner& route() const { return route_; }
  [[nodiscard]] const SafeChannelConfig& safety() const { return safety_; }
  /// How far from the robot a pedestrian still shapes the route (m): as far as the route's speed
  /// limit drives in its horizon, PlannerConfig::v_max * PlannerConfig::horizon_s (9.6 m).
  [[nodiscard]] double route_range_m() const;

 private:
  /// A route the car could follow this cycle, and how it fares against the predictions.
  struct Candidate {
    TimedPath route;                ///< The route with its own timing.
    TimedPath path;                 ///< The route as it will be driven (speed planning's timing).
    DecisionStatus status = DecisionStatus::ok;  ///< Decision::status when it is followed.
    bool safe = false;              ///< Conflict-free to the horizon.
    double arrival_s = 0.0;         ///< When it promises to reach the goal (s).
    double conflict_s = 0.0;        ///< Unsafe: its first predicted conflict (s).
    double command_speed_mps = 0.0; ///< With speed planning: the speed to command next.
  };
  void judge(const Observation& obs, Candidate& c);
  /// route_choice: candidates_[0] replaced by the best of it and the route planner's alternatives
  /// when it is delayed or unsafe.
  void choose_route(const Observation& obs);
  /// `path` replaced by the car's drivable way onto it (drivable_start()), time-stamped.
  void make_drivable(const Observation& obs, TimedPath& path) const;
  /// Time-stamps `path`'s points as the route's speed profile drives them from the robot's state,
  /// with its length and duration.
  void time_along(const Observation& obs, TimedPath& path) const;
  void plan_speed_along(const Observation& obs, Candidate& c);
  void check_own_timing(Candidate& c);
  /// motion_search: the route as the guide of the motion search, evading when it finds nothing.
  Decision decide_by_motion(const Observation& obs);
  /// An evasive manoeuvre (or braking without evasion), preferring pure pursuit of `route` when
  /// there is one; `status` unless evasion is on. The decision's path is left to the caller.
  Decision evade(const Observation& obs, const TimedPath* route, DecisionStatus status);
  /// motion_search: the search's first command into `d`, guided by `route` (the straight line to
  /// the goal when it has fewer than two points); false when no sequence is conflict-free.
  bool search_motion(const Observation& obs, std::span<const Vec2> route, Decision& d);
  [[nodiscard]] int check_rows() const;
  /// The observation the route is planned on: with route_range, only the pedestrians within
  /// route_range_m() of the robot.
  const Observation& route_observation(const Observation& obs);
  [[nodiscard]] bool previous_route(const Observation& obs, TimedPath& out) const;
  /// time_consistent: the route's passing timing, the path driven_ from now on.
  void pass_timing(const Observation& obs);

  PlannerConfig given_;  // the route's parameters as given (params()); route_ runs them as dc needs
  DynamicChannelPlanner route_;
  SafeChannelConfig safety_;
  sim::PurePursuitConfig pursuit_;
  PredictedCrowd predicted_;
  std::vector<Vec2> positions_;
  std::vector<Pedestrian> near_;  // the pedestrians the route is planned among
  Observation route_obs_;
  std::optional<TimedPath> previous_;  // the route followed last cycle
  TimedPath driven_;                   // time_consistent: the path planned to be driven last cycle
  double driven_at_s_ = 0.0;           // the observation time it was planned at
  Evasion evasion_;
  MotionSearch motion_;
  std::vector<std::size_t> motion_previous_;  // the motion search's sequence (command indices)
  double motion_at_s_ = 0.0;                   // the observation time its first hold began
  int motion_age_ = 0;                          // cycles since the last full motion search
  std::vector<std::size_t> shifted_;
  long cycle_ = 0;
  SpeedPlanner speed_;
  SpeedPlan plan_;
  std::vector<Candidate> candidates_;
};

/// dc with the defaults of PlannerConfig (the route) and SafeChannelConfig overridden by name;
/// throws std::invalid_argument for an unknown name (listing every valid one) or a bad value.
std::unique_ptr<Planner> make_safe_channel_planner(std::span<const NamedParam> overrides);

}  // namespace dynchan::planners
