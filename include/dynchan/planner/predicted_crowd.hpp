// SPDX-License-Identifier: MIT
// The pedestrians' predicted positions on a regular time grid: what the speed planner, the path's
// conflict check and the evasive manoeuvres of the Dynamic Channel planner are checked against.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

/// Positions of `count` pedestrians at the times k * dt_s from now, k = 0..steps, stored by row
/// (one row per time, the pedestrians in one fixed order in every row).
struct PredictedCrowd {
  double dt_s = 0.1;              ///< Time between rows (s). [Limit: > 0]
  int steps = 0;                  ///< Rows after the present one; the grid ends at steps * dt_s. [Limit: >= 0]
  std::size_t count = 0;          ///< Pedestrians per row.
  std::vector<Vec2> positions;    ///< (steps + 1) * count positions (m).

  /// The time of row k (s).
  [[nodiscard]] double time_s(int k) const { return k * dt_s; }
  /// The positions of every pedestrian at row k.
  [[nodiscard]] std::span<const Vec2> row(int k) const {
    return {positions.data() + static_cast<std::size_t>(k) * count, count};
  }
  /// Pedestrian i at row k.
  [[nodiscard]] Vec2 at(int k, std::size_t i) const { return positions[static_cast<std::size_t>(k) * count + i]; }
};

/// The centre-to-centre distance to keep from a pedestrian's prediction t seconds ahead: it grows
/// with the look-ahead as the prediction's error does.
struct GrowingClearance {
  double base_m = 1.2;       ///< Distance kept from where a pedestrian is now (m). [Limit: >= 0]
  double growth_mps = 0.15;  ///< Added per second of look-ahead (m/s). [Limit: >= 0]
  [[nodiscard]] double at(double t_s) const { return base_m + growth_mps * t_s; }
};

/// Where a trajectory first comes too close to a prediction.
struct PredictedConflict {
  int row = -1;                 ///< First row k with a pedestrian closer than clearance(t_k); -1: none.
  std::size_t pedestrian = 0;   ///< Which pedestrian (index into the rows), when row >= 0.
  double min_margin_m = 0.0;    ///< Smallest distance minus clearance over the rows checked (m).
};

/// Checks `trajectory[k]`, the robot's position at row k (k = 0..min(trajectory.size(), steps + 1) - 1),
/// against every pedestrian of the same row.
PredictedConflict first_conflict(std::span<const Vec2> trajectory, const PredictedCrowd& crowd,
                                 const GrowingClearance& clearance);

}  // namespace dynchan
