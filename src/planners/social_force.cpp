// SPDX-License-Identifier: MIT
// The social force model (Helbing and Molnar 1995) for the robot: relaxation towards the desired
// velocity plus exponential repulsion from each pedestrian, integrated into a velocity.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "dynchan/planners/social_force.hpp"

namespace dynchan::planners {

std::span<const ConfigField<SocialForceConfig>> SocialForceConfig::fields() {
  static const std::array<ConfigField<SocialForceConfig>, 12> f{{
      {"relaxation_time_s", &SocialForceConfig::relaxation_time_s, "s", 0, true, 1e3,
       "relaxation time tau towards the desired velocity"},
      {"repulsion_mps2", &SocialForceConfig::repulsion_mps2, "m/s^2", 0, false, 1e4, "repulsion strength A"},
      {"repulsion_range_m", &SocialForceConfig::repulsion_range_m, "m", 0.01, false, 1e3, "repulsion range B (below 1 cm exp((r - d) / B) overflows)"},
      {"radius_m", &SocialForceConfig::radius_m, "m", 0, true, 1e3, "combined radius r, centre to centre"},
      {"margin_m", &SocialForceConfig::margin_m, "m", 0, false, 1e3, "margin added to radius_m"},
      {"anisotropy", &SocialForceConfig::anisotropy, "1", 0, false, 1, "weight lambda of a pedestrian behind"},
      {"side_bias", &SocialForceConfig::side_bias, "1", 0, false, 1e3, "sideways share of the repulsion"},
      {"anticipation_s", &SocialForceConfig::anticipation_s, "s", 0, false, 60,
       "repulsion evaluated where the two are closest within this time; 0: now"},
      {"interaction_range_m", &SocialForceConfig::interaction_range_m, "m", 0, true, 1e4,
       "pedestrians farther are ignored"},
      {"time_step_s", &SocialForceConfig::time_step_s, "s", 0, true, 10, "integration step of the first decision"},
      {"steering_gain", &SocialForceConfig::steering_gain, "rad/rad", 0, true, 1e3, "velocity tracking steering gain"},
      {"creep_speed_mps", &SocialForceConfig::creep_speed_mps, "m/s", 0, false, 1e3,
       "velocity tracking speed when the velocity points behind"},
  }};
  return f;
}

void validate(const SocialForceConfig& config) { validate_fields(config, "SocialForceConfig"); }

Vec2 social_force(Vec2 position, Vec2 velocity, double heading_rad, Vec2 goal, std::span<const Pedestrian> pedestrians,
                  double max_speed, const SocialForceConfig& c) {
  validate(c);
  if (!is_finite(position) || !is_finite(velocity) || !std::isfinite(heading_rad) || !is_finite(goal) ||
      !(std::isfinite(max_speed) && max_speed >= 0.0)) {
    throw std::invalid_argument("social_force: robot state, goal and max_speed must be finite");
  }
  Vec2 force = (normalized(goal - position) * max_speed - velocity) / c.relaxation_time_s;
  const Vec2 motion = norm(velocity) > stand_still_mps ? normalized(velocity)
                                                       : Vec2{std::cos(heading_rad), std::sin(heading_rad)};
  const Vec2 right = -perp(motion);
  const double r = c.radius_m + c.margin_m;
  for (const Pedestrian& p : pedestrians) {
    const Vec2 away_now = position - p.position;
    const double d_now = norm(away_now);
    if (!std::isfinite(d_now) || !is_finite(p.velocity)) {
      throw std::invalid_argument("social_force: pedestrian state must be finite");
    }
    if (d_now >= c.interaction_range_m) continue;
    // Where the two will be closest within the anticipation time (now, when it is 0).
    const Vec2 v_rel = velocity - p.velocity;
    const double v_rel_sq = norm_sq(v_rel);
    const double t_close =
        v_rel_sq > 0.0 ? std::clamp(-dot(away_now, v_rel) / v_rel_sq, 0.0, c.anticipation_s) : 0.0;
    const Vec2 away = away_now + v_rel * t_close;
    const double d = norm(away);
    // Dead on course (or on top of each other) the normal is undefined: pass on the right.
    Vec2 n;
    if (d > 0.0) {
      n = away / d;
    } else {
      const Vec2 along = v_rel_sq > 0.0 ? normalized(v_rel) : motion;
      n = -perp(along);
    }
    const double cos_phi = d_now > 0.0 ? -dot(away_now / d_now, motion) : 1.0;  // 1: straight ahead
    const double w = c.anisotropy + (1.0 - c.anisotropy) * 0.5 * (1.0 + cos_phi);
    const double magnitude = c.repulsion_mps2 * std::exp((r - d) / c.repulsion_range_m);
    // Pedestrians ahead are passed on the right: the sideways share grows with cos phi.
    force += (n * w + right * (c.side_bias * std::max(0.0, cos_phi))) * magnitude;
  }
  return force;
}

SocialForcePlanner::SocialForcePlanner(SocialForceConfig config) : config_(config) { validate(config_); }

void SocialForcePlanner::reset(std::uint64_t /*seed*/) {
  velocity_ = {};
  last_time_s_.reset();
}

Decision SocialForcePlanner::decide(const Observation& obs) {
  validate(obs.limits);
  if (!std::isfinite(obs.time_s)) throw std::invalid_argument("social-force: observation time must be finite");
  const double v_max = obs.limits.max_speed_mps;
  double dt = config_.time_step_s;
  if (!last_time_s_) {
    velocity_ = car_velocity(obs.robot);
  } else {
    dt = std::clamp(obs.time_s - *last_time_s_, 0.0, 10.0);
  }
  last_time_s_ = obs.time_s;
  const Vec2 f =
      social_force(obs.robot.position, velocity_, obs.robot.heading_rad, obs.goal, obs.pedestrians, v_max, config_);
  velocity_ += f * dt;
  if (norm(velocity_) > v_max) velocity_ = normalized(velocity_) * v_max;
  Decision d;
  d.kind = Decision::Kind::command;
  d.command = track_velocity(obs.robot, velocity_, obs.limits, config_.tracking());
  d.status = DecisionStatus::ok;
  return d;
}

}  // namespace dynchan::planners
