// SPDX-License-Identifier: MIT
// Speed planning along a given path: when to slow down, wait or speed up so that the robot keeps
// its clearance from every predicted pedestrian, within its speed and acceleration limits. An exact
// search of the path's distance-time plane on a grid (docs/design.md, "Speed planning").
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/planner/predicted_crowd.hpp"
#include "dynchan/timed_path.hpp"

namespace dynchan {

/// How the speed planner keeps its distance, how far ahead it looks and how fine its grid is.
struct SpeedPlanConfig {
  /// Centre-to-centre distance kept from every predicted pedestrian at look-ahead 0 (m); the
  /// trials count a collision below 1 m. [Limit: 0 < x <= 1e3]
  double clearance_m = 1.3;
  /// Added to the clearance per second of look-ahead, as the prediction's error grows (m/s): the
  /// constant-velocity prediction is off by 0.26 m (median) and 0.68 m (90th percentile) after
  /// 2 s. [Limit: 0 <= x <= 1e3]
  double clearance_growth_mps = 0.3;
  /// How far ahead the profile is planned (s); the grid ends at the last step within it.
  /// [Limit: resolution_s <= x <= 600]
  double horizon_s = 5.0;
  /// Time step of the grid (s). Speed levels are min(accel, brake) * resolution_s apart.
  /// [Limit: 1e-3 <= x <= 10]
  double resolution_s = 0.1;

  /// The fields by name, with unit, range and documentation.
  static std::span<const ConfigField<SpeedPlanConfig>> fields();
};

/// The robot's longitudinal limits along the path.
struct SpeedLimits {
  double v_max_mps = 1.2;   ///< Speed limit (m/s). [Limit: 0 < x <= 1e3]
  double accel_mps2 = 1.0;  ///< Largest acceleration (m/s^2). [Limit: 0 < x <= 1e3]
  double brake_mps2 = 2.0;  ///< Largest deceleration (m/s^2). [Limit: 0 < x <= 1e3]

