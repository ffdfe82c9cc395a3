// SPDX-License-Identifier: MIT
// Generalized Velocity Obstacles by sampling and rollout, as the paper ran the baseline.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "dynchan/planners/gvo.hpp"
#include "dynchan/planners/velocity_tracking.hpp"

namespace dynchan::planners {

std::span<const ConfigField<GvoConfig>> GvoConfig::fields() {
  static const std::array<ConfigField<GvoConfig>, 8> f{{
      {"samples", &GvoConfig::samples, "1", 1, false, 10000, "controls sampled per decision"},
      {"horizon_s", &GvoConfig::horizon_s, "s", 0, true, 60, "rollout horizon"},
      {"check_hz", &GvoConfig::check_hz, "Hz", 1e-4, false, 1000, "collision-check rate along the rollout (a step of at most 10,000 s)"},
      {"radius_m", &GvoConfig::radius_m, "m", 0, true, 1e3, "collision radius, centre to centre"},
      {"margin_m", &GvoConfig::margin_m, "m", 0, false, 1e3, "margin added to radius_m"},
      {"speed_weight", &GvoConfig::speed_weight, "1", 0, false, 1e6, "weight of the speed term of the cost"},
      {"include_preferred", &GvoConfig::include_preferred, "1", 0, false, 1,
       "1: the preferred control is a candidate too"},
      {"steering_gain", &GvoConfig::steering_gain, "rad/rad", 0, true, 1e3, "gain of the preferred steering"},
  }};
  return f;
}

namespace {

/// Collision checks along one rollout: the horizon at check_hz, at least one.
int rollout_checks(const GvoConfig& config) {
  return std::max(1, static_cast<int>(std::ceil(config.horizon_s * config.check_hz - 1e-9)));
}

}  // namespace

void validate(const GvoConfig& config) {
  validate_fields(config, "GvoConfig");
  // Each field may be within its range while together they ask for a minute per decision.
  const double checks = static_cast<double>(config.samples) * rollout_checks(config);
  if (checks > kGvoMaxChecks) {
    char what[200];
    std::snprintf(what, sizeof what,
                  "GvoConfig: samples x horizon_s x check_hz (rollout checks per pedestrian and decision) must be at "
                  "most %.0f; %d x %g x %g gives %.3g",
                  kGvoMaxChecks, config.samples, config.horizon_s, config.check_hz, checks);
    throw std::invalid_argument(what);
  }
}

GvoPlanner::GvoPlanner(GvoConfig config) : config_(config) { validate(config_); }

void GvoPlanner::reset(std::uint64_t seed) {
  rng_ = Random(seed);
  candidates_.clear();
  preferred_ = {};
}

Decision GvoPlanner::decide(const Observation& obs) {
  const sim::RobotLimits& lim = obs.limits;
  validate(lim);
  const double radius = config_.radius_m + config_.margin_m;
  const double dt = 1.0 / config_.check_hz;
  const int checks = rollout_checks(config_);
  const double horizon = checks * dt;

  // Preferred control: full speed, steering straight at the goal as if nobody were there.
  const Vec2 to_goal = obs.goal - obs.robot.position;
  const VelocityTrackingConfig steer_cfg{config_.steering_gain, 0.0};
  preferred_ = {lim.max_speed_mps, track_velocity(obs.robot, to_goal, lim, steer_cfg).steering_rad};
  if (norm(to_goal) < stand_still_mps) preferred_ = {0.0, obs.robot.steering_rad};

  // Where every pedestrian will be at each check; only those that can come within the radius
  // during the horizon matter: the robot moves at most max_speed * horizon, and a pedestrian at
  // most as far from where it is as its farthest prediction (|v| * horizon at constant velocity).
  predict_crowd(predictor_of(obs), obs.pedestrians, dt, checks, predicted_);
  relevant_.clear();
  for (std::size_t i = 0; i < obs.pedestrians.size(); ++i) {
    const Pedestrian& p = obs.pedestrians[i];
    double walk = 0.0;
    for (int k = 1; k <= checks; ++k) walk = std::max(walk, distance(predicted_.at(k, i), p.position));
    const double reach = radius + lim.max_speed_mps * horizon + walk;
    if (distance(p.position, obs.robot.position) < reach) relevant_.push_back(i);
  }

  const auto evaluate = [&](sim::Command u) {
    GvoCandidate c{u, std::numeric_limits<double>::infinity(), 0.0};
    const double dv = (u.speed_mps - preferred_.speed_mps) / lim.max_speed_mps;
    const double ds = (u.steering_rad - preferred_.steering_rad) / lim.max_steering_rad;
    c.cost = config_.speed_weight * dv * dv + ds * ds;
    if (relevant_.empty()) return c;
    sim::CarState s = obs.robot;
    for (int k = 1; k <= checks && std::isinf(c.first_collision_s); ++k) {
      s = step(s, u, lim, dt);
      for (const std::size_t i : relevant_) {
        if (distance(s.position, predicted_.at(k, i)) < radius) {
          c.first_collision_s = k * dt;
          break;
        }
      }
    }
    return c;
  };

  candidates_.clear();
  for (int i = 0; i < config_.samples; ++i) {
    const double v = rng_.uniform(0.0, lim.max_speed_mps);
    const double delta = rng_.uniform(-lim.max_steering_rad, lim.max_steering_rad);
    candidates_.push_back(evaluate({v, delta}));
  }
  if (config_.include_preferred == 1) candidates_.push_back(evaluate(preferred_));

  // Collision-free and nearest u*, else latest first collision (then nearest u*).
  const auto better = [](const GvoCandidate& a, const GvoCandidate& b) {
    if (a.first_collision_s != b.first_collision_s) return a.first_collision_s > b.first_collision_s;
    return a.cost < b.cost;
  };
  const GvoCandidate* best = &candidates_.front();
  for (const GvoCandidate& c : candidates_) {
    if (better(c, *best)) best = &c;
  }
  Decision d;
  d.kind = Decision::Kind::command;
  d.command = best->control;
  d.status = std::isinf(best->first_collision_s) ? DecisionStatus::ok : DecisionStatus::no_free_control;
  return d;
}

}  // namespace dynchan::planners
