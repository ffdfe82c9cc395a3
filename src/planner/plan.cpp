// SPDX-License-Identifier: MIT
// plan(): triangulate the crowd, search the dual graph with Timed A*, pull the path taut through
// the channel with the circle funnel, and time-stamp it.
#include "dynchan/plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynchan/speed_profile.hpp"
#include "dynchan/timed_astar.hpp"
#include "dynchan/triangulation.hpp"

namespace dynchan {

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::ok:
      return "ok";
    case PlanStatus::no_path:
      return "no_path";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

/// Most waypoints plan() adds to bring the funnel's path back through gates it missed (see
/// ChannelPlanner::plan); each costs one more run of the funnel.
constexpr std::size_t kMaxFunnelWaypoints = 8;

/// How far a path may reach into a clearance circle before plan() plans it again (m): far below
/// any clearance that matters, far above the rounding of the tangents that touch the circles.
constexpr double kCircleTolerance_m = 1e-6;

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

/// The vertices the triangulation is built on: pedestrians first, then static anchors.
struct VertexSet {
  std::vector<Vec2> points;
  std::vector<SearchVertex> search;
  std::vector<ChannelVertex> report;
};

void add_anchor(VertexSet& set, Vec2 p, std::int64_t id) {
  set.points.push_back(p);
  set.search.push_back({p, {}, 0.0});
  set.report.push_back({PedId{id}, p, true});
}

void add_rectangle(VertexSet& set, Vec2 lo, Vec2 hi, std::int64_t first_id) {
  add_anchor(set, lo, first_id);
  add_anchor(set, {hi.x, lo.y}, first_id - 1);
  add_anchor(set, hi, first_id - 2);
  add_anchor(set, {lo.x, hi.y}, first_id - 3);
}

bool strictly_inside(Vec2 p, const Workspace& w) {
  return p.x > w.min.x && p.x < w.max.x && p.y > w.min.y && p.y < w.max.y;
}
bool inside_or_on(Vec2 p, const Workspace& w) {
  return p.x >= w.min.x && p.x <= w.max.x && p.y >= w.min.y && p.y <= w.max.y;
}

/// Fills `set` (its storage reused) with the scene's pedestrians and anchors.
void build_vertices(const Scene& scene, const PlannerConfig& config, VertexSet& set) {
  set.points.clear();
  set.search.clear();
  set.report.clear();
  for (const Pedestrian& p : scene.pedestrians) {
    set.points.push_back(p.position);
    set.search.push_back({p.position, p.velocity, config.r_base()});
    set.report.push_back({p.id, p.position, false});
  }
  // Static anchors: the workspace corners (ids -1..-4), as in the paper's experiments, and a frame
  // (ids -5..-8) around everything whenever the workspace does not already enclose it, so that the
  // start and goal always lie in a triangle and the robot can always go around the crowd.
  bool need_frame = true;
  if (scene.workspace) {
    add_rectangle(set, scene.workspace->min, scene.workspace->max, -1);
    need_frame = !inside_or_on(scene.robot.position, *scene.workspace) ||
                 !inside_or_on(scene.goal, *scene.workspace) ||
                 std::any_of(scene.pedestrians.begin(), scene.pedestrians.end(),
                             [&](const Pedestrian& p) { return !strictly_inside(p.position, *scene.workspace); });
  }
  if (need_frame) {
    Vec2 lo = scene.robot.position;
    Vec2 hi = lo;
    for (const Vec2& p : set.points) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    for (const Vec2& p : {scene.goal}) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    const double m = config.frame_margin_m + config.d_thresh();
    add_rectangle(set, lo - Vec2{m, m}, hi + Vec2{m, m}, -5);
  }
}

/// Throws if two pedestrians share an id or an id is negative; `ids` is scratch storage.
void require_unique_ids(const Scene& scene, std::vector<std::int64_t>& ids) {
  // Sort a copy (cheaper than hashing at these sizes).
  ids.resize(scene.pedestrians.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = scene.pedestrians[i].id.value;
  std::sort(ids.begin(), ids.end());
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
  r.local_free_circle.reset();
  r.expansions = 0;
  r.timing = {};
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
  VertexSet vertices;
  Triangulation triangulation;
  SearchWorkspace search;
  SearchResult found;
  std::vector<Portal> portals;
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

void ChannelPlanner::plan(const Scene& scene, PlanResult& result) {
  if (!ws_) throw std::logic_error("ChannelPlanner::plan: the planner was moved from");
  const auto t_start = Clock::now();
  const PlannerConfig& config = config_;
  Workspace& ws = *ws_;
  validate_values(scene);
  require_unique_ids(scene, ws.ids);
  reset(result);

  VertexSet& vs = ws.vertices;
  build_vertices(scene, config, vs);
  ws.triangulation.assign(vs.points);
  const Triangulation& tri = ws.triangulation;
  result.timing.triangulation_us = micros_since(t_start);

  const auto t_search = Clock::now();
  SearchProblem problem;
  problem.triangulation = &tri;
  problem.vertices = vs.search;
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
  SearchResult& found = ws.found;
  timed_astar(problem, ws.search, found);
  result.timing.search_us = micros_since(t_search);
  result.expansions = found.expansions;
  if (found.start_face != kOuterFace) result.local_free_circle = circumcircle(tri, found.start_face);

  for (const int f : found.faces) {
    const Face& face = tri.faces()[static_cast<std::size_t>(f)];
    result.channel.push_back(face.v);
  }
  result.vertices.assign(vs.report.begin(), vs.report.end());
  if (!found.found) {
    result.status = PlanStatus::no_path;
    result.reason = found.reason;
    result.timing.total_us = micros_since(t_start);
    return;
  }

  // Clearance circles: one per gate end, the largest any of its gates asks for.
  const auto t_funnel = Clock::now();
  result.circles.assign(result.vertices.size(), Circle{});
  std::vector<Portal>& portals = ws.portals;
  portals.clear();
  for (const SearchGate& g : found.gates) {
    const SearchVertex& l = vs.search[static_cast<std::size_t>(g.left)];
    const SearchVertex& r = vs.search[static_cast<std::size_t>(g.right)];
    Circle& cl = result.circles[static_cast<std::size_t>(g.left)];
    Circle& cr = result.circles[static_cast<std::size_t>(g.right)];
    cl = {l.position, std::max(cl.radius, clearance_radius(l, r, problem.clearance))};
    cr = {r.position, std::max(cr.radius, clearance_radius(r, l, problem.clearance))};
    portals.push_back({g.left, g.right});
    result.gates.push_back({result.vertices[static_cast<std::size_t>(g.left)].id,
                            result.vertices[static_cast<std::size_t>(g.right)].id, g.point, g.eta_s,
                            g.feasible, g.checked});
  }
  make_circles_consistent(scene.robot.position, scene.goal, result.circles, portals);
  result.funnel = funnel_path(scene.robot.position, scene.goal, result.circles, portals);
  // A channel but no path to return: no_path with the reason, the funnel's pieces dropped.
  const auto no_path_after_funnel = [&](std::string reason) {
    result.status = PlanStatus::no_path;
    result.reason = std::move(reason);
    result.funnel = {};
    result.path.points.clear();  // a path sampled before it was refused is not returned either
    result.timing.funnel_us = micros_since(t_funnel);
    result.timing.total_us = micros_since(t_start);
  };
  // Checks the funnel's path and samples it; false (no_path set) when there is none to return.
  const auto sample = [&] {
    if (!result.funnel.settled) {  // a degenerate channel the funnel gave up on: no path it can vouch for
      no_path_after_funnel("the funnel did not settle on a path through the channel's " + std::to_string(portals.size()) +
                           " gates within its work bound");
      return false;
    }
    double samples = 1.0;
    for (const PathPiece& p : result.funnel.pieces) samples += std::ceil(p.length() / config.sample_step_m) + 1.0;
    if (!(samples <= kMaxPathSamples)) {  // a path of a million kilometres: too many points to return
      no_path_after_funnel("the path is " + std::to_string(result.funnel.length_m) + " m long: more than 1e6 points at "
                           "sample_step_m = " + std::to_string(config.sample_step_m) + " m (raise sample_step_m)");
      return false;
    }
    result.path.points = sample_path(result.funnel, config.sample_step_m);
    return true;
  };
  if (!sample()) return;
  // The funnel's path must cross every gate of the channel in order. In rare channels (a few random
  // crowds in a million, more among degenerate ones, where the channel winds round circles in ways
  // the funnel's local tests do not foresee) it misses a gate: the path is then planned again through
  // a waypoint in the middle of the free gap of each gate it missed, and a channel it still
  // cannot follow gets no path rather than one through a closed gate.
  std::vector<PortalWaypoint> through;
  bool in_order = false;  // Whether the path's first crossings of the gates come in order.
  // The first gate missed; none when the gates are first crossed in order (which implies that).
  const auto first_missed = [&]() -> std::optional<std::size_t> {
    in_order = crosses_portals_in_order(result.path.points, result.circles, portals);
    return in_order ? std::nullopt : first_uncrossed_portal(result.path.points, result.circles, portals);
  };
  for (std::optional<std::size_t> missed = first_missed(); missed; missed = first_missed()) {
    const std::size_t k = *missed;
    if (through.size() >= kMaxFunnelWaypoints ||
        std::any_of(through.begin(), through.end(), [&](const PortalWaypoint& w) { return w.portal == k; })) {
      const GateCrossing& g = result.gates[k];
      no_path_after_funnel("the funnel's path misses gate " + std::to_string(g.a.value) + "-" +
                           std::to_string(g.b.value) + " (" + std::to_string(k + 1) + " of " +
                           std::to_string(portals.size()) + ") of the channel");
      return;
    }
    const Circle& l = result.circles[static_cast<std::size_t>(portals[k].left)];
    const Circle& r = result.circles[static_cast<std::size_t>(portals[k].right)];
    const double len = distance(l.center, r.center);
    const double from_left = len > 0.0 ? std::clamp(0.5 * (len + l.radius - r.radius), 0.0, len) / len : 0.5;
    through.insert(std::upper_bound(through.begin(), through.end(), k,
                                    [](std::size_t x, const PortalWaypoint& w) { return x < w.portal; }),
                   PortalWaypoint{k, l.center + (r.center - l.center) * from_left});
    result.funnel = funnel_path(scene.robot.position, scene.goal, result.circles, portals, through);
    if (!sample()) return;
  }
  // Rarer still (a few random crowds in a million), the path crosses every gate but strays from the
  // channel on the way: round a circle that reaches across a later gate, crossing it early, or into
  // a circle the funnel's local tests missed. The path is then planned again through a waypoint in
  // the free stretch of every gate, and kept if it does neither; else the funnel's own path stands.
  if (!in_order || !keeps_circles(result.path.points, result.circles, kCircleTolerance_m)) {
    free_waypoints(result.circles, portals, through);
    FunnelPath own = std::move(result.funnel);
    std::vector<Vec2> own_points = std::move(result.path.points);
    result.funnel = funnel_path(scene.robot.position, scene.goal, result.circles, portals, through);
    bool better = result.funnel.settled;
    if (better) {
      if (!sample()) return;
      better = crosses_portals_in_order(result.path.points, result.circles, portals) &&
               keeps_circles(result.path.points, result.circles, kCircleTolerance_m);
    }
    if (!better) {
      result.funnel = std::move(own);
      result.path.points = std::move(own_points);
    }
  }
  result.path.times_s = time_stamps(problem.profile, result.path.points, scene.robot.speed_mps, problem.heading);
  result.path.length_m = result.funnel.length_m;
  result.path.duration_s = result.path.times_s.empty() ? 0.0 : result.path.times_s.back();
  result.timing.funnel_us = micros_since(t_funnel);
  result.status = PlanStatus::ok;
  result.timing.total_us = micros_since(t_start);
}

}  // namespace dynchan
