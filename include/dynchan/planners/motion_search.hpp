// SPDX-License-Identifier: MIT
// A search of the car's own motions in space and time: sequences of held commands (forward arcs
// at a speed and steering angle, or braking), each stepped with the car model and checked row by
// row against the predicted pedestrians, the best kept at each step (a beam search), scored by the
// time they promise to reach the goal along a guide route. Where the speed planner can only wait
// on a fixed path for a walker to pass, this finds the swerve behind the walker.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/sim/robot.hpp"
#include "dynchan/timed_path.hpp"

namespace dynchan::planners {

/// Parameters of the motion search. Validated by validate(); the table fields() lists them.
struct MotionSearchConfig {
  /// How long each command of a sequence is held (s); a whole number of prediction rows.
  /// [Limit: > 0, <= 10]
  double hold_s = 0.5;
  /// Look-ahead (s): sequences are this long, rounded up to whole holds. [Limit: > 0, <= 60]
  double horizon_s = 4.0;
  /// Sequences kept after each hold. [Limit: 1..1000]
  int beam_width = 12;
  /// Steering angles sampled, evenly over [-max_steering, max_steering]. [Limit: 1..51]
  int steering_levels = 5;
  /// Forward speeds sampled, evenly over (0, max_speed], besides braking. [Limit: 1..20]
  int speed_levels = 2;
  /// Two sequences whose cars end within the same cell of this size (and heading and speed bins)
  /// are one: only the better is kept, so that the beam spreads (m). [Limit: > 0, <= 100]
  double cell_m = 0.3;
  /// The fields by name, with unit, range and documentation.
  static std::span<const ConfigField<MotionSearchConfig>> fields();
};

/// Throws std::invalid_argument naming the first field out of its range.
void validate(const MotionSearchConfig& config);

/// The prediction rows a hold of hold_s spans on a grid of dt_s: hold_s / dt_s when that is a
/// whole number >= 1 (within 1e-6 of one), nullopt otherwise.
std::optional<int> rows_per_hold(double hold_s, double dt_s);

/// What the search found.
struct MotionPlan {
  /// A sequence free of predicted conflicts to the horizon, or one that reaches the goal free of them.
  bool found = false;
  /// Whether it reaches the goal (within the tolerance) before the horizon.
  bool reaches_goal = false;
  /// The arrival it promises (s): its own, or the horizon's plus the rest of the guide route at
  /// full speed from where it ends.
  double arrival_s = 0.0;
  /// The first command of the sequence: what to send now.
  sim::Command command;
  /// The command of each hold, from now.
  std::vector<sim::Command> commands;
  /// Their indices into the search's grid of commands (to pass back as `previous`).
  std::vector<std::size_t> command_indices;
  /// The car's positions at every prediction row, from now (for replays).
  TimedPath path;
};

/// Length of the shortest forward path of a car at `position` heading `heading_rad` to `target`
/// that turns at radius_m first, either way, then drives straight (m): how far a car with that
/// turning radius has to drive to a point. A target inside one turning circle is reached turning
/// the other way (the shorter two-arc way is not considered, so that it is then an overestimate).
double turn_then_straight_m(Vec2 position, double heading_rad, Vec2 target, double radius_m);

/// The search, with working memory kept from call to call. Not thread-safe: one per thread.
class MotionSearch {
 public:
  /// Throws std::invalid_argument when the config is out of range.
  explicit MotionSearch(MotionSearchConfig config = {});
  ~MotionSearch();
  MotionSearch(MotionSearch&&) noexcept;
  MotionSearch& operator=(MotionSearch&&) noexcept;
  MotionSearch(const MotionSearch&) = delete;
  MotionSearch& operator=(const MotionSearch&) = delete;
  [[nodiscard]] const MotionSearchConfig& config() const { return config_; }
  /// Makes (or finds, made by another search) the table of held commands for these limits and a
  /// prediction step of dt_s: search() does when they change, this does it ahead (once per
  /// process and car; about 215 million instructions for dc's defaults). Throws std::invalid_argument for invalid limits or
  /// a hold that is not a whole number of steps.
  void prepare(const sim::RobotLimits& limits, double dt_s);
  /// Searches from `robot` against `crowd` (rows every crowd.dt_s from now), keeping `clearance`
  /// from every pedestrian at each row, towards `goal` along `guide` (a polyline from near the
  /// robot to the goal; the straight line when empty). Every hold comes from a table of each
  /// command held from a grid of speeds (0.05 m/s, or max_speed_mps / 64 for a car faster than
  /// 3.2 m/s) and steering angles (0.05 rad), stepped with
  /// sim::step and made once per process for these limits and shared: the car's state is rounded to
  /// the grid at the start of each hold. `previous`, when it names a command (MotionPlan::
  /// command_indices) for every hold to the horizon, is a sequence kept in the beam while it is
  /// conflict-free (last cycle's, shifted to now); with `only_previous` it is the only one tried, a
  /// check of it as the search would score it. A sequence conflicts at a row when the car is closer than clearance.at(t) to a
  /// predicted pedestrian; one that comes within goal_tolerance_m of the goal stays there.
  /// Throws std::invalid_argument for a non-finite robot state, goal, guide point, prediction or
  /// tolerance, a malformed crowd or one whose prediction ends before
  /// the horizon, or a hold that is not a whole number of rows.
  MotionPlan search(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                    const GrowingClearance& clearance, std::span<const Vec2> guide, Vec2 goal, double goal_tolerance_m,
                    std::span<const std::size_t> previous = {}, bool only_previous = false);

