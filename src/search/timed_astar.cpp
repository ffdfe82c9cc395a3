// SPDX-License-Identifier: MIT
#include "dynchan/search/timed_astar.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynchan/tolerances.hpp"

namespace dynchan {

Vec2 best_crossing_point(Vec2 p0, Vec2 p1, Vec2 from, Vec2 to) {
  const Vec2 e = p1 - p0;
  const double len_sq = norm_sq(e);
  if (len_sq <= tol::length_m * tol::length_m) return p0;
  const auto clamp_param = [&](Vec2 q) {
    return std::clamp(dot(q - p0, e) / len_sq, 0.0, 1.0);
  };
  const double d_from = cross(e, from - p0);
  double d_to = cross(e, to - p0);
  Vec2 target = to;
  // Signs, not the product: with sub-nanometre offsets d_from * d_to underflows to 0 and two
  // points on the same side were taken for opposite sides (a NaN crossing point, found by fuzzing).
  if ((d_from > 0.0 && d_to > 0.0) || (d_from < 0.0 && d_to < 0.0)) {
    // Same side: reflect the target across the gate line; the straight line to the mirror image
    // crosses the line where |from - q| + |q - to| is least.
    const Vec2 foot = p0 + e * (dot(to - p0, e) / len_sq);
    target = foot * 2.0 - to;
    d_to = -d_to;
  }
  double s = 0.0;
  if (d_from == 0.0 && d_to == 0.0) {
    s = clamp_param(lerp(from, target, 0.5));  // both on the line: any point between them
  } else {
    const Vec2 hit = from + (target - from) * (d_from / (d_from - d_to));
    s = clamp_param(hit);  // the sum is convex along the line: clamping the minimiser is exact
  }
  return p0 + e * s;
}

std::array<Vec2, 2> usable_gate(Vec2 a, Vec2 b, double clear_a, double clear_b) {
  const Vec2 ab = b - a;
  const double len = norm(ab);
  if (len <= tol::length_m) return {a, a};
  const Vec2 u = ab / len;
  if (clear_a + clear_b >= len) {
    const double total = clear_a + clear_b;
    const double s = total > 0.0 ? len * clear_a / total : 0.5 * len;
    const Vec2 q = a + u * s;
    return {q, q};
  }
  return {a + u * clear_a, b - u * clear_b};
}

namespace {

struct Node {
  int face;
  int slot;         // which edge of `face` it was entered through (0..2), 3 for the start
  int parent;       // node index, -1 for the start node
  int left, right;  // the gate crossed to enter `face` (vertex indices); -1 for the start
  Waypoint at;      // where and when the robot crosses it
  double f_s;       // ETA + heuristic
  bool checked;
  FeasibleSet feasible;
  int anchor;                    // the node whose waypoint the leg to `at` starts from; -1 for the start
  std::array<Vec2, 2> usable;    // the usable part of the gate crossed
  std::array<Circle, 2> ends;    // its ends, with the clearance kept from each
};

struct QueueEntry {
  double f_s;
  int node;
  bool operator>(const QueueEntry& o) const { return f_s > o.f_s || (f_s == o.f_s && node > o.node); }
};

/// Time to drive from a waypoint to q, turning from its arrival direction.
StretchTime leg(const SearchProblem& pb, const Waypoint& from, Vec2 q, Vec2* dir_out) {
  const Vec2 step = q - from.point;
  const double len = norm(step);
  const Vec2 dir = len > 0.0 ? step / len : from.dir;
  double v = from.speed;
  if (len > 0.0) v = std::min(v, pb.profile.corner_speed_between_units(from.dir, dir));
  if (dir_out != nullptr) *dir_out = dir;
  return drive_stretch(pb.profile, len, v);
}

Vec2 at(const SearchVertex& v, double t) { return v.position + v.velocity * t; }

}  // namespace

namespace {

/// clearance_radius() with the gate vector e (from self to the other end) and its length given.
double clearance_toward(const SearchVertex& self, Vec2 e, double len, const ClearanceModel& m) {
  if (self.clearance_m <= 0.0) return 0.0;  // static anchor
  const double v_proj = len > 0.0 ? dot(self.velocity, e) / len : 0.0;
  if (v_proj >= 0.0) return self.clearance_m + m.k_threat_s * v_proj;
  return std::max(m.r_min, self.clearance_m + m.k_enlarge_s * v_proj);
}

}  // namespace

double clearance_radius(const SearchVertex& self, const SearchVertex& other, const ClearanceModel& m) {
  const Vec2 e = other.position - self.position;
  return clearance_toward(self, e, norm(e), m);
}

namespace {

/// Places the crossing point from `from` with the gate's ends where they are at t_gate, with the
/// clearances in step.ends, and times the leg: sets step.ends' centres, usable and at.
void place_crossing(const SearchProblem& pb, const Waypoint& from, const SearchVertex& vl, const SearchVertex& vr,
                    double t_gate, GateStep& step) {
  step.ends[0].center = at(vl, t_gate);
  step.ends[1].center = at(vr, t_gate);
  step.usable = usable_gate(step.ends[0].center, step.ends[1].center, step.ends[0].radius, step.ends[1].radius);
  step.at.point = best_crossing_point(step.usable[0], step.usable[1], from.point, pb.goal);
  const StretchTime st = leg(pb, from, step.at.point, &step.at.dir);
  step.at.eta_s = from.eta_s + st.time_s;
  step.at.speed = st.v_out;
}

/// The feasibility check at step.at.eta_s. Beyond the horizon the paper releases the check because
/// the ETA is too uncertain there: the question "when" is dropped, not "whether" — a gate that is
/// narrow at every future time (a standing pair, or a group walking side by side) stays closed.
/// Without this, the search would buy its way through a closed gate by detouring until the gate's
/// ETA passes the horizon.
void judge_crossing(const SearchProblem& pb, GateStep& step) {
  // Ends moving near 1e9 m/s, placed at ever later ETAs, can leave the range of doubles after a
  // few gates (found by a library review): such a crossing is not one the robot can make.
  if (!is_finite(step.at.point) || !std::isfinite(step.at.eta_s) || !std::isfinite(step.at.speed)) {
    step.checked = true;
    step.allowed = false;
    return;
  }
  step.checked = step.at.eta_s <= pb.horizon_s;
  step.allowed = step.checked ? step.feasible.contains(step.at.eta_s) : !step.feasible.empty();
}

}  // namespace

GateStep cross_gate(const SearchProblem& pb, const Waypoint& from, int left, int right) {
  const SearchVertex& vl = pb.vertices[static_cast<std::size_t>(left)];
  const SearchVertex& vr = pb.vertices[static_cast<std::size_t>(right)];
  // Place the node with the gate as it is at the arrival time at `from`, estimate the ETA, then
  // place it again with the gate as it will be at that ETA and re-estimate (one fixed-point step).
  GateStep step;
  step.feasible = gate_feasible_set(vr.position - vl.position, vr.velocity - vl.velocity,
                                    vl.clearance_m + vr.clearance_m);
  if (step.feasible.empty()) {  // never wide enough: closed whatever the ETA
    step.allowed = false;
    return step;
  }
  const Vec2 e = vr.position - vl.position;
  const double len = norm(e);
  step.ends[0].radius = clearance_toward(vl, e, len, pb.clearance);
  step.ends[1].radius = clearance_toward(vr, -e, len, pb.clearance);  // the same as clearance_radius(vr, vl)
  place_crossing(pb, from, vl, vr, from.eta_s, step);
  // A gate whose ends stand still is where it is at any time: one pass gives the fixed point.
  if (!(vl.velocity == Vec2{} && vr.velocity == Vec2{})) place_crossing(pb, from, vl, vr, step.at.eta_s, step);
  judge_crossing(pb, step);
  return step;
}

GateStep recross_gate(const SearchProblem& pb, const Waypoint& from, int left, int right, const GateStep& like) {
  GateStep step = like;
  place_crossing(pb, from, pb.vertices[static_cast<std::size_t>(left)], pb.vertices[static_cast<std::size_t>(right)],
                 like.at.eta_s, step);
  judge_crossing(pb, step);
  return step;
}

bool segments_meet(Vec2 p0, Vec2 p1, Vec2 a, Vec2 b) {
  const auto straddles = [](double s0, double s1) { return (s0 <= 0.0 && s1 >= 0.0) || (s0 >= 0.0 && s1 <= 0.0); };
  return straddles(cross(p1 - p0, a - p0), cross(p1 - p0, b - p0)) && straddles(cross(b - a, p0 - a), cross(b - a, p1 - a));
}

Waypoint crossing_on_leg(const SpeedProfile& profile, const Waypoint& from, Vec2 to, Vec2 a, Vec2 b) {
  const Vec2 d = to - from.point;
  const double len = norm(d);
  Waypoint x{from.point, from.dir, from.eta_s, from.speed};
  if (!(len > 0.0)) return x;
  x.dir = d / len;
  // Parameter of the crossing along the leg, from the gate line's side tests at both ends.
  const double s0 = cross(b - a, from.point - a);
  const double s1 = cross(b - a, to - a);
  const double u = s0 == s1 ? 0.0 : std::clamp(s0 / (s0 - s1), 0.0, 1.0);
  x.point = from.point + d * u;
  const double v = std::min(from.speed, profile.corner_speed_between_units(from.dir, x.dir));
  const StretchTime st = drive_stretch(profile, len * u, v);
  x.eta_s = from.eta_s + st.time_s;
  x.speed = st.v_out;
  return x;
}

double time_to_goal(const SearchProblem& pb, const Waypoint& from) {
  return leg(pb, from, pb.goal, nullptr).time_s;
}

double lower_bound_to_goal(const SearchProblem& pb, const Waypoint& from) {
  // Any remaining route is at least the straight line long, starts at the waypoint's speed, and can
  // only lose time to corners: driving the straight line without turning is a lower bound, and a
  // consistent one (accelerating along a longer route never arrives sooner). It is tighter than
  // distance / v_max by the time still needed to get up to speed.
  return drive_stretch(pb.profile, distance(from.point, pb.goal), from.speed).time_s;
}

namespace {

/// The channel of goal-face node `goal_node`: its faces and gates, from the start.
void write_channel(const SearchProblem& pb, const std::vector<Node>& nodes, int goal_node, std::vector<int>& faces,
                   std::vector<SearchGate>& gates) {
  faces.clear();
  gates.clear();
  // A gate that an any-angle leg passes is reported where and when that leg crosses it.
  int leg_end = goal_node;
  for (int n = goal_node; n >= 0; n = nodes[static_cast<std::size_t>(n)].parent) {
    const Node& node = nodes[static_cast<std::size_t>(n)];
    faces.push_back(node.face);
    if (node.parent < 0) break;
    Waypoint at = node.at;
    if (n == nodes[static_cast<std::size_t>(leg_end)].anchor) leg_end = n;
    if (n != leg_end) {
      const Node& end = nodes[static_cast<std::size_t>(leg_end)];
      at = crossing_on_leg(pb.profile, nodes[static_cast<std::size_t>(end.anchor)].at, end.at.point, node.usable[0],
                           node.usable[1]);
    }
    gates.push_back(SearchGate{nodes[static_cast<std::size_t>(node.parent)].face, node.left, node.right, at.point,
                               at.eta_s, node.feasible, at.eta_s <= pb.horizon_s});
  }
  std::reverse(faces.begin(), faces.end());
  std::reverse(gates.begin(), gates.end());
}

}  // namespace

namespace {

/// The search's working memory (SearchWorkspace::Impl).
struct SearchMemory {
  std::vector<Node> nodes;
  std::vector<unsigned char> closed;  // times each state was expanded
  std::vector<QueueEntry> open;       // a min-heap on f_s (std::push_heap / pop_heap with greater<>)
  std::vector<int> goals;             // the goal-face nodes kept as channels, best first
  std::vector<SearchChannel> spare;   // storage of earlier results' alternatives, for reuse
};

/// Empties a result for reuse, keeping its alternatives' storage in `spare`.
void reset(SearchResult& result, std::vector<SearchChannel>& spare) {
  result.found = false;
  result.reason.clear();
  result.faces.clear();
  result.gates.clear();
  result.eta_goal_s = 0.0;
  result.expansions = 0;
  for (SearchChannel& c : result.alternatives) spare.push_back(std::move(c));
  result.alternatives.clear();
}

/// Throws std::invalid_argument for a problem out of range (its triangulation checked before).
void check(const SearchProblem& pb) {
  if (pb.state_expansions < 1 || pb.state_expansions > kMaxStateExpansions)
    throw std::invalid_argument("timed_astar: state_expansions must be in [1, " + std::to_string(kMaxStateExpansions) + "]");
  if (pb.channel_candidates < 1) throw std::invalid_argument("timed_astar: channel_candidates must be >= 1");
  if (!(pb.candidate_slack >= 0.0)) throw std::invalid_argument("timed_astar: candidate_slack must be >= 0");
}

/// One run of the search from the start's face to the goal's. A search state is a face together
/// with the edge it was entered through: the crossing point, and so the time, depend on it. Four
/// slots per face: three edges and the start. A state may be expanded up to state_expansions
/// times: the crossing point, direction and speed it is reached with depend on the path before it,
/// so a later, slower arrival can still lead on faster.
class Search {
 public:
  Search(const SearchProblem& pb, SearchMemory& memory, int start_face, int goal_face)
      : pb_(pb),
        faces_(pb.triangulation->faces()),
        nodes_(memory.nodes),
        closed_(memory.closed),
        open_(memory.open),
        goals_(memory.goals),
        goal_face_(goal_face),
        per_state_(static_cast<unsigned char>(pb.state_expansions)) {
    nodes_.clear();
    closed_.assign(faces_.size() * 4, 0);
    open_.clear();
    goals_.clear();
    const Waypoint start{pb.start, pb.heading, 0.0, pb.speed_mps};
    const double f_start = start_face == goal_face ? time_to_goal(pb, start) : lower_bound_to_goal(pb, start);
    nodes_.push_back(Node{start_face, 3, -1, -1, -1, start, f_start, true, {}, -1, {}, {}});
    push(nodes_[0].f_s, 0);
  }

