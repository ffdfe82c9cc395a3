// SPDX-License-Identifier: MIT
// wait-and-go: the paper's simplest baseline.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planners/velocity_tracking.hpp"

namespace dynchan::planners {

/// Parameters of the wait-and-go planner.
struct WaitAndGoConfig {
  /// Wait while a pedestrian ahead (in the half-plane towards the goal) is closer than this,
  /// centre to centre (m). [Limit: > 0]
  double stop_distance_m = 1.6;
  /// Velocity-obstacle radius: radius_m + margin_m, centre to centre (m). [Limit: > 0]
  double radius_m = 1.0;
  /// Added to radius_m for the velocity obstacle (m). [Limit: >= 0]
  double margin_m = 0.2;
  /// Wait when going would collide within this time (s). [Limit: >= 0]
  double horizon_s = 2.0;
  /// Steering gain towards the goal (rad/rad). [Limit: > 0]
  double steering_gain = 1.0;
  /// Speed while the goal lies behind the car (m/s). [Limit: >= 0]
  double creep_speed_mps = 0.2;

  static std::span<const ConfigField<WaitAndGoConfig>> fields();
  [[nodiscard]] VelocityTrackingConfig tracking() const { return {steering_gain, creep_speed_mps}; }
};
void validate(const WaitAndGoConfig& config);

/// Wait-and-go: the car drives at full speed straight at the goal (track_velocity of
/// max_speed * unit(goal - position)). It waits (speed 0, still steering at the goal) when
///   - a pedestrian in the half-plane ahead (towards the goal) is closer than stop_distance_m, or
///   - the go velocity lies in a pedestrian's velocity obstacle of radius radius_m + margin_m with
///     a collision within horizon_s, and standing still would not collide sooner (waiting cannot
///     help against someone walking into a standing robot);
/// and goes again on the first cycle neither holds. Status go or wait (solved either way). The
/// pedestrians' velocities are the observation's predictor's effective velocities over horizon_s.
class WaitAndGoPlanner final : public Planner {
 public:
  explicit WaitAndGoPlanner(WaitAndGoConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "wait-and-go"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return config_params(config_); }
  void reset(std::uint64_t seed) override;
  Decision decide(const Observation& observation) override;
  [[nodiscard]] const WaitAndGoConfig& config() const { return config_; }

 private:
  WaitAndGoConfig config_;
  std::vector<Pedestrian> modelled_;  // the observed pedestrians with their effective velocities (scratch)
};

}  // namespace dynchan::planners
