// SPDX-License-Identifier: MIT
// Random channels for the funnel and the checks of a path through one, written once for the tests
// of src/funnel/ (and any test that hands the funnel a channel).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dynchan/funnel/funnel.hpp"

namespace dynchan::testkit {

/// A channel for the funnel, plus the extra obstacles (end caps) that close it for the reference.
struct Channel {
  Vec2 start;
  Vec2 goal;
  std::vector<Circle> circles;  ///< Funnel circles: the left wall, then the right wall.
  std::vector<Portal> portals;
  std::vector<Circle> caps;  ///< Obstacles for the reference only.
};

/// The channel as text (17 digits), for failure messages.
std::string describe(const Channel& ch);
/// The path's pieces as text (17 digits), for failure messages.
std::string describe(const FunnelPath& path);

struct CorridorSpec {
  int min_steps = 8;                   ///< Stations are 1 + [min_steps, max_steps] along the centre line.
  int max_steps = 30;
  bool closed = true;                  ///< Solid walls and caps at both ends (for the reference).
  double zero_radius_probability = 0;  ///< Chance that a circle has radius 0 (open walls).
  double oversize_probability = 0;     ///< Chance of a radius that make_circles_consistent must shrink.
  double max_turn_rad = 2.4;           ///< Bound on the heading, relative to the first station's.
};

/// A random bent corridor: a centre line of stations h apart whose heading drifts, a circle on
/// each side of every station at half-width w, portals zipping the two walls into a triangle
/// strip, start just before the first portal and goal just after the last. With `closed`, the
/// radii make each wall solid (neighbours overlap) and caps of overlapping circles close both
/// ends, so the only way from start to goal runs through the corridor. The circles are already
/// made consistent. Throws when no valid corridor came out of 200 attempts.
Channel random_corridor(std::uint64_t seed, const CorridorSpec& spec);

/// The arc length along the path of its first point on the segment [a, b], if any.
std::optional<double> first_crossing(const FunnelPath& path, Vec2 a, Vec2 b);

/// Every property the funnel promises on one channel; returns a description of the first
/// violation, or an empty string.
std::string check_path_properties(const Channel& ch, const FunnelPath& path);

/// The planner property test's check on the sampled path (plan() samples every 0.25 m): every
/// portal's centre-to-centre segment is crossed, in order, by a segment between two samples
/// (closed segments, no tolerance, so that an anchor missed by an ulp counts as missed), and no
/// sample enters a circle by more than 1e-6 m. Returns the first violation, or an empty string.
std::string check_sampled_like_the_planner(const Channel& ch, const FunnelPath& path);

/// Both checks above, as expectations that print the channel and the path.
void expect_planner_properties(const Channel& ch, const FunnelPath& path);

/// plan()'s last two steps: make the circles consistent, then the funnel; checks the path against
/// the consistent circles. Returns them.
std::vector<Circle> expect_consistent_planner_properties(Vec2 start, Vec2 goal, std::vector<Circle> circles,
                                                         const std::vector<Portal>& portals);

}  // namespace dynchan::testkit
