// SPDX-License-Identifier: MIT
#include "dynchan/sim/crowd_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynchan/planner/plan.hpp"  // kMaxSceneValue

namespace dynchan::sim {

DatasetCrowd::DatasetCrowd(Dataset dataset) : dataset_(std::move(dataset)) {
  // What every planner refuses in a scene is refused here once, not trial by trial.
  const auto refuse = [&](const char* what, double value) {
    char text[160];
    std::snprintf(text, sizeof text, what, value);
    throw std::invalid_argument("data set " + dataset_.name() + ": " + text);
  };
  const Workspace& b = dataset_.bbox();
  const double reach = std::max({std::abs(b.min.x), std::abs(b.min.y), std::abs(b.max.x), std::abs(b.max.y)});
  if (!(reach <= kMaxSceneValue)) refuse("positions reach %g m from the origin, beyond the planners' +-1e9 m", reach);
  // The paper's trials run between midpoints of the workspace's sides: a workspace of no width or
  // no height gives trials whose start is their goal.
  if (!(b.max.x > b.min.x)) refuse("every position has the same x (%g): the workspace has no width", b.min.x);
  if (!(b.max.y > b.min.y)) refuse("every position has the same y (%g): the workspace has no height", b.min.y);
  for (const Track& track : dataset_.tracks()) {
    for (std::size_t i = 1; i < track.samples.size(); ++i) {
      const TrackSample& a = track.samples[i - 1];
      const TrackSample& c = track.samples[i];
      const double speed = distance(a.position, c.position) / (c.t_s - a.t_s);
      if (!(speed <= kMaxSceneValue)) refuse("a pedestrian moves at %g m/s, beyond the planners' +-1e9 m/s", speed);
    }
  }
}

void DatasetCrowd::observe(double t_s, std::vector<Pedestrian>& out) const {
  dataset_.observe(wrap_time(dataset_, t_s), out);
}

SyntheticCrowdSource::SyntheticCrowdSource(const SyntheticCrowdConfig& config, std::uint64_t seed)
    : crowd_(config, seed) {}

void SyntheticCrowdSource::observe(double t_s, std::vector<Pedestrian>& out) const {
  out = crowd_.observe(std::clamp(t_s, 0.0, crowd_.config().duration_s));
}

}  // namespace dynchan::sim
