// SPDX-License-Identifier: MIT
// dc-paper: the Dynamic Channel planner as the paper describes it, behind the Planner interface,
// and PlannerConfig by name.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::planners {

/// The Dynamic Channel planner behind the Planner interface. When plan() reports no_path the robot
/// brakes to a stop and holds, steering unchanged: it stands inside its local free circle (the
/// circumcircle of the Delaunay face it occupies, which no pedestrian centre enters) and replans
/// next cycle.
class DynamicChannelPlanner final : public Planner {
 public:
  explicit DynamicChannelPlanner(PlannerConfig config = {});
  [[nodiscard]] std::string_view name() const override { return "dc-paper"; }
  [[nodiscard]] std::vector<NamedParam> params() const override;
  void reset(std::uint64_t seed) override;
  Decision decide(const Observation& observation) override;
  /// The scene and result of the last cycle (for rendering and replays).
  [[nodiscard]] const Scene& last_scene() const { return last_scene_; }
  [[nodiscard]] const PlanResult& last_result() const { return last_result_; }
  [[nodiscard]] const PlannerConfig& config() const { return config_; }
  /// The timing the next plans read passing times from (ChannelPlanner::set_passing_timing);
  /// an empty path clears it.
  void set_passing_timing(const TimedPath& timing) { timing_ = timing; }

 private:
  PlannerConfig config_;
  std::optional<ChannelPlanner> planner_;  // config_ with v_max capped at the robot's limit
  Scene last_scene_;
  PlanResult last_result_;
  TimedPath timing_;
};

/// Every config value of PlannerConfig by name (plus d_thresh).
std::vector<NamedParam> planner_config_params(const PlannerConfig& config);

/// PlannerConfig defaults overridden by name; throws std::invalid_argument naming `planner` for an
/// unknown name or the derived d_thresh (range checks happen when the planner validates it).
PlannerConfig dc_config(std::string_view planner, std::span<const NamedParam> overrides);

}  // namespace dynchan::planners
