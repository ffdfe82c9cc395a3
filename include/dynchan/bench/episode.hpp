// SPDX-License-Identifier: MIT
// One trial recorded cycle by cycle, and the self-contained HTML episode viewer made from it
// (`dynchan replay`): a canvas animation with play/pause and a time slider, showing the crowd with
// velocity arrows, the robot and its trail, and for the Dynamic Channel planners the channel, the
// gates coloured by feasibility and the planned path.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/trials/trial.hpp"

namespace dynchan::bench {

/// A gate crossed by the planned channel, at one cycle.
struct EpisodeGate {
  Vec2 a, b;              ///< Its ends (m).
  double eta_s = 0.0;     ///< The robot's estimated arrival (s from the cycle).
  bool feasible = false;  ///< Wide enough at the ETA (or beyond the horizon, check released).
};

/// One control cycle.
struct EpisodeFrame {
  double time_s = 0.0;                          ///< Since the trial start (s).
  sim::CarState robot;                          ///< Robot state at the cycle's start.
  std::vector<Pedestrian> pedestrians;          ///< Everyone present.
  std::vector<bool> sensed;                     ///< Parallel to pedestrians: given to the planner.
  std::string status;                           ///< The planner's status word.
  bool ok = true;                               ///< The planner found a solution.
  std::vector<Vec2> path;                       ///< Planned path (path planners), may be empty.
  /// The car's own planned motion, every 0.1 s from the robot (dc's motion search, status
  /// `motion`), empty otherwise.
  std::vector<Vec2> motion;
  std::vector<std::array<Vec2, 3>> channel;     ///< Channel faces (dc planners).
  std::vector<EpisodeGate> gates;               ///< Gates crossed (dc planners).
  std::vector<std::pair<Vec2, Vec2>> unsafe;    ///< Triangulation edges between pedestrians narrower than d_thresh now (dc).
};

/// A recorded trial.
struct Episode {
  std::string crowd;            ///< Crowd name, e.g. "eth_univ" or "synthetic".
  std::string planner;          ///< Planner name.
  Workspace workspace;          ///< The trial's workspace.
  sim::SimConfig sim;           ///< Simulation parameters (sensor range, collision distance).
  sim::TrialResult result;      ///< The trial's scores (per-cycle vectors cleared).
  std::vector<EpisodeFrame> frames;
};

/// Runs the trial and records every cycle (for dc and dc-static: their last scene and plan).
Episode record_episode(const sim::CrowdSource& crowd, planners::Planner& planner, const sim::TrialSpec& spec,
                       const sim::SimConfig& config);

/// The episode as JSON (coordinates rounded to the centimetre, times to the millisecond).
nlohmann::json episode_json(const Episode& episode);

/// One self-contained HTML page (inline script and data, no network access) that animates the
/// episode. With "#selftest" in its URL it draws the first frame, moves the slider to the middle and
/// writes {errors, frames, pixels_first, signature_first, signature_moved} as JSON into
/// <pre id="selftest">, for headless-browser tests.
std::string episode_html(const Episode& episode);

}  // namespace dynchan::bench
