// SPDX-License-Identifier: MIT
#include <algorithm>
#include <stdexcept>
#include <string>

#include "dynchan/planners/dc_planner.hpp"

namespace dynchan::planners {

DynamicChannelPlanner::DynamicChannelPlanner(PlannerConfig config) : config_(config) { validate(config_); }

std::vector<NamedParam> planner_config_params(const PlannerConfig& config) {
  std::vector<NamedParam> out = config_params(config);
  out.emplace_back("d_thresh", config.d_thresh());
  return out;
}

std::vector<NamedParam> DynamicChannelPlanner::params() const { return planner_config_params(config_); }

void DynamicChannelPlanner::reset(std::uint64_t /*seed*/) {
  last_scene_ = {};
  last_result_ = {};
  timing_ = {};
}

Decision DynamicChannelPlanner::decide(const Observation& obs) {
  Scene& scene = last_scene_;
  scene.robot = to_robot_state(obs.robot);
  scene.goal = obs.goal;
  scene.pedestrians.assign(obs.pedestrians.begin(), obs.pedestrians.end());
  scene.workspace = obs.workspace;
  // The planner's speed model is the robot's: its limit may not exceed the robot's. The planner
  // keeps its working memory from cycle to cycle; it is made anew only when that limit changes.
  const double v_max = std::min(config_.v_max, obs.limits.max_speed_mps);
  if (!planner_ || planner_->config().v_max != v_max) {
    PlannerConfig config = config_;
    config.v_max = v_max;
    planner_.emplace(config);
  }
  Decision d;
  if (scene.robot.position == scene.goal) {  // plan() refuses it
    d.kind = Decision::Kind::command;
    d.command = {0.0, obs.robot.steering_rad};
    d.status = DecisionStatus::at_goal;
    return d;
  }
  planner_->set_passing_timing(timing_.points, timing_.times_s);
  planner_->plan(scene, last_result_);
  if (has_path(last_result_.status)) {
    d.status = last_result_.status == PlanStatus::ok ? DecisionStatus::ok : DecisionStatus::stray_path;
    d.kind = Decision::Kind::path;
    d.path = last_result_.path;
  } else {
    d.status = DecisionStatus::no_path;
    d.kind = Decision::Kind::command;
    d.command = {0.0, obs.robot.steering_rad};  // brake and hold inside the local free circle
  }
  return d;
}

// make_planner() and planner_names() live in registry.cpp.

}  // namespace dynchan::planners
