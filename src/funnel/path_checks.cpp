// SPDX-License-Identifier: MIT
// Checks of a path against a channel: the portals crossed in order, the circles kept, and the
// free stretches of each portal.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "dynchan/funnel/funnel.hpp"

namespace dynchan {

namespace {

/// Where segment [p, q] meets segment [a, b] (ends included), as a fraction along [p, q].
std::optional<double> meets(Vec2 p, Vec2 q, Vec2 a, Vec2 b) {
  const double d1 = cross(b - a, p - a);
  const double d2 = cross(b - a, q - a);
  const double d3 = cross(q - p, a - p);
  const double d4 = cross(q - p, b - p);
  const auto straddles = [](double u, double v) { return (u <= 0.0 && v >= 0.0) || (u >= 0.0 && v <= 0.0); };
  if (!straddles(d1, d2) || !straddles(d3, d4) || (d1 == 0.0 && d2 == 0.0)) return std::nullopt;
  const double s = d1 / (d1 - d2);
  return std::isfinite(s) ? s : 0.0;
}

}  // namespace

std::optional<std::size_t> first_uncrossed_portal(std::span<const Vec2> polyline, std::span<const Circle> circles,
                                                  std::span<const Portal> portals) {
  std::size_t segment = 0;  // The polyline's segment where the portal before was met,
  double at = 0.0;          // and how far along it.
  for (std::size_t k = 0; k < portals.size(); ++k) {
    const Vec2 a = circles[static_cast<std::size_t>(portals[k].left)].center;
    const Vec2 b = circles[static_cast<std::size_t>(portals[k].right)].center;
    bool found = false;
    for (std::size_t i = segment; i + 1 < polyline.size() && !found; ++i) {
      const std::optional<double> s = meets(polyline[i], polyline[i + 1], a, b);
      if (s && (i > segment || *s >= at)) {
        segment = i;
        at = *s;
        found = true;
      }
    }
    if (!found) return k;
  }
  return std::nullopt;
}

namespace {

/// Bounding boxes of runs of consecutive points of a polyline, each run ending on the point the
/// next one begins with (so that every segment lies in one run): most runs are far from a given
/// portal or circle, and one box test skips them. At most kMax runs, on the stack.
class PolylineRuns {
 public:
  explicit PolylineRuns(std::span<const Vec2> polyline) : points_(polyline) {
    const std::size_t segments = polyline.size() > 1 ? polyline.size() - 1 : 0;
    step_ = std::max<std::size_t>(kMinStep, (segments + kMax - 1) / kMax);
    count_ = polyline.empty() ? 0 : std::max<std::size_t>(1, (segments + step_ - 1) / step_);  // one point: one run
    for (std::size_t r = 0; r < count_; ++r) {
      Box& b = boxes_[r];
      b = {polyline[first(r)], polyline[first(r)]};
      for (std::size_t i = first(r) + 1; i <= last(r); ++i) {
        b.lo = {std::min(b.lo.x, polyline[i].x), std::min(b.lo.y, polyline[i].y)};
        b.hi = {std::max(b.hi.x, polyline[i].x), std::max(b.hi.y, polyline[i].y)};
      }
    }
  }
  [[nodiscard]] std::size_t count() const { return count_; }
  /// The first and last point of run r (indices into the polyline).
  [[nodiscard]] std::size_t first(std::size_t r) const { return r * step_; }
  [[nodiscard]] std::size_t last(std::size_t r) const { return std::min((r + 1) * step_, points_.size() - 1); }
  /// Whether run r's box meets the box [lo, hi] grown by `margin`.
  [[nodiscard]] bool near(std::size_t r, Vec2 lo, Vec2 hi, double margin) const {
    const Box& b = boxes_[r];
    return b.hi.x >= lo.x - margin && b.lo.x <= hi.x + margin && b.hi.y >= lo.y - margin && b.lo.y <= hi.y + margin;
  }

