// SPDX-License-Identifier: MIT
// plan(): triangulate the crowd, search the dual graph with Timed A*, pull the path taut through
// the channel with the circle funnel, and time-stamp it. The stages are in this folder's other
// files (stages.hpp).
#include "dynchan/planner/plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dynchan/search/speed_profile.hpp"
#include "dynchan/search/timed_astar.hpp"
#include "dynchan/triangulation/triangulation.hpp"
#include "stages.hpp"

namespace dynchan {

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::ok:
      return "ok";
    case PlanStatus::no_path:
      return "no_path";
    case PlanStatus::stray_path:
      return "stray_path";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

double micros_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

bool within_bound(double x) { return std::abs(x) <= kMaxSceneValue; }  // false for NaN too

void require_finite(Vec2 v, const std::string& what) {
  if (!is_finite(v)) throw std::invalid_argument(what + " must be finite");
  if (!within_bound(v.x) || !within_bound(v.y)) {
    throw std::invalid_argument(what + " must be within +-1e9");
  }
}

/// Throws if two pedestrians share an id or an id is negative; `ids` is scratch storage.
void require_unique_ids(const Scene& scene, std::vector<std::int64_t>& ids) {
  // Sort a copy (cheaper than hashing at these sizes), unless it is sorted already: trackers and
  // dataset frames usually list pedestrians by id.
  ids.resize(scene.pedestrians.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = scene.pedestrians[i].id.value;
  if (!std::is_sorted(ids.begin(), ids.end())) std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end()) throw std::invalid_argument("pedestrian id " + std::to_string(*dup) + " is a duplicate");
  if (!ids.empty() && ids.front() < 0) {
    throw std::invalid_argument("pedestrian id " + std::to_string(ids.front()) +
                                " is negative (negative ids are reserved for the workspace anchors)");
  }
}

/// Validates everything but the ids.
void validate_values(const Scene& scene) {
  require_finite(scene.robot.position, "robot.position");
  require_finite(scene.goal, "goal");
  if (!std::isfinite(scene.robot.heading_rad) || !within_bound(scene.robot.heading_rad)) {
    throw std::invalid_argument("robot.heading must be finite and within +-1e9");
  }
  if (!std::isfinite(scene.robot.speed_mps) || scene.robot.speed_mps < 0.0 || !within_bound(scene.robot.speed_mps)) {
    throw std::invalid_argument("robot.speed must be a finite number in [0, 1e9]");
  }
  if (scene.robot.position == scene.goal) throw std::invalid_argument("the goal equals the robot's position");
  if (scene.workspace) {
    require_finite(scene.workspace->min, "workspace.min");
    require_finite(scene.workspace->max, "workspace.max");
    if (!(scene.workspace->min.x < scene.workspace->max.x && scene.workspace->min.y < scene.workspace->max.y)) {
      throw std::invalid_argument("workspace.min must be below and left of workspace.max");
    }
  }
  for (std::size_t i = 0; i < scene.pedestrians.size(); ++i) {
    const Pedestrian& p = scene.pedestrians[i];
    // The field name is built only for the error: this loop runs on every planning call.
    if (!within_bound(p.position.x) || !within_bound(p.position.y)) {
      require_finite(p.position, "pedestrians[" + std::to_string(i) + "].position");
    }
    if (!within_bound(p.velocity.x) || !within_bound(p.velocity.y)) {
      require_finite(p.velocity, "pedestrians[" + std::to_string(i) + "].velocity");
    }
  }
}

/// Empties a result for reuse, keeping its vectors' storage.
void reset(PlanResult& r) {
  r.status = PlanStatus::no_path;
  r.reason.clear();
  r.vertices.clear();
  r.channel.clear();
  r.gates.clear();
  r.circles.clear();
  r.funnel = {};
  r.path.points.clear();
  r.path.times_s.clear();
  r.path.length_m = 0.0;
  r.path.duration_s = 0.0;
  r.alternatives.clear();
  r.local_free_circle.reset();
  r.expansions = 0;
  r.passing_rounds = 0;
  r.passing_converged = false;
  r.timing = {};
}

/// The search over the triangulated crowd, from the scene and the config.
SearchProblem search_problem(const Scene& scene, const PlannerConfig& config, const Triangulation& tri,
                             std::span<const SearchVertex> vertices) {
  SearchProblem problem;
  problem.triangulation = &tri;
  problem.vertices = vertices;
  problem.start = scene.robot.position;
  problem.goal = scene.goal;
  problem.heading = scene.robot.speed_mps > 0.0
                        ? Vec2{std::cos(scene.robot.heading_rad), std::sin(scene.robot.heading_rad)}
                        : Vec2{};
  problem.speed_mps = scene.robot.speed_mps;
  problem.profile = SpeedProfile{config.v_max, config.a_max, config.turn_speed_floor};
  problem.clearance = ClearanceModel{config.r_obs, config.k_threat_s, config.k_enlarge_s};
  problem.horizon_s = config.horizon_s;
  problem.max_expansions = static_cast<std::size_t>(config.max_expansions);
  problem.state_expansions = static_cast<std::size_t>(config.state_expansions);
  problem.channel_candidates = static_cast<std::size_t>(config.channel_candidates);
  problem.candidate_slack = config.candidate_slack;
  return problem;
}

/// What the search says in the result: its expansions, the robot's local free circle, the
/// vertices, and when it found no channel, no_path with its reason.
void report_search(const SearchResult& found, const Triangulation& tri, const planner_detail::VertexSet& vs,
                   PlanResult& result) {
  result.expansions = found.expansions;
  if (found.start_face != kOuterFace) result.local_free_circle = circumcircle(tri, found.start_face);
  result.vertices.assign(vs.report.begin(), vs.report.end());
  if (!found.found) {
    result.status = PlanStatus::no_path;
    result.reason = found.reason;
  }
}

/// The chosen channel's faces and gates, as the result reports them.
void report_channel(const SearchResult& found, const Triangulation& tri, PlanResult& result) {
  for (const int f : found.faces) result.channel.push_back(tri.faces()[static_cast<std::size_t>(f)].v);
  for (const SearchGate& g : found.gates) {
    result.gates.push_back({result.vertices[static_cast<std::size_t>(g.left)].id,
                            result.vertices[static_cast<std::size_t>(g.right)].id, g.point, g.eta_s,
                            g.feasible, g.checked});
  }
}

}  // namespace

