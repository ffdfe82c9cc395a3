// SPDX-License-Identifier: MIT
// The planner's input: the robot, its goal and the crowd at one instant.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

/// A pedestrian's identifier as given by the data (not an index). Static anchors get negative ids.
struct PedId {
  std::int64_t value = 0;
  constexpr bool operator==(const PedId&) const = default;
  constexpr auto operator<=>(const PedId&) const = default;
};

/// One pedestrian, assumed to move linearly: p(tau) = position + velocity * tau.
struct Pedestrian {
  PedId id;        ///< Identifier, unique within a scene.
  Vec2 position;   ///< Current position (m).
  Vec2 velocity;   ///< Current velocity (m/s).
};

/// The robot's state at planning time.
struct RobotState {
  Vec2 position;            ///< Position (m).
  double heading_rad = 0.0; ///< Heading, counter-clockwise from +x (rad).
  double speed_mps = 0.0;   ///< Forward speed (m/s). [Limit: >= 0]
};

/// An axis-aligned rectangle, metres.
struct Workspace {
  Vec2 min;  ///< Lower-left corner.
  Vec2 max;  ///< Upper-right corner.
};

/// Everything the planner sees at one instant.
struct Scene {
  RobotState robot;                     ///< The robot.
  Vec2 goal;                            ///< Goal position (m).
  std::vector<Pedestrian> pedestrians;  ///< The observed crowd.
  std::optional<Workspace> workspace;   ///< Optional workspace: its corners become static anchors.
};

}  // namespace dynchan
