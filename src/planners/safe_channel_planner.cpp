// SPDX-License-Identifier: MIT
#include "dynchan/planners/safe_channel_planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "dynchan/planners/drivable_start.hpp"
#include "dynchan/search/speed_profile.hpp"
#include "dynchan/tolerances.hpp"

namespace dynchan::planners {

std::span<const ConfigField<SafeChannelConfig>> SafeChannelConfig::fields() {
  using C = SafeChannelConfig;
  static const std::array<ConfigField<C>, 24> f{{
      {"predict_check", &C::predict_check, "1", 0, false, 1, "check the car's motion along the route against the predictions"},
      {"speed_planning", &C::speed_planning, "1", 0, false, 1, "plan the speed along the route against the predictions"},
      {"evasion", &C::evasion, "1", 0, false, 1, "evade (1) or brake (0) when no safe continuation exists"},
      {"hysteresis", &C::hysteresis, "1", 0, false, 1, "keep the previous route unless the new one is clearly better"},
      {"route_range", &C::route_range, "1", 0, false, 1,
       "plan the route among the pedestrians within v_max * horizon_s of the robot (1), or among all (0)"},
      {"time_consistent", &C::time_consistent, "1", 0, false, 1,
       "place the route's circles where pedestrians are as the robot passes them on last cycle's timing"},
      {"drivable_start", &C::drivable_start, "1", 0, false, 1,
       "start the route along the car's heading, no tighter than its turning radius"},
      {"route_choice", &C::route_choice, "1", 0, false, 1,
       "when the chosen route is delayed or unsafe, follow the candidate channel that safely arrives first"},
      {"standing_gates", &C::standing_gates, "1", 0, false, 1,
       "a narrow gate keeps a standing pedestrian's circle and takes the room from the walker's"},
      {"arc_speed", &C::arc_speed, "1", 0, false, 1,
       "pure pursuit slows for the heading error to the route, not for the angle to its goal point"},
      {"motion_search", &C::motion_search, "1", 0, false, 1,
       "drive the car's own motions in space and time found along the route (1), or the route (0)"},
      {"motion_clearance_m", &C::motion_clearance_m, "m", 0, false, 100,
       "the motion search's centre distance kept from where a pedestrian is now"},
      {"motion_beam_width", &C::motion_beam_width, "1", 1, false, 1000, "sequences the motion search keeps after each hold"},
      {"motion_hold_s", &C::motion_hold_s, "s", 0, true, 10, "how long the motion search holds each command"},
      {"motion_speed_levels", &C::motion_speed_levels, "1", 1, false, 20, "forward speeds the motion search samples besides braking"},
      {"motion_period", &C::motion_period, "cycles", 1, false, 100, "control cycles between two full motion searches"},
      {"route_period", &C::route_period, "cycles", 1, false, 100, "control cycles between route replans"},
      {"passive_safety", &C::passive_safety, "1", 0, false, 1,
       "evasion without a free manoeuvre: least likely to collide (0), or stand when no sooner to collide (1)"},
      {"switch_s", &C::switch_s, "s", 0, false, 60,
       "evasion without a free constant manoeuvre: also switch to another command at this time (0: never)"},
      {"safety_horizon_s", &C::horizon_s, "s", 0, true, 60, "look-ahead of the check, the speed planner and the evasion"},
      {"safety_dt_s", &C::dt_s, "s", 0, true, 1, "time step of the predictions and the check"},
      {"clearance_m", &C::clearance_m, "m", 0, false, 100, "centre distance kept from where a pedestrian is now"},
      {"clearance_growth_mps", &C::clearance_growth_mps, "m/s", 0, false, 10,
       "clearance added per second of look-ahead"},
      {"hysteresis_s", &C::hysteresis_s, "s", 0, false, 60, "how much earlier a new route must arrive to replace the previous"},
  }};
  return f;
}

void validate(const SafeChannelConfig& config) {
  validate_fields(config, "dc");
  if (!rows_per_hold(config.motion_hold_s, config.dt_s)) {
    throw std::invalid_argument("dc: motion_hold_s = " + std::to_string(config.motion_hold_s) +
                                " s is not a whole number of safety_dt_s = " + std::to_string(config.dt_s) + " s");
  }
}

namespace {

SpeedPlanConfig speed_plan_config(const SafeChannelConfig& c) {
  validate(c);
  SpeedPlanConfig out;
  out.clearance_m = c.clearance_m;
  out.clearance_growth_mps = c.clearance_growth_mps;
  out.horizon_s = c.horizon_s;
  out.resolution_s = c.dt_s;
  return out;
}

MotionSearchConfig motion_config(const SafeChannelConfig& c) {
  MotionSearchConfig out;
  out.horizon_s = c.horizon_s;
  out.hold_s = c.motion_hold_s;
  out.speed_levels = c.motion_speed_levels;
  out.beam_width = c.motion_beam_width;
  return out;
}

EvasionConfig evasion_config(const SafeChannelConfig& c) {
  EvasionConfig out;
  out.passive_safety = c.passive_safety;
  out.switch_s = c.switch_s;
  out.horizon_s = c.horizon_s;
  return out;
}

}  // namespace

namespace {

PlannerConfig route_config(PlannerConfig c, const SafeChannelConfig& safety) {
  if (safety.time_consistent) c.passing_rounds = std::max(c.passing_rounds, 1);
  if (safety.route_choice && safety.speed_planning) c.alternatives = 1;
  if (safety.standing_gates && c.standing_speed_mps == 0.0) c.standing_speed_mps = kStandingSpeedMps;
  return c;
}

}  // namespace

SafeChannelPlanner::SafeChannelPlanner(PlannerConfig route, SafeChannelConfig safety)
    : given_(route), route_(route_config(route, safety)), safety_(safety), evasion_(evasion_config(safety)), motion_(motion_config(safety)), speed_(speed_plan_config(safety)) {
  pursuit_.slow_for_goal_angle = safety_.arc_speed == 0;
  // The motion search's table for the default car, ahead of the first cycle.
  if (safety_.motion_search) motion_.prepare(sim::RobotLimits{}, safety_.dt_s);
}

std::vector<NamedParam> SafeChannelPlanner::params() const {
  std::vector<NamedParam> out = planner_config_params(given_);
  for (const NamedParam& p : config_params(safety_)) out.push_back(p);
  return out;
}

void SafeChannelPlanner::reset(std::uint64_t seed) {
  route_.reset(seed);
  cycle_ = 0;
  previous_.reset();
  driven_ = {};
  motion_previous_.clear();
  motion_age_ = 0;
}

namespace {

/// The part of `path` after the point nearest to `here`, starting at `here`.
std::vector<Vec2> remainder_from(const std::vector<Vec2>& path, Vec2 here) {
  std::size_t best_segment = 0;
  double best_d = std::numeric_limits<double>::infinity();
  Vec2 best_point = path.front();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i];
    const Vec2 ab = path[i + 1] - a;
    const double len_sq = norm_sq(ab);
    const double u = len_sq > 0.0 ? std::clamp(dot(here - a, ab) / len_sq, 0.0, 1.0) : 0.0;
    const Vec2 q = a + ab * u;
    if (const double d = distance(here, q); d < best_d) {
      best_d = d;
      best_segment = i;
      best_point = q;
    }
  }
  std::vector<Vec2> out{here};
  if (best_point != here) out.push_back(best_point);
  for (std::size_t i = best_segment + 1; i < path.size(); ++i) {
    if (path[i] != out.back()) out.push_back(path[i]);
  }
  return out;
}

}  // namespace