void validate(const Scene& scene) {
  validate_values(scene);
  std::vector<std::int64_t> ids;
  require_unique_ids(scene, ids);
}

/// What a ChannelPlanner keeps between calls.
struct ChannelPlanner::Workspace {
  std::vector<std::int64_t> ids;
  planner_detail::VertexSet vertices;
  Triangulation triangulation;
  SearchWorkspace search;
  SearchResult found;
  planner_detail::PathWorkspace path;
  // The time-consistent channel (passing_rounds).
  std::vector<SearchVertex> shifted;   // the vertices where they are when the path passes them
  std::vector<double> passing;         // their passing times (s)
  std::vector<double> passing_next;    // the next round's
  std::vector<Vec2> polyline;          // the search's channel, or the timing given, as a timed polyline
  std::vector<double> polyline_s;
  std::vector<Vec2> timing;            // set_passing_timing()'s
  std::vector<double> timing_s;
  planner_detail::ChannelCircles exit_circles;  // exit_circles: the search's channel's circles
};

ChannelPlanner::ChannelPlanner(const PlannerConfig& config) : config_(config), ws_(std::make_unique<Workspace>()) {
  validate(config_);
}
ChannelPlanner::~ChannelPlanner() = default;
ChannelPlanner::ChannelPlanner(ChannelPlanner&&) noexcept = default;
ChannelPlanner& ChannelPlanner::operator=(ChannelPlanner&&) noexcept = default;

PlanResult ChannelPlanner::plan(const Scene& scene) {
  PlanResult result;
  plan(scene, result);
  return result;
}

PlanResult plan(const Scene& scene, const PlannerConfig& config) { return ChannelPlanner(config).plan(scene); }

bool ChannelPlanner::channel_path(const SearchProblem& problem, PlanResult& result) {
  if (config_.exit_circles) {
    // The search's channel's circles, unshrunk: a robot inside one leaves it first.
    planner_detail::channel_circles(ws_->found.gates, problem.vertices, problem.clearance, config_.standing_speed_mps,
                                    ws_->exit_circles);
    if (const std::optional<Vec2> exit = planner_detail::exit_point(problem.start, problem.heading,
                                                                    ws_->exit_circles.circles)) {
      SearchProblem from_exit = problem;
      from_exit.start = *exit;
      if (funnel_stage(from_exit, result)) {
        planner_detail::prepend_exit(problem.start, *exit, config_.sample_step_m, result);
        planner_detail::time_stamp_path(problem, result);  // from the robot, the way out included
        return true;
      }
    }
  }
  return funnel_stage(problem, result);
}

