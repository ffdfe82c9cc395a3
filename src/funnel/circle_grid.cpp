// SPDX-License-Identifier: MIT
#include "circle_grid.hpp"

#include "tangents.hpp"

namespace dynchan::funnel_detail {

CircleGrid::CircleGrid(std::span<const Circle> circles) : stamp_(circles.size(), 0) {
  std::vector<int> ids;
  for (std::size_t i = 0; i < circles.size(); ++i) {
    if (circles[i].radius > tol::enter_depth_m) ids.push_back(static_cast<int>(i));
  }
  if (ids.empty()) return;
  lo_ = hi_ = circles[static_cast<std::size_t>(ids.front())].center;
  for (const int i : ids) {
    const Circle& c = circles[static_cast<std::size_t>(i)];
    lo_ = {std::min(lo_.x, c.center.x - c.radius), std::min(lo_.y, c.center.y - c.radius)};
    hi_ = {std::max(hi_.x, c.center.x + c.radius), std::max(hi_.y, c.center.y + c.radius)};
  }
  const double w = hi_.x - lo_.x;
  const double h = hi_.y - lo_.y;
  constexpr double kMaxCellsPerSide = 1024.0;
  cell_ = std::max({std::sqrt(w * h / static_cast<double>(ids.size())), std::max(w, h) / kMaxCellsPerSide,
                    tol::length_m});
  nx_ = static_cast<int>(std::min(kMaxCellsPerSide, std::floor(w / cell_) + 1.0));
  ny_ = static_cast<int>(std::min(kMaxCellsPerSide, std::floor(h / cell_) + 1.0));
  constexpr int kMaxCellsPerCircle = 64;
  std::vector<std::size_t> count(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
  std::vector<int> gridded;
  for (const int i : ids) {
    const Circle& c = circles[static_cast<std::size_t>(i)];
    const auto [x0, y0] = cell_of(c.center - Vec2{c.radius, c.radius});
    const auto [x1, y1] = cell_of(c.center + Vec2{c.radius, c.radius});
    if ((x1 - x0 + 1) * (y1 - y0 + 1) > kMaxCellsPerCircle) {
      big_.push_back(i);
      continue;
    }
    gridded.push_back(i);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) ++count[index(x, y) + 1];
    }
  }
  for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
  start_ = count;
  items_.resize(count.back());
  for (const int i : gridded) {
    const Circle& c = circles[static_cast<std::size_t>(i)];
    const auto [x0, y0] = cell_of(c.center - Vec2{c.radius, c.radius});
    const auto [x1, y1] = cell_of(c.center + Vec2{c.radius, c.radius});
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) items_[count[index(x, y)]++] = i;
    }
  }
}

}  // namespace dynchan::funnel_detail
