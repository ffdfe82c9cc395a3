// SPDX-License-Identifier: MIT
// Evasion and passive safety: when no safe continuation of the planned path exists, an evasive
// manoeuvre for the car-like robot, chosen by its predicted clearance and time to collision over
// the next seconds.
//
// The car model (sim::step) has no reverse and cannot turn in place, so every manoeuvre is a
// forward arc at a constant desired speed and steering angle, or braking to rest at a steering
// angle, or one of those switching once to another (EvasionConfig::switch_s); reverse and sideways
// motion are not among them.
#pragma once

#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planners/velocity_tracking.hpp"
#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::planners {

/// Parameters of the evasive manoeuvre. Validated by validate(); the table fields() lists them.
struct EvasionConfig {
  /// Collision when a predicted pedestrian centre is closer than this to the robot (m); the trial's
  /// 1 m. [Limit: > 0, <= 100]
  double collision_distance_m = 1.0;
  /// Safety margin added to collision_distance_m for the present instant (m). [Limit: >= 0, <= 10]
  double margin_m = 0.1;
  /// Growth of the margin per second of look-ahead, as the prediction's error grows (m/s): the
  /// margin at t is margin_m + margin_growth_mps * t, 0.4 m at 2 s by default (the prediction's
  /// error over 2 s has a median of 0.26 m and a 90th percentile of 0.68 m). [Limit: >= 0, <= 10]
  double margin_growth_mps = 0.15;
  /// Look-ahead (s): each manoeuvre is held and checked this long, on the prediction's grid.
  /// [Limit: > 0, <= 60]
  double horizon_s = 3.0;
  /// Steering angles sampled, evenly over [-max_steering, max_steering] (0 alone for 1). [Limit: 1..51]
  int steering_levels = 5;
  /// Forward speeds sampled, evenly over (0, max_speed]; braking to rest (speed 0) is sampled at
  /// every steering angle besides. [Limit: 1..20]
  int speed_levels = 2;
  /// Clearance beyond collision_distance_m + margin a manoeuvre free of collisions is preferred to
  /// keep (m); clearances are measured up to this value and reported capped at it. [Limit: >= 0, <= 10]
  double comfort_clearance_m = 0.3;
  /// A free manoeuvre that never strays further than this from the preferred command's route, at
  /// the same distance travelled, follows that route (m): it is preferred to one that leaves it,
  /// so the robot slows down on its route rather than swerving off it. [Limit: >= 0, <= 100]
  double route_tolerance_m = 0.25;
  /// When no manoeuvre is free: take the one least likely to collide, the largest normalized
  /// clearance (0); or passive safety (1): the latest time to collision, and standing whenever
  /// standing meets its collision within one prediction step of that. 0 by default: the replayed
  /// walkers do not react, and a car standing in a walker's line is walked into (docs/ablation.md).
  /// [Limit: 0 or 1]
  int passive_safety = 0;
  /// When no constant manoeuvre is free, manoeuvres that switch once, at this time, from each
  /// candidate's command to braking or full speed, at full lock either way or straight, are tried
  /// too (s): turn away, then straighten or turn back; or brake, let a walker pass, then go.
  /// 0, or a time not strictly within the horizon: never.
  /// [Limit: >= 0, <= 60]
  double switch_s = 1.0;
  /// Score every candidate over the whole horizon (1), or give up on one as soon as the candidates
  /// scored so far show that it cannot be chosen (0: the same choice, at a fraction of the cost;
  /// see Evasion). 1 is for inspecting every candidate's scores. [Limit: 0 or 1]
  int exhaustive = 0;

  /// The fields by name.
  static std::span<const ConfigField<EvasionConfig>> fields();
};

/// Throws std::invalid_argument naming the first field out of range, e.g.
/// "EvasionConfig.horizon_s = 0.000000 is out of range (0.000000, 60.000000] (s)".
void validate(const EvasionConfig& config);

/// Required distance between robot and predicted pedestrian t seconds ahead (m):
/// collision_distance_m + margin_m + margin_growth_mps * t.
double required_distance_m(const EvasionConfig& config, double ahead_s);

/// The margin at `ahead_s`: required_distance_m(ahead_s) - collision_distance_m, but never below
/// kMinMarginM (the scale of normalized clearances).
double margin_at_m(const EvasionConfig& config, double ahead_s);
/// The floor of margin_at_m (m), so that a zero margin still scales clearances.
inline constexpr double kMinMarginM = 1e-3;

/// Most prediction rows one choice may check: ceil(horizon_s / crowd.dt_s) beyond this is misuse.
inline constexpr int kMaxEvasionRows = 1000;

/// Whether the chosen manoeuvre keeps the required distance over the whole horizon.
enum class EvasionStatus {
  free,         ///< No predicted pedestrian comes within the required distance within the horizon.
  best_effort,  ///< Every manoeuvre comes too close; the least bad one (see Evasion).
};
/// "free" or "best_effort".
std::string_view to_string(EvasionStatus status);

