// SPDX-License-Identifier: MIT
// The synthetic crowd of the paper's observability experiment: pairs of pedestrians spawned at
// the left and right edges of a larger workspace, walking to random goals on the far edge and
// re-drawing goal and speed every few seconds. Seeded, deterministic and portable.
#pragma once

#include <cstdint>
#include <vector>

#include "dynchan/geometry.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::sim {

/// Parameters of the synthetic crowd. Validated by validate(); every field must be finite.
struct SyntheticCrowdConfig {
  double width_m = 30.0;          ///< Workspace extent along x, from x = 0 (m). [Limit: > 0]
  double height_m = 20.0;         ///< Workspace extent along y, from y = 0 (m). [Limit: > 0]
  double spawn_period_s = 5.0;    ///< Every this long, one pedestrian spawns at each side edge (s); paper: 5 s. [Limit: > 0]
  double redraw_period_s = 3.0;   ///< Every this long after its spawn, a pedestrian re-draws goal and speed (s); paper: 3 s. [Limit: > 0]
  double min_speed_mps = 0.8;     ///< Speeds are uniform in [min, max] (m/s). [Limit: > 0]
  double max_speed_mps = 1.6;     ///< (m/s). [Limit: >= min_speed_mps]
  double edge_margin_m = 0.5;     ///< Spawn and goal heights are uniform in [margin, height - margin] (m). [Limit: 0 <= x < height/2]
  double duration_s = 300.0;      ///< observe(t) is valid for t in [0, duration_s] (s). [Limit: >= 0]
  double robot_inset_m = 1.0;     ///< The robot's start and goal lie this far inside their corners, along x and y (m). [Limit: 0 <= x < min(width, height)/2]
};

/// Throws std::invalid_argument naming the first field of `config` out of its range.
void validate(const SyntheticCrowdConfig& config);

/// Which diagonal the robot drives in a trial.
enum class CrowdTaskDirection {
  lower_right_to_upper_left,  ///< Start near (width, 0), goal near (0, height).
  upper_left_to_lower_right,  ///< The reverse.
};

/// The robot's task in the synthetic scene.
struct CrowdTask {
  Vec2 start;                ///< Start position (m).
  Vec2 goal;                 ///< Goal position (m).
  double heading_rad = 0.0;  ///< Heading from start towards goal (rad).
};

/// One pedestrian's whole life as a piecewise-linear track.
struct PedestrianTrack {
  PedId id;                    ///< k-th spawned pedestrian has id k (k >= 0).
  bool from_left = true;       ///< Spawned on the left edge (walks to x = width) or the right (to x = 0).
  std::vector<double> times_s; ///< Knot times: spawn, each re-draw, and exit (last) (s).
  std::vector<Vec2> points;    ///< Position at each knot (m); the last lies on the far edge.
  std::vector<Vec2> goals;     ///< Goal drawn at each knot but the last (m), on the far edge.
  std::vector<double> speeds_mps; ///< Speed drawn at each knot but the last (m/s).

  [[nodiscard]] double spawn_s() const { return times_s.front(); }
  [[nodiscard]] double exit_s() const { return times_s.back(); }
};

/// The synthetic crowd.
///
/// Pedestrian pair i spawns at t = i * spawn_period_s for every such t <= duration_s: ids 2i on
/// the left edge (x = 0) and 2i + 1 on the right edge (x = width), each at a uniform height.
/// At spawn and every redraw_period_s after it, a pedestrian draws a goal on the far edge
/// (uniform height) and a uniform speed, and walks straight to the goal at that speed; it leaves
/// (is no longer observed) when it reaches the far edge. Pedestrian k draws from its own
/// std::mt19937_64 seeded from (seed, k) by SplitMix64, through a uniform computed from the raw
/// 64-bit output (top 53 bits), so tracks are identical on every standard library and do not
/// depend on duration_s.
class SyntheticCrowd {
 public:
  /// Precomputes every track. Throws std::invalid_argument for an invalid config or one that
  /// would spawn more than 10^6 pedestrians.
  SyntheticCrowd(const SyntheticCrowdConfig& config, std::uint64_t seed);

  /// Pedestrians present at time t (spawn <= t < exit), ordered by id, with their positions and
  /// current velocities (at a re-draw instant, the new velocity). Throws std::invalid_argument
  /// when t is not in [0, duration_s].
  [[nodiscard]] std::vector<Pedestrian> observe(double t_s) const;

  /// The workspace rectangle [0, width] x [0, height].
  [[nodiscard]] Workspace workspace() const;

  /// The robot's start, goal and initial heading for a trial.
  [[nodiscard]] CrowdTask task(CrowdTaskDirection direction) const;

  /// Every pedestrian's track, by id.
  [[nodiscard]] const std::vector<PedestrianTrack>& tracks() const { return tracks_; }

  [[nodiscard]] const SyntheticCrowdConfig& config() const { return config_; }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }

 private:
  SyntheticCrowdConfig config_;
  std::uint64_t seed_;
  std::vector<PedestrianTrack> tracks_;
};

}  // namespace dynchan::sim
