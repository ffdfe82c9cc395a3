// SPDX-License-Identifier: MIT
// orca: optimal reciprocal collision avoidance (van den Berg, Guy, Lin, Manocha, ISRR 2011),
// with the robot taking the whole avoidance (the replayed pedestrians do not react).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planners/velocity_tracking.hpp"

namespace dynchan::planners {

/// Parameters of the ORCA planner.
struct OrcaConfig {
  /// Time horizon tau of the velocity obstacles (s). [Limit: > 0]
  double time_horizon_s = 5.0;
  /// Pedestrians farther than this (centre distance) are ignored (m). [Limit: > 0]
  double neighbor_dist_m = 10.0;
  /// At most this many nearest pedestrians are considered. [Limit: 1..10000]
  int max_neighbors = 10;
  /// Combined radius of robot and pedestrian, centre to centre (m); 1 m is the collision distance. [Limit: > 0]
  double radius_m = 1.0;
  /// Added to radius_m (m). [Limit: >= 0]
  double margin_m = 0.2;
  /// Time step used for the constraint of a pedestrian already closer than the radius (s); the
  /// control period. [Limit: > 0, <= 10]
  double time_step_s = 0.1;
  /// Velocity tracking: steering gain (rad/rad). [Limit: > 0]
  double steering_gain = 1.0;
  /// Velocity tracking: creep speed when the velocity points behind (m/s). [Limit: >= 0]
  double creep_speed_mps = 0.2;

  static std::span<const ConfigField<OrcaConfig>> fields();
  [[nodiscard]] VelocityTrackingConfig tracking() const { return {steering_gain, creep_speed_mps}; }
};
void validate(const OrcaConfig& config);

/// A directed line in velocity space; the allowed half-plane lies to its left:
/// cross(direction, v - point) >= 0. `direction` has unit length.
struct OrcaLine {
  Vec2 point;
  Vec2 direction;
};

/// The ORCA half-plane of the robot (relative position `rel_position` = pedestrian - robot,
/// relative velocity `rel_velocity` = robot - pedestrian) for combined radius `radius`, horizon
/// tau and the time step for the already-colliding case. The robot takes full responsibility:
/// the line passes through v + u, not v + u / 2.
OrcaLine orca_line(Vec2 robot_velocity, Vec2 rel_position, Vec2 rel_velocity, double radius, double tau,
                   double time_step);

/// Result of the ORCA linear program.
struct OrcaSolution {
  Vec2 velocity;          ///< The new velocity (m/s).
  bool feasible = true;   ///< False when the 2-D program was infeasible and the 3-D fallback chose.
};

/// The velocity closest to `preferred` in the intersection of the half-planes and the disc of
/// radius max_speed (the 2-D linear program, solved incrementally in the given line order);
/// when that is empty, the velocity in the disc minimising the largest violation of any
/// half-plane (the 3-D linear program).
OrcaSolution solve_orca(std::span<const OrcaLine> lines, double max_speed, Vec2 preferred);

/// ORCA's new velocity for a robot at `position` with `velocity` wanting `preferred`, among the
/// pedestrians (nearest max_neighbors within neighbor_dist_m), speed limit `max_speed`.
OrcaSolution orca_velocity(Vec2 position, Vec2 velocity, Vec2 preferred, std::span<const Pedestrian> pedestrians,
                           double max_speed, const OrcaConfig& config);

/// ORCA planner: preferred velocity max_speed towards the goal, ORCA velocity tracked by
/// track_velocity(). Status ok, or infeasible (not solved) when the 3-D fallback was used.
class OrcaPlanner final : public Planner {
 public:
  explicit OrcaPlanner(OrcaConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "orca"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return config_params(config_); }
  void reset(std::uint64_t seed) override;
  Decision decide(const Observation& observation) override;
  [[nodiscard]] const OrcaConfig& config() const { return config_; }
  /// The velocity chosen by the last decision (m/s).
  [[nodiscard]] Vec2 last_velocity() const { return last_velocity_; }

 private:
  OrcaConfig config_;
  Vec2 last_velocity_;
  std::vector<Pedestrian> modelled_;  // the observed pedestrians with their effective velocities (scratch)
};

}  // namespace dynchan::planners
