// SPDX-License-Identifier: MIT
// The Dynamic Channel planner's one entry point: plan().
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/funnel/funnel.hpp"
#include "dynchan/gates/gates.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/scene.hpp"
#include "dynchan/timed_path.hpp"

namespace dynchan {

struct SearchProblem;

/// Outcome of a planning call.
enum class PlanStatus {
  ok,       ///< A channel was found and a path computed through it.
  no_path,  ///< No channel whose gates are all feasible at the robot's arrival; see reason.
  /// A channel was found and a path returned, but the path strays from the channel (it crosses a
  /// gate out of order or enters a clearance circle) and planning it again through every gate's
  /// free stretch did not do better; see reason. The path is the funnel's own.
  stray_path,
};

/// "ok", "no_path" or "stray_path".
std::string_view to_string(PlanStatus status);

/// Whether plan() returned a path: ok or stray_path.
[[nodiscard]] constexpr bool has_path(PlanStatus status) { return status != PlanStatus::no_path; }

/// A vertex of the triangulation as reported: a pedestrian, or a static anchor (negative id).
struct ChannelVertex {
  PedId id;          ///< Pedestrian id; anchors have negative ids.
  Vec2 position;     ///< Position at planning time (m).
  bool is_anchor;    ///< True for static anchors (workspace or frame corners).
};

/// A gate crossed by the channel, in crossing order.
struct GateCrossing {
  PedId a;               ///< Left end, seen in the direction of travel.
  PedId b;               ///< Right end.
  Vec2 point;            ///< The crossing point used by the search (m).
  double eta_s;          ///< Estimated time of arrival at the gate (s from now).
  FeasibleSet feasible;  ///< Times at which the gate is wide enough.
  bool checked;          ///< False when eta_s lay beyond the horizon and the check was released.
};

/// Wall-clock time of each stage of one call, microseconds.
struct PlanTiming {
  double triangulation_us = 0.0;
  double search_us = 0.0;
  double funnel_us = 0.0;
  double total_us = 0.0;
};

/// Everything plan() returns.
struct PlanResult {
  PlanStatus status = PlanStatus::no_path;
  std::string reason;                        ///< Why not, or how the path strays, when status != ok.
  std::vector<ChannelVertex> vertices;       ///< Vertices referred to by `channel`, by index.
  std::vector<std::array<int, 3>> channel;   ///< Faces of the channel, start to goal, as vertex indices.
  std::vector<GateCrossing> gates;           ///< Gates crossed, in order.
  std::vector<Circle> circles;               ///< Clearance circle of each gate end and of each pedestrian beside the channel that the path was planned round (docs/design.md, section 4); parallel to vertices, radius 0 when unused.
  FunnelPath funnel;                         ///< Exact path: segments and arcs.
  TimedPath path;                            ///< Sampled, time-stamped path.
  /// With PlannerConfig::alternatives: the paths through the other candidate channels (those
  /// within candidate_slack of the search's best), sampled and time-stamped like `path`, in the
  /// search's order. Each is the funnel's path through its channel's circles, not planned again
  /// round the pedestrians beside that channel: a caller checks them against the crowd itself.
  std::vector<TimedPath> alternatives;
  std::optional<Circle> local_free_circle;   ///< Circumcircle of the robot's face (always set when a face was found).
  std::size_t expansions = 0;                ///< A* expansions made.
  /// With PlannerConfig::passing_rounds: the rounds the path was planned in (0: none, or a first
  /// round without a path fell back on the circles at the present positions), and whether the last
  /// one's passing times were those of its own path, within kPassingTimeToleranceS.
  int passing_rounds = 0;
  bool passing_converged = false;
  PlanTiming timing;                         ///< Stage timings.
};

/// Largest magnitude plan() accepts for any coordinate, velocity component, heading or speed of a
/// scene: beyond it squared distances and the frame of anchors overflow (the scene file reader
/// applies the same bound, io::kMaxAbsValue). The tolerances assume coordinates up to about 1e6 m.
inline constexpr double kMaxSceneValue = 1e9;

/// Most points plan() samples along a path (sample_step_m apart); a longer path (e.g. 1e6 m at the
/// default 0.25 m step) gives no_path with a reason asking for a larger sample_step_m.
inline constexpr double kMaxPathSamples = 1e6;

/// Plans a path from scene.robot.position to scene.goal through the crowd.
/// Throws std::invalid_argument for invalid input (non-finite numbers or beyond kMaxSceneValue, start equal to goal,
/// duplicate or negative pedestrian ids, a config out of range); otherwise returns ok or no_path with a reason.
/// The start and the goal may lie outside the workspace, and as close to each other as doubles allow.
/// Equivalent to ChannelPlanner(config).plan(scene).
PlanResult plan(const Scene& scene, const PlannerConfig& config = {});

/// plan() for a robot that replans at a high rate: one config, and the working memory
/// (triangulation, vertex arrays, search nodes) kept from call to call, so that a warmed-up call
/// allocates little beyond the triangulation's own blocks. Results equal plan()'s. Not thread-safe:
/// one ChannelPlanner per thread. A moved-from planner may only be assigned to or destroyed (plan()
/// on it throws std::logic_error).
class ChannelPlanner {
 public:
  /// Throws std::invalid_argument when the config is out of range.
  explicit ChannelPlanner(const PlannerConfig& config = {});
  ~ChannelPlanner();
  ChannelPlanner(ChannelPlanner&&) noexcept;
  ChannelPlanner& operator=(ChannelPlanner&&) noexcept;
  ChannelPlanner(const ChannelPlanner&) = delete;
  ChannelPlanner& operator=(const ChannelPlanner&) = delete;

  [[nodiscard]] const PlannerConfig& config() const { return config_; }
  /// Plans as plan() does.
  [[nodiscard]] PlanResult plan(const Scene& scene);
  /// The same into `result`, overwriting it and reusing its vectors' storage. An invalid scene
  /// throws before `result` is touched.
  void plan(const Scene& scene, PlanResult& result);
  /// With passing_rounds: the first round reads each pedestrian's passing time from this timed
  /// path (the robot's position at times_s[i] seconds from the next plan's scene, times ascending)
  /// instead of the search's ETAs; kept until replaced, and cleared by an empty path.
  void set_passing_timing(std::span<const Vec2> points, std::span<const double> times_s);

 private:
  struct Workspace;
  /// The funnel stage on the search's channel (ws_->found): the path, its circles and its gates in
  /// `result`; false (result no_path with the reason) when there is none.
  bool channel_path(const SearchProblem& problem, PlanResult& result);
  /// channel_path() from problem.start, inside circles or not.
  bool funnel_stage(const SearchProblem& problem, PlanResult& result);
  /// channel_path() round the circles of pedestrians where they are when the path passes them
  /// (PlannerConfig::passing_rounds).
  bool time_consistent_path(const SearchProblem& now, PlanResult& result);
  PlannerConfig config_;
  std::unique_ptr<Workspace> ws_;
};

/// Throws std::invalid_argument naming the first problem with the scene.
void validate(const Scene& scene);

}  // namespace dynchan
