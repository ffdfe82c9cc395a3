// SPDX-License-Identifier: MIT
// Path repair: the funnel's path must cross every gate of the channel in order and keep the
// circles; where it does not, it is planned again through waypoints in the gates.
#include <algorithm>
#include <string>
#include <utility>

#include "stages.hpp"

namespace dynchan::planner_detail {

/// The first gate missed; none when the gates are first crossed in order (which implies that).
/// Sets in_order_.
std::optional<std::size_t> ChannelPath::first_missed() {
  in_order_ = crosses_portals_in_order(result_.path.points, circles_, portals_);
  return in_order_ ? std::nullopt : first_uncrossed_portal(result_.path.points, circles_, portals_);
}

/// A waypoint in the middle of the free gap of gate k, among the others in gate order.
void ChannelPath::add_waypoint(std::size_t k) {
  const Circle& l = circles_[static_cast<std::size_t>(portals_[k].left)];
  const Circle& r = circles_[static_cast<std::size_t>(portals_[k].right)];
  const double len = distance(l.center, r.center);
  const double from_left = len > 0.0 ? std::clamp(0.5 * (len + l.radius - r.radius), 0.0, len) / len : 0.5;
  through_.insert(std::upper_bound(through_.begin(), through_.end(), k,
                                   [](std::size_t x, const PortalWaypoint& w) { return x < w.portal; }),
                  PortalWaypoint{k, l.center + (r.center - l.center) * from_left});
}

// In rare channels (a few random crowds in a million, more among degenerate ones, where the channel
// winds round circles in ways the funnel's local tests do not foresee) the path misses a gate: it is
// then planned again through a waypoint in the middle of the free gap of each gate it missed, and a
// channel it still cannot follow gets no path rather than one through a closed gate.
bool ChannelPath::repair_missed_gates() {
  for (std::optional<std::size_t> missed = first_missed(); missed; missed = first_missed()) {
    const std::size_t k = *missed;
    if (through_.size() >= kMaxFunnelWaypoints ||
        std::any_of(through_.begin(), through_.end(), [&](const PortalWaypoint& w) { return w.portal == k; })) {
      const GateCrossing& g = result_.gates[k];
      return no_path("the funnel's path misses gate " + std::to_string(g.a.value) + "-" + std::to_string(g.b.value) +
                     " (" + std::to_string(k + 1) + " of " + std::to_string(portals_.size()) + ") of the channel");
    }
    add_waypoint(k);
    run_funnel();
    if (!sample()) return false;
  }
  return true;
}

// Rarer still (a few random crowds in a million), the path crosses every gate but strays from the
// channel on the way: round a circle that reaches across a later gate, crossing it early, or into a
// circle the funnel's local tests missed. The path is then planned again through a waypoint in the
// free stretch of every gate, and kept if it does neither; else the funnel's own path stands, and
// plan() reports it as stray_path.
bool ChannelPath::repair_strays() {
  if (in_order_ && keeps_circles(result_.path.points, circles_, tol::circle_entry_m)) return true;
  const bool own_in_order = in_order_;
  free_waypoints(circles_, portals_, through_);
  FunnelPath own = std::move(result_.funnel);
  std::vector<Vec2> own_points = std::move(result_.path.points);
  run_funnel();
  bool better = result_.funnel.settled;
  if (better) {
    if (!sample()) return false;
    better = crosses_portals_in_order(result_.path.points, circles_, portals_) &&
             keeps_circles(result_.path.points, circles_, tol::circle_entry_m);
  }
  if (!better) {
    strays_ = true;
    result_.reason = std::string("the path ") + (own_in_order ? "enters a clearance circle" : "crosses a gate out of order") +
                     "; planned again through every gate's free stretch, it did no better";
    result_.funnel = std::move(own);
    result_.path.points = std::move(own_points);
  }
  return true;
}

}  // namespace dynchan::planner_detail