  /// Expands nodes in order of f until the goal-face nodes are found (up to channel_candidates of
  /// them, within the slack of the first) or the open list runs dry. False, with result.reason,
  /// when it stopped at the expansion limit before reaching the goal's face.
  bool run(SearchResult& result) {
    // Nodes pop in order of f (nearly: see write), and a goal-face node's f is its exact ETA: the
    // search goes on for alternatives up to (1 + candidate_slack) times the first one's ETA.
    double goal_bound = kInfinity;
    while (!open_.empty()) {
      std::pop_heap(open_.begin(), open_.end(), std::greater<>{});
      const QueueEntry top = open_.back();
      open_.pop_back();
      if (top.f_s > goal_bound) break;
      const int face = nodes_[static_cast<std::size_t>(top.node)].face;
      const std::size_t here = state(face, nodes_[static_cast<std::size_t>(top.node)].slot);
      if (closed_[here] >= per_state_) continue;
      ++closed_[here];
      if (face == goal_face_) {
        if (goals_.empty()) goal_bound = top.f_s * (1.0 + pb_.candidate_slack);
        if (std::none_of(goals_.begin(), goals_.end(), [&](int g) { return same_faces(g, top.node); })) {
          goals_.push_back(top.node);
        }
        if (goals_.size() >= pb_.channel_candidates) break;
        continue;
      }
      if (pb_.max_expansions != 0 && result.expansions >= pb_.max_expansions) {  // N expansions made, N reported
        if (!goals_.empty()) break;  // the channels found so far
        result.reason = "search stopped at the expansion limit (max_expansions)";
        return false;
      }
      ++result.expansions;
      expand(top.node);
    }
    return true;
  }

