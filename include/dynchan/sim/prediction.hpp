// SPDX-License-Identifier: MIT
// Where the observed pedestrians will be. Every planner that predicts asks one Predictor, so that a
// report can separate what prediction costs from what planning costs: constant velocity (the
// paper's model, the default) or the replay's own future (analysis only: no robot has it).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::sim {

class CrowdSource;

/// The predictors a trial can give its planner.
enum class Prediction {
  constant_velocity,  ///< p + v t: the paper's linear model ("cv").
  truth,              ///< The replay's own future positions ("truth"), for analysis only.
};
/// "cv" or "truth".
std::string_view to_string(Prediction prediction);
/// Parses "cv" or "truth"; throws std::invalid_argument naming the value and the choices.
Prediction parse_prediction(std::string_view text);

/// Predicts the positions of observed pedestrians.
class Predictor {
 public:
  virtual ~Predictor() = default;
  [[nodiscard]] virtual Prediction kind() const = 0;
  /// Positions of `pedestrians` (as observed now) `ahead_s` >= 0 seconds from now, in their order;
  /// `out` is overwritten.
  virtual void predict(std::span<const Pedestrian> pedestrians, double ahead_s, std::vector<Vec2>& out) const = 0;
  /// The velocities a planner that models each pedestrian as moving linearly should use over a
  /// look-ahead of `horizon_s` >= 0 seconds: the mean velocity of the prediction over it,
  /// (predicted position at horizon_s - position now) / horizon_s, and at 0 s the observed
  /// velocity. `out` is overwritten; throws std::invalid_argument for a negative or non-finite
  /// look-ahead.
  virtual void effective_velocities(std::span<const Pedestrian> pedestrians, double horizon_s,
                                    std::vector<Vec2>& out) const;
};

/// p + v t for every pedestrian.
class ConstantVelocityPredictor final : public Predictor {
 public:
  [[nodiscard]] Prediction kind() const override { return Prediction::constant_velocity; }
  void predict(std::span<const Pedestrian> pedestrians, double ahead_s, std::vector<Vec2>& out) const override;
  /// The observed velocities themselves (exactly, not through a division).
  void effective_velocities(std::span<const Pedestrian> pedestrians, double horizon_s,
                            std::vector<Vec2>& out) const override;
};

/// One shared constant-velocity predictor (stateless), for planners given none.
const Predictor& constant_velocity_predictor();

/// The crowd's own future: each pedestrian's position in the replay `ahead_s` after the present
/// instant set by set_now(). A pedestrian absent from the crowd then (its track ended) is predicted
/// at constant velocity from now.
class TruthPredictor final : public Predictor {
 public:
  /// `crowd` must outlive the predictor.
  explicit TruthPredictor(const CrowdSource& crowd) : crowd_(&crowd) {}
  /// The present instant on the crowd's own clock (s).
  void set_now(double crowd_time_s);
  [[nodiscard]] Prediction kind() const override { return Prediction::truth; }
  void predict(std::span<const Pedestrian> pedestrians, double ahead_s, std::vector<Vec2>& out) const override;

 private:
  const CrowdSource* crowd_;
  double now_s_ = 0.0;
  mutable std::vector<Pedestrian> future_;  // the crowd at now + ahead (scratch)
};

/// The predictions of `predictor` for `pedestrians` at k * dt_s, k = 0..steps, in one grid (row 0 is
/// where they are now). `out` is overwritten; throws std::invalid_argument unless dt_s > 0 is finite
/// and 0 <= steps <= kMaxPredictionSteps.
void predict_crowd(const Predictor& predictor, std::span<const Pedestrian> pedestrians, double dt_s, int steps,
                   PredictedCrowd& out);

/// `pedestrians` with each velocity replaced by predictor.effective_velocities() over `horizon_s`
/// (>= 0 s): the crowd as a velocity-obstacle planner with that look-ahead models it. `out` is
/// overwritten; with the constant-velocity predictor it is a copy of `pedestrians`.
void with_effective_velocities(const Predictor& predictor, std::span<const Pedestrian> pedestrians, double horizon_s,
                               std::vector<Pedestrian>& out);

/// Most rows predict_crowd() builds after the present one.
inline constexpr int kMaxPredictionSteps = 100'000;

}  // namespace dynchan::sim
