// SPDX-License-Identifier: MIT
#include "dynchan/search/speed_profile.hpp"

#include <algorithm>
#include <cmath>

namespace dynchan {

double SpeedProfile::corner_speed(double phi_rad) const {
  const double phi = std::clamp(phi_rad, 0.0, M_PI);
  return v_max * std::max(turn_speed_floor, std::cos(0.5 * phi));
}

double SpeedProfile::corner_speed_from_cos(double cos_phi) const {
  const double c = std::clamp(cos_phi, -1.0, 1.0);
  return v_max * std::max(turn_speed_floor, std::sqrt(0.5 * (1.0 + c)));
}

double SpeedProfile::corner_speed_between(Vec2 a, Vec2 b) const {
  if (norm_sq(a) == 0.0 || norm_sq(b) == 0.0) return v_max;
  return corner_speed_from_cos(dot(a, b) / std::sqrt(norm_sq(a) * norm_sq(b)));
}

double SpeedProfile::corner_speed_between_units(Vec2 a, Vec2 b) const {
  if (norm_sq(a) == 0.0 || norm_sq(b) == 0.0) return v_max;
  return corner_speed_from_cos(dot(a, b));  // clamped to [-1, 1] there
}

StretchTime drive_stretch(const SpeedProfile& profile, double length_m, double v_in) {
  const double v_max = profile.v_max;
  const double a = profile.a_max;
  const double u = std::clamp(v_in, 0.0, v_max);
  const double length = std::max(0.0, length_m);
  // Distance needed to reach v_max from u.
  const double d_accel = (v_max * v_max - u * u) / (2.0 * a);
  if (length <= d_accel) {
    const double v_end = std::max(u, std::sqrt(u * u + 2.0 * a * length));  // u * u may underflow
    // 2 L / (u + v_end) equals (v_end - u) / a but cannot cancel to a negative time when v_end
    // rounds below u (tiny a or L); u + v_end > 0 here unless L = 0.
    return {length > 0.0 ? 2.0 * length / (u + v_end) : 0.0, v_end};
  }
  return {(v_max - u) / a + (length - d_accel) / v_max, v_max};
}

std::vector<double> time_stamps(const SpeedProfile& profile, std::span<const Vec2> points, double v0,
                                Vec2 heading) {
  std::vector<double> times(points.size(), 0.0);
  double t = 0.0;
  double v = std::clamp(v0, 0.0, profile.v_max);
  Vec2 prev_dir = normalized(heading);
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Vec2 step = points[i] - points[i - 1];
    const double len = norm(step);
    if (len > 0.0) {
      const Vec2 dir = step / len;
      // Slow down for the corner at points[i-1] (braking is taken as immediate).
      v = std::min(v, profile.corner_speed_between_units(prev_dir, dir));
      const StretchTime st = drive_stretch(profile, len, v);
      t += st.time_s;
      v = st.v_out;
      prev_dir = dir;
    }
    times[i] = t;
  }
  return times;
}

}  // namespace dynchan
