// SPDX-License-Identifier: MIT
// The crowds the planner benchmarks run on: sixteen seeded random crowds per size (0.2 pedestrians
// per m^2, speeds around 1.3 m/s, the robot at rest on the left edge's midpoint, the goal on the
// right edge's midpoint, the square as the workspace).
#pragma once

#include <vector>

#include "dynchan/scenes/random_scene.hpp"

namespace dynchan::bench {

inline constexpr int kCrowdsPerSize = 16;  ///< Distinct seeded crowds cycled through per size.

/// The kCrowdsPerSize crowds of n pedestrians (at 0.2 per m^2 unless told).
inline std::vector<Scene> benchmark_crowds(int n, double density_per_m2 = 0.2) {
  std::vector<Scene> scenes;
  for (int s = 0; s < kCrowdsPerSize; ++s) {
    CrowdSpec spec;
    spec.pedestrians = n;
    spec.density_per_m2 = density_per_m2;
    scenes.push_back(random_crowd(spec, 1000u * static_cast<unsigned>(n) + static_cast<unsigned>(s)));
  }
  return scenes;
}

/// What plan() triangulates for one of these crowds: the pedestrians' positions, then the
/// workspace's corners (its anchors).
inline std::vector<Vec2> anchored_points(const Scene& scene) {
  std::vector<Vec2> points;
  for (const auto& p : scene.pedestrians) points.push_back(p.position);
  const Workspace w = scene.workspace.value();
  points.insert(points.end(), {w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}});
  return points;
}

}  // namespace dynchan::bench
