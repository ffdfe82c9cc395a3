// SPDX-License-Identifier: MIT
#include "dynchan/scenes/random_scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dynchan {

double Random::uniform(double lo, double hi) {
  const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;  // 53 random bits -> [0, 1)
  return lo + (hi - lo) * u;
}

int Random::integer(int lo, int hi) {
  const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo) + 1;
  return lo + static_cast<int>(engine_() % span);
}

double Random::normal() {
  const double u1 = 1.0 - uniform(0.0, 1.0);  // (0, 1]
  const double u2 = uniform(0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Scene random_crowd(const CrowdSpec& spec, std::uint64_t seed) {
  if (spec.pedestrians < 0 || !(spec.density_per_m2 > 0.0) || !(spec.speed_mps >= 0.0) ||
      !(spec.speed_jitter >= 0.0)) {
    throw std::invalid_argument("random_crowd: pedestrians >= 0, density > 0, speeds >= 0 required");
  }
  Random rng(seed);
  const double side = std::sqrt(static_cast<double>(std::max(spec.pedestrians, 1)) / spec.density_per_m2);
  Scene scene;
  scene.robot.position = {0.0, side / 2.0};
  scene.goal = {side, side / 2.0};
  if (spec.workspace) scene.workspace = Workspace{{0.0, 0.0}, {side, side}};
  scene.pedestrians.reserve(static_cast<std::size_t>(spec.pedestrians));
  for (int i = 0; i < spec.pedestrians; ++i) {
    Pedestrian p;
    p.id = PedId{i + 1};
    p.position = {rng.uniform(0.02, 0.98) * side, rng.uniform(0.02, 0.98) * side};  // strictly inside
    const double speed =
        spec.speed_mps > 0.0 ? std::max(0.0, spec.speed_mps + spec.speed_jitter * rng.normal()) : 0.0;
    const double heading = rng.uniform(-M_PI, M_PI);
    p.velocity = {speed * std::cos(heading), speed * std::sin(heading)};
    scene.pedestrians.push_back(p);
  }
  return scene;
}

}  // namespace dynchan
