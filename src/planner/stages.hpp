// SPDX-License-Identifier: MIT
// What the stages of ChannelPlanner::plan() (src/planner/) hand one another: the vertices the crowd
// is triangulated on (vertices.cpp), the channel's clearance circles (channel_circles.cpp), and the
// funnel stage (ChannelPath: channel_path.cpp, with the candidate choice, the pedestrians beside the
// channel in beside.cpp and the path repair in repair.cpp). Internal: not installed.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/funnel/funnel.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/scene.hpp"
#include "dynchan/search/timed_astar.hpp"
#include "dynchan/tolerances.hpp"
#include "dynchan/triangulation/triangulation.hpp"

namespace dynchan::planner_detail {

/// Most waypoints plan() adds to bring the funnel's path back through gates it missed (see
/// ChannelPath::repair_missed_gates); each costs one more run of the funnel.
inline constexpr std::size_t kMaxFunnelWaypoints = 8;

/// Most pedestrians beside the channel that plan() gives portals of their own (see beside_channel),
/// and the longest channel it does so in (gates). Beyond either the crowd is degenerate (thousands
/// of collinear pedestrians, a channel of thousands of gates), and a funnel through more portals can
/// cycle to its work bound, which takes seconds there: the funnel's own path stays as it is.
inline constexpr std::size_t kMaxBesidePortals = 16;
inline constexpr std::size_t kMaxBesideGates = 1000;

// --- vertices.cpp -------------------------------------------------------------------------------

/// The vertices the triangulation is built on: pedestrians first, then static anchors.
struct VertexSet {
  std::vector<Vec2> points;
  std::vector<SearchVertex> search;
  std::vector<ChannelVertex> report;
};

/// Fills `set` (its storage reused) with the scene's pedestrians and anchors: the workspace's
/// corners (ids -1..-4) and, unless the workspace encloses everything, a frame (ids -5..-8).
void build_vertices(const Scene& scene, const PlannerConfig& config, VertexSet& set);

// --- channel_circles.cpp ------------------------------------------------------------------------

/// The clearance circles the funnel stage works with: one for each vertex that can need one (the
/// channel's gate ends, then also the pedestrians beside it), not one per vertex of the crowd, so
/// that no step of that stage costs time in proportion to the crowd. They are in the order of
/// their vertices' indices: the funnel breaks ties by circle index, so it plans exactly as it would
/// with a circle for every vertex (radius 0 for the others, which no portal names and it ignores).
struct ChannelCircles {
  std::vector<int> vertex;      // The vertex of each circle, ascending.
  std::vector<Circle> circles;
  std::vector<Portal> portals;  // The channel's gates, as indices of circles.
  std::vector<int> work;        // add_beside's storage: where each circle went; on its scratch, the new vertices.

