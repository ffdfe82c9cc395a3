// SPDX-License-Identifier: MIT
// Why a trial ended in a collision: each collision gets one class, the first that matches in this
// order, decided from the crowd itself (not from the planner):
//
//   start_blocked  the colliding pedestrian was within kStartBlockedRadiusM of the start at t = 0,
//                  and the hit came before kReactionWindowS (a hit at t = 0 is always one);
//   appeared       the colliding pedestrian had been in the crowd for less than kReactionWindowS
//                  (ped_seen_s below): its track began too late for anyone to react;
//   early          the hit came before kReactionWindowS;
//   prediction     the pedestrian's true position at the hit lies more than kPredictionErrorM from
//                  the constant-velocity prediction made kReactionWindowS before the hit, from the
//                  crowd's observation then (prediction_error_m below);
//   avoidable      everything else: seen for at least kReactionWindowS, moving close to linearly.
//
// ped_seen_s: how long the colliding pedestrian had been present in the crowd at the hit, looked up
// on the trial's control grid: k * step_s for the largest k such that its id is in the crowd at
// every instant hit - j * step_s, j = 0..k (the look-back runs before the trial's start when it
// must, and stops at kSeenLookbackS). Presence in the crowd, not within the sensor range: with a
// limited range the class still says what the replay allowed, not what the sensor saw.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "dynchan/scene.hpp"
#include "dynchan/sim/robot.hpp"

namespace dynchan::sim {

class CrowdSource;

/// A pedestrian this close to the start at t = 0 may block it (m).
inline constexpr double kStartBlockedRadiusM = 1.5;
/// The time a planner needs to react (s): the window of start_blocked and early, the least
/// presence that is not appeared, and how far ahead the prediction of the prediction class looks.
inline constexpr double kReactionWindowS = 2.0;
/// A constant-velocity prediction this far off (m) makes the prediction class.
inline constexpr double kPredictionErrorM = 1.0;
/// Below this speed (m/s) the robot stood still at the hit: the pedestrian walked into it (passive).
inline constexpr double kPassiveSpeedMps = 0.1;
/// ped_seen_s looks back at most this far (s): a longer presence reads as this value.
inline constexpr double kSeenLookbackS = 60.0;

/// The collision classes in their order of precedence; none when the trial did not collide.
enum class CollisionClass { none, start_blocked, appeared, early, prediction, avoidable };
/// The classes that a collision can have, in order of precedence.
inline constexpr std::array<CollisionClass, 5> kCollisionClasses{
    CollisionClass::start_blocked, CollisionClass::appeared, CollisionClass::early, CollisionClass::prediction,
    CollisionClass::avoidable};
/// "start_blocked", "appeared", "early", "prediction", "avoidable"; "" for none.
std::string_view to_string(CollisionClass collision_class);
/// Position of a class in kCollisionClasses (0..4); none has no index (throws std::invalid_argument).
std::size_t class_index(CollisionClass collision_class);

/// A collision as the trial saw it.
struct CollisionEvent {
  double crowd_start_s = 0.0;  ///< The trial's start on the crowd's clock (s).
  Vec2 start;                  ///< The trial's start position (m).
  double time_s = 0.0;         ///< The hit, since the trial's start (s). [Limit: >= 0]
  double step_s = 0.1;         ///< The control period: the grid of the presence look-back (s). [Limit: > 0]
  CarState robot;              ///< The robot at the hit.
  Pedestrian pedestrian;       ///< The colliding pedestrian at the hit (the nearest one).
};

/// What the taxonomy says of one collision.
struct CollisionAnalysis {
  CollisionClass collision_class = CollisionClass::none;
  PedId pedestrian;                           ///< The colliding pedestrian.
  double ped_seen_s = 0.0;                    ///< Its presence in the crowd up to the hit (s), as defined above.
  std::optional<double> prediction_error_m;   ///< As defined above; empty when it was not in the crowd then.
  double robot_speed_mps = 0.0;               ///< The robot's speed at the hit (m/s).
  double ped_speed_mps = 0.0;                 ///< The pedestrian's speed at the hit (m/s).
  bool passive = false;                       ///< robot_speed_mps < kPassiveSpeedMps.
};

/// Classifies one collision against `crowd`, the crowd the trial ran in. Throws
/// std::invalid_argument for a negative or non-finite hit time or a step that is not > 0.
CollisionAnalysis classify_collision(const CrowdSource& crowd, const CollisionEvent& event);

}  // namespace dynchan::sim
