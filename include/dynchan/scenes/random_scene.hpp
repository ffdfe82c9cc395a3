// SPDX-License-Identifier: MIT
// Seeded random crowds for tests, benchmarks and the scaling experiment.
#pragma once

#include <cstdint>
#include <random>

#include "dynchan/scene.hpp"

namespace dynchan {

/// Portable random numbers: the standard distributions differ between library implementations,
/// so these are computed from the raw engine output and give the same values everywhere.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);
  /// Uniform integer in [lo, hi].
  int integer(int lo, int hi);
  /// Standard normal (Box-Muller).
  double normal();

 private:
  std::mt19937_64 engine_;
};

/// Parameters of a random crowd-crossing scene.
struct CrowdSpec {
  int pedestrians = 30;         ///< Crowd size. [Limit: >= 0]
  double density_per_m2 = 0.2;  ///< Pedestrians per square metre: sets the square's side. [Limit: > 0]
  double speed_mps = 1.3;       ///< Mean walking speed (m/s); 0 makes a static crowd. [Limit: >= 0]
  double speed_jitter = 0.3;    ///< Standard deviation of the speed (m/s). [Limit: >= 0]
  bool workspace = true;        ///< Give the square as the scene's workspace.
};

/// A square crowd of the given density with uniformly random positions and headings; the robot
/// stands at rest on the left edge's midpoint facing right, the goal is the right edge's midpoint.
Scene random_crowd(const CrowdSpec& spec, std::uint64_t seed);

}  // namespace dynchan
