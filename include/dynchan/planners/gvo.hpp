// SPDX-License-Identifier: MIT
// gvo: Generalized Velocity Obstacles (Wilkie, van den Berg, Manocha, IROS 2009) as the paper ran it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/scenes/random_scene.hpp"

namespace dynchan::planners {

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
  sim::Command control;     ///< Sampled (speed, steering).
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
/// no_free_control (not solved). Decision::Kind::command.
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
  sim::Command preferred_;
};

}  // namespace dynchan::planners
