// SPDX-License-Identifier: MIT
// The vertices plan() triangulates: the pedestrians, the workspace's corners and a frame round
// everything.
#include <algorithm>

#include "stages.hpp"

namespace dynchan::planner_detail {

namespace {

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

}  // namespace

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

}  // namespace dynchan::planner_detail