  /// The channels found into `result` (their storage taken from `spare`), or the reason there is
  /// none.
  void write(SearchResult& result, std::vector<SearchChannel>& spare) {
    if (goals_.empty()) {
      result.reason = "no channel: every route from the robot's face to the goal's face crosses a gate too "
                      "narrow at the robot's arrival (" + std::to_string(blocked_) + " gates blocked)";
      return;
    }
    // Legs that start further back (any-angle) can arrive sooner than their parent's bound promised,
    // so goal-face nodes do not always pop in order of ETA: order them, and keep those within the slack
    // of the fastest.
    const auto eta = [this](int n) { return nodes_[static_cast<std::size_t>(n)].f_s; };
    std::stable_sort(goals_.begin(), goals_.end(), [&](int a, int b) { return eta(a) < eta(b); });
    const double bound = eta(goals_[0]) * (1.0 + pb_.candidate_slack);
    goals_.erase(std::find_if(goals_.begin(), goals_.end(), [&](int g) { return eta(g) > bound; }), goals_.end());
    result.found = true;
    write_channel(pb_, nodes_, goals_[0], result.faces, result.gates);
    result.eta_goal_s = nodes_[static_cast<std::size_t>(goals_[0])].f_s;
    for (std::size_t k = 1; k < goals_.size(); ++k) {
      if (spare.empty()) spare.emplace_back();
      result.alternatives.push_back(std::move(spare.back()));
      spare.pop_back();
      SearchChannel& alt = result.alternatives.back();
      write_channel(pb_, nodes_, goals_[k], alt.faces, alt.gates);
      alt.eta_goal_s = nodes_[static_cast<std::size_t>(goals_[k])].f_s;
    }
  }

