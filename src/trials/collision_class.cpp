// SPDX-License-Identifier: MIT
#include "dynchan/trials/collision_class.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "dynchan/sim/crowd_source.hpp"
#include "dynchan/tolerances.hpp"

namespace dynchan::sim {

std::string_view to_string(CollisionClass collision_class) {
  switch (collision_class) {
    case CollisionClass::none:
      return "";
    case CollisionClass::start_blocked:
      return "start_blocked";
    case CollisionClass::appeared:
      return "appeared";
    case CollisionClass::early:
      return "early";
    case CollisionClass::prediction:
      return "prediction";
    case CollisionClass::avoidable:
      return "avoidable";
  }
  return "";
}

std::size_t class_index(CollisionClass collision_class) {
  const auto it = std::find(kCollisionClasses.begin(), kCollisionClasses.end(), collision_class);
  if (it == kCollisionClasses.end()) throw std::invalid_argument("a trial without a collision has no collision class");
  return static_cast<std::size_t>(it - kCollisionClasses.begin());
}

namespace {

const Pedestrian* find_id(const std::vector<Pedestrian>& crowd, PedId id) {
  const auto it = std::find_if(crowd.begin(), crowd.end(), [id](const Pedestrian& p) { return p.id == id; });
  return it == crowd.end() ? nullptr : &*it;
}

// How long `id` has been in the crowd without a break at `hit_s` (crowd clock), on a grid of step_s.
double presence_s(const CrowdSource& crowd, PedId id, double hit_s, double step_s) {
  std::vector<Pedestrian> present;
  const auto max_steps = static_cast<long long>(std::floor(kSeenLookbackS / step_s + tol::time_s));
  long long k = 0;
  while (k < max_steps) {
    crowd.observe(hit_s - static_cast<double>(k + 1) * step_s, present);
    if (find_id(present, id) == nullptr) break;
    ++k;
  }
  return static_cast<double>(k) * step_s;
}

bool start_blocked(const CrowdSource& crowd, const CollisionEvent& e) {
  if (!(e.time_s < kReactionWindowS)) return false;
  std::vector<Pedestrian> present;
  crowd.observe(e.crowd_start_s, present);
  const Pedestrian* p = find_id(present, e.pedestrian.id);
  return p != nullptr && distance(p->position, e.start) < kStartBlockedRadiusM;
}

// |true position at the hit - constant-velocity prediction made kReactionWindowS before|.
std::optional<double> prediction_error(const CrowdSource& crowd, const CollisionEvent& e) {
  std::vector<Pedestrian> then;
  crowd.observe(e.crowd_start_s + e.time_s - kReactionWindowS, then);
  const Pedestrian* p = find_id(then, e.pedestrian.id);
  if (p == nullptr) return std::nullopt;
  const Vec2 predicted = p->position + p->velocity * kReactionWindowS;
  const double error = distance(predicted, e.pedestrian.position);
  if (!std::isfinite(error)) return std::nullopt;
  return error;
}

}  // namespace

CollisionAnalysis classify_collision(const CrowdSource& crowd, const CollisionEvent& e) {
  if (!(std::isfinite(e.time_s) && e.time_s >= 0.0)) throw std::invalid_argument("collision time must be a finite number >= 0 s");
  if (!(std::isfinite(e.step_s) && e.step_s > 0.0)) throw std::invalid_argument("collision look-back step must be a finite number > 0 s");
  CollisionAnalysis a;
  a.pedestrian = e.pedestrian.id;
  a.robot_speed_mps = e.robot.speed_mps;
  a.ped_speed_mps = norm(e.pedestrian.velocity);
  a.passive = std::abs(e.robot.speed_mps) < kPassiveSpeedMps;
  a.ped_seen_s = presence_s(crowd, e.pedestrian.id, e.crowd_start_s + e.time_s, e.step_s);
  a.prediction_error_m = prediction_error(crowd, e);
  if (start_blocked(crowd, e)) {
    a.collision_class = CollisionClass::start_blocked;
  } else if (a.ped_seen_s < kReactionWindowS - tol::time_s) {
    a.collision_class = CollisionClass::appeared;
  } else if (e.time_s < kReactionWindowS) {
    a.collision_class = CollisionClass::early;
  } else if (a.prediction_error_m && *a.prediction_error_m > kPredictionErrorM) {
    a.collision_class = CollisionClass::prediction;
  } else {
    a.collision_class = CollisionClass::avoidable;
  }
  return a;
}

}  // namespace dynchan::sim
