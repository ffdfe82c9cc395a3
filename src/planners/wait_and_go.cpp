// SPDX-License-Identifier: MIT
// Wait-and-go: straight at the goal, stopping while someone is too close or on a collision course.
#include <array>
#include <cmath>

#include "dynchan/planners/wait_and_go.hpp"

namespace dynchan::planners {

std::span<const ConfigField<WaitAndGoConfig>> WaitAndGoConfig::fields() {
  static const std::array<ConfigField<WaitAndGoConfig>, 6> f{{
      {"stop_distance_m", &WaitAndGoConfig::stop_distance_m, "m", 0, true, 1e3,
       "wait while a pedestrian ahead is closer than this"},
      {"radius_m", &WaitAndGoConfig::radius_m, "m", 0, true, 1e3, "velocity-obstacle radius, centre to centre"},
      {"margin_m", &WaitAndGoConfig::margin_m, "m", 0, false, 1e3, "margin added to radius_m"},
      {"horizon_s", &WaitAndGoConfig::horizon_s, "s", 0, false, 1e3,
       "wait when going would collide within this time"},
      {"steering_gain", &WaitAndGoConfig::steering_gain, "rad/rad", 0, true, 1e3, "steering gain towards the goal"},
      {"creep_speed_mps", &WaitAndGoConfig::creep_speed_mps, "m/s", 0, false, 1e3,
       "speed while the goal lies behind the car"},
  }};
  return f;
}

void validate(const WaitAndGoConfig& config) { validate_fields(config, "WaitAndGoConfig"); }

WaitAndGoPlanner::WaitAndGoPlanner(WaitAndGoConfig config) : config_(config) { validate(config_); }

void WaitAndGoPlanner::reset(std::uint64_t /*seed*/) {}

Decision WaitAndGoPlanner::decide(const Observation& obs) {
  validate(obs.limits);
  const Vec2 here = obs.robot.position;
  const Vec2 direction = normalized(obs.goal - here);
  const Vec2 go_velocity = direction * obs.limits.max_speed_mps;
  const double radius = config_.radius_m + config_.margin_m;

  // Each pedestrian's velocity as the predictor sees it over the look-ahead (with constant
  // velocity: the observed one).
  with_effective_velocities(predictor_of(obs), obs.pedestrians, config_.horizon_s, modelled_);
  bool wait = false;
  for (const Pedestrian& p : modelled_) {
    const Vec2 rel = p.position - here;
    if (norm(rel) < config_.stop_distance_m && dot(rel, direction) > 0.0) {
      wait = true;
      break;
    }
    const auto t_go = time_to_collision(rel, go_velocity - p.velocity, radius);
    if (t_go && *t_go <= config_.horizon_s) {
      const auto t_stand = time_to_collision(rel, -p.velocity, radius);
      if (!t_stand || *t_stand > *t_go) {
        wait = true;
        break;
      }
    }
  }

  Decision d;
  d.kind = Decision::Kind::command;
  d.command = track_velocity(obs.robot, go_velocity, obs.limits, config_.tracking());
  if (norm(go_velocity) == 0.0) d.command = {0.0, obs.robot.steering_rad};
  if (wait) d.command.speed_mps = 0.0;
  d.status = wait ? DecisionStatus::wait : DecisionStatus::go;
  return d;
}

}  // namespace dynchan::planners
