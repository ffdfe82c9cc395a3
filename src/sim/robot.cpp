// SPDX-License-Identifier: MIT
#include "dynchan/sim/robot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dynchan::sim {
namespace {

/// State values this close outside a limit are rounding, and are clamped rather than rejected.
constexpr double limit_slack = 1e-9;
/// Longest sub-step while the steering angle is changing (s).
constexpr double max_substep_s = 0.005;
/// Cap on the number of sub-steps in one call (reached only with a very slow steering rate).
constexpr int max_substeps = 4000;

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw std::invalid_argument(std::string("RobotLimits.") + field + " must be " + rule);
}

void require_positive(double value, const char* field) {
  require(std::isfinite(value) && value > 0.0, field, "finite and > 0");
}

/// std::remainder(angle, 2 pi), without the call for an angle already within [-pi, pi], which it
/// returns unchanged (the quotient rounds to 0, also at +-pi, half of 2 pi exactly).
double wrap_angle(double angle) {
  return std::abs(angle) <= std::numbers::pi ? angle : std::remainder(angle, 2.0 * std::numbers::pi);
}

/// Whether an arc of length ds == 0 leaves `position` and `heading` (in [-pi, pi]) exactly as they
/// are: advance_arc adds signed zeros to them, which changes no value but a zero's sign.
bool standing_still(double ds, Vec2 position, double heading) {
  return ds == 0.0 && position.x != 0.0 && position.y != 0.0 && heading != 0.0;
}

/// Moves along an arc of length ds and curvature kappa, exactly; `heading` in [-pi, pi].
void advance_arc(Vec2& position, double& heading, double ds, double kappa) {
  const double dtheta = kappa * ds;
  const double half = 0.5 * dtheta;
  // sin(half) / half, with its Taylor series near zero.
  const double sinc = std::abs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double chord = ds * sinc;
  position += Vec2{std::cos(heading + half), std::sin(heading + half)} * chord;
  heading = wrap_angle(heading + dtheta);
}

/// A quantity ramping at `rate` from `from` until it reaches `to`, then holding.
struct Ramp {
  double from = 0.0;
  double to = 0.0;
  double rate = 0.0;    // signed
  double t_end = 0.0;   // time the target is reached

  Ramp(double from_, double to_, double up_rate, double down_rate) : from(from_), to(to_) {
    if (to >= from) {
      rate = up_rate;
      t_end = (to - from) / up_rate;
    } else {
      rate = -down_rate;
      t_end = (from - to) / down_rate;
    }
  }
  [[nodiscard]] double value(double t) const { return t >= t_end ? to : from + rate * t; }
  /// Integral of value() over [0, t].
  [[nodiscard]] double integral(double t) const {
    if (t <= t_end) return from * t + 0.5 * rate * t * t;
    return from * t_end + 0.5 * rate * t_end * t_end + to * (t - t_end);
  }
};

}  // namespace

void validate(const RobotLimits& limits) {
  require_positive(limits.wheelbase_m, "wheelbase_m");
  require_positive(limits.max_speed_mps, "max_speed_mps");
  require_positive(limits.max_accel_mps2, "max_accel_mps2");
  require_positive(limits.max_brake_mps2, "max_brake_mps2");
  require(std::isfinite(limits.max_steering_rad) && limits.max_steering_rad > 0.0 &&
              limits.max_steering_rad < 0.5 * std::numbers::pi,
          "max_steering_rad", "in (0, pi/2)");
  require_positive(limits.max_steering_rate_radps, "max_steering_rate_radps");
}