  /// The table of held commands (internal; shared between searches of the same limits).
  struct HeldTable;

 private:
  struct Node {
    sim::CarState state;
    double cos_heading = 1.0, sin_heading = 0.0;
    double score = 0.0;         // promised arrival (s)
    std::size_t parent = 0;     // index into the previous hold's nodes
    std::size_t segment = 0;    // the guide segment nearest to the car
    sim::Command command;       // held over the hold that ends here
    std::size_t command_index = 0;
    bool arrived = false;       // reached the goal: stays there
    double arrival_s = 0.0;     // when it arrived
    bool previous = false;      // follows `previous`
  };
  /// The promised arrival: t_s, then the car's way onto the guide and along it at full speed.
  double score(Node& n, double t_s, const sim::RobotLimits& limits) const;
  /// The guide's point at distance s_m along it, searched from segment `from_segment` on.
  [[nodiscard]] Vec2 point_at(double s_m, std::size_t from_segment) const;
  /// Moves `n` over a hold of commands_[command] from the table.
  void step_from_table(Node& n, std::size_t command);
  /// The cell, heading bin and speed level of a sequence's end: the beam keeps one per key.
  [[nodiscard]] std::uint64_t cell_of(const Node& n, const sim::RobotLimits& limits) const;
  /// The best children_, at most beam_width (and the previous sequence), into `kept`.
  void keep_best(std::vector<Node>& kept) const;
  /// The best complete sequence, with its commands and path.
  MotionPlan trace_back(int hold_rows, int holds, double dt);

  MotionSearchConfig config_;
  std::shared_ptr<const HeldTable> table_;
  std::vector<sim::Command> commands_;
  std::vector<std::vector<Node>> levels_;
  std::vector<Node> children_;
  mutable std::vector<std::size_t> order_;
  std::vector<std::uint64_t> keys_;
  std::vector<Vec2> rows_;
  std::vector<Vec2> near_;
  std::vector<std::size_t> near_begin_;
  std::vector<Vec2> guide_;
  std::vector<double> guide_s_;
  Vec2 goal_;
  double goal_tolerance_m_ = 0.0;
  double radius_m_ = 0.0;
};

}  // namespace dynchan::planners