  /// Index of vertex v's circle (v must have one).
  [[nodiscard]] int of(int v) const {
    return static_cast<int>(std::lower_bound(vertex.begin(), vertex.end(), v) - vertex.begin());
  }
};

/// The clearance circles of a channel: one per gate end, the largest any of its gates asks for,
/// and the gates as the funnel's portals.
/// With standing_speed_mps > 0 (PlannerConfig), a gate narrower than its ends' circles between a
/// standing and a walking pedestrian takes the room it lacks from the walker's circle.
void channel_circles(std::span<const SearchGate> gates, std::span<const SearchVertex> vertices,
                     const ClearanceModel& clearance, double standing_speed_mps, ChannelCircles& out);

/// The circles as PlanResult reports them (one per vertex, parallel to `vertices` of them), and the
/// funnel's arcs indexed into them (a pinch waypoint's index stays past the vertices').
void report_circles(const ChannelCircles& cc, std::size_t vertices, std::vector<Circle>& out, FunnelPath& funnel);

// --- beside.cpp ---------------------------------------------------------------------------------

/// A pedestrian beside the channel whose circle the funnel does not see, as no gate has it as an
/// end: the vertex across a wall of a channel face (an edge that is neither of the face's gates), or
/// the start's or the goal's face's vertex that is no end of that face's one gate. Its circle
/// (`radius`, its clearance with its velocity projected on the way into the channel) can reach
/// into the channel, and the funnel's path through it. plan() gives it a portal of its own where the path
/// cuts it.
struct Beside {
  int vertex = 0;
  std::size_t face = 0;  // Index of the channel face it is beside: passed before gate `face`.
  int side = 0;          // +1 on the path's left, -1 on its right, 0: the path tells.
  double radius = 0.0;
  bool passed = false;   // Given a portal of its own.
  double had = 0.0;      // Its circle's radius from the gates (non-zero when it is a gate end too).
  int slot = 0;          // Index of its circle among the channel's (ChannelCircles).
};

/// The pedestrians beside the channel `faces` (`gates` between them), in channel order.
void beside_channel(const Triangulation& tri, std::span<const int> faces, std::span<const SearchGate> gates,
                    std::span<const SearchVertex> vertices, const ClearanceModel& model, std::vector<Beside>& out);

/// Gives the pedestrians `beside` circles of their own among `cc`'s (radius 0 until plan() sizes
/// them; a gate end keeps its circle), keeping the order, and sets their slots. `scratch` is
/// storage.
void add_beside(std::vector<Beside>& beside, ChannelCircles& cc, ChannelCircles& scratch);

// --- passing_times.cpp --------------------------------------------------------------------------

/// For each vertex, the time (s, in [0, horizon_s]) at which the robot, moving along the polyline
/// `points` at the time stamps `times`, comes closest to it moving at its velocity (0 for a static
/// anchor).
void passing_times(std::span<const Vec2> points, std::span<const double> times,
                   std::span<const SearchVertex> vertices, double horizon_s, std::vector<double>& out);

/// The search's channel as a timed polyline: the start at 0, each gate's crossing point at its ETA,
/// the goal at the ETA there.
void search_polyline(const SearchProblem& problem, const SearchResult& found, std::vector<Vec2>& points,
                     std::vector<double>& times);

/// The vertices `now`, each moved along its velocity to where it is at `times[i]`.
void shift_vertices(std::span<const SearchVertex> now, std::span<const double> times, std::vector<SearchVertex>& out);

// --- exit.cpp -----------------------------------------------------------------------------------

/// Most circles exit_point() moves out of in turn; and how far outside a circle it stops (m).
inline constexpr std::size_t kMaxExitSteps = 8;
inline constexpr double kExitMarginM = 0.01;

/// The point where a robot at `start`, inside some of `circles`, is outside all of them: moved
/// straight out of the circle it is deepest in, in turn (a robot on a centre moves along
/// `heading`). None when `start` is inside none, or no point outside all is found in kMaxExitSteps.
std::optional<Vec2> exit_point(Vec2 start, Vec2 heading, std::span<const Circle> circles);

/// Puts the straight way out from `start` to `exit`, sampled at `step_m`, before result's path
/// (which starts at `exit`) and its funnel's pieces. The time stamps are the caller's.
void prepend_exit(Vec2 start, Vec2 exit, double step_m, PlanResult& result);

// --- channel_path.cpp ---------------------------------------------------------------------------

/// Time-stamps result.path from the problem's start, speed and heading, with its length (the
/// funnel's) and duration.
void time_stamp_path(const SearchProblem& problem, PlanResult& result);

/// The funnel stage's storage, kept from call to call.
struct PathWorkspace {
  std::vector<Beside> beside;           // Pedestrians beside the channel (see beside_channel).
  std::vector<Circle> beside_circles;   // Their circles.
  std::vector<std::size_t> cut;         // Those the path cuts (indices into beside).
  std::vector<Portal> funnel_portals;   // The gates, with portals of their own for some of them.
  std::vector<std::size_t> gate_at;     // Index of each gate in funnel_portals.
  std::vector<PortalWaypoint> shifted;  // Waypoints indexed into funnel_portals.
  ChannelCircles channel;               // The chosen channel's circles (see ChannelCircles).
  ChannelCircles candidate;             // A candidate channel's circles (see choose_channel).
  FunnelPath candidate_funnel;          // Its funnel path.
  // PlannerConfig::alternatives: the funnel paths not chosen, the first others_count of others,
  // swapped in from candidate_funnel (the rest are left over from earlier plans).
  std::vector<FunnelPath> others;
  std::size_t others_count = 0;
};

/// The funnel stage of one plan() call, after the search found a channel: the path through the
/// channel round the clearance circles of its gates' ends (and of the pedestrians beside it),
/// sampled, and planned again where it strays. Writes result.funnel, result.path and
/// result.circles; a step that returns false has set result to no_path with the reason.
class ChannelPath {
 public:
  /// `problem`: the search's, for the start, the goal, the robot's speed and heading, the time model
  /// and the clearances.
  ChannelPath(const PlannerConfig& config, const SearchProblem& problem, PathWorkspace& ws, PlanResult& result);

  /// Of the channels the search offers (`found` and its alternatives), makes the one whose funnel
  /// path arrives first `found`, and its circles and path this stage's (channel_path.cpp).
  void choose_channel(SearchResult& found);
  /// Checks the funnel's path and samples it into result.path.points.
  [[nodiscard]] bool sample();
  /// Plans the path round the pedestrians beside the channel that it cuts (beside.cpp).
  [[nodiscard]] bool pass_beside(const SearchResult& found);
  /// Plans the path again through waypoints in the gates it misses (repair.cpp).
  [[nodiscard]] bool repair_missed_gates();
  /// Plans the path again through every gate's free stretch where it strays from the channel
  /// (repair.cpp).
  [[nodiscard]] bool repair_strays();
  /// Whether the path returned strays from the channel (repair_strays() kept the funnel's own).
  [[nodiscard]] bool strays() const { return strays_; }
  /// Reports the circles and time-stamps the path.
  void finish();

 private:
  void pull(std::span<const SearchGate> gates, ChannelCircles& cc, FunnelPath& path) const;
  [[nodiscard]] double arrival_s(const FunnelPath& path) const;
  bool no_path(std::string reason);
  void run_funnel();
  // beside.cpp
  [[nodiscard]] Circle circle_of(const Beside& b) const;
  bool mark_cut();
  void show_beside(bool shown);
  [[nodiscard]] std::size_t portals_given() const;
  void order_beside();
  void build_beside_portals();
  [[nodiscard]] bool keeps_beside_circles(bool kept_gate_ends) const;
  // repair.cpp
  std::optional<std::size_t> first_missed();
  void add_waypoint(std::size_t k);

  const PlannerConfig& config_;
  const SearchProblem& problem_;
  PathWorkspace& ws_;
  PlanResult& result_;
  std::vector<Circle>& circles_;        // The chosen channel's circles (result.circles at the end),
  const std::vector<Portal>& portals_;  // and portals.
  bool own_portals_ = false;             // The funnel runs through ws_.funnel_portals, not the portals.
  std::vector<PortalWaypoint> through_;  // Waypoints, by gate.
  bool in_order_ = false;                // Whether the path's first crossings of the gates come in order.
  bool strays_ = false;                  // The path returned strays from the channel.
};

}  // namespace dynchan::planner_detail
