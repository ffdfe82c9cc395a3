// SPDX-License-Identifier: MIT
// The speed planner: a breadth-first sweep of the path's distance-time plane in which the distances
// reachable at one time and one speed level are a bitset, and a step is shifts, ORs and one AND
// with the cells that step leaves free (docs/design.md, "Speed planning").
#include "dynchan/search/speed_plan.hpp"

#include <array>
#include <stdexcept>

#include "dynchan/tolerances.hpp"
#include "speed_plan_stages.hpp"

namespace dynchan {

using namespace speed_plan_detail;

namespace {

/// Largest value of each speed limit (m/s, m/s^2).
constexpr double kMaxLimit = 1e3;

void validate_input(std::span<const Vec2> path, double v0, const SpeedLimits& limits, const PredictedCrowd& crowd,
                    const SpeedGrid& g) {
  if (path.empty()) throw std::invalid_argument("speed plan: the path has no points");
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!is_finite(path[i]) || std::abs(path[i].x) > kMaxValue || std::abs(path[i].y) > kMaxValue) {
      throw std::invalid_argument("speed plan: path point " + std::to_string(i) + " is not finite or beyond 1e9 m");
    }
  }
  if (!std::isfinite(v0) || v0 < 0.0 || v0 > limits.v_max_mps * (1.0 + kLevelSlack)) {
    throw std::invalid_argument("speed plan: v0 = " + number(v0) + " m/s is outside [0, v_max_mps = " +
                                number(limits.v_max_mps) + "]");
  }
  if (!std::isfinite(crowd.dt_s) || crowd.dt_s <= 0.0 || crowd.steps < 0) {
    throw std::invalid_argument("speed plan: the predicted crowd's dt_s must be > 0 and steps >= 0");
  }
  const double rows = static_cast<double>(crowd.steps) + 1.0;
  if (static_cast<double>(crowd.positions.size()) != rows * static_cast<double>(crowd.count)) {
    throw std::invalid_argument("speed plan: the predicted crowd holds " + std::to_string(crowd.positions.size()) +
                                " positions, not (steps + 1) * count");
  }
  if (crowd.count > 0 && crowd.steps * crowd.dt_s < g.steps * g.dt_s - tol::time_s) {
    throw std::invalid_argument("speed plan: the prediction ends at " + number(crowd.steps * crowd.dt_s) +
                                " s, before the horizon's last step at " + number(g.steps * g.dt_s) + " s");
  }
}

}  // namespace

std::span<const ConfigField<SpeedPlanConfig>> SpeedPlanConfig::fields() {
  using C = SpeedPlanConfig;
  static const std::array<ConfigField<C>, 4> fields{{
      {"clearance_m", &C::clearance_m, "m", 0.0, true, 1e3,
       "centre-to-centre distance kept from every predicted pedestrian at look-ahead 0"},
      {"clearance_growth_mps", &C::clearance_growth_mps, "m/s", 0.0, false, 1e3,
       "added to the clearance per second of look-ahead"},
      {"horizon_s", &C::horizon_s, "s", 0.0, true, 600.0, "how far ahead the profile is planned"},
      {"resolution_s", &C::resolution_s, "s", 1e-3, false, 10.0, "time step of the grid"},
  }};
  return fields;
}

std::span<const ConfigField<SpeedLimits>> SpeedLimits::fields() {
  using L = SpeedLimits;
  static const std::array<ConfigField<L>, 3> fields{{
      {"v_max_mps", &L::v_max_mps, "m/s", 0.0, true, kMaxLimit, "speed limit"},
      {"accel_mps2", &L::accel_mps2, "m/s^2", 0.0, true, kMaxLimit, "largest acceleration"},
      {"brake_mps2", &L::brake_mps2, "m/s^2", 0.0, true, kMaxLimit, "largest deceleration"},
  }};
  return fields;
}

void validate(const SpeedPlanConfig& config) {
  validate_fields(config, "SpeedPlanConfig");
  if (config.horizon_s < config.resolution_s) {
    throw std::invalid_argument("SpeedPlanConfig.horizon_s = " + number(config.horizon_s) +
                                " is shorter than one step (resolution_s = " + number(config.resolution_s) + ")");
  }
}

