// SPDX-License-Identifier: MIT
#include "dynchan/planner/path_timing.hpp"

#include <algorithm>
#include <cmath>

namespace dynchan {

double sampled_arrival_s(const SpeedProfile& profile, const FunnelPath& path, double step_m, double v0,
                         Vec2 heading) {
  double t = 0.0;
  double v = std::clamp(v0, 0.0, profile.v_max);
  Vec2 prev_dir = normalized(heading);
  // One straight stretch of length len in direction dir (unit), after the corner from prev_dir.
  const auto drive = [&](double len, Vec2 dir) {
    v = std::min(v, profile.corner_speed_between_units(prev_dir, dir));
    const StretchTime st = drive_stretch(profile, len, v);
    t += st.time_s;
    v = st.v_out;
    prev_dir = dir;
  };
  for (const PathPiece& p : path.pieces) {
    const double len = p.length();
    if (!(len > 0.0)) continue;  // sampled as repeated points: no time, no turn
    if (p.kind == PathPiece::Kind::segment) {
      drive(len, (p.to - p.from) / len);
      continue;
    }
    // An arc sampled in n equal chords, each turning by `step` from the one before.
    const double n = sample_stretches(p, step_m);
    const double side = p.sweep_rad > 0.0 ? 1.0 : -1.0;
    const double step = side * len / p.radius / n;  // signed turn per chord (rad)
    const double chord = 2.0 * p.radius * std::sin(0.5 * std::abs(step));
    const Vec2 out = (p.from - p.center) / p.radius;  // unit, from the centre to the arc's start
    const Vec2 tangent = Vec2{-out.y, out.x} * side;
    const double c = std::cos(0.5 * step);
    const double s = std::sin(0.5 * step);
    Vec2 dir{c * tangent.x - s * tangent.y, s * tangent.x + c * tangent.y};  // the first chord's
    const double cs = std::cos(step);
    const double sn = std::sin(step);
    const double cap = profile.corner_speed_from_cos(cs);  // the corner between two chords
    drive(chord, dir);
    double left = n - 1.0;
    while (left > 0.0 && v < cap) {  // accelerating up to the corners' speed
      dir = {cs * dir.x - sn * dir.y, sn * dir.x + cs * dir.y};
      drive(chord, dir);
      left -= 1.0;
    }
    if (left > 0.0) {  // from here each chord starts at cap and takes the same time
      const StretchTime st = drive_stretch(profile, chord, cap);
      t += left * st.time_s;
      v = st.v_out;
      const double rest = left * step;  // the last chord's direction
      const double cr = std::cos(rest);
      const double sr = std::sin(rest);
      dir = {cr * dir.x - sr * dir.y, sr * dir.x + cr * dir.y};
      prev_dir = dir;
    }
  }
  return t;
}

}  // namespace dynchan