bool SafeChannelPlanner::previous_route(const Observation& obs, TimedPath& out) const {
  if (!previous_ || previous_->points.size() < 2) return false;
  out.points = remainder_from(previous_->points, obs.robot.position);
  if (out.points.size() < 2) return false;
  time_along(obs, out);
  return true;
}

void SafeChannelPlanner::time_along(const Observation& obs, TimedPath& path) const {
  const PlannerConfig& c = route_.config();
  const SpeedProfile profile{std::min(c.v_max, obs.limits.max_speed_mps), c.a_max, c.turn_speed_floor};
  const Vec2 heading = obs.robot.speed_mps > 0.0
                           ? Vec2{std::cos(obs.robot.heading_rad), std::sin(obs.robot.heading_rad)}
                           : Vec2{};
  path.times_s = time_stamps(profile, path.points, obs.robot.speed_mps, heading);
  path.duration_s = path.times_s.empty() ? 0.0 : path.times_s.back();
  path.length_m = 0.0;
  for (std::size_t i = 1; i < path.points.size(); ++i) path.length_m += distance(path.points[i - 1], path.points[i]);
}

void SafeChannelPlanner::check_own_timing(Candidate& c) {
  // Where the path's own time stamps put the robot at each row of the predictions.
  const int rows = check_rows();
  positions_.resize(static_cast<std::size_t>(rows));
  std::size_t i = 0;
  const std::vector<Vec2>& pts = c.path.points;
  const std::vector<double>& ts = c.path.times_s;
  for (int k = 0; k < rows; ++k) {
    const double t = predicted_.time_s(k);
    while (i + 1 < ts.size() && ts[i + 1] <= t) ++i;
    if (i + 1 >= ts.size()) {
      positions_[static_cast<std::size_t>(k)] = pts.back();
      continue;
    }
    const double span = ts[i + 1] - ts[i];
    const double u = span > 0.0 ? std::clamp((t - ts[i]) / span, 0.0, 1.0) : 0.0;
    positions_[static_cast<std::size_t>(k)] = lerp(pts[i], pts[i + 1], u);
  }
  c.safe = first_conflict(positions_, predicted_, safety_.clearance()).row < 0;
  c.arrival_s = c.path.duration_s;
}

