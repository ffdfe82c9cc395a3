// SPDX-License-Identifier: MIT
// The baseline planners, side by side with the Dynamic Channel planner behind the one Planner
// interface: Generalized Velocity Obstacles (the paper's GVO), wait-and-go, the Dynamic Channel
// planner with pedestrian motion ignored (dc-static), ORCA and the social force model; and the
// shared conversion of a desired velocity into the car's speed and steering.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dynchan/config.hpp"
#include "dynchan/random_scene.hpp"
#include "dynchan/sim/planner.hpp"

namespace dynchan::sim {

// ---------------------------------------------------------------------------------------------
// Config fields by name: every baseline config lists its fields once, with unit and range; the
// registry reads overrides through the list, params() reports it and validate() checks it.

/// One numeric field of a config struct `Config`.
template <class Config>
struct ConfigField {
  std::string_view name;                                  ///< Name on the command line and in reports.
  std::variant<double Config::*, int Config::*> member;   ///< The field; int fields take whole numbers.
  std::string_view unit;                                  ///< Unit, e.g. "m", "s", "1".
  double min;                                             ///< Smallest valid value.
  bool min_exclusive;                                     ///< The value must be strictly greater than min.
  double max;                                             ///< Largest valid value (may be +infinity).
  std::string_view doc;                                   ///< One line of documentation.
};

/// Value of one field as a double.
template <class Config>
double field_value(const Config& config, const ConfigField<Config>& f) {
  return std::visit([&](auto member) { return static_cast<double>(config.*member); }, f.member);
}

/// Every field of `config` by name, in declaration order.
template <class Config>
std::vector<NamedParam> config_params(const Config& config) {
  std::vector<NamedParam> out;
  for (const auto& f : Config::fields()) out.emplace_back(std::string(f.name), field_value(config, f));
  return out;
}

/// What is wrong with `value` for field `f` (range_problem(): its range, whole numbers for an int
/// field); empty when it is valid.
template <class Config>
std::string field_problem(const ConfigField<Config>& f, double value) {
  const bool integer = std::holds_alternative<int Config::*>(f.member);
  return range_problem(value, f.min, f.min_exclusive, f.max, integer, std::isinf(f.max), f.unit);
}

/// Throws std::invalid_argument naming the first field of `config` out of its range, e.g.
/// "GvoConfig.samples: expected a whole number in [1, 10000], got 0".
template <class Config>
void validate_fields(const Config& config, std::string_view config_name) {
  for (const auto& f : Config::fields()) {
    if (const std::string problem = field_problem(f, field_value(config, f)); !problem.empty())
      throw std::invalid_argument(std::string(config_name) + "." + std::string(f.name) + ": " + problem);
  }
}

/// Sets the field called `name` to `value`; false when there is no such field. Throws
/// std::invalid_argument naming the parameter when the value is out of the field's range (or not a
/// whole number for an int field): "parameter samples: expected a whole number in [1, 10000], got 2.5".
template <class Config>
bool set_config_param(Config& config, std::string_view name, double value) {
  for (const auto& f : Config::fields()) {
    if (f.name != name) continue;
    if (const std::string problem = field_problem(f, value); !problem.empty())
      throw std::invalid_argument("parameter " + std::string(name) + ": " + problem);
    if (const auto* dm = std::get_if<double Config::*>(&f.member)) {
      config.*(*dm) = value;
    } else {
      config.*(std::get<int Config::*>(f.member)) = static_cast<int>(value);
    }
    return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Velocity tracking: the holonomic planners (ORCA, social force) output a velocity; the car
// follows it with this law.

/// Parameters of track_velocity().
struct VelocityTrackingConfig {
  /// Proportional steering gain: steering = clamp(gain * heading error, +-max_steering) (rad/rad). [Limit: > 0]
  double steering_gain = 1.0;
  /// Speed while the desired velocity points behind the car (|heading error| > pi/2): a car cannot
  /// turn in place, so it steers fully towards it and creeps forward (m/s). [Limit: >= 0]
  double creep_speed_mps = 0.2;
};

/// Throws std::invalid_argument naming the first field out of range.
void validate(const VelocityTrackingConfig& config);

/// Desired speeds below this are "stand still" (m/s).
inline constexpr double stand_still_mps = 1e-6;

/// The car's command that follows the desired velocity `desired` (m/s, world frame):
///   e        = desired heading - current heading, wrapped to [-pi, pi]
///   steering = clamp(steering_gain * e, -max_steering_rad, max_steering_rad)
///   speed    = min(|desired|, max_speed_mps) * cos(e)                      when |e| <= pi/2
///   speed    = min(|desired|, max_speed_mps, creep_speed_mps), full lock   when |e| >  pi/2
/// so the car slows in proportion to its heading error. A desired speed below stand_still_mps
/// commands speed 0 and keeps the current steering angle. Throws std::invalid_argument for a
/// non-finite desired velocity or state, or invalid limits/config.
Command track_velocity(const CarState& state, Vec2 desired, const RobotLimits& limits,
                       const VelocityTrackingConfig& config);

/// Earliest time t >= 0 at which |p - v t| < radius (p: position of the other relative to the
/// robot, v: velocity of the robot relative to the other); 0 when already closer than radius;
/// std::nullopt when never. This is the velocity-obstacle test: v is in VO(p, radius) iff a value
/// is returned.
std::optional<double> time_to_collision(Vec2 p, Vec2 v, double radius);

// ---------------------------------------------------------------------------------------------
// gvo: Generalized Velocity Obstacles (Wilkie, van den Berg, Manocha, IROS 2009) as the paper ran it.

/// Parameters of the GVO planner. Defaults are the paper's where it gives them.
struct GvoConfig {
  /// Controls sampled per decision (the paper's sampling_per_timestep). [Limit: 1..10000]
  int samples = 40;
  /// Rollout horizon (s); the paper's time_horizon. [Limit: > 0, <= 60]
  double horizon_s = 3.5;
  /// Rate at which the rollout is checked against the predictions (Hz); the paper's 10 Hz. [Limit: > 0, <= 1000]
  double check_hz = 10.0;
  /// Collision when robot and pedestrian centres come closer than radius_m + margin_m (m); 1 m is
  /// the evaluation's collision distance. [Limit: > 0]
  double radius_m = 1.0;
  /// Safety margin added to radius_m (m). [Limit: >= 0]
  double margin_m = 0.1;
  /// Weight of the speed term of the distance to the preferred control (1). [Limit: >= 0]
  double speed_weight = 1.0;
  /// 1: the preferred control itself is a candidate besides the samples; 0: samples only. [Limit: 0 or 1]
  int include_preferred = 1;
  /// Gain of the preferred steering, clamp(gain * heading error to the goal) (rad/rad). [Limit: > 0]
  double steering_gain = 1.0;

  /// The fields by name.
  static std::span<const ConfigField<GvoConfig>> fields();
};
/// Most rollout checks one pedestrian may cost a GVO decision: samples x ceil(horizon_s x check_hz).
/// The defaults ask for 1,400. At the limit (10,000 samples, 10 s, 10 Hz) a decision among ucy_univ's
/// 35 pedestrians took 80 ms on average and 0.17 s at most (Release, 2-core machine).
inline constexpr double kGvoMaxChecks = 1e6;
/// Throws std::invalid_argument naming the first field out of range, or the product of samples,
/// horizon_s and check_hz when it exceeds kGvoMaxChecks.
void validate(const GvoConfig& config);

/// One evaluated control of the last GVO decision.
struct GvoCandidate {
  Command control;          ///< Sampled (speed, steering).
  double first_collision_s; ///< Time of the first predicted collision, +infinity when none (s).
  double cost;              ///< Distance to the preferred control (see GvoPlanner).
};

/// GVO: each decision samples `samples` controls (speed uniform in [0, max_speed], steering uniform
/// in [-max_steering, max_steering]: the whole feasible set, reachable this step or not; the
/// rollout applies the acceleration and steering-rate limits, so a control that cannot be reached
/// at once is simulated as the car would actually approach it). Each is held for horizon_s and
/// simulated with sim::step at check_hz; at every check time each pedestrian's predicted position
/// (the observation's predictor: p + v t by default) is tested (collision: centre distance <
/// radius_m + margin_m). Among collision-free
/// controls the one nearest the preferred control u* = (max_speed, clamp(steering_gain * heading
/// error to goal)) is taken, by
///   cost = speed_weight * ((v - v*) / max_speed)^2 + ((delta - delta*) / max_steering)^2;
/// when none is free, the one with the latest first collision (ties: lower cost), status
/// "no_free_control" and ok = false. Decision::Kind::command.
class GvoPlanner final : public Planner {
 public:
  explicit GvoPlanner(GvoConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "gvo"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return config_params(config_); }
  void reset(std::uint64_t seed) override;
  Decision decide(const Observation& observation) override;
  [[nodiscard]] const GvoConfig& config() const { return config_; }
  /// Every control evaluated by the last decision (samples, then the preferred one if included).
  [[nodiscard]] const std::vector<GvoCandidate>& last_candidates() const { return candidates_; }

 private:
  GvoConfig config_;
  Random rng_{0};
  std::vector<GvoCandidate> candidates_;
  PredictedCrowd predicted_;          // every observed pedestrian at each check time
  std::vector<std::size_t> relevant_;  // those that can come within the radius (indices into predicted_)
  Command preferred_;
};

// ---------------------------------------------------------------------------------------------
// wait-and-go: the paper's simplest baseline.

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
/// and goes again on the first cycle neither holds. Status "go" or "wait" (ok either way). The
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

// ---------------------------------------------------------------------------------------------
// dc-static: the ablation of the Dynamic Channel planner.

/// The Dynamic Channel planner shown the crowd with every velocity set to zero: every gate is
/// checked at the present and every circle keeps its base radius. Same config as "dc".
class StaticChannelPlanner final : public Planner {
 public:
  explicit StaticChannelPlanner(PlannerConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "dc-static"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return inner_.params(); }
  void reset(std::uint64_t seed) override { inner_.reset(seed); }
  Decision decide(const Observation& observation) override;
  /// The wrapped planner (its last scene has the frozen crowd).
  [[nodiscard]] const DynamicChannelPlanner& inner() const { return inner_; }

 private:
  DynamicChannelPlanner inner_;
  std::vector<Pedestrian> frozen_;
};

// ---------------------------------------------------------------------------------------------
// orca: optimal reciprocal collision avoidance (van den Berg, Guy, Lin, Manocha, ISRR 2011),
// with the robot taking the whole avoidance (the replayed pedestrians do not react).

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
/// track_velocity(). Status "ok", or "infeasible" (ok = false) when the 3-D fallback was used.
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

// ---------------------------------------------------------------------------------------------
// social-force: Helbing & Molnar's social force model for the robot.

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
/// car's velocity) and tracks it with track_velocity(). Status "ok".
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

}  // namespace dynchan::sim