void validate(const SpeedLimits& limits) { validate_fields(limits, "SpeedLimits"); }

SpeedGrid speed_grid(const SpeedLimits& limits, const SpeedPlanConfig& config) {
  validate(config);
  validate(limits);
  SpeedGrid g;
  g.dt_s = config.resolution_s;
  const double steps = std::floor(config.horizon_s / g.dt_s + kLevelSlack);
  if (steps > kMaxSpeedPlanSteps) {
    throw std::invalid_argument("SpeedPlanConfig.horizon_s / resolution_s = " + number(steps) + " steps exceeds " +
                                std::to_string(kMaxSpeedPlanSteps));
  }
  g.steps = static_cast<int>(steps);
  const double a_unit = std::min(limits.accel_mps2, limits.brake_mps2);
  g.dv_mps = a_unit * g.dt_s;
  const double levels = std::floor(limits.v_max_mps / g.dv_mps + kLevelSlack);
  if (levels > kMaxSpeedLevels) {
    throw std::invalid_argument("SpeedLimits.v_max_mps / (min(accel, brake) * resolution_s) = " + number(levels) +
                                " speed levels exceeds " + std::to_string(kMaxSpeedLevels));
  }
  if (levels < 1.0) {
    throw std::invalid_argument("SpeedLimits.v_max_mps = " + number(limits.v_max_mps) +
                                " is below one speed level (min(accel, brake) * resolution_s = " + number(g.dv_mps) +
                                " m/s)");
  }
  g.top_level = static_cast<int>(levels);
  g.up_levels = static_cast<int>(std::floor(limits.accel_mps2 / a_unit + kLevelSlack));
  g.down_levels = static_cast<int>(std::floor(limits.brake_mps2 / a_unit + kLevelSlack));
  g.cell_m = g.dv_mps * g.dt_s / 2.0;
  // The distance cells reachable within the horizon: at most 2 * top_level per step.
  const double cells = 2.0 * g.top_level * static_cast<double>(g.steps) + 2.0;
  const double words = static_cast<double>(g.steps + 1) * (g.top_level + 1) * std::ceil(cells / kWordBits);
  if (words > kMaxSpeedPlanWords) {
    throw std::invalid_argument("SpeedPlanConfig.resolution_s = " + number(g.dt_s) +
                                " makes the grid too large for the horizon and limits (" + number(words) +
                                " words of 64 cells, at most " + number(kMaxSpeedPlanWords) + ")");
  }
  return g;
}

std::string_view to_string(SpeedPlanStatus status) {
  switch (status) {
    case SpeedPlanStatus::reaches_end: return "reaches_end";
    case SpeedPlanStatus::clear_to_horizon: return "clear_to_horizon";
    case SpeedPlanStatus::conflict: return "conflict";
  }
  return "unknown";
}

SpeedPlanner::SpeedPlanner(const SpeedPlanConfig& config) : config_(config), ws_(std::make_unique<Workspace>()) {
  validate(config_);
}
SpeedPlanner::~SpeedPlanner() = default;
SpeedPlanner::SpeedPlanner(SpeedPlanner&&) noexcept = default;
SpeedPlanner& SpeedPlanner::operator=(SpeedPlanner&&) noexcept = default;

SpeedPlan plan_speed(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits,
                     const PredictedCrowd& crowd, const SpeedPlanConfig& config) {
  SpeedPlanner planner(config);
  SpeedPlan out;
  planner.plan(path, v0_mps, limits, crowd, out);
  return out;
}

void SpeedPlanner::plan(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits,
                        const PredictedCrowd& crowd, SpeedPlan& out) {
  if (!ws_) throw std::logic_error("SpeedPlanner: plan() on a moved-from planner");
  Workspace& ws = *ws_;
  ws.g = speed_grid(limits, config_);
  validate_input(path, v0_mps, limits, crowd, ws.g);
  ws.config = config_;
  ws.crowd = &crowd;
  ws.prepare(path, std::min(v0_mps, limits.v_max_mps), limits);  // a rounding above v_max is v_max
  ws.prepare_crowd();
  const Workspace::Outcome outcome = ws.search();
  ws.trace_back(outcome);
  ws.write(outcome, out);
}

}  // namespace dynchan