void SafeChannelPlanner::plan_speed_along(const Observation& obs, Candidate& c) {
  const SpeedLimits limits{obs.limits.max_speed_mps, obs.limits.max_accel_mps2, obs.limits.max_brake_mps2};
  speed_.plan(c.path.points, std::clamp(obs.robot.speed_mps, 0.0, limits.v_max_mps), limits, predicted_, plan_);
  c.safe = plan_.status != SpeedPlanStatus::conflict;
  c.conflict_s = plan_.conflict_s.value_or(kInfinity);
  c.command_speed_mps = plan_.command_speed_mps;
  // The arrival it promises: its own, or the horizon's distance and the rest at full speed.
  const double s_end = plan_.s_m.empty() ? 0.0 : plan_.s_m.back();
  c.arrival_s = plan_.arrival_s ? *plan_.arrival_s
                                : plan_.dt_s * static_cast<double>(plan_.s_m.size() - 1) +
                                      std::max(0.0, c.path.length_m - s_end) / limits.v_max_mps;
  // The profile's time-stamped stretch, then the rest of the route at the route's own pace.
  TimedPath timed = plan_.path;
  if (!plan_.arrival_s && !timed.points.empty()) {
    double along = 0.0;
    double t = timed.times_s.back();
    for (std::size_t i = 1; i < c.path.points.size(); ++i) {
      const double seg = distance(c.path.points[i - 1], c.path.points[i]);
      along += seg;
      if (along <= s_end + 1e-9) continue;
      t += c.path.times_s[i] - c.path.times_s[i - 1];
      timed.points.push_back(c.path.points[i]);
      timed.times_s.push_back(t);
    }
    timed.length_m = c.path.length_m;
    timed.duration_s = t;
  }
  c.path = std::move(timed);
}

void SafeChannelPlanner::make_drivable(const Observation& obs, TimedPath& path) const {
  // The car's turning radii: at kDrivableTurnFraction of full lock, and at full lock.
  const sim::RobotLimits& l = obs.limits;
  const double tan_lock = std::tan(l.max_steering_rad);
  path.points = drivable_start(path.points, obs.robot.position, obs.robot.heading_rad,
                               l.wheelbase_m / (kDrivableTurnFraction * tan_lock), route_.config().sample_step_m,
                               EndReach{l.wheelbase_m / tan_lock, obs.goal_tolerance_m});
  time_along(obs, path);
}

