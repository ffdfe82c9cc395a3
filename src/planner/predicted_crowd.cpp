// SPDX-License-Identifier: MIT
#include "dynchan/planner/predicted_crowd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynchan {

PredictedConflict first_conflict(std::span<const Vec2> trajectory, const PredictedCrowd& crowd,
                                 const GrowingClearance& clearance) {
  PredictedConflict out;
  out.min_margin_m = std::numeric_limits<double>::infinity();
  const int rows = static_cast<int>(std::min<std::size_t>(trajectory.size(), static_cast<std::size_t>(crowd.steps) + 1));
  for (int k = 0; k < rows; ++k) {
    const double keep = clearance.at(crowd.time_s(k));
    const std::span<const Vec2> row = crowd.row(k);
    for (std::size_t i = 0; i < row.size(); ++i) {
      const double margin = distance(trajectory[static_cast<std::size_t>(k)], row[i]) - keep;
      out.min_margin_m = std::min(out.min_margin_m, margin);
      if (margin < 0.0 && out.row < 0) {
        out.row = k;
        out.pedestrian = i;
      }
    }
  }
  return out;
}

}  // namespace dynchan
