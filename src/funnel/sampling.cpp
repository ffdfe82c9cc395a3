// SPDX-License-Identifier: MIT
// The pieces of a path, and sampling them into a polyline.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/funnel/funnel.hpp"

namespace dynchan {

double PathPiece::length() const {
  if (kind == Kind::segment) return distance(from, to);
  return std::abs(sweep_rad) * radius;
}

Vec2 PathPiece::point_at(double s) const {
  const double len = length();
  if (!(len > 0.0)) return from;
  s = std::clamp(s, 0.0, len);
  if (s >= len) return to;
  if (kind == Kind::segment) return lerp(from, to, s / len);
  const double angle = (sweep_rad > 0.0 ? 1.0 : -1.0) * s / radius;
  const double c = std::cos(angle);
  const double sn = std::sin(angle);
  const Vec2 a = from - center;
  return center + Vec2{c * a.x - sn * a.y, sn * a.x + c * a.y};
}

double sample_stretches(const PathPiece& p, double step_m) {
  // Along an arc, samples are also at most a quarter turn apart: the chord of an arc of more than
  // half a turn (a tight U-turn round a small circle, shorter than step_m) passes the circle's
  // centre on the wrong side, and the sampled path would miss the gates that end there.
  constexpr double kMaxSampleTurnRad = 0.5 * std::numbers::pi;
  const double by_turn = p.kind == PathPiece::Kind::arc ? std::ceil(std::abs(p.sweep_rad) / kMaxSampleTurnRad) : 1.0;
  return std::max({1.0, std::ceil(p.length() / step_m), by_turn});
}

std::vector<Vec2> sample_path(const FunnelPath& path, double step_m) {
  if (!(step_m > 0.0) || !std::isfinite(step_m)) {
    throw std::invalid_argument("sample_path: step_m must be a positive finite number, got " +
                                std::to_string(step_m));
  }
  constexpr double kMaxSamples = 5e7;
  double count = 1.0;
  for (const PathPiece& p : path.pieces) count += sample_stretches(p, step_m) + 1.0;
  if (!(count <= kMaxSamples)) {
    throw std::invalid_argument("sample_path: step_m = " + std::to_string(step_m) +
                                " m would give more than 5e7 samples");
  }
  std::vector<Vec2> out;
  if (path.pieces.empty()) return out;
  out.reserve(static_cast<std::size_t>(count));
  out.push_back(path.pieces.front().from);
  for (const PathPiece& p : path.pieces) {
    const double len = p.length();
    const auto n = static_cast<std::size_t>(sample_stretches(p, step_m));
    for (std::size_t k = 1; k < n; ++k) {
      out.push_back(p.point_at(len * static_cast<double>(k) / static_cast<double>(n)));
    }
    out.push_back(p.to);
  }
  return out;
}

}  // namespace dynchan
