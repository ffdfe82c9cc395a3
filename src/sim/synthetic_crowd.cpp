// SPDX-License-Identifier: MIT
#include "dynchan/sim/synthetic_crowd.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace dynchan::sim {
namespace {

/// Most pedestrians one crowd may hold.
constexpr double max_pedestrians = 1e6;
/// Most re-draws in one track; after that the pedestrian walks straight to its last goal. Not
/// reached in practice: each re-draw brings it a fixed fraction of the way to the far edge.
constexpr std::size_t max_redraws = 10000;
/// A position this close to the far edge counts as having reached it (m).
constexpr double edge_tolerance_m = 1e-9;

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw std::invalid_argument(std::string("SyntheticCrowdConfig.") + field + " must be " + rule);
}

/// SplitMix64 finaliser (Steele, Lea, Flood 2014): spreads (seed, k) over the engine's seeds.
std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Uniform in [lo, hi] from the engine's raw output: the top 53 bits give u in [0, 1).
/// Unlike std::uniform_real_distribution, this is the same on every standard library.
double uniform(std::mt19937_64& engine, double lo, double hi) {
  const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

PedestrianTrack make_track(const SyntheticCrowdConfig& c, std::uint64_t seed, std::int64_t k) {
  std::mt19937_64 engine(splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(k))));
  PedestrianTrack track;
  track.id = PedId{k};
  track.from_left = (k % 2) == 0;
  const double x_near = track.from_left ? 0.0 : c.width_m;
  const double x_far = track.from_left ? c.width_m : 0.0;
  const double y_lo = c.edge_margin_m;
  const double y_hi = c.height_m - c.edge_margin_m;

  double t = static_cast<double>(k / 2) * c.spawn_period_s;
  Vec2 pos{x_near, uniform(engine, y_lo, y_hi)};
  for (std::size_t redraw = 0;; ++redraw) {
    const Vec2 goal{x_far, uniform(engine, y_lo, y_hi)};
    const double speed = uniform(engine, c.min_speed_mps, c.max_speed_mps);
    track.times_s.push_back(t);
    track.points.push_back(pos);
    track.goals.push_back(goal);
    track.speeds_mps.push_back(speed);
    const double dist = distance(pos, goal);
    const double t_reach = t + dist / speed;
    if (t_reach <= t + c.redraw_period_s || redraw + 1 >= max_redraws) {
      track.times_s.push_back(t_reach);
      track.points.push_back(goal);
      return track;
    }
    pos += (goal - pos) * (speed * c.redraw_period_s / dist);
    t += c.redraw_period_s;
    if (std::abs(pos.x - x_far) <= edge_tolerance_m) {  // reached the far edge by rounding
      pos.x = x_far;
      track.times_s.push_back(t);
      track.points.push_back(pos);
      return track;
    }
  }
}

}  // namespace

void validate(const SyntheticCrowdConfig& c) {
  require(std::isfinite(c.width_m) && c.width_m > 0.0, "width_m", "finite and > 0");
  require(std::isfinite(c.height_m) && c.height_m > 0.0, "height_m", "finite and > 0");
  require(std::isfinite(c.spawn_period_s) && c.spawn_period_s > 0.0, "spawn_period_s", "finite and > 0");
  require(std::isfinite(c.redraw_period_s) && c.redraw_period_s > 0.0, "redraw_period_s", "finite and > 0");
  require(std::isfinite(c.min_speed_mps) && c.min_speed_mps > 0.0, "min_speed_mps", "finite and > 0");
  require(std::isfinite(c.max_speed_mps) && c.max_speed_mps >= c.min_speed_mps, "max_speed_mps",
          "finite and >= min_speed_mps");
  require(std::isfinite(c.edge_margin_m) && c.edge_margin_m >= 0.0 && c.edge_margin_m < 0.5 * c.height_m,
          "edge_margin_m", "in [0, height_m / 2)");
  require(std::isfinite(c.duration_s) && c.duration_s >= 0.0, "duration_s", "finite and >= 0");
  require(std::isfinite(c.robot_inset_m) && c.robot_inset_m >= 0.0 &&
              c.robot_inset_m < 0.5 * std::min(c.width_m, c.height_m),
          "robot_inset_m", "in [0, min(width_m, height_m) / 2)");
  require(2.0 * (std::floor(c.duration_s / c.spawn_period_s) + 1.0) <= max_pedestrians, "duration_s",
          "small enough to spawn at most 10^6 pedestrians (duration_s / spawn_period_s <= 5e5)");
}

SyntheticCrowd::SyntheticCrowd(const SyntheticCrowdConfig& config, std::uint64_t seed)
    : config_(config), seed_(seed) {
  validate(config_);
  const auto pairs = static_cast<std::int64_t>(std::floor(config_.duration_s / config_.spawn_period_s)) + 1;
  tracks_.reserve(static_cast<std::size_t>(2 * pairs));
  for (std::int64_t k = 0; k < 2 * pairs; ++k) tracks_.push_back(make_track(config_, seed_, k));
}

std::vector<Pedestrian> SyntheticCrowd::observe(double t_s) const {
  if (!std::isfinite(t_s) || t_s < 0.0 || t_s > config_.duration_s) {
    throw std::invalid_argument("SyntheticCrowd::observe: t = " + std::to_string(t_s) + " s is outside [0, " +
                                std::to_string(config_.duration_s) + "] s");
  }
  std::vector<Pedestrian> out;
  for (const PedestrianTrack& track : tracks_) {
    if (track.spawn_s() > t_s) break;  // tracks are in spawn order
    if (t_s >= track.exit_s()) continue;
    // Segment i holds t: times_s[i] <= t < times_s[i + 1].
    const auto it = std::upper_bound(track.times_s.begin(), track.times_s.end(), t_s);
    const auto i = static_cast<std::size_t>(it - track.times_s.begin()) - 1;
    const Vec2 velocity = normalized(track.goals[i] - track.points[i]) * track.speeds_mps[i];
    out.push_back({track.id, track.points[i] + velocity * (t_s - track.times_s[i]), velocity});
  }
  return out;
}

Workspace SyntheticCrowd::workspace() const { return {{0.0, 0.0}, {config_.width_m, config_.height_m}}; }

CrowdTask SyntheticCrowd::task(CrowdTaskDirection direction) const {
  const double d = config_.robot_inset_m;
  const Vec2 lower_right{config_.width_m - d, d};
  const Vec2 upper_left{d, config_.height_m - d};
  CrowdTask task;
  if (direction == CrowdTaskDirection::lower_right_to_upper_left) {
    task.start = lower_right;
    task.goal = upper_left;
  } else {
    task.start = upper_left;
    task.goal = lower_right;
  }
  const Vec2 dir = task.goal - task.start;
  task.heading_rad = std::atan2(dir.y, dir.x);
  return task;
}

}  // namespace dynchan::sim