  /// The fields by name, with unit and range.
  static std::span<const ConfigField<SpeedLimits>> fields();
};

/// Throws std::invalid_argument naming the first field out of its range.
void validate(const SpeedPlanConfig& config);
/// Throws std::invalid_argument naming the first field out of its range.
void validate(const SpeedLimits& limits);

/// The grid the search runs on. Times are k * dt_s, k = 0..steps. After the first step speeds are
/// levels j * dv_mps, j = 0..top_level, and one step changes the level by at most up_levels
/// (accelerating) or down_levels (braking); the speed changes linearly within a step, so a step
/// from level i to level j advances (i + j) cells of cell_m, and every distance after the first
/// step is offset_m + n * cell_m, offset_m = v0 * dt_s / 2 (the first step goes from v0, which
/// need not be a level, to any level within the limits).
struct SpeedGrid {
  double dt_s = 0.0;      ///< Time step (s).
  int steps = 0;          ///< Steps to the horizon.
  double dv_mps = 0.0;    ///< Speed between levels: min(accel, brake) * dt_s (m/s).
  int top_level = 0;      ///< Highest level: v_max / dv, rounded down.
  int up_levels = 0;      ///< Levels one step may gain: accel / min(accel, brake), rounded down.
  int down_levels = 0;    ///< Levels one step may lose: brake / min(accel, brake), rounded down.
  double cell_m = 0.0;    ///< Distance cell dv * dt / 2 (m).
};

/// The grid for these limits and this config. Throws std::invalid_argument when either is out of
/// range, or when the grid would be too large (more than kMaxSpeedPlanSteps steps or
/// kMaxSpeedLevels levels).
SpeedGrid speed_grid(const SpeedLimits& limits, const SpeedPlanConfig& config);

/// Most steps a grid may have (horizon_s / resolution_s).
inline constexpr int kMaxSpeedPlanSteps = 10'000;
/// Most speed levels a grid may have (v_max / (min(accel, brake) * resolution_s)).
inline constexpr int kMaxSpeedLevels = 1'000;
/// Most words of 64 cells the search may keep (steps x levels x distance cells / 64).
inline constexpr double kMaxSpeedPlanWords = 1 << 24;

/// What the returned profile achieves.
enum class SpeedPlanStatus {
  reaches_end,       ///< Comes to rest at the path's end and stays there, conflict-free to the horizon.
  clear_to_horizon,  ///< Conflict-free to the horizon without reaching the end.
  conflict,          ///< No profile on the grid is conflict-free; this one's first conflict is the latest.
};

/// "reaches_end", "clear_to_horizon" or "conflict".
std::string_view to_string(SpeedPlanStatus status);

/// A speed profile along the path, and the time-stamped path it implies.
struct SpeedPlan {
  SpeedPlanStatus status = SpeedPlanStatus::conflict;
  double dt_s = 0.0;                 ///< Time step of the profile (s).
  std::vector<double> s_m;           ///< Distance along the path at k * dt_s, k = 0..steps (m).
  std::vector<double> v_mps;         ///< Speed at k * dt_s (m/s).
  /// When the robot comes to rest at the end, to stay there to the horizon (s): always set for
  /// reaches_end, and for conflict when only conflicts before clear_from_s stand in the way.
  std::optional<double> arrival_s;
  std::optional<double> conflict_s;  ///< conflict: this profile's first predicted conflict (s).
  /// conflict at t = 0 (the robot already within someone's clearance): the earliest time from which
  /// a profile is conflict-free to the horizon, when one is; this profile is, and is the best of
  /// those by the objective (s).
  std::optional<double> clear_from_s;
  double command_speed_mps = 0.0;    ///< v(dt_s): the speed to command for the next step (m/s).
  /// Where the robot is when: every grid time's point, and every path vertex passed, up to the
  /// arrival (reaches_end) or the horizon.
  TimedPath path;
};

/// Plans the speed along `path` (a polyline, the robot at its first point; repeated points allowed)
/// for a robot moving at v0_mps, against the predicted crowd. The robot may not pass the path's end:
/// every state of the profile can still stop before it (when it cannot even by braking at once, the
/// path is continued straight along its last segment to where it can). A pedestrian conflicts with
/// the robot at grid time t when their distance is below clearance_m + clearance_growth_mps * t;
/// positions between the crowd's rows are interpolated linearly. Objective: the earliest arrival at
/// the end; otherwise the greatest distance at the horizon, ties broken towards the lower final
/// speed; otherwise the latest first conflict (ties: the lowest, then the farthest state before it,
/// then braking at once). When the robot is within someone's clearance already at t = 0, every
/// profile conflicts then: the one returned is conflict-free from the earliest step that any can be
/// (clear_from_s), and the best by the objective from there. Exact on the grid (SpeedGrid).
/// Throws std::invalid_argument for an empty path, non-finite or huge (> 1e9) numbers, v0 outside
/// [0, v_max] (beyond a relative rounding of 1e-9, taken as v_max), a malformed crowd or one whose
/// prediction ends before the horizon, or an invalid config.
SpeedPlan plan_speed(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits,
                     const PredictedCrowd& crowd, const SpeedPlanConfig& config = {});

/// plan_speed() for a robot that replans at a high rate: the working memory kept from call to call.
/// Results equal plan_speed()'s. Not thread-safe: one SpeedPlanner per thread.
class SpeedPlanner {
 public:
  /// Throws std::invalid_argument when the config is out of range.
  explicit SpeedPlanner(const SpeedPlanConfig& config = {});
  ~SpeedPlanner();
  SpeedPlanner(SpeedPlanner&&) noexcept;
  SpeedPlanner& operator=(SpeedPlanner&&) noexcept;
  SpeedPlanner(const SpeedPlanner&) = delete;
  SpeedPlanner& operator=(const SpeedPlanner&) = delete;

  [[nodiscard]] const SpeedPlanConfig& config() const { return config_; }
  /// Plans as plan_speed() does, into `out` (its vectors' storage reused).
  void plan(std::span<const Vec2> path, double v0_mps, const SpeedLimits& limits, const PredictedCrowd& crowd,
            SpeedPlan& out);

 private:
  struct Workspace;
  SpeedPlanConfig config_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace dynchan
