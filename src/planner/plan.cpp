// SPDX-License-Identifier: MIT
// plan(): triangulate the crowd, search the dual graph with Timed A*, pull the path taut through
// the channel with the circle funnel, and time-stamp it.
#include "dynchan/plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynchan/path_timing.hpp"
#include "dynchan/text.hpp"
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

/// Most pedestrians beside the channel that plan() gives portals of their own (see beside_channel),
/// and the longest channel it does so in (gates). Beyond either the crowd is degenerate (thousands
/// of collinear pedestrians, a channel of thousands of gates), and a funnel through more portals can
/// cycle to its work bound, which takes seconds there: the funnel's own path stays as it is.
constexpr std::size_t kMaxBesidePortals = 16;
constexpr std::size_t kMaxBesideGates = 1000;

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
                    std::span<const SearchVertex> vertices, const ClearanceModel& model, std::vector<Beside>& out) {
  out.clear();
  if (gates.empty()) return;
  const auto is_gate = [](const SearchGate* g, int a, int b) {
    return g != nullptr && ((g->left == a && g->right == b) || (g->left == b && g->right == a));
  };
  // Its clearance as for a gate end, with its velocity projected on the way into the channel: towards
  // the nearest point of the wall (or gate) [a, b] it is beside.
  const auto add = [&](int v, std::size_t j, int side, int a, int b) {
    const SearchVertex& self = vertices[static_cast<std::size_t>(v)];
    if (self.clearance_m <= 0.0) return;  // an anchor keeps no clearance
    const Vec2 pa = vertices[static_cast<std::size_t>(a)].position;
    const Vec2 ab = vertices[static_cast<std::size_t>(b)].position - pa;
    const double len_sq = norm_sq(ab);
    const double t = len_sq > 0.0 ? std::clamp(dot(self.position - pa, ab) / len_sq, 0.0, 1.0) : 0.0;
    out.push_back({v, j, side, clearance_radius(self, SearchVertex{pa + ab * t, Vec2{}, 0.0}, model)});
  };
  for (std::size_t j = 0; j < faces.size(); ++j) {
    if (faces[j] < 0 || static_cast<std::size_t>(faces[j]) >= tri.faces().size()) continue;
    const Face& f = tri.faces()[static_cast<std::size_t>(faces[j])];
    const SearchGate* in = j > 0 ? &gates[j - 1] : nullptr;
    const SearchGate* out_gate = j < gates.size() ? &gates[j] : nullptr;
    // The start's or the goal's face: its vertex off the face's one gate is beside the path too.
    if (const SearchGate* only = in == nullptr ? out_gate : (out_gate == nullptr ? in : nullptr)) {
      for (const int v : f.v) {
        if (v != only->left && v != only->right) add(v, j, 0, only->left, only->right);
      }
    }
    for (int i = 0; i < 3; ++i) {
      const int a = f.v[static_cast<std::size_t>((i + 1) % 3)];
      const int b = f.v[static_cast<std::size_t>((i + 2) % 3)];
      if (is_gate(in, a, b) || is_gate(out_gate, a, b)) continue;
      const int across = f.neighbor[static_cast<std::size_t>(i)];
      if (across == kOuterFace) continue;
      const Face& n = tri.faces()[static_cast<std::size_t>(across)];
      int p = -1;
      for (const int v : n.v) p = v != a && v != b ? v : p;
      if (p < 0) continue;
      // In a face between two gates the wall joins two ends of one side.
      int side = 0;
      if (in != nullptr && out_gate != nullptr) {
        side = (a == in->left || a == out_gate->left) && (b == in->left || b == out_gate->left) ? 1 : -1;
      }
      add(p, j, side, a, b);
    }
  }
}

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
void channel_circles(std::span<const SearchGate> gates, std::span<const SearchVertex> vertices,
                     const ClearanceModel& clearance, ChannelCircles& out) {
  out.vertex.clear();
  for (const SearchGate& g : gates) {
    out.vertex.push_back(g.left);
    out.vertex.push_back(g.right);
  }
  std::sort(out.vertex.begin(), out.vertex.end());
  out.vertex.erase(std::unique(out.vertex.begin(), out.vertex.end()), out.vertex.end());
  out.circles.assign(out.vertex.size(), Circle{});
  out.portals.clear();
  for (const SearchGate& g : gates) {
    const SearchVertex& l = vertices[static_cast<std::size_t>(g.left)];
    const SearchVertex& r = vertices[static_cast<std::size_t>(g.right)];
    const Portal portal{out.of(g.left), out.of(g.right)};
    Circle& cl = out.circles[static_cast<std::size_t>(portal.left)];
    Circle& cr = out.circles[static_cast<std::size_t>(portal.right)];
    cl = {l.position, std::max(cl.radius, clearance_radius(l, r, clearance))};
    cr = {r.position, std::max(cr.radius, clearance_radius(r, l, clearance))};
    out.portals.push_back(portal);
  }
}

