// SPDX-License-Identifier: MIT
// The funnel stage of plan(): the candidate channel whose funnel path arrives first, and the path
// through it sampled and time-stamped.
#include <cmath>
#include <string>
#include <utility>

#include "dynchan/planner/path_timing.hpp"
#include "dynchan/search/speed_profile.hpp"
#include "dynchan/text.hpp"
#include "stages.hpp"

namespace dynchan::planner_detail {

ChannelPath::ChannelPath(const PlannerConfig& config, const SearchProblem& problem, PathWorkspace& ws,
                         PlanResult& result)
    : config_(config),
      problem_(problem),
      ws_(ws),
      result_(result),
      circles_(ws.channel.circles),
      portals_(ws.channel.portals) {}

/// The channel's circles (made consistent) and the funnel's path through them.
void ChannelPath::pull(std::span<const SearchGate> gates, ChannelCircles& cc, FunnelPath& path) const {
  channel_circles(gates, problem_.vertices, problem_.clearance, config_.standing_speed_mps, cc);
  make_circles_consistent(problem_.start, problem_.goal, cc.circles, cc.portals);
  path = funnel_path(problem_.start, problem_.goal, cc.circles, cc.portals);
}

/// When the robot arrives along the path, sampled as plan() samples it (+inf for a path it would
/// not return).
double ChannelPath::arrival_s(const FunnelPath& path) const {
  if (!path.settled || path.pieces.empty() || !(path.length_m / config_.sample_step_m < kMaxPathSamples)) {
    return kInfinity;
  }
  return sampled_arrival_s(problem_.profile, path, config_.sample_step_m, problem_.speed_mps, problem_.heading);
}

// The search ranks channels by the time through its crossing points, but the robot drives the
// funnel's path, and the two orders can differ.
void ChannelPath::choose_channel(SearchResult& found) {
  ws_.others_count = 0;
  pull(found.gates, ws_.channel, result_.funnel);
  if (found.alternatives.empty()) return;
  double best_s = arrival_s(result_.funnel);
  for (SearchChannel& alt : found.alternatives) {
    pull(alt.gates, ws_.candidate, ws_.candidate_funnel);
    double t = arrival_s(ws_.candidate_funnel);
    if (t < best_s) {
      std::swap(t, best_s);
      std::swap(found.faces, alt.faces);
      std::swap(found.gates, alt.gates);
      std::swap(found.eta_goal_s, alt.eta_goal_s);
      std::swap(ws_.channel, ws_.candidate);
      std::swap(result_.funnel, ws_.candidate_funnel);
    }
    // The one not chosen (the candidate, or the one it replaced; t its arrival), when returnable.
    if (config_.alternatives && std::isfinite(t)) {
      if (ws_.others_count == ws_.others.size()) ws_.others.emplace_back();
      std::swap(ws_.others[ws_.others_count++], ws_.candidate_funnel);  // the next pull() overwrites it
    }
  }
}

/// A channel but no path to return: no_path with the reason, the funnel's pieces dropped. False.
bool ChannelPath::no_path(std::string reason) {
  result_.status = PlanStatus::no_path;
  result_.reason = std::move(reason);
  result_.funnel = {};
  report_circles(ws_.channel, problem_.vertices.size(), result_.circles, result_.funnel);
  result_.path.points.clear();  // a path sampled before it was refused is not returned either
  return false;
}

bool ChannelPath::sample() {
  if (!result_.funnel.settled) {  // a degenerate channel the funnel gave up on: no path it can vouch for
    return no_path("the funnel did not settle on a path through the channel's " + std::to_string(portals_.size()) +
                   " gates within its work bound");
  }
  double samples = 1.0;
  for (const PathPiece& p : result_.funnel.pieces) samples += std::ceil(p.length() / config_.sample_step_m) + 1.0;
  if (!(samples <= kMaxPathSamples)) {  // a path of a million kilometres: too many points to return
    return no_path("the path is " + format_number(result_.funnel.length_m) + " m long: more than 1e6 points at "
                   "sample_step_m = " + format_number(config_.sample_step_m) + " m (raise sample_step_m)");
  }
  result_.path.points = sample_path(result_.funnel, config_.sample_step_m);
  return true;
}

/// The funnel through the waypoints, and through the portals of the pedestrians beside the channel
/// once they were kept (the waypoints moved to their gates there).
void ChannelPath::run_funnel() {
  std::span<const Portal> portals = portals_;
  std::span<const PortalWaypoint> at = through_;
  if (own_portals_) {
    portals = ws_.funnel_portals;
    ws_.shifted.assign(through_.begin(), through_.end());
    for (PortalWaypoint& w : ws_.shifted) w.portal = ws_.gate_at[w.portal];
    at = ws_.shifted;
  }
  result_.funnel = funnel_path(problem_.start, problem_.goal, circles_, portals, at);
}

namespace {

/// Time-stamps `path`'s points from the problem's start, speed and heading; `length_m` is the exact
/// path's.
void stamp(const SearchProblem& problem, double length_m, TimedPath& path) {
  path.times_s = time_stamps(problem.profile, path.points, problem.speed_mps, problem.heading);
  path.length_m = length_m;
  path.duration_s = path.times_s.empty() ? 0.0 : path.times_s.back();
}

}  // namespace

void time_stamp_path(const SearchProblem& problem, PlanResult& result) {
  stamp(problem, result.funnel.length_m, result.path);
}

void ChannelPath::finish() {
  report_circles(ws_.channel, problem_.vertices.size(), result_.circles, result_.funnel);
  time_stamp_path(problem_, result_);
  // choose_channel() kept only the funnel paths with a finite arrival: settled, and short enough
  // to sample.
  for (std::size_t i = 0; i < ws_.others_count; ++i) {
    const FunnelPath& f = ws_.others[i];
    TimedPath& alt = result_.alternatives.emplace_back();
    alt.points = sample_path(f, config_.sample_step_m);
    stamp(problem_, f.length_m, alt);
  }
}

}  // namespace dynchan::planner_detail