 private:
  static std::size_t state(int face, int slot) {
    return static_cast<std::size_t>(face) * 4 + static_cast<std::size_t>(slot);
  }

  void push(double f_s, int node) {
    open_.push_back({f_s, node});
    std::push_heap(open_.begin(), open_.end(), std::greater<>{});
  }

  /// Whether `face` is on the path of `node`. Channels are loopless: a face may not appear twice on
  /// one node's path. Every node on the path of a node being expanded has been expanded itself, so
  /// a face with no closed state is on no path: the walk up the parents is needed only for faces
  /// expanded before.
  [[nodiscard]] bool on_path(int node, int face) const {
    if (!(closed_[state(face, 0)] | closed_[state(face, 1)] | closed_[state(face, 2)] | closed_[state(face, 3)])) {
      return false;
    }
    for (int n = node; n >= 0; n = nodes_[static_cast<std::size_t>(n)].parent) {
      if (nodes_[static_cast<std::size_t>(n)].face == face) return true;
    }
    return false;
  }

  /// Whether the straight leg from node `from`'s waypoint to p crosses the usable part of every
  /// gate entered after it, down to node `to`, in the channel's order, each at a time it is open (a
  /// gate beyond the horizon: it is open at some time, as when it was entered). The order is not
  /// implied: each gate's ends are placed where they are at its own ETA, so in a moving crowd the
  /// gates of a fan round one pedestrian need not cross the line in the order of the channel.
  [[nodiscard]] bool in_sight(int from, int to, Vec2 p) const {
    const Waypoint& w = nodes_[static_cast<std::size_t>(from)].at;
    double later = kInfinity;  // when the leg crosses the gate after this one
    for (int n = to; n != from && n >= 0; n = nodes_[static_cast<std::size_t>(n)].parent) {
      const Node& m = nodes_[static_cast<std::size_t>(n)];
      if (!segments_meet(w.point, p, m.usable[0], m.usable[1])) return false;
      // Nor may it cut into the clearance of the gate's ends between the gates (the chord of a
      // fan round one pedestrian): it would promise a shorter path than the funnel can keep.
      for (const Circle& c : m.ends) {
        if (distance_to_segment(c.center, w.point, p) < c.radius - tol::length_m) return false;
      }
      const double t = crossing_on_leg(pb_.profile, w, p, m.usable[0], m.usable[1]).eta_s;
      if (t > later + tol::time_s) return false;
      later = t;
      if (t <= pb_.horizon_s && !m.feasible.contains(t)) return false;
    }
    return true;
  }