/// Gives the pedestrians `beside` circles of their own among `cc`'s (radius 0 until plan() sizes
/// them; a gate end keeps its circle), keeping the order, and sets their slots. `scratch` is
/// storage.
void add_beside(std::vector<Beside>& beside, ChannelCircles& cc, ChannelCircles& scratch) {
  std::vector<int>& more = scratch.work;
  more.clear();
  for (const Beside& b : beside) more.push_back(b.vertex);
  std::sort(more.begin(), more.end());
  scratch.vertex.clear();
  std::set_union(cc.vertex.begin(), cc.vertex.end(), more.begin(), more.end(), std::back_inserter(scratch.vertex));
  scratch.vertex.erase(std::unique(scratch.vertex.begin(), scratch.vertex.end()), scratch.vertex.end());
  // Both lists ascend: one walk finds where each old circle went.
  scratch.circles.assign(scratch.vertex.size(), Circle{});
  cc.work.resize(cc.vertex.size());
  for (std::size_t i = 0, j = 0; i < cc.vertex.size(); ++i) {
    while (scratch.vertex[j] != cc.vertex[i]) ++j;
    cc.work[i] = static_cast<int>(j);
    scratch.circles[j] = cc.circles[i];
  }
  for (Portal& g : cc.portals) {  // in place: plan() holds spans of them
    g = {cc.work[static_cast<std::size_t>(g.left)], cc.work[static_cast<std::size_t>(g.right)]};
  }
  std::swap(cc.vertex, scratch.vertex);
  std::swap(cc.circles, scratch.circles);
  for (Beside& b : beside) b.slot = cc.of(b.vertex);
}