void SafeChannelPlanner::judge(const Observation& obs, Candidate& c) {
  if (safety_.drivable_start && c.path.points.size() >= 2) make_drivable(obs, c.path);
  c.route = c.path;
  if (c.path.points.size() < 2) {
    c.safe = false;
    c.conflict_s = 0.0;
    return;
  }
  if (safety_.speed_planning) {
    plan_speed_along(obs, c);
  } else if (safety_.predict_check) {
    check_own_timing(c);
  } else {
    c.safe = true;
    c.arrival_s = c.path.duration_s;
  }
}

namespace {

/// Safe before unsafe; of two safe ones the earlier arrival, of two unsafe ones the later conflict.
bool better(const auto& a, const auto& b) {
  if (a.safe != b.safe) return a.safe;
  return a.safe ? a.arrival_s < b.arrival_s : a.conflict_s > b.conflict_s;
}

}  // namespace

void SafeChannelPlanner::choose_route(const Observation& obs) {
  const Candidate& first = candidates_[0];
  // Driven at its own pace (within a step of the speed planner's grid): nothing to gain.
  if (first.safe && first.arrival_s <= first.route.duration_s + safety_.dt_s) return;
  const DecisionStatus status = first.status;  // the route planner's, for every channel it offers
  for (const TimedPath& alt : route_.last_result().alternatives) {
    Candidate c{{}, alt, status};
    judge(obs, c);
    if (better(c, candidates_[0])) candidates_[0] = std::move(c);
  }
}

double SafeChannelPlanner::route_range_m() const {
  const PlannerConfig& c = route_.config();
  return c.v_max * c.horizon_s;
}

const Observation& SafeChannelPlanner::route_observation(const Observation& obs) {
  if (!safety_.route_range) return obs;
  const double range = route_range_m();
  near_.clear();
  for (const Pedestrian& p : obs.pedestrians) {
    if (distance(p.position, obs.robot.position) <= range) near_.push_back(p);
  }
  route_obs_ = obs;
  route_obs_.pedestrians = near_;
  return route_obs_;
}

void SafeChannelPlanner::pass_timing(const Observation& obs) {
  TimedPath from_now;
  const double elapsed = obs.time_s - driven_at_s_;
  const std::vector<double>& ts = driven_.times_s;
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const double t = ts[i] - elapsed;
    if (t < 0.0) continue;
    if (from_now.points.empty() && i > 0 && ts[i] > ts[i - 1]) {  // where the robot was to be now
      const double u = (elapsed - ts[i - 1]) / (ts[i] - ts[i - 1]);
      from_now.points.push_back(lerp(driven_.points[i - 1], driven_.points[i], u));
      from_now.times_s.push_back(0.0);
    }
    from_now.points.push_back(driven_.points[i]);
    from_now.times_s.push_back(t);
  }
  route_.set_passing_timing(from_now);
}

int SafeChannelPlanner::check_rows() const {
  return std::min(predicted_.steps, static_cast<int>(std::ceil(safety_.horizon_s / safety_.dt_s - 1e-9))) + 1;
}

