// SPDX-License-Identifier: MIT
// Simulator fixtures shared by the sim tests, written once: a crowd of pedestrians walking in
// straight lines for ever, and a straight navigation task.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/sim/prediction.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::testkit {

/// The pedestrians' constant-velocity predictions every dt_s for `steps` rows.
inline PredictedCrowd cv_predictions(const std::vector<Pedestrian>& peds, double dt_s, int steps) {
  PredictedCrowd grid;
  sim::predict_crowd(sim::constant_velocity_predictor(), peds, dt_s, steps, grid);
  return grid;
}

/// Pedestrians moving linearly for ever (p + v t), in a given workspace; timeline [0, t_last_s].
class LinearCrowd final : public sim::CrowdSource {
 public:
  LinearCrowd(std::vector<Pedestrian> peds, Workspace w, double t_last_s = 1000.0)
      : peds_(std::move(peds)), w_(w), t_last_s_(t_last_s) {}
  [[nodiscard]] std::string name() const override { return "linear"; }
  [[nodiscard]] Workspace workspace() const override { return w_; }
  [[nodiscard]] double t_first_s() const override { return 0.0; }
  [[nodiscard]] double t_last_s() const override { return t_last_s_; }
  void observe(double t, std::vector<Pedestrian>& out) const override {
    out = peds_;
    for (Pedestrian& p : out) p.position += p.velocity * t;
  }

 private:
  std::vector<Pedestrian> peds_;
  Workspace w_;
  double t_last_s_;
};

inline std::unique_ptr<sim::CrowdSource> linear_crowd(std::vector<Pedestrian> peds, Workspace workspace) {
  return std::make_unique<LinearCrowd>(std::move(peds), workspace);
}

/// From start to goal, heading at the goal, with a time limit and a seed.
inline sim::TrialSpec straight_task(Vec2 start, Vec2 goal, double limit_s, std::uint64_t seed = 7) {
  sim::TrialSpec s;
  s.start = start;
  s.goal = goal;
  s.heading_rad = std::atan2(goal.y - start.y, goal.x - start.x);
  s.time_limit_s = limit_s;
  s.seed = seed;
  return s;
}

}  // namespace dynchan::testkit
