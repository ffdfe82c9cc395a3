// SPDX-License-Identifier: MIT
// Timed A*: search of the triangulation's dual graph that crosses a gate only when it will be wide
// enough at the robot's estimated time of arrival (ETA).
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dynchan/gates/gates.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/search/speed_profile.hpp"
#include "dynchan/triangulation/triangulation.hpp"

namespace dynchan {

/// A triangulation vertex as the search sees it.
struct SearchVertex {
  Vec2 position;       ///< Position now (m).
  Vec2 velocity;       ///< Linear velocity (m/s); zero for static anchors.
  double clearance_m;  ///< Clearance the robot keeps from it: r_obs + S_safe for pedestrians, 0 for anchors.
};

/// Velocity-dependent clearance around a gate end (the paper's "threatening" and "enlarging"
/// pedestrians): shared by the search's node placement and the funnel's circles.
struct ClearanceModel {
  double r_min = 1.0;        ///< Never below this for a pedestrian (m): r_obs.
  double k_threat_s = 0.4;   ///< Gain for motion into the channel (s).
  double k_enlarge_s = 0.2;  ///< Reduction for motion away from the channel (s).
};

/// Radius kept around gate end `self` of the gate (self, other): its clearance_m plus k_threat_s
/// times its velocity component towards `other` (into the channel), or minus k_enlarge_s times
/// the component away from it, never below r_min; 0 for static anchors (clearance_m == 0).
double clearance_radius(const SearchVertex& self, const SearchVertex& other, const ClearanceModel& model);

/// Largest SearchProblem::state_expansions.
inline constexpr std::size_t kMaxStateExpansions = 16;

/// Everything the search needs. Spans must outlive the call.
struct SearchProblem {
  const Triangulation* triangulation = nullptr;  ///< The crowd's triangulation.
  std::span<const SearchVertex> vertices;        ///< Indexed like the triangulation's input points.
  Vec2 start;                                    ///< Robot position (m).
  Vec2 goal;                                     ///< Goal position (m).
  Vec2 heading;                                  ///< Robot heading as a unit vector (zero: none).
  double speed_mps = 0.0;                        ///< Robot speed now (m/s).
  SpeedProfile profile;                          ///< Time model for ETAs.
  ClearanceModel clearance;                      ///< Clearance kept from gate ends when placing nodes.
  double horizon_s = 8.0;                        ///< ETAs beyond this release the feasibility check.
  std::size_t max_expansions = 0;                ///< 0: unlimited.
  /// Times a state (a face and the edge it was entered through) may be expanded (>= 1). A state's
  /// cost depends on the path that reached it (its crossing point, direction and speed), so the
  /// first arrival does not always lead on best; 1 is classic A*. At most kMaxStateExpansions.
  std::size_t state_expansions = 1;
  /// Channels to return (>= 1): the best, and up to channel_candidates - 1 alternatives.
  std::size_t channel_candidates = 1;
  /// An alternative's ETA at the goal is at most (1 + candidate_slack) times the best's.
  double candidate_slack = 0.0;
};

/// One gate crossed by the channel.
struct SearchGate {
  int face = 0;          ///< Face the channel leaves through this gate.
  int left = 0;          ///< Vertex index on the robot's left.
  int right = 0;         ///< Vertex index on the robot's right.
  Vec2 point;            ///< Crossing point (target-attractive placement at the ETA).
  double eta_s = 0.0;    ///< ETA at the crossing point.
  FeasibleSet feasible;  ///< When the gate is wide enough (threshold: sum of the ends' clearances).
  bool checked = true;   ///< False when the ETA was beyond the horizon.
};

/// A channel of the search, with its gates and the ETA at the goal.
struct SearchChannel {
  std::vector<int> faces;         ///< Start face to goal face (loopless).
  std::vector<SearchGate> gates;  ///< faces.size() - 1 gates, in crossing order.
  double eta_goal_s = 0.0;        ///< Estimated arrival time at the goal.
};

/// Result of the search.
struct SearchResult {
  bool found = false;
  std::string reason;              ///< Why not, when !found.
  int start_face = kOuterFace;     ///< Face containing the start.
  int goal_face = kOuterFace;      ///< Face containing the goal.
  std::vector<int> faces;          ///< The channel, start face to goal face (loopless).
  std::vector<SearchGate> gates;   ///< faces.size() - 1 gates, in crossing order.
  double eta_goal_s = 0.0;         ///< Estimated arrival time at the goal.
  std::size_t expansions = 0;      ///< Nodes expanded.
  /// Other channels to the goal face (SearchProblem::channel_candidates), in order of ETA, each
  /// with other faces than the best and than each other; for the planner to time through the funnel.
  std::vector<SearchChannel> alternatives;
};

/// The point q of segment [p0, p1] minimising |from - q| + |q - to| (the target-attractive node).
Vec2 best_crossing_point(Vec2 p0, Vec2 p1, Vec2 from, Vec2 to);

/// The part of gate (a, b) kept clear_a from a and clear_b from b; when the gate is narrower than
/// clear_a + clear_b it collapses to the point dividing it in that ratio.
std::array<Vec2, 2> usable_gate(Vec2 a, Vec2 b, double clear_a, double clear_b);

/// Where the robot is at a node of the search: the state the next leg depends on.
struct Waypoint {
  Vec2 point;          ///< Position (m).
  Vec2 dir;            ///< Unit direction of arrival (zero: none yet).
  double eta_s = 0.0;  ///< Arrival time (s from now).
  double speed = 0.0;  ///< Speed on arrival (m/s).
};

/// The robot's state after crossing the gate (left, right) from `from`, and whether it may.
struct GateStep {
  Waypoint at;                   ///< State at the crossing point.
  std::array<Vec2, 2> usable{};  ///< The part of the gate the point was placed on (usable_gate(), at the ETA).
  std::array<Circle, 2> ends{};  ///< The gate's left and right ends there, each with the clearance kept from it.
  FeasibleSet feasible;          ///< Feasible set of the gate.
  bool checked = true;   ///< False when beyond the horizon.
  bool allowed = true;   ///< The ETA lies in the feasible set; beyond the horizon: the set is not empty.
};

/// One step of the search: target-attractive crossing point, kept clearance_radius() from both ends,
/// with the gate's ends where they will be at the ETA (one fixed-point refinement), ETA from the speed profile, and the feasibility check.
GateStep cross_gate(const SearchProblem& problem, const Waypoint& from, int left, int right);

/// The same gate crossed from another waypoint, placed once with the gate where it is at the
/// ETA of `like` (a crossing of this gate from elsewhere, whose feasible set and clearances it
/// reuses): the search's any-angle leg, whose ETA is close to that of the ordinary one.
GateStep recross_gate(const SearchProblem& problem, const Waypoint& from, int left, int right, const GateStep& like);

/// Whether segment [p0, p1] meets segment [a, b] (touching counts).
bool segments_meet(Vec2 p0, Vec2 p1, Vec2 a, Vec2 b);

/// Where and when the straight leg from `from` to `to` crosses the line through gate part [a, b]
/// (the time from the speed profile, turning first from the arrival direction of `from`): the
/// crossing of a gate that an any-angle leg passes without stopping at its own crossing point.
Waypoint crossing_on_leg(const SpeedProfile& profile, const Waypoint& from, Vec2 to, Vec2 a, Vec2 b);

/// Time to drive from `from` straight to the goal (the last leg of a channel).
double time_to_goal(const SearchProblem& problem, const Waypoint& from);

/// The search's heuristic: the time to drive the straight line from `from` to the goal from its
/// speed, accelerating, with no corner (admissible and consistent; see timed_astar.cpp).
double lower_bound_to_goal(const SearchProblem& problem, const Waypoint& from);

/// Working memory of timed_astar() (nodes, open list, closed states), kept between calls by a
/// planner that replans at a high rate so that a call allocates nothing once warmed up.
class SearchWorkspace {
 public:
  SearchWorkspace();
  ~SearchWorkspace();
  SearchWorkspace(SearchWorkspace&&) noexcept;
  SearchWorkspace& operator=(SearchWorkspace&&) noexcept;
  SearchWorkspace(const SearchWorkspace&) = delete;
  SearchWorkspace& operator=(const SearchWorkspace&) = delete;

 private:
  friend void timed_astar(const SearchProblem& problem, SearchWorkspace& workspace, SearchResult& result);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs Timed A* from the face containing problem.start to the face containing problem.goal.
SearchResult timed_astar(const SearchProblem& problem);

/// The same into `result` (overwritten, its storage reused), with the given working memory.
void timed_astar(const SearchProblem& problem, SearchWorkspace& workspace, SearchResult& result);

}  // namespace dynchan
