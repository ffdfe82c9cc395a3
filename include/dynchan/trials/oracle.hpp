// SPDX-License-Identifier: MIT
// The omniscient oracle: the reference upper bound of the trial protocol, not a robot planner.
// It knows every pedestrian's whole future in the replay and asks whether a point robot of speed
// at most max_speed_mps (any heading change, any acceleration: the car's kinematics ignored) can go
// from the trial's start to within goal_tolerance_m of its goal, never within collision_distance_m
// of a pedestrian centre at the instants the simulator checks (every control cycle from t = 0),
// before the time limit; and if so, how fast. Every success of a robot with that speed limit under
// the same protocol is a success of the oracle's exact problem. Never a baseline to beat.
//
// How: the reachable set is propagated one control cycle at a time on a grid of cell_m cells, each
// reached cell holding one reachable point (its witness, kept as close to the cell's centre as the
// moves allow): a cell is reached at cycle k+1 when a point within max_speed_mps / control_hz of a
// witness of cycle k lies in it, clear of every pedestrian at that instant. Every witness is a
// truly reachable point, so the oracle is conservative: its successes are real (the path is checked
// again against the crowd) and its travel times are upper bounds of the exact minimum; what it can
// miss is a passage narrower than about a cell (docs/design.md measures how much).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dynchan/config/config_fields.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::sim {

/// The name `dynchan sim --planner` and the bench give the oracle.
inline constexpr std::string_view kOracleName = "oracle";

/// Cells around the workspace beyond collision_distance_m: every useful detour lies within the
/// workspace grown by collision_distance_m (docs/design.md); these cells only round it outwards.
inline constexpr int kOracleMarginCells = 4;

/// Coarser searches run first, on cells 2^k times cell_m for k = kOracleCoarseLevels..1 (those
/// of at most kOracleCoarsestCellM): each path found bounds the next finer search.
inline constexpr int kOracleCoarseLevels = 2;
inline constexpr double kOracleCoarsestCellM = 0.4;

/// Largest grid the oracle builds (cells): about 40 bytes a cell, so 2 GB at most.
inline constexpr double kOracleMaxCells = 5e7;

/// The oracle's resolution.
struct OracleConfig {
  double cell_m = 0.05;  ///< Grid cell size (m); one witness per cell. [Limit: 0.001 <= x <= 1]

  /// The fields by name, with unit and range.
  static std::span<const ConfigField<OracleConfig>> fields();
};

/// Throws std::invalid_argument naming the field out of range.
void validate(const OracleConfig& config);

/// The oracle's parameters by name, for reports.
std::vector<NamedParam> oracle_params(const OracleConfig& config);

/// OracleConfig defaults overridden by name; throws std::invalid_argument for an unknown name or a
/// value out of range.
OracleConfig oracle_config(std::span<const NamedParam> overrides);

/// The oracle's grid: cell (i, j) is [origin.x + i cell_m, origin.x + (i+1) cell_m) x [origin.y + j
/// cell_m, ...), over the workspace grown by collision_distance_m and kOracleMarginCells cells and
/// holding the start and the goal's tolerance disc.
struct OracleGrid {
  Vec2 origin;         ///< Lower-left corner (m).
  double cell_m = 0.0; ///< Cell size (m).
  int columns = 0;     ///< Cells along x.
  int rows = 0;        ///< Cells along y.
  /// Centre of cell (i, j) (m).
  [[nodiscard]] Vec2 centre(int i, int j) const { return {origin.x + (i + 0.5) * cell_m, origin.y + (j + 0.5) * cell_m}; }
};

/// The grid solve_oracle() searches for this trial; throws std::invalid_argument beyond
/// kOracleMaxCells cells.
OracleGrid oracle_grid(const Workspace& workspace, const TrialSpec& spec, const SimConfig& sim, const OracleConfig& config);

/// What the oracle found for one trial.
struct OracleSolution {
  /// success: the goal is reached; collision: no robot of that speed avoids a collision (the start
  /// is blocked at t = 0, or every reachable point is blocked at some instant); timeout: a robot
  /// can stay clear but not reach the goal within the time limit.
  Outcome outcome = Outcome::timeout;
  int cycles = 0;               ///< The control cycle at which the trial ends (its time: cycles / control_hz).
  std::vector<Vec2> positions;  ///< success: a shortest-time path, the position at every cycle 0..cycles.
  std::string reason;           ///< collision and timeout: why.
  /// collision: a point the robot can be at just before, and the pedestrian who then blocks it
  /// (the start and its nearest pedestrian when the start is blocked), for the collision's class.
  Vec2 hit_point;
  Pedestrian hit_pedestrian;
  std::size_t grid_cells = 0;   ///< Cells of the grid searched.
  std::size_t witnesses = 0;    ///< Reached cells (witness changes) over the whole search.
};

/// Solves one trial. Throws std::invalid_argument for a bad config or a grid beyond kOracleMaxCells.
OracleSolution solve_oracle(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim,
                            const OracleConfig& config = {});

/// One trial scored like run_trial() scores a planner's: travel_time_s and path_length_m of the
/// shortest-time path, min_distance_m and personal_space_s along it, peds_mean and peds_per_cycle
/// over the pedestrians present (the oracle knows all of them). No planning time per cycle (one search per trial), so the
/// plan_time fields are 0. Throws std::logic_error if the path found fails its own check.
TrialResult oracle_trial(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim,
                         const OracleConfig& config = {});

}  // namespace dynchan::sim
