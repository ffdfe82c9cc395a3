// SPDX-License-Identifier: MIT
// social-force: Helbing & Molnar's social force model for the robot.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planners/velocity_tracking.hpp"

namespace dynchan::planners {

/// Parameters of the social force planner.
struct SocialForceConfig {
  /// Relaxation time tau towards the desired velocity (s). [Limit: > 0]
  double relaxation_time_s = 0.5;
  /// Repulsion strength A (m/s^2): the force per unit mass at contact distance. [Limit: >= 0]
  double repulsion_mps2 = 3.0;
  /// Repulsion range B (m). [Limit: > 0]
  double repulsion_range_m = 0.8;
  /// Combined radius r of robot and pedestrian (m). [Limit: > 0]
  double radius_m = 1.0;
  /// Added to radius_m (m). [Limit: >= 0]
  double margin_m = 0.2;
  /// Anisotropy lambda: weight of a pedestrian straight behind (1 ahead) (1). [Limit: 0..1]
  double anisotropy = 0.5;
  /// Sideways share of the repulsion, pushing to pass a pedestrian on the robot's right (1). [Limit: >= 0]
  double side_bias = 0.5;
  /// Anticipation: the repulsion is evaluated where robot and pedestrian will be closest within
  /// this time, both moving on (s); 0 is the instantaneous Helbing-Molnar force. [Limit: 0..60]
  double anticipation_s = 3.0;
  /// Pedestrians farther than this are ignored (m). [Limit: > 0]
  double interaction_range_m = 8.0;
  /// Integration step of the first decision after reset(); later ones use the elapsed time (s). [Limit: > 0, <= 10]
  double time_step_s = 0.1;
  /// Velocity tracking: steering gain (rad/rad). [Limit: > 0]
  double steering_gain = 1.0;
  /// Velocity tracking: creep speed when the velocity points behind (m/s). [Limit: >= 0]
  double creep_speed_mps = 0.2;

  static std::span<const ConfigField<SocialForceConfig>> fields();
  [[nodiscard]] VelocityTrackingConfig tracking() const { return {steering_gain, creep_speed_mps}; }
};
void validate(const SocialForceConfig& config);

/// The social force on the robot (per unit mass, m/s^2) at `position` with `velocity`:
///   (max_speed * unit(goal - position) - velocity) / tau
///   + sum_j A exp((r - d_j) / B) (w_j n_j + side_bias max(0, cos phi_j) right),
/// over pedestrians closer than interaction_range_m, where r = radius_m + margin_m, and d_j and n_j
/// are the distance and the unit vector from pedestrian j to the robot at time t_j, the time of
/// closest approach in [0, anticipation_s] when both keep their velocities (t_j = 0 with
/// anticipation_s = 0: Helbing and Molnar's instantaneous force). Dead on course (d_j = 0) n_j is
/// the robot's right, perpendicular to the relative velocity. w_j = lambda + (1 - lambda)
/// (1 + cos phi_j) / 2, phi_j the angle between the robot's direction of motion (its heading when
/// standing) and the present direction to pedestrian j; `right` is the unit vector to the right of
/// that direction of motion.
Vec2 social_force(Vec2 position, Vec2 velocity, double heading_rad, Vec2 goal, std::span<const Pedestrian> pedestrians,
                  double max_speed, const SocialForceConfig& config);

/// Social force planner: integrates the force into the model's velocity (explicit Euler over the
/// time since the last decision, speed capped at max_speed; after reset() it starts from the
/// car's velocity) and tracks it with track_velocity(). Status ok.
class SocialForcePlanner final : public Planner {
 public:
  explicit SocialForcePlanner(SocialForceConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "social-force"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return config_params(config_); }
  void reset(std::uint64_t seed) override;
  Decision decide(const Observation& observation) override;
  [[nodiscard]] const SocialForceConfig& config() const { return config_; }
  /// The model velocity after the last decision (m/s).
  [[nodiscard]] Vec2 last_velocity() const { return velocity_; }

 private:
  SocialForceConfig config_;
  Vec2 velocity_;
  std::optional<double> last_time_s_;
};

}  // namespace dynchan::planners