/// The circles as PlanResult reports them (one per vertex, parallel to `vertices` of them), and the
/// funnel's arcs indexed into them (a pinch waypoint's index stays past the vertices').
void report_circles(const ChannelCircles& cc, std::size_t vertices, std::vector<Circle>& out, FunnelPath& funnel) {
  out.assign(vertices, Circle{});
  for (std::size_t i = 0; i < cc.vertex.size(); ++i) out[static_cast<std::size_t>(cc.vertex[i])] = cc.circles[i];
  const auto m = static_cast<int>(cc.vertex.size());
  for (PathPiece& p : funnel.pieces) {
    if (p.circle < 0) continue;
    p.circle = p.circle < m ? cc.vertex[static_cast<std::size_t>(p.circle)] : p.circle - m + static_cast<int>(vertices);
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
  std::vector<Beside> beside;          // Pedestrians beside the channel (see beside_channel).
  std::vector<Circle> beside_circles;  // Their circles.
  std::vector<std::size_t> cut;        // Those the path cuts (indices into beside).
  std::vector<Portal> funnel_portals;  // The gates, with portals of their own for some of them.
  std::vector<std::size_t> gate_at;    // Index of each gate in funnel_portals.
  std::vector<PortalWaypoint> shifted;  // Waypoints indexed into funnel_portals.
  ChannelCircles channel;             // Its circles (see ChannelCircles).
  ChannelCircles candidate;           // A candidate channel's circles (the channel choice in plan()).
  FunnelPath candidate_funnel;            // Its funnel path.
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
  problem.state_expansions = static_cast<std::size_t>(config.state_expansions);
  problem.channel_candidates = static_cast<std::size_t>(config.channel_candidates);
  problem.candidate_slack = config.candidate_slack;
  SearchResult& found = ws.found;
  timed_astar(problem, ws.search, found);
  result.timing.search_us = micros_since(t_search);
  result.expansions = found.expansions;
  if (found.start_face != kOuterFace) result.local_free_circle = circumcircle(tri, found.start_face);
  result.vertices.assign(vs.report.begin(), vs.report.end());
  if (!found.found) {
    result.status = PlanStatus::no_path;
    result.reason = found.reason;
    result.timing.total_us = micros_since(t_start);
    return;
  }

  // The funnel's path through the channel, round the clearance circles of its gates' ends. The
  // search ranks channels by the time through its crossing points, but the robot drives the
  // funnel's path, and the two orders can differ: of the channels the search offers, the one whose
  // funnel path arrives first is planned.
  const auto t_funnel = Clock::now();
  // The chosen channel's circles and portals (result.circles at the end).
  std::vector<Circle>& circles = ws.channel.circles;
  const std::vector<Portal>& portals = ws.channel.portals;
  const auto pull = [&](std::span<const SearchGate> gates, ChannelCircles& cc, FunnelPath& path) {
    channel_circles(gates, vs.search, problem.clearance, cc);
    make_circles_consistent(scene.robot.position, scene.goal, cc.circles, cc.portals);
    path = funnel_path(scene.robot.position, scene.goal, cc.circles, cc.portals);
  };
  pull(found.gates, ws.channel, result.funnel);
  if (!found.alternatives.empty()) {
    const auto arrival_s = [&](const FunnelPath& path) {
      if (!path.settled || path.pieces.empty() || !(path.length_m / config.sample_step_m < kMaxPathSamples)) {
        return kInfinity;
      }
      return sampled_arrival_s(problem.profile, path, config.sample_step_m, scene.robot.speed_mps, problem.heading);
    };
    double best_s = arrival_s(result.funnel);
    for (SearchChannel& alt : found.alternatives) {
      pull(alt.gates, ws.candidate, ws.candidate_funnel);
      const double t = arrival_s(ws.candidate_funnel);
      if (!(t < best_s)) continue;
      best_s = t;
      std::swap(found.faces, alt.faces);
      std::swap(found.gates, alt.gates);
      std::swap(found.eta_goal_s, alt.eta_goal_s);
      std::swap(ws.channel, ws.candidate);
      std::swap(result.funnel, ws.candidate_funnel);
    }
  }
  for (const int f : found.faces) result.channel.push_back(tri.faces()[static_cast<std::size_t>(f)].v);
  for (const SearchGate& g : found.gates) {
    result.gates.push_back({result.vertices[static_cast<std::size_t>(g.left)].id,
                            result.vertices[static_cast<std::size_t>(g.right)].id, g.point, g.eta_s,
                            g.feasible, g.checked});
  }
  // A channel but no path to return: no_path with the reason, the funnel's pieces dropped.
  const auto no_path_after_funnel = [&](std::string reason) {
    result.status = PlanStatus::no_path;
    result.reason = std::move(reason);
    result.funnel = {};
    report_circles(ws.channel, vs.search.size(), result.circles, result.funnel);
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
      no_path_after_funnel("the path is " + format_number(result.funnel.length_m) + " m long: more than 1e6 points at "
                           "sample_step_m = " + format_number(config.sample_step_m) + " m (raise sample_step_m)");
      return false;
    }
    result.path.points = sample_path(result.funnel, config.sample_step_m);
    return true;
  };
  if (!sample()) return;
  // Pedestrians beside the channel (beside_channel): where the path cuts the circle of one, the
  // funnel runs again with it as the end of a portal of its own, on the side the path passes it,
  // before the gate after its face (up to 3 rounds, each adding those the last path cut); that path
  // is kept if it keeps all their circles and crosses the gates in order, and the funnel runs
  // through those portals from then on (waypoints are indexed by gate, and moved to them).
  std::span<const Portal> funnel_portals = portals;
  bool own_portals = false;
  std::vector<PortalWaypoint> through;
  const auto run_funnel = [&] {
    std::span<const PortalWaypoint> at = through;
    if (own_portals) {
      ws.shifted.assign(through.begin(), through.end());
      for (PortalWaypoint& w : ws.shifted) w.portal = ws.gate_at[w.portal];
      at = ws.shifted;
    }
    result.funnel = funnel_path(scene.robot.position, scene.goal, circles, funnel_portals, at);
  };
  std::vector<Beside>& beside = ws.beside;
  beside_channel(tri, found.faces, found.gates, vs.search, problem.clearance, beside);
  if (portals.size() > kMaxBesideGates) beside.clear();
  if (!beside.empty()) {
    add_beside(beside, ws.channel, ws.candidate);
  }
  for (Beside& b : beside) b.had = circles[static_cast<std::size_t>(b.slot)].radius;
  // A pedestrian's circle beside the channel: like make_circles_consistent, it keeps off the start
  // and the goal.
  const auto circle_of = [&](const Beside& b) {
    const Vec2 c = vs.search[static_cast<std::size_t>(b.vertex)].position;
    if (b.had > 0.0) return Circle{c, b.had};  // a gate end: its gate's circle
    return Circle{c, std::min({b.radius, distance(c, scene.robot.position), distance(c, scene.goal)})};
  };
  // Gives a portal to the pedestrians whose circle the path cuts (a gate end keeps its own circle);
  // true if there is one.
  const auto mark_cut = [&] {
    ws.beside_circles.clear();  // one pass over the path for all of them
    for (const Beside& b : beside) ws.beside_circles.push_back(b.passed ? Circle{} : circle_of(b));
    cut_circles(result.path.points, ws.beside_circles, kCircleTolerance_m, ws.cut);
    for (const std::size_t k : ws.cut) {
      Beside& b = beside[k];
      const Circle circle = ws.beside_circles[k];
      b.passed = true;
      Circle& own = circles[static_cast<std::size_t>(b.slot)];
      if (own.radius <= 0.0) own = circle;
      if (b.side == 0) {  // the side of the path's nearest sample it lies on
        const std::vector<Vec2>& pts = result.path.points;
        const Vec2 c = circle.center;
        std::size_t i = 0;
        for (std::size_t k = 1; k < pts.size(); ++k) i = norm_sq(pts[k] - c) < norm_sq(pts[i] - c) ? k : i;
        const Vec2 dir = pts[std::min(i + 1, pts.size() - 1)] - pts[i > 0 ? i - 1 : 0];
        b.side = cross(dir, c - pts[i]) > 0.0 ? 1 : -1;
      }
    }
    return !ws.cut.empty();
  };
  // The circles of the pedestrians given a portal, or the radii they had before.
  const auto show_beside = [&](bool shown) {
    for (const Beside& b : beside) {
      if (b.passed) circles[static_cast<std::size_t>(b.slot)].radius = shown && b.had <= 0.0 ? circle_of(b).radius : b.had;
    }
  };
  const auto portals_given = [&] {
    return static_cast<std::size_t>(std::count_if(beside.begin(), beside.end(), [](const Beside& b) { return b.passed; }));
  };
  if (mark_cut() && portals_given() > kMaxBesidePortals) {
    show_beside(false);
  } else if (portals_given() > 0) {
    // Whether the funnel's own path keeps the gate ends' circles: then so must the new one.
    show_beside(false);
    const bool kept_gate_ends = keeps_circles(result.path.points, circles, kCircleTolerance_m);
    show_beside(true);
    FunnelPath own = std::move(result.funnel);
    std::vector<Vec2> own_points = std::move(result.path.points);
    bool kept = false;
    // In the start's face the nearest to the start comes first, in the goal's the farthest from the goal.
    const auto key = [&](const Beside& b) {
      const Vec2 c = vs.search[static_cast<std::size_t>(b.vertex)].position;
      return b.face == 0 ? distance(c, scene.robot.position) : b.face == portals.size() ? -distance(c, scene.goal) : 0.0;
    };
    std::stable_sort(beside.begin(), beside.end(), [&](const Beside& x, const Beside& y) {
      return x.face != y.face ? x.face < y.face : key(x) < key(y);
    });
    constexpr int kRounds = 3;
    for (int round = 0; round < kRounds && !kept; ++round) {
      std::vector<Portal>& fp = ws.funnel_portals;
      fp.clear();
      ws.gate_at.clear();
      std::size_t next = 0;  // beside is in channel order
      for (std::size_t j = 0; j <= portals.size(); ++j) {
        for (; next < beside.size() && beside[next].face == j; ++next) {
          const Beside& b = beside[next];
          if (!b.passed) continue;
          const Portal& g = portals[std::min(j, portals.size() - 1)];
          fp.push_back(b.side > 0 ? Portal{b.slot, g.right} : Portal{g.left, b.slot});
        }
        if (j < portals.size()) {
          ws.gate_at.push_back(fp.size());
          fp.push_back(portals[j]);
        }
      }
      result.funnel = funnel_path(scene.robot.position, scene.goal, circles, fp);
      if (!result.funnel.settled) break;
      if (!sample()) return;
      const bool more = mark_cut();
      if (portals_given() > kMaxBesidePortals) break;
      // Going round a circle rather than through it costs at most half its circumference: a
      // longer path went round something else too (the other way round the crowd).
      double detour = 0.0;
      for (const Beside& b : beside) detour += b.passed ? std::numbers::pi * circle_of(b).radius : 0.0;
      kept = !more && result.funnel.length_m <= own.length_m + detour &&
             crosses_portals_in_order(result.path.points, circles, portals) &&
             (kept_gate_ends ? keeps_circles(result.path.points, circles, kCircleTolerance_m)
                             : std::all_of(beside.begin(), beside.end(), [&](const Beside& b) {
                                 return !b.passed ||
                                        keeps_circles(result.path.points,
                                                      std::span(&circles[static_cast<std::size_t>(b.slot)], 1),
                                                      kCircleTolerance_m);
                               }));
      if (!more) break;
    }
    if (kept) {
      funnel_portals = ws.funnel_portals;
      own_portals = true;
    } else {
      result.funnel = std::move(own);
      result.path.points = std::move(own_points);
      show_beside(false);
    }
  }
  // The funnel's path must cross every gate of the channel in order. In rare channels (a few random
  // crowds in a million, more among degenerate ones, where the channel winds round circles in ways
  // the funnel's local tests do not foresee) it misses a gate: the path is then planned again through
  // a waypoint in the middle of the free gap of each gate it missed, and a channel it still
  // cannot follow gets no path rather than one through a closed gate.
  bool in_order = false;  // Whether the path's first crossings of the gates come in order.
  // The first gate missed; none when the gates are first crossed in order (which implies that).
  const auto first_missed = [&]() -> std::optional<std::size_t> {
    in_order = crosses_portals_in_order(result.path.points, circles, portals);
    return in_order ? std::nullopt : first_uncrossed_portal(result.path.points, circles, portals);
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
    const Circle& l = circles[static_cast<std::size_t>(portals[k].left)];
    const Circle& r = circles[static_cast<std::size_t>(portals[k].right)];
    const double len = distance(l.center, r.center);
    const double from_left = len > 0.0 ? std::clamp(0.5 * (len + l.radius - r.radius), 0.0, len) / len : 0.5;
    through.insert(std::upper_bound(through.begin(), through.end(), k,
                                    [](std::size_t x, const PortalWaypoint& w) { return x < w.portal; }),
                   PortalWaypoint{k, l.center + (r.center - l.center) * from_left});
    run_funnel();
    if (!sample()) return;
  }
  // Rarer still (a few random crowds in a million), the path crosses every gate but strays from the
  // channel on the way: round a circle that reaches across a later gate, crossing it early, or into
  // a circle the funnel's local tests missed. The path is then planned again through a waypoint in
  // the free stretch of every gate, and kept if it does neither; else the funnel's own path stands.
  if (!in_order || !keeps_circles(result.path.points, circles, kCircleTolerance_m)) {
    free_waypoints(circles, portals, through);
    FunnelPath own = std::move(result.funnel);
    std::vector<Vec2> own_points = std::move(result.path.points);
    run_funnel();
    bool better = result.funnel.settled;
    if (better) {
      if (!sample()) return;
      better = crosses_portals_in_order(result.path.points, circles, portals) &&
               keeps_circles(result.path.points, circles, kCircleTolerance_m);
    }
    if (!better) {
      result.funnel = std::move(own);
      result.path.points = std::move(own_points);
    }
  }
  report_circles(ws.channel, vs.search.size(), result.circles, result.funnel);
  result.path.times_s = time_stamps(problem.profile, result.path.points, scene.robot.speed_mps, problem.heading);
  result.path.length_m = result.funnel.length_m;
  result.path.duration_s = result.path.times_s.empty() ? 0.0 : result.path.times_s.back();
  result.timing.funnel_us = micros_since(t_funnel);
  result.status = PlanStatus::ok;
  result.timing.total_us = micros_since(t_start);
}

}  // namespace dynchan