  /// Whether node n's channel has the same faces as node m's.
  [[nodiscard]] bool same_faces(int n, int m) const {
    for (; n >= 0 && m >= 0; n = nodes_[static_cast<std::size_t>(n)].parent, m = nodes_[static_cast<std::size_t>(m)].parent) {
      if (nodes_[static_cast<std::size_t>(n)].face != nodes_[static_cast<std::size_t>(m)].face) return false;
    }
    return n < 0 && m < 0;
  }

  /// Pushes a child of `node` for every neighbouring face whose gate is open at the arrival.
  void expand(int node) {
    const int face = nodes_[static_cast<std::size_t>(node)].face;
    const Face& f = faces_[static_cast<std::size_t>(face)];
    for (int i = 0; i < 3; ++i) {
      const int next = f.neighbor[static_cast<std::size_t>(i)];
      if (next == kOuterFace) continue;
      const Face& nf = faces_[static_cast<std::size_t>(next)];
      const int slot = nf.neighbor[0] == face ? 0 : (nf.neighbor[1] == face ? 1 : 2);
      if (closed_[state(next, slot)] >= per_state_ || on_path(node, next)) continue;
      // Leaving `face` across the edge opposite v[i]: v[i+2] is on the left, v[i+1] on the right.
      const int left = f.v[static_cast<std::size_t>((i + 2) % 3)];
      const int right = f.v[static_cast<std::size_t>((i + 1) % 3)];
      GateStep step = cross_gate(pb_, nodes_[static_cast<std::size_t>(node)].at, left, right);
      if (!step.allowed) {
        ++blocked_;
        continue;
      }
      const int anchor = pull_taut(node, left, right, step);
      const double f_s = next == goal_face_ ? step.at.eta_s + time_to_goal(pb_, step.at)  // exact
                                            : step.at.eta_s + lower_bound_to_goal(pb_, step.at);
      Node child{next, slot, node, left, right, step.at, f_s, step.checked, step.feasible, anchor, step.usable, step.ends};
      nodes_.push_back(std::move(child));
      push(nodes_.back().f_s, static_cast<int>(nodes_.size() - 1));
    }
  }