bool ChannelPlanner::funnel_stage(const SearchProblem& problem, PlanResult& result) {
  Workspace& ws = *ws_;
  result.status = PlanStatus::no_path;
  result.reason.clear();
  result.channel.clear();
  result.gates.clear();
  result.alternatives.clear();
  planner_detail::ChannelPath path(config_, problem, ws.path, result);
  path.choose_channel(ws.found);
  report_channel(ws.found, ws.triangulation, result);
  const bool ok = path.sample() && path.pass_beside(ws.found) && path.repair_missed_gates() && path.repair_strays();
  if (ok) path.finish();
  if (ok) result.status = path.strays() ? PlanStatus::stray_path : PlanStatus::ok;
  return ok;
}

bool ChannelPlanner::time_consistent_path(const SearchProblem& now, PlanResult& result) {
  Workspace& ws = *ws_;
  SearchProblem problem = now;
  const double cap = config_.horizon_s;  // passing times beyond the search's horizon are not checked
  const auto round_at = [&](const std::vector<double>& times) {
    planner_detail::shift_vertices(now.vertices, times, ws.shifted);
    problem.vertices = ws.shifted;
    return channel_path(problem, result);
  };
  if (ws.timing.empty()) {
    planner_detail::search_polyline(now, ws.found, ws.polyline, ws.polyline_s);
    planner_detail::passing_times(ws.polyline, ws.polyline_s, now.vertices, cap, ws.passing);
  } else {
    planner_detail::passing_times(ws.timing, ws.timing_s, now.vertices, cap, ws.passing);
  }
  // The first round places the circles at the search's ETAs (or along the timing given); a round
  // that finds no path falls back on the previous round's, and the first on the paper's circles at
  // the present positions.
  if (!round_at(ws.passing)) return channel_path(now, result);
  for (int round = 1;; ++round) {
    planner_detail::passing_times(result.path.points, result.path.times_s, now.vertices, cap, ws.passing_next);
    // Only the pedestrians with a circle shape the path: the others' closest approach can jump
    // along a path they do not touch.
    double moved = 0.0;
    for (std::size_t i = 0; i < ws.passing.size(); ++i) {
      if (result.circles[i].radius > 0.0) moved = std::max(moved, std::abs(ws.passing_next[i] - ws.passing[i]));
    }
    result.passing_rounds = round;
    result.passing_converged = moved < kPassingTimeToleranceS;
    if (result.passing_converged || round == config_.passing_rounds) return true;
    std::swap(ws.passing, ws.passing_next);
    if (!round_at(ws.passing)) {
      round_at(ws.passing_next);  // the previous round, again
      result.passing_rounds = round;
      return true;
    }
  }
}

void ChannelPlanner::set_passing_timing(std::span<const Vec2> points, std::span<const double> times_s) {
  if (!ws_) throw std::logic_error("ChannelPlanner::set_passing_timing: the planner was moved from");
  if (points.size() != times_s.size()) {
    throw std::invalid_argument("set_passing_timing: " + std::to_string(points.size()) + " points but " +
                                std::to_string(times_s.size()) + " times");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    require_finite(points[i], "set_passing_timing: point " + std::to_string(i));
    if (!std::isfinite(times_s[i]) || (i > 0 && times_s[i] < times_s[i - 1])) {
      throw std::invalid_argument("set_passing_timing: the times must be finite and ascending (time " +
                                  std::to_string(i) + ")");
    }
  }
  ws_->timing.assign(points.begin(), points.end());
  ws_->timing_s.assign(times_s.begin(), times_s.end());
}

void ChannelPlanner::plan(const Scene& scene, PlanResult& result) {
  if (!ws_) throw std::logic_error("ChannelPlanner::plan: the planner was moved from");
  const auto t_start = Clock::now();
  Workspace& ws = *ws_;
  validate_values(scene);
  require_unique_ids(scene, ws.ids);
  reset(result);

  planner_detail::build_vertices(scene, config_, ws.vertices);
  ws.triangulation.assign(ws.vertices.points);
  result.timing.triangulation_us = micros_since(t_start);

  const auto t_search = Clock::now();
  const SearchProblem problem = search_problem(scene, config_, ws.triangulation, ws.vertices.search);
  SearchResult& found = ws.found;
  timed_astar(problem, ws.search, found);
  result.timing.search_us = micros_since(t_search);
  report_search(found, ws.triangulation, ws.vertices, result);
  if (!found.found) {
    result.timing.total_us = micros_since(t_start);
    return;
  }

  // The funnel's path through the channel, round the clearance circles of its gates' ends (and of
  // the pedestrians beside it), checked against the channel and planned again where it strays;
  // with passing_rounds, round the circles where those pedestrians will be as the path passes.
  const auto t_funnel = Clock::now();
  if (config_.passing_rounds > 0) {
    time_consistent_path(problem, result);
  } else {
    channel_path(problem, result);
  }
  result.timing.funnel_us = micros_since(t_funnel);
  result.timing.total_us = micros_since(t_start);
}

}  // namespace dynchan
