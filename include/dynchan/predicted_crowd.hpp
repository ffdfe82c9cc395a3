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

}  // namespace dynchan
