// SPDX-License-Identifier: MIT
// dc-static: the Dynamic Channel planner with pedestrian motion ignored (the ablation).
#include "dynchan/planners/dc_static.hpp"

namespace dynchan::planners {

StaticChannelPlanner::StaticChannelPlanner(PlannerConfig config) : inner_(config) {}

Decision StaticChannelPlanner::decide(const Observation& observation) {
  frozen_.assign(observation.pedestrians.begin(), observation.pedestrians.end());
  for (Pedestrian& p : frozen_) p.velocity = {};  // every gate at the present, every circle at r_base
  Observation frozen = observation;
  frozen.pedestrians = frozen_;
  return inner_.decide(frozen);
}

}  // namespace dynchan::planners
