// SPDX-License-Identifier: MIT
#include "dynchan/sim/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dynchan/sim/crowd_source.hpp"

namespace dynchan::sim {

std::string_view to_string(Prediction prediction) {
  switch (prediction) {
    case Prediction::constant_velocity:
      return "cv";
    case Prediction::truth:
      return "truth";
  }
  return "unknown";
}

Prediction parse_prediction(std::string_view text) {
  if (text == "cv") return Prediction::constant_velocity;
  if (text == "truth") return Prediction::truth;
  throw std::invalid_argument("prediction '" + std::string(text) + "' is not one of: cv, truth");
}

void ConstantVelocityPredictor::predict(std::span<const Pedestrian> pedestrians, double ahead_s,
                                        std::vector<Vec2>& out) const {
  out.resize(pedestrians.size());
  for (std::size_t i = 0; i < pedestrians.size(); ++i) {
    out[i] = pedestrians[i].position + pedestrians[i].velocity * ahead_s;
  }
}

namespace {

void check_look_ahead(double horizon_s) {
  if (!(horizon_s >= 0.0 && std::isfinite(horizon_s))) {
    throw std::invalid_argument("an effective velocity needs a finite look-ahead >= 0 s");
  }
}

void observed_velocities(std::span<const Pedestrian> pedestrians, std::vector<Vec2>& out) {
  out.resize(pedestrians.size());
  for (std::size_t i = 0; i < pedestrians.size(); ++i) out[i] = pedestrians[i].velocity;
}

}  // namespace

void Predictor::effective_velocities(std::span<const Pedestrian> pedestrians, double horizon_s,
                                     std::vector<Vec2>& out) const {
  check_look_ahead(horizon_s);
  if (horizon_s == 0.0) return observed_velocities(pedestrians, out);  // the limit of the mean: the velocity now
  predict(pedestrians, horizon_s, out);
  for (std::size_t i = 0; i < pedestrians.size(); ++i) out[i] = (out[i] - pedestrians[i].position) / horizon_s;
}

void ConstantVelocityPredictor::effective_velocities(std::span<const Pedestrian> pedestrians, double horizon_s,
                                                     std::vector<Vec2>& out) const {
  check_look_ahead(horizon_s);
  observed_velocities(pedestrians, out);
}

void with_effective_velocities(const Predictor& predictor, std::span<const Pedestrian> pedestrians, double horizon_s,
                               std::vector<Pedestrian>& out) {
  std::vector<Vec2> velocities;
  predictor.effective_velocities(pedestrians, horizon_s, velocities);
  out.assign(pedestrians.begin(), pedestrians.end());
  for (std::size_t i = 0; i < out.size(); ++i) out[i].velocity = velocities[i];
}

const Predictor& constant_velocity_predictor() {
  static const ConstantVelocityPredictor predictor;
  return predictor;
}

void TruthPredictor::set_now(double crowd_time_s) { now_s_ = crowd_time_s; }

void TruthPredictor::predict(std::span<const Pedestrian> pedestrians, double ahead_s, std::vector<Vec2>& out) const {
  crowd_->observe(now_s_ + ahead_s, future_);
  // Both lists are small; the crowd lists them by id in most sources, so sort once and search.
  std::sort(future_.begin(), future_.end(), [](const Pedestrian& a, const Pedestrian& b) { return a.id < b.id; });
  out.resize(pedestrians.size());
  for (std::size_t i = 0; i < pedestrians.size(); ++i) {
    const Pedestrian& p = pedestrians[i];
    const auto it = std::lower_bound(future_.begin(), future_.end(), p.id,
                                     [](const Pedestrian& a, PedId id) { return a.id < id; });
    out[i] = (it != future_.end() && it->id == p.id) ? it->position : p.position + p.velocity * ahead_s;
  }
}

void predict_crowd(const Predictor& predictor, std::span<const Pedestrian> pedestrians, double dt_s, int steps,
                   PredictedCrowd& out) {
  if (!(dt_s > 0.0 && std::isfinite(dt_s))) throw std::invalid_argument("prediction step must be a finite number > 0 s");
  if (steps < 0 || steps > kMaxPredictionSteps) {
    throw std::invalid_argument("prediction steps must be in [0, " + std::to_string(kMaxPredictionSteps) + "]");
  }
  out.dt_s = dt_s;
  out.steps = steps;
  out.count = pedestrians.size();
  out.positions.resize(static_cast<std::size_t>(steps + 1) * pedestrians.size());
  std::vector<Vec2> row;
  for (int k = 0; k <= steps; ++k) {
    if (k == 0) {
      row.resize(pedestrians.size());
      for (std::size_t i = 0; i < pedestrians.size(); ++i) row[i] = pedestrians[i].position;
    } else {
      predictor.predict(pedestrians, k * dt_s, row);
    }
    std::copy(row.begin(), row.end(), out.positions.begin() + static_cast<std::ptrdiff_t>(k * pedestrians.size()));
  }
}

}  // namespace dynchan::sim