Decision SafeChannelPlanner::decide(const Observation& obs) {
  if (!safety_.motion_search && !safety_.predict_check && !safety_.speed_planning && !safety_.hysteresis &&
      !safety_.evasion) {
    return route_.decide(obs);
  }
  // The speed planner and the evasion look equally far ahead.
  predict_crowd(predictor_of(obs), obs.pedestrians, safety_.dt_s,
                static_cast<int>(std::ceil(safety_.horizon_s / safety_.dt_s - 1e-9)), predicted_);
  if (safety_.motion_search) return decide_by_motion(obs);
  candidates_.clear();
  Candidate kept;
  kept.status = DecisionStatus::kept;
  // Only hysteresis and a route period longer than one cycle read the previous route.
  const bool keeps_routes = safety_.hysteresis || safety_.route_period > 1;
  // Between route replans the previous route is followed while it stays safe.
  const bool due = cycle_++ % safety_.route_period == 0;
  if (!due && previous_route(obs, kept.path)) {
    judge(obs, kept);
    if (kept.safe) candidates_.push_back(std::move(kept));
  }
  // The fresh route, and the previous cycle's from where the robot is now.
  Decision fresh;
  if (candidates_.empty()) {
    if (safety_.time_consistent) pass_timing(obs);
    fresh = route_.decide(route_observation(obs));
    if (fresh.kind == Decision::Kind::path) candidates_.push_back({{}, std::move(fresh.path), fresh.status});
    Candidate previous;
    previous.status = DecisionStatus::kept;
    if (safety_.hysteresis && previous_route(obs, previous.path)) candidates_.push_back(std::move(previous));
    for (Candidate& c : candidates_) judge(obs, c);
    if (safety_.route_choice && safety_.speed_planning && fresh.kind == Decision::Kind::path) choose_route(obs);
  }
  // Safe before unsafe; of two safe ones the fresh route only when it arrives hysteresis_s
  // earlier; of two unsafe ones the later conflict.
  Candidate* chosen = candidates_.empty() ? nullptr : &candidates_[0];
  if (candidates_.size() == 2) {
    const Candidate& f = candidates_[0];
    const Candidate& k = candidates_[1];
    const bool take_kept = f.safe != k.safe ? k.safe
                           : f.safe         ? k.arrival_s <= f.arrival_s + safety_.hysteresis_s
                                            : k.conflict_s > f.conflict_s;
    if (take_kept) chosen = &candidates_[1];
  }
  if (safety_.time_consistent) {
    driven_ = chosen != nullptr ? chosen->path : TimedPath{};
    driven_at_s_ = obs.time_s;
  }
  Decision d;
  if (chosen != nullptr && chosen->safe) {
    d.status = chosen->status;
    if (keeps_routes) previous_ = chosen->route;
    d.path = std::move(chosen->path);
    if (!safety_.speed_planning) {
      d.kind = Decision::Kind::path;
      return d;
    }
    // Pure pursuit of the route steers; the speed is the planned profile's (pure pursuit's own,
    // slower for a large heading error or the stop at the end, when that is lower).
    const sim::PursuitResult pr = pure_pursuit(obs.robot, chosen->route, obs.limits, pursuit_);
    d.kind = Decision::Kind::command;
    d.command = {std::min(pr.command.speed_mps, chosen->command_speed_mps), pr.command.steering_rad};
    return d;
  }
  // No safe continuation.
  if (chosen == nullptr) return evade(obs, nullptr, fresh.status);
  if (keeps_routes) previous_ = chosen->route;
  Decision e = evade(obs, &chosen->route, DecisionStatus::conflict);
  e.path = std::move(chosen->path);  // the route as it was to be driven
  return e;
}

Decision SafeChannelPlanner::evade(const Observation& obs, const TimedPath* route, DecisionStatus status) {
  // Evade, preferring what pure pursuit of the route would do; or brake and hold, as the paper's
  // planner does without a path.
  Decision d;
  d.kind = Decision::Kind::command;
  d.command = {0.0, obs.robot.steering_rad};
  d.status = status;
  if (safety_.evasion) {
    sim::Command preferred = d.command;
    if (route != nullptr) preferred = pure_pursuit(obs.robot, *route, obs.limits, pursuit_).command;
    const EvasionChoice e = evasion_.choose(obs.robot, obs.limits, predicted_, preferred);
    d.command = e.manoeuvre.command;
    d.status = e.status == EvasionStatus::free ? DecisionStatus::evade_free : DecisionStatus::evade_best_effort;
  }
  return d;
}