  /// The path so far, pulled taut where a straight line fits (any-angle, as in Theta*): the leg
  /// may start at the waypoint the node's own leg started from, when the straight line from there
  /// crosses every gate in between within its usable part (in_sight); then `step` becomes that
  /// leg's crossing. The funnel pulls the path taut through the channel, so zigzags between
  /// crossing points are not driven and must not be charged for their corners. Tried only when the
  /// line from there to the ordinary crossing point already passes the node's own gate part (cheap,
  /// and nearly always true when the full test is). Returns the node the leg starts from.
  int pull_taut(int node, int left, int right, GateStep& step) const {
    const Node& here = nodes_[static_cast<std::size_t>(node)];
    const int back = here.anchor;
    if (back < 0 || !segments_meet(nodes_[static_cast<std::size_t>(back)].at.point, step.at.point, here.usable[0],
                                   here.usable[1])) {
      return node;
    }
    GateStep direct = recross_gate(pb_, nodes_[static_cast<std::size_t>(back)].at, left, right, step);
    if (!direct.allowed || !(direct.at.eta_s < step.at.eta_s) || !in_sight(back, node, direct.at.point)) return node;
    step = direct;
    return back;
  }

  const SearchProblem& pb_;
  const std::vector<Face>& faces_;
  std::vector<Node>& nodes_;
  std::vector<unsigned char>& closed_;
  std::vector<QueueEntry>& open_;
  std::vector<int>& goals_;
  int goal_face_;
  unsigned char per_state_;
  std::size_t blocked_ = 0;  // gates found closed
};

}  // namespace

struct SearchWorkspace::Impl : SearchMemory {};

SearchWorkspace::SearchWorkspace() : impl_(std::make_unique<Impl>()) {}
SearchWorkspace::~SearchWorkspace() = default;
SearchWorkspace::SearchWorkspace(SearchWorkspace&&) noexcept = default;
SearchWorkspace& SearchWorkspace::operator=(SearchWorkspace&&) noexcept = default;

SearchResult timed_astar(const SearchProblem& pb) {
  SearchWorkspace workspace;
  SearchResult result;
  timed_astar(pb, workspace, result);
  return result;
}

void timed_astar(const SearchProblem& pb, SearchWorkspace& workspace, SearchResult& result) {
  if (pb.triangulation == nullptr) throw std::invalid_argument("timed_astar: no triangulation");
  SearchMemory& memory = *workspace.impl_;
  reset(result, memory.spare);
  check(pb);
  const Triangulation& tri = *pb.triangulation;
  const Location start_loc = tri.locate(pb.start);
  const Location goal_loc = tri.locate(pb.goal);
  result.start_face = start_loc.face;
  result.goal_face = goal_loc.face;
  if (start_loc.face == kOuterFace || goal_loc.face == kOuterFace) {
    result.reason = start_loc.face == kOuterFace ? "the start lies outside the triangulated area"
                                                 : "the goal lies outside the triangulated area";
    return;
  }
  Search search(pb, memory, start_loc.face, goal_loc.face);
  if (search.run(result)) search.write(result, memory.spare);
}

}  // namespace dynchan