 private:
  static constexpr std::size_t kMax = 64;
  static constexpr std::size_t kMinStep = 8;
  struct Box {
    Vec2 lo, hi;
  };
  std::span<const Vec2> points_;
  std::array<Box, kMax> boxes_;
  std::size_t step_ = kMinStep;
  std::size_t count_ = 0;
};

}  // namespace

bool crosses_portals_in_order(std::span<const Vec2> polyline, std::span<const Circle> circles,
                              std::span<const Portal> portals) {
  const PolylineRuns runs(polyline);
  // Where the portal before was first met: segment index, then fraction along it (compared as a
  // pair, not summed: a sum rounds a fraction near 1 up to the next segment's start).
  std::pair<std::size_t, double> last{0, 0.0};
  for (const Portal& portal : portals) {
    const Vec2 a = circles[static_cast<std::size_t>(portal.left)].center;
    const Vec2 b = circles[static_cast<std::size_t>(portal.right)].center;
    const Vec2 lo{std::min(a.x, b.x), std::min(a.y, b.y)};
    const Vec2 hi{std::max(a.x, b.x), std::max(a.y, b.y)};
    std::optional<std::pair<std::size_t, double>> first;
    for (std::size_t r = 0; r < runs.count() && !first; ++r) {
      if (!runs.near(r, lo, hi, 0.0)) continue;
      for (std::size_t i = runs.first(r); i < runs.last(r) && !first; ++i) {
        const Vec2 p = polyline[i], q = polyline[i + 1];
        if (std::max(p.x, q.x) < lo.x || std::min(p.x, q.x) > hi.x || std::max(p.y, q.y) < lo.y ||
            std::min(p.y, q.y) > hi.y) {
          continue;
        }
        if (const std::optional<double> s = meets(p, q, a, b)) first = {i, *s};
      }
    }
    if (!first || *first < last) return false;
    last = *first;
  }
  return true;
}

namespace {

/// Whether a point of the polyline (its runs given) lies more than tolerance_m inside circle c.
bool enters(const PolylineRuns& runs, std::span<const Vec2> polyline, const Circle& c, double tolerance_m) {
  const double keep = c.radius - tolerance_m;
  if (!(keep > 0.0)) return false;
  const double keep_sq = keep * keep;
  for (std::size_t r = 0; r < runs.count(); ++r) {
    if (!runs.near(r, c.center, c.center, keep)) continue;
    for (std::size_t i = runs.first(r); i <= runs.last(r); ++i) {
      if (norm_sq(polyline[i] - c.center) < keep_sq) return true;
    }
  }
  return false;
}

}  // namespace

bool keeps_circles(std::span<const Vec2> polyline, std::span<const Circle> circles, double tolerance_m) {
  const PolylineRuns runs(polyline);
  return std::none_of(circles.begin(), circles.end(),
                      [&](const Circle& c) { return enters(runs, polyline, c, tolerance_m); });
}

void cut_circles(std::span<const Vec2> polyline, std::span<const Circle> circles, double tolerance_m,
                 std::vector<std::size_t>& cut) {
  cut.clear();
  const PolylineRuns runs(polyline);
  for (std::size_t k = 0; k < circles.size(); ++k) {
    if (enters(runs, polyline, circles[k], tolerance_m)) cut.push_back(k);
  }
}

void free_waypoints(std::span<const Circle> circles, std::span<const Portal> portals,
                    std::vector<PortalWaypoint>& out) {
  out.clear();
  std::vector<std::pair<double, double>> covered;  // Stretches of the portal's segment inside a circle.
  for (std::size_t k = 0; k < portals.size(); ++k) {
    const Vec2 a = circles[static_cast<std::size_t>(portals[k].left)].center;
    const Vec2 b = circles[static_cast<std::size_t>(portals[k].right)].center;
    const double len = distance(a, b);
    if (!(len > 0.0) || !std::isfinite(len)) continue;
    const Vec2 u = (b - a) / len;
    covered.clear();
    for (const Circle& c : circles) {
      if (!(c.radius > 0.0)) continue;
      const double t = dot(c.center - a, u);
      const double h_sq = c.radius * c.radius - norm_sq(c.center - (a + u * t));
      if (!(h_sq > 0.0)) continue;
      const double h = std::sqrt(h_sq);
      covered.emplace_back(t - h, t + h);
    }
    std::sort(covered.begin(), covered.end());
    double best = 0.0, middle = 0.0, from = 0.0;  // The longest free stretch so far, and where the next begins.
    const auto free_until = [&](double to) {
      if (to - from > best) {
        best = to - from;
        middle = 0.5 * (from + to);
      }
    };
    for (const auto& [lo, hi] : covered) {
      if (from >= len) break;
      free_until(std::min(lo, len));
      from = std::max(from, hi);
    }
    if (from < len) free_until(len);
    if (best > 0.0) out.push_back({k, a + u * middle});
  }
}

}  // namespace dynchan