/// One candidate manoeuvre, evaluated against the prediction.
struct Manoeuvre {
  sim::Command command;             ///< Desired speed and steering, applied now (until switch_s).
  sim::Command then;                ///< The command held from switch_s to the horizon.
  /// When `then` takes over (s, a whole number of prediction steps); +infinity: `command` is held
  /// over the whole horizon (and `then` equals it).
  double switch_s = std::numeric_limits<double>::infinity();
  /// First prediction time k * dt (k >= 1) at which some pedestrian is closer than
  /// required_distance_m(k * dt); +infinity when none is within the horizon (s).
  double time_to_collision_s = 0.0;
  /// Smallest predicted distance minus required_distance_m over the rows k >= 1 of the horizon,
  /// capped at comfort_clearance_m (m): < 0 exactly when time_to_collision_s is finite.
  double min_clearance_m = 0.0;
  /// Smallest (distance - collision_distance_m) / margin_at_m(k * dt) over the rows k >= 1 of the
  /// horizon and the pedestrians near it, capped at 1: how far beyond the collision distance the
  /// car stays, in units of the margin the prediction's error calls for at that look-ahead. < 1
  /// exactly when time_to_collision_s is finite; < 0 when the car meets a predicted pedestrian.
  double normalized_clearance = 1.0;
  bool ends_at_rest = false;        ///< The speed is 0 at the end of the horizon.
  /// Given up before the horizon because it could no longer be chosen (EvasionConfig::exhaustive
  /// = 0): its time to collision and clearances cover only the rows checked (the clearances are
  /// upper bounds), and ends_at_rest is false.
  bool pruned = false;
};

/// The chosen manoeuvre and whether it is free.
struct EvasionChoice {
  Manoeuvre manoeuvre;                           ///< Its command, time to collision, clearance, rest.
  EvasionStatus status = EvasionStatus::best_effort;
};

/// Chooses evasive manoeuvres; one instance holds its working memory, so serves one thread.
/// Candidates, in this order: the preferred command (clamped to the limits), then every sampled
/// steering angle with braking to rest and with every sampled speed (one equal to the preferred
/// command is not repeated); when none of those is free and switch_s lies within the horizon,
/// each of them switching at switch_s to the six commands of EvasionConfig::switch_s besides.
/// Each is held from the robot's state for the horizon and simulated with sim::step at the
/// prediction's times k * dt, k = 1..ceil(horizon_s / dt); its positions are tested against every
/// pedestrian the prediction puts near the robot at that time: within the farthest the car can
/// drive by then, plus the required distance and comfort_clearance_m, of the robot's position
/// (the others cannot matter).
///
/// Progress is measured against the preferred command's own rollout, its route: a manoeuvre's
/// route deviation is the largest distance, over the rows, between its position and the route's
/// point at the same distance travelled (the route goes on straight past its end); its deviation
/// is the mean distance, over the rows, between its position and the preferred command's at the
/// same time (m). The choice is lexicographic:
///   1. a free manoeuvre beats any other;
///   2. among free ones, one with min_clearance_m >= comfort_clearance_m beats one without; then
///      one whose route deviation is within route_tolerance_m (slowing down or stopping on the
///      route) beats one leaving the route; then the smaller deviation (progress); then the larger
///      clearance. (Deviation alone would not do: circling at full lock stays nearer, on average,
///      to a straight run at full speed than braking on it does.)
///   3. when none is free, the largest normalized clearance (the one least likely to meet a
///      walker, whose prediction's error grows with the look-ahead as the margin does), then the
///      latest time to collision, then the largest min clearance. With passive_safety = 1 instead:
///      the latest time to collision, then the largest min clearance; but when a manoeuvre that
///      ends at rest has a time to collision within one prediction step of that best one, the best
///      of those ending at rest is taken (motion wins only by meeting a collision more than a step
///      later than every way of stopping);
///   4. remaining ties: the smaller deviation, then the command nearest the preferred one by
///      |v - v_pref| / max_speed + |delta - delta_pref| / (2 max_steering).
/// The first candidate wins exact ties.
///
/// Branch and bound (unless EvasionConfig::exhaustive): each candidate is rolled out and checked
/// row by row, and given up (Manoeuvre::pruned) once the candidates scored over the whole horizon
/// so far show that it cannot be chosen, its scores only getting worse with more rows: it is in
/// collision and a complete one is free; or it is in collision with a smaller normalized clearance
/// than a complete one (passive_safety = 0), or with a collision row earlier than a complete one's
/// and either more than a row earlier or earlier than a complete one ending at rest's
/// (passive_safety = 1); or it comes closer than comfort_clearance_m and a complete free one does
/// not. A switching candidate starts from its trunk's scores at switch_s, so a trunk already out of
/// the running there, or given up before it, gives up its switching candidates unrolled. The
/// preferred command's candidate is always complete (it is the route).
class Evasion {
 public:
  explicit Evasion(EvasionConfig config = {});
  /// The manoeuvre for a robot in `robot`, with `limits`, among pedestrians predicted by `crowd`,
  /// given the planner's `preferred` command. Throws std::invalid_argument (one line naming the
  /// problem) for invalid limits, a state that is not finite or outside the limits, a NaN in
  /// `preferred`, a prediction whose size does not match its steps and count, whose dt_s is not a
  /// finite positive number, that ends before the horizon, needs more than kMaxEvasionRows rows,
  /// or holds a non-finite position among the rows used.
  EvasionChoice choose(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                       const sim::Command& preferred);
  /// Every candidate of the last choice, in candidate order.
  [[nodiscard]] std::span<const Manoeuvre> candidates() const { return candidates_; }
  [[nodiscard]] const EvasionConfig& config() const { return config_; }