CarState step(const CarState& state, const Command& command, const RobotLimits& limits, double dt_s) {
  validate(limits);
  if (!is_finite(state.position) || !std::isfinite(state.heading_rad) || !std::isfinite(state.speed_mps) ||
      !std::isfinite(state.steering_rad)) {
    throw std::invalid_argument("step: the car state must be finite");
  }
  if (state.speed_mps < -limit_slack || state.speed_mps > limits.max_speed_mps + limit_slack) {
    throw std::invalid_argument("step: state speed " + std::to_string(state.speed_mps) +
                                " m/s is outside [0, max_speed_mps]");
  }
  if (std::abs(state.steering_rad) > limits.max_steering_rad + limit_slack) {
    throw std::invalid_argument("step: state steering " + std::to_string(state.steering_rad) +
                                " rad exceeds max_steering_rad");
  }
  if (std::isnan(command.speed_mps) || std::isnan(command.steering_rad)) {
    throw std::invalid_argument("step: the command is NaN");
  }
  if (!std::isfinite(dt_s) || dt_s < 0.0 || dt_s > max_step_s) {
    throw std::invalid_argument("step: dt_s must be in [0, " + std::to_string(max_step_s) + "] s, got " +
                                std::to_string(dt_s));
  }

  const double v0 = std::clamp(state.speed_mps, 0.0, limits.max_speed_mps);
  const double d0 = std::clamp(state.steering_rad, -limits.max_steering_rad, limits.max_steering_rad);
  const double v_target = std::clamp(command.speed_mps, 0.0, limits.max_speed_mps);
  const double d_target = std::clamp(command.steering_rad, -limits.max_steering_rad, limits.max_steering_rad);

  const Ramp speed(v0, v_target, limits.max_accel_mps2, limits.max_brake_mps2);
  const Ramp steer(d0, d_target, limits.max_steering_rate_radps, limits.max_steering_rate_radps);

  Vec2 position = state.position;
  double heading = wrap_angle(state.heading_rad);
  const double inv_wheelbase = 1.0 / limits.wheelbase_m;

  // Phase 1: the steering angle changes; midpoint curvature on short sub-steps, exact distance.
  const double t1 = std::min(steer.t_end, dt_s);
  if (t1 > 0.0) {
    const int n = std::clamp(static_cast<int>(std::ceil(t1 / max_substep_s)), 1, max_substeps);
    const double h = t1 / n;
    double travelled = speed.integral(0.0);  // speed.integral(ta)
    for (int i = 0; i < n; ++i) {
      const double ta = i * h;
      const double tb = (i + 1 == n) ? t1 : (i + 1) * h;
      const double travelled_b = speed.integral(tb);
      const double ds = travelled_b - travelled;
      travelled = travelled_b;
      if (standing_still(ds, position, heading)) continue;
      const double kappa = std::tan(steer.value(0.5 * (ta + tb))) * inv_wheelbase;
      advance_arc(position, heading, ds, kappa);
    }
  }
  // Phase 2: constant steering angle; one exact arc.
  if (dt_s > t1) {
    const double ds = speed.integral(dt_s) - speed.integral(t1);
    if (!standing_still(ds, position, heading)) advance_arc(position, heading, ds, std::tan(d_target) * inv_wheelbase);
  }

  CarState next;
  next.position = position;
  next.heading_rad = heading;
  next.speed_mps = std::clamp(speed.value(dt_s), 0.0, limits.max_speed_mps);
  next.steering_rad = std::clamp(steer.value(dt_s), -limits.max_steering_rad, limits.max_steering_rad);
  return next;
}

double turning_radius(double steering_rad, const RobotLimits& limits) {
  validate(limits);
  const double t = std::abs(std::tan(steering_rad));
  if (t == 0.0) return std::numeric_limits<double>::infinity();
  return limits.wheelbase_m / t;
}

double farthest_travel_m(double v0_mps, const RobotLimits& limits, double t_s) {
  const double v0 = std::clamp(v0_mps, 0.0, limits.max_speed_mps);
  const double t_up = (limits.max_speed_mps - v0) / limits.max_accel_mps2;
  if (t_s <= t_up) return v0 * t_s + 0.5 * limits.max_accel_mps2 * t_s * t_s;
  return v0 * t_up + 0.5 * limits.max_accel_mps2 * t_up * t_up + limits.max_speed_mps * (t_s - t_up);
}

RobotState to_robot_state(const CarState& state) {
  RobotState r;
  r.position = state.position;
  r.heading_rad = state.heading_rad;
  r.speed_mps = state.speed_mps;
  return r;
}

Vec2 car_velocity(const CarState& state) {
  return Vec2{std::cos(state.heading_rad), std::sin(state.heading_rad)} * state.speed_mps;
}

}  // namespace dynchan::sim
