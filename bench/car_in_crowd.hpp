// SPDX-License-Identifier: MIT
// The car the local planners' benchmarks place in the benchmark crowds: at the crowd's centre, in a
// seeded state (heading, speed and steering drawn from the limits), with the crowd predicted at
// constant velocity on a grid that covers the horizon.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

#include "benchmark_crowds.hpp"
#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/sim/prediction.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::bench {

/// One call's input.
struct CarInCrowd {
  sim::CarState robot;
  Vec2 goal;
  PredictedCrowd crowd;
};

/// The kCrowdsPerSize inputs of n pedestrians (n = 0: each crowd's car, with nobody around).
inline std::vector<CarInCrowd> cars_in_crowds(int n, const sim::RobotLimits& limits, double grid_step_s, double horizon_s,
                                              double density_per_m2 = 0.2) {
  std::vector<CarInCrowd> inputs;
  Random rng(77);
  for (const Scene& scene : benchmark_crowds(n, density_per_m2)) {
    CarInCrowd in;
    const Workspace w = scene.workspace.value();
    in.robot.position = (w.min + w.max) * 0.5;
    in.robot.heading_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
    in.robot.speed_mps = rng.uniform(0.0, limits.max_speed_mps);
    in.robot.steering_rad = rng.uniform(-limits.max_steering_rad, limits.max_steering_rad);
    in.goal = scene.goal;
    sim::predict_crowd(sim::constant_velocity_predictor(), n == 0 ? std::span<const Pedestrian>{} : scene.pedestrians,
                       grid_step_s, static_cast<int>(std::ceil(horizon_s / grid_step_s - 1e-9)), in.crowd);
    inputs.push_back(std::move(in));
  }
  return inputs;
}

}  // namespace dynchan::bench
