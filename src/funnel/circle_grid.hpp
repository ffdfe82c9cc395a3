// SPDX-License-Identifier: MIT
// A uniform grid over circles, for the tightener's question "which circles might this piece of
// the path enter" (tightener.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan::funnel_detail {

/// Uniform grid over the circles of positive radius, for "which circles might this piece enter".
/// About one cell per circle; a circle covering many cells is kept in a short list checked
/// always, so that one huge circle does not fill the grid.
class CircleGrid {
 public:
  explicit CircleGrid(std::span<const Circle> circles);

  /// Starts a query: each circle is reported at most once until the next begin().
  void begin() { ++query_; }

  /// Calls f(index) for every circle, not yet reported in this query, whose bounding box may
  /// meet the box [lo, hi].
  template <class F>
  void visit(Vec2 lo, Vec2 hi, F&& f) {
    const auto report = [&](int i) {
      std::size_t& s = stamp_[static_cast<std::size_t>(i)];
      if (s == query_) return;
      s = query_;
      f(i);
    };
    for (const int i : big_) report(i);
    if (items_.empty() || hi.x < lo_.x || hi.y < lo_.y || lo.x > hi_.x || lo.y > hi_.y) return;
    const auto [x0, y0] = cell_of(lo);
    const auto [x1, y1] = cell_of(hi);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        for (std::size_t k = start_[index(x, y)]; k < start_[index(x, y) + 1]; ++k) report(items_[k]);
      }
    }
  }

  /// The same along a segment, cell by cell rather than over its whole bounding box.
  template <class F>
  void visit_segment(Vec2 a, Vec2 b, F&& f) {
    const double len = distance(a, b);
    const double chunks = std::clamp(std::ceil(len / cell_), 1.0, 2.0 * (nx_ + ny_) + 1.0);
    const auto n = static_cast<int>(chunks);
    for (int k = 0; k < n; ++k) {
      const Vec2 p = lerp(a, b, static_cast<double>(k) / n);
      const Vec2 q = lerp(a, b, static_cast<double>(k + 1) / n);
      visit({std::min(p.x, q.x), std::min(p.y, q.y)}, {std::max(p.x, q.x), std::max(p.y, q.y)}, f);
    }
  }

 private:
  [[nodiscard]] std::pair<int, int> cell_of(Vec2 p) const {
    const auto clamp_cell = [](double v, int n) {
      return static_cast<int>(std::clamp(std::floor(v), 0.0, static_cast<double>(n - 1)));
    };
    return {clamp_cell((p.x - lo_.x) / cell_, nx_), clamp_cell((p.y - lo_.y) / cell_, ny_)};
  }
  [[nodiscard]] std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
  }

  Vec2 lo_;
  Vec2 hi_;
  double cell_ = 1.0;
  int nx_ = 1;
  int ny_ = 1;
  std::vector<std::size_t> start_;  // Cell k holds items_[start_[k] .. start_[k + 1]).
  std::vector<int> items_;
  std::vector<int> big_;
  std::vector<std::size_t> stamp_;
  std::size_t query_ = 0;
};
}  // namespace dynchan::funnel_detail