Decision SafeChannelPlanner::decide_by_motion(const Observation& obs) {
  // The guide: the route planned afresh every route_period cycles, in between the previous one
  // from where the robot is now; as the car can drive it.
  TimedPath route;
  DecisionStatus status = DecisionStatus::no_path;
  const bool due = cycle_++ % safety_.route_period == 0;
  if (!due && previous_route(obs, route)) {
    status = DecisionStatus::kept;
  } else {
    route = {};
    if (safety_.time_consistent) pass_timing(obs);
    Decision fresh = route_.decide(route_observation(obs));
    status = fresh.status;
    if (fresh.kind == Decision::Kind::path) route = std::move(fresh.path);
  }
  const bool has_route = route.points.size() >= 2;
  if (has_route && safety_.drivable_start) make_drivable(obs, route);
  previous_.reset();
  if (has_route) previous_ = route;
  Decision d;
  if (!search_motion(obs, route.points, d)) {
    // No conflict-free sequence of the car's own motions; the route's own timing, keeping a larger
    // clearance, would find none either: evade.
    d = evade(obs, has_route ? &route : nullptr, has_route ? DecisionStatus::conflict : status);
    if (has_route) d.path = std::move(route);
  }
  if (safety_.time_consistent) {
    driven_ = d.path;
    driven_at_s_ = obs.time_s;
  }
  return d;
}

bool SafeChannelPlanner::search_motion(const Observation& obs, std::span<const Vec2> route, Decision& d) {
  // Last cycle's sequence from now on, hold by hold (the command under way at each hold's start),
  // its last command held to the horizon.
  shifted_.clear();
  if (!motion_previous_.empty()) {
    const double hold = motion_.config().hold_s;
    const double elapsed = std::max(0.0, obs.time_s - motion_at_s_);
    const std::size_t n = motion_previous_.size();
    for (std::size_t j = 0; j < n; ++j) {
      const auto i = static_cast<std::size_t>(std::floor((elapsed + static_cast<double>(j) * hold) / hold + 1e-9));
      shifted_.push_back(motion_previous_[std::min(i, n - 1)]);
    }
  }
  const std::array<Vec2, 2> straight{obs.robot.position, obs.goal};
  const std::span<const Vec2> guide = route.size() >= 2 ? route : std::span<const Vec2>(straight);
  const GrowingClearance clearance{safety_.motion_clearance_m, safety_.clearance_growth_mps};
  // Between full searches, last cycle's sequence while it stays conflict-free.
  MotionPlan m;
  const bool follow = !shifted_.empty() && motion_age_ + 1 < safety_.motion_period;
  if (follow) {
    m = motion_.search(obs.robot, obs.limits, predicted_, clearance, guide, obs.goal, obs.goal_tolerance_m, shifted_, true);
  }
  if (follow && m.found) {
    ++motion_age_;
  } else {
    m = motion_.search(obs.robot, obs.limits, predicted_, clearance, guide, obs.goal, obs.goal_tolerance_m, shifted_);
    motion_age_ = 0;
  }
  if (!m.found) {
    motion_previous_.clear();
    return false;
  }
  // The sequence as found, and when; a sequence followed keeps the time its holds began.
  if (motion_age_ == 0) {
    motion_previous_ = m.command_indices;
    motion_at_s_ = obs.time_s;
  }
  d.kind = Decision::Kind::command;
  d.command = m.command;
  d.status = DecisionStatus::motion;
  d.path = std::move(m.path);
  return true;
}

std::unique_ptr<Planner> make_safe_channel_planner(std::span<const NamedParam> overrides) {
  SafeChannelConfig safety;
  std::vector<NamedParam> route;
  for (const NamedParam& p : overrides) {
    if (set_config_param(safety, p.first, p.second)) continue;
    if (p.first != "d_thresh" && find_field<PlannerConfig>(p.first) == nullptr) {
      throw std::invalid_argument("planner dc has no parameter '" + p.first + "' (known: " + field_names<PlannerConfig>() +
                                  ", " + field_names<SafeChannelConfig>() + ")");
    }
    route.push_back(p);
  }
  return std::make_unique<SafeChannelPlanner>(dc_config("dc", route), safety);
}

}  // namespace dynchan::planners