 private:
  /// A constant candidate's scores over the rows up to the switch, where its switching candidates
  /// start from; or up to the row where it was given up, before the switch.
  struct Partial {
    double min_clearance_m = 0.0;
    double normalized_clearance = 0.0;
    int collision_row = 0;
    bool reached_switch = false;  // false: given up before the switch
  };
  /// What the candidates scored over the whole horizon so far guarantee of the choice.
  struct Bound {
    bool free = false;          // one is free
    bool comfortable = false;   // one is free and keeps comfort_clearance_m
    double normalized = -std::numeric_limits<double>::infinity();  // the largest normalized clearance
    int latest_row = 0;         // the latest collision row (rows + 1: free)
    int latest_rest_row = -1;   // the latest collision row of one ending at rest (-1: none)
  };

  /// Each row's required distance and the pedestrians near the robot then (near_), checking that
  /// every position of rows 1..rows is finite.
  void gather_crowd(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd, int rows);
  /// Rolls out and scores the candidates from `first` on (score_candidate), in candidate order,
  /// the switching ones best trunk first (the largest normalized clearance at the switch).
  void score(const sim::CarState& robot, const sim::RobotLimits& limits, double dt, int rows, int switch_row,
             std::size_t first);
  /// Rolls candidate c out over rows 1..rows (a switching one continues its trunk's state at
  /// switch_row, with its trunk's scores there), checking each row against the crowd, until the
  /// horizon or until it cannot be chosen; then, if complete, its deviations and the bound.
  void score_candidate(std::size_t c, const sim::CarState& robot, const sim::RobotLimits& limits, double dt, int rows,
                       int switch_row);
  /// Candidate c's position at row k against the pedestrians near the robot then.
  void check_row(std::size_t c, int k, Vec2 p);
  /// Whether candidate c, scored up to some row, can still be chosen over the complete ones.
  [[nodiscard]] bool may_be_chosen(std::size_t c, int rows) const;
  /// The preferred command's route (candidate 0's rollout, complete).
  void set_route(const sim::CarState& robot, int rows, double end_heading_rad);
  /// How far complete candidate c strays from the route, and from its positions.
  void measure_deviations(std::size_t c, int rows);
  /// Adds complete candidate c to the bound.
  void tighten_bound(std::size_t c, int rows);
  /// The lexicographic choice among the candidates not pruned.
  [[nodiscard]] EvasionChoice pick(const sim::Command& preferred, const sim::RobotLimits& limits, int rows) const;

  EvasionConfig config_;
  std::vector<Manoeuvre> candidates_;
  std::vector<std::size_t> trunk_;   // per candidate: the candidate it switches from, or none
  std::vector<sim::CarState> at_switch_;  // per candidate: its state at the switch row
  std::vector<Partial> at_switch_score_;  // per candidate: its scores over the rows up to the switch
  std::vector<int> collision_row_;  // per candidate: first row in collision, or rows + 1
  std::vector<Vec2> positions_;     // candidate-major: candidates x rows, rows 1..rows
  Bound bound_;                     // of the complete candidates so far
  std::vector<std::size_t> order_;  // the order in which score() takes the candidates
  std::vector<double> required_m_;  // per row 1..rows: required_distance_m
  std::vector<double> reach_sq_;    // per row: (required distance + comfort_clearance_m)^2
  std::vector<double> margin_m_;    // per row: margin_at_m
  std::vector<Vec2> near_;          // the pedestrians near the robot, row by row
  std::vector<std::size_t> near_begin_;  // row k's are near_[near_begin_[k - 1], near_begin_[k])
  Vec2 route_end_direction_;            // the preferred command's heading at the horizon
  std::vector<double> deviation_;   // per candidate: mean distance from the preferred command's rollout
  std::vector<double> route_deviation_;  // per candidate: largest distance from its route
  std::vector<Vec2> route_;              // the preferred command's positions, rows 0..rows
  std::vector<double> route_length_;     // distance travelled along route_ at each row
};

/// One-shot Evasion(config).choose(robot, limits, crowd, preferred).
EvasionChoice choose_evasion(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                             const sim::Command& preferred, const EvasionConfig& config = {});

}  // namespace dynchan::planners
