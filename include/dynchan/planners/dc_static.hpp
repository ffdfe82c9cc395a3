// SPDX-License-Identifier: MIT
// dc-static: the ablation of the Dynamic Channel planner.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/planner.hpp"

namespace dynchan::planners {

/// The Dynamic Channel planner shown the crowd with every velocity set to zero: every gate is
/// checked at the present and every circle keeps its base radius. Same config as "dc".
class StaticChannelPlanner final : public Planner {
 public:
  explicit StaticChannelPlanner(PlannerConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "dc-static"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return inner_.params(); }
  void reset(std::uint64_t seed) override { inner_.reset(seed); }
  Decision decide(const Observation& observation) override;
  /// The wrapped planner (its last scene has the frozen crowd).
  [[nodiscard]] const DynamicChannelPlanner& inner() const { return inner_; }

 private:
  DynamicChannelPlanner inner_;
  std::vector<Pedestrian> frozen_;
};

}  // namespace dynchan::planners
