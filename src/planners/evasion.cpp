// SPDX-License-Identifier: MIT
// Evasive manoeuvres: commands held over the horizon, or switching once, each simulated and tested
// against the predicted pedestrians near the robot row by row, and given up as soon as the complete
// ones show that it cannot be chosen (branch and bound).
#include "dynchan/planners/evasion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dynchan::planners {

std::span<const ConfigField<EvasionConfig>> EvasionConfig::fields() {
  static const std::array<ConfigField<EvasionConfig>, 11> f{{
      {"collision_distance_m", &EvasionConfig::collision_distance_m, "m", 0, true, 100,
       "collision distance, centre to centre"},
      {"margin_m", &EvasionConfig::margin_m, "m", 0, false, 10, "safety margin at the present instant"},
      {"margin_growth_mps", &EvasionConfig::margin_growth_mps, "m/s", 0, false, 10,
       "growth of the margin per second of look-ahead"},
      {"horizon_s", &EvasionConfig::horizon_s, "s", 0, true, 60, "look-ahead of every manoeuvre"},
      {"steering_levels", &EvasionConfig::steering_levels, "1", 1, false, 51, "steering angles sampled"},
      {"speed_levels", &EvasionConfig::speed_levels, "1", 1, false, 20, "forward speeds sampled besides braking"},
      {"comfort_clearance_m", &EvasionConfig::comfort_clearance_m, "m", 0, false, 10,
       "clearance beyond the required distance a free manoeuvre is preferred to keep"},
      {"route_tolerance_m", &EvasionConfig::route_tolerance_m, "m", 0, false, 100,
       "largest distance from the preferred command's route at which a free manoeuvre still follows it"},
      {"passive_safety", &EvasionConfig::passive_safety, "1", 0, false, 1,
       "without a free manoeuvre: least likely to collide (0), or stand when no later to collide (1)"},
      {"switch_s", &EvasionConfig::switch_s, "s", 0, false, 60,
       "when no constant manoeuvre is free, also try switching to another command at this time (0: never)"},
      {"exhaustive", &EvasionConfig::exhaustive, "1", 0, false, 1,
       "score every candidate over the whole horizon (1), or give up on those that cannot be chosen (0)"},
  }};
  return f;
}

void validate(const EvasionConfig& config) { validate_fields(config, "EvasionConfig"); }

double required_distance_m(const EvasionConfig& config, double ahead_s) {
  return config.collision_distance_m + config.margin_m + config.margin_growth_mps * ahead_s;
}

double margin_at_m(const EvasionConfig& config, double ahead_s) {
  return std::max(kMinMarginM, required_distance_m(config, ahead_s) - config.collision_distance_m);
}

std::string_view to_string(EvasionStatus status) {
  switch (status) {
    case EvasionStatus::free: return "free";
    case EvasionStatus::best_effort: return "best_effort";
  }
  return "unknown";
}

namespace {

/// A candidate with no trunk: rolled out from the robot's state.
constexpr std::size_t kNoTrunk = std::numeric_limits<std::size_t>::max();
/// State values this close outside a limit are rounding (as sim::step treats them).
constexpr double kStateSlack = 1e-9;
/// horizon_s / dt_s within this of a whole number of rows is that number (rounding of the quotient).
constexpr double kRowRounding = 1e-9;
/// Relative slack of the radius within which a pedestrian is near the robot (gather_crowd), and
/// the absolute slack per metre of the robot's coordinates: far above the rounding of a rollout.
constexpr double kNearSlack = 1e-9;

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("Evasion: " + what); }

void check_state(const sim::CarState& robot, const sim::RobotLimits& limits) {
  validate(limits);
  if (!is_finite(robot.position) || !std::isfinite(robot.heading_rad) || !std::isfinite(robot.speed_mps) ||
      !std::isfinite(robot.steering_rad)) {
    fail("the robot state must be finite");
  }
  if (robot.speed_mps < -kStateSlack || robot.speed_mps > limits.max_speed_mps + kStateSlack) {
    fail("robot.speed_mps = " + std::to_string(robot.speed_mps) + " is outside [0, max_speed_mps]");
  }
  if (std::abs(robot.steering_rad) > limits.max_steering_rad + kStateSlack) {
    fail("robot.steering_rad = " + std::to_string(robot.steering_rad) + " exceeds max_steering_rad");
  }
}

/// Prediction rows 1..rows cover the horizon; validates the prediction's shape.
int horizon_rows(const PredictedCrowd& crowd, const EvasionConfig& config) {
  if (!std::isfinite(crowd.dt_s) || crowd.dt_s <= 0.0) {
    fail("crowd.dt_s must be finite and > 0, got " + std::to_string(crowd.dt_s));
  }
  if (crowd.steps < 0) fail("crowd.steps must be >= 0, got " + std::to_string(crowd.steps));
  const std::size_t rows_held = static_cast<std::size_t>(crowd.steps) + 1;
  const bool sized = crowd.count == 0 ? crowd.positions.empty()
                                      : crowd.positions.size() % crowd.count == 0 &&
                                            crowd.positions.size() / crowd.count == rows_held;
  if (!sized) {
    fail("crowd.positions holds " + std::to_string(crowd.positions.size()) + " positions, not (steps + 1) x count = " +
         std::to_string(rows_held) + " x " + std::to_string(crowd.count));
  }
  const double quotient = config.horizon_s / crowd.dt_s;
  if (quotient > kMaxEvasionRows) {
    fail("horizon_s / crowd.dt_s = " + std::to_string(quotient) + " rows exceeds " + std::to_string(kMaxEvasionRows));
  }
  const int rows = std::max(1, static_cast<int>(std::ceil(quotient - kRowRounding)));
  if (crowd.steps < rows) {
    fail("the prediction ends at " + std::to_string(crowd.steps * crowd.dt_s) + " s, before the horizon " +
         std::to_string(rows * crowd.dt_s) + " s");
  }
  return rows;
}

sim::Command clamped_preferred(const sim::Command& preferred, const sim::RobotLimits& limits) {
  if (std::isnan(preferred.speed_mps) || std::isnan(preferred.steering_rad)) fail("the preferred command is NaN");
  return {std::clamp(preferred.speed_mps, 0.0, limits.max_speed_mps),
          std::clamp(preferred.steering_rad, -limits.max_steering_rad, limits.max_steering_rad)};
}

/// Distance of `u` from the preferred command, each axis over its full range (the last tie-break).
double command_distance(const sim::Command& u, const sim::Command& preferred, const sim::RobotLimits& limits) {
  return std::abs(u.speed_mps - preferred.speed_mps) / limits.max_speed_mps +
         std::abs(u.steering_rad - preferred.steering_rad) / (2.0 * limits.max_steering_rad);
}

/// The preferred command, then each steering level braking and at each speed level.
void sample_commands(const sim::Command& preferred, const sim::RobotLimits& limits, const EvasionConfig& config,
                     std::vector<Manoeuvre>& out) {
  out.clear();
  out.push_back({preferred, preferred});
  const int ns = config.steering_levels;
  const int nv = config.speed_levels;
  for (int i = 0; i < ns; ++i) {
    // Written so that the middle level of an odd count is exactly 0 and the ends exactly +-max.
    const double delta = ns == 1 ? 0.0 : limits.max_steering_rad * (2 * i - (ns - 1)) / (ns - 1);
    for (int j = 0; j <= nv; ++j) {
      const sim::Command u{limits.max_speed_mps * j / nv, delta};
      if (u.speed_mps == preferred.speed_mps && u.steering_rad == preferred.steering_rad) continue;
      out.push_back({u, u});
    }
  }
}

/// Appends, for every candidate held so far (its trunk), a switch at `switch_s` to each of the
/// commands `then_commands` gives that differs from the trunk's: braking or full speed, at full
/// lock either way or straight (turn back, straighten, stop). `trunk` gets each one's trunk index.
void add_switching(double switch_s, const sim::RobotLimits& limits, std::vector<Manoeuvre>& out,
                   std::vector<std::size_t>& trunk) {
  const std::size_t held = out.size();
  trunk.assign(held, kNoTrunk);
  for (std::size_t a = 0; a < held; ++a) {
    for (const double speed : {0.0, limits.max_speed_mps}) {
      for (const double steering : {-limits.max_steering_rad, 0.0, limits.max_steering_rad}) {
        if (speed == out[a].command.speed_mps && steering == out[a].command.steering_rad) continue;
        Manoeuvre m;
        m.command = out[a].command;
        m.then = {speed, steering};
        m.switch_s = switch_s;
        out.push_back(m);
        trunk.push_back(a);
      }
    }
  }
}

/// Largest distance, over the rows, between a candidate's `positions` (rows 1..) and the point of `route` at the
/// same distance travelled (along the chords between rows); beyond the route's end, the route goes
/// on straight along `end_direction`.
double route_deviation(const Vec2* positions, const std::vector<Vec2>& route, const std::vector<double>& route_length,
                       Vec2 end_direction) {
  const std::size_t rows = route.size() - 1;
  double worst = 0.0;
  double travelled = 0.0;
  Vec2 previous = route[0];
  std::size_t j = 0;  // the route segment [j, j + 1] holding `travelled`, or rows beyond the end
  for (std::size_t k = 1; k <= rows; ++k) {
    const Vec2 p = positions[k - 1];
    travelled += distance(p, previous);
    previous = p;
    while (j < rows && route_length[j + 1] < travelled) ++j;
    Vec2 on_route;
    if (j == rows) {
      on_route = route[rows] + end_direction * (travelled - route_length[rows]);
    } else {
      const double segment = route_length[j + 1] - route_length[j];
      const double f = segment > 0.0 ? (travelled - route_length[j]) / segment : 0.0;
      on_route = route[j] + (route[j + 1] - route[j]) * f;
    }
    worst = std::max(worst, distance(p, on_route));
  }
  return worst;
}


}  // namespace

Evasion::Evasion(EvasionConfig config) : config_(config) { validate(config_); }

EvasionChoice Evasion::choose(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                              const sim::Command& preferred_in) {
  check_state(robot, limits);
  const sim::Command preferred = clamped_preferred(preferred_in, limits);
  const int rows = horizon_rows(crowd, config_);
  gather_crowd(robot, limits, crowd, rows);
  sample_commands(preferred, limits, config_, candidates_);
  trunk_.assign(candidates_.size(), kNoTrunk);
  const int switch_row = static_cast<int>(std::lround(config_.switch_s / crowd.dt_s));
  const bool switching = config_.switch_s > 0.0 && switch_row >= 1 && switch_row < rows;
  bound_ = {};
  score(robot, limits, crowd.dt_s, rows, switching ? switch_row : 0, 0);
  // A pruned candidate is in collision or loses to a complete free one: the bound knows whether
  // any constant candidate is free.
  if (switching && !bound_.free) {
    // The constant candidates keep their scores; only the switching ones are added and scored.
    const std::size_t constant = candidates_.size();
    add_switching(switch_row * crowd.dt_s, limits, candidates_, trunk_);
    score(robot, limits, crowd.dt_s, rows, switch_row, constant);
  }
  return pick(preferred, limits, rows);
}

void Evasion::gather_crowd(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                           int rows) {
  const double cap = config_.comfort_clearance_m;
  const auto r = static_cast<std::size_t>(rows);
  required_m_.resize(r);
  reach_sq_.resize(r);
  margin_m_.resize(r);
  near_.clear();
  near_begin_.assign(1, 0);
  const double slack = kNearSlack * (1.0 + std::abs(robot.position.x) + std::abs(robot.position.y));
  for (int k = 1; k <= rows; ++k) {
    const auto row = static_cast<std::size_t>(k - 1);
    const double t = crowd.time_s(k);
    required_m_[row] = required_distance_m(config_, t);
    const double reach = required_m_[row] + cap;
    reach_sq_[row] = reach * reach;
    margin_m_[row] = margin_at_m(config_, t);
    // Every candidate is within the farthest the car can drive of the robot's position, so a
    // pedestrian farther than that plus the reach is out of every candidate's reach.
    const double radius = (sim::farthest_travel_m(robot.speed_mps, limits, t) + reach) * (1.0 + kNearSlack) + slack;
    for (const Vec2& q : crowd.row(k)) {
      if (!is_finite(q)) fail("the prediction holds a non-finite position at row " + std::to_string(k));
      const Vec2 offset = q - robot.position;
      if (dot(offset, offset) < radius * radius) near_.push_back(q);
    }
    near_begin_.push_back(near_.size());
  }
}

void Evasion::score(const sim::CarState& robot, const sim::RobotLimits& limits, double dt, int rows, int switch_row,
                    std::size_t first) {
  const std::size_t n = candidates_.size();
  positions_.resize(static_cast<std::size_t>(rows) * n);
  at_switch_.resize(n);
  at_switch_score_.resize(n);
  collision_row_.resize(n);
  deviation_.resize(n, 0.0);
  route_deviation_.resize(n, 0.0);
  // Best first, to tighten the bound early: the switching candidates of the trunks with the
  // largest normalized clearance up to the switch (an upper bound of theirs) first.
  order_.clear();
  for (std::size_t c = first; c < n; ++c) order_.push_back(c);
  if (first > 0) {
    std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
      return at_switch_score_[trunk_[a]].normalized_clearance > at_switch_score_[trunk_[b]].normalized_clearance;
    });
  }
  for (const std::size_t c : order_) score_candidate(c, robot, limits, dt, rows, switch_row);
}

void Evasion::score_candidate(std::size_t c, const sim::CarState& robot, const sim::RobotLimits& limits, double dt,
                              int rows, int switch_row) {
  const auto r = static_cast<std::size_t>(rows);
  Manoeuvre& m = candidates_[c];
  const std::size_t trunk = trunk_[c];
  const bool constant = trunk == kNoTrunk;
  // Braking at rest: sim::step would move the car by exactly zero, whatever the steering does.
  const bool stays_put = robot.speed_mps <= 0.0 && m.command.speed_mps == 0.0 && (constant || m.then.speed_mps == 0.0);
  const sim::Command held = constant ? m.command : m.then;
  Vec2* out = positions_.data() + c * r;
  m.pruned = false;
  sim::CarState s = robot;
  int k = 1;
  if (constant) {
    m.min_clearance_m = config_.comfort_clearance_m;
    m.normalized_clearance = 1.0;
    collision_row_[c] = rows + 1;
  } else {
    // The trunk's rows up to the switch, and its scores over them.
    const Partial& at = at_switch_score_[trunk];
    m.min_clearance_m = at.min_clearance_m;
    m.normalized_clearance = at.normalized_clearance;
    collision_row_[c] = at.collision_row;
    // A trunk given up before the switch was in collision and out of the running already: its
    // switching candidates share its rows up to then, so they are too, and the bound only grows.
    m.pruned = !at.reached_switch;
    if (!m.pruned) {
      s = at_switch_[trunk];
      std::copy_n(positions_.data() + trunk * r, static_cast<std::size_t>(switch_row), out);
    }
    k = m.pruned ? rows + 1 : switch_row + 1;
  }
  // The preferred command's rollout is the route: it never stops before the horizon.
  const bool may_stop = c != 0 && config_.exhaustive == 0;
  for (; k <= rows; ++k) {
    if (may_stop && !may_be_chosen(c, rows)) {
      m.pruned = true;
      // Its switching candidates start from here.
      if (constant && k <= switch_row) {
        at_switch_score_[c] = {m.min_clearance_m, m.normalized_clearance, collision_row_[c], false};
      }
      break;
    }
    if (!stays_put) s = step(s, held, limits, dt);
    out[k - 1] = s.position;
    check_row(c, k, s.position);
    if (k == switch_row && constant) {
      // Standing still, the wheels still turn towards the command's steering angle.
      at_switch_[c] = stays_put ? step(robot, m.command, limits, k * dt) : s;
      at_switch_score_[c] = {m.min_clearance_m, m.normalized_clearance, collision_row_[c], true};
    }
  }
  m.time_to_collision_s = collision_row_[c] > rows ? std::numeric_limits<double>::infinity() : collision_row_[c] * dt;
  m.ends_at_rest = !m.pruned && (stays_put || s.speed_mps == 0.0);
  if (m.pruned) return;
  if (c == 0) set_route(robot, rows, s.heading_rad);
  measure_deviations(c, rows);
  tighten_bound(c, rows);
}

void Evasion::check_row(std::size_t c, int k, Vec2 p) {
  const auto row = static_cast<std::size_t>(k - 1);
  const double required = required_m_[row];
  const double reach_sq = reach_sq_[row];
  const double margin = margin_m_[row];
  Manoeuvre& m = candidates_[c];
  for (std::size_t i = near_begin_[row]; i < near_begin_[row + 1]; ++i) {
    const Vec2 offset = p - near_[i];
    const double d2 = dot(offset, offset);
    if (d2 >= reach_sq) continue;
    const double d = std::sqrt(d2);
    const double clearance = d - required;
    m.min_clearance_m = std::min(m.min_clearance_m, clearance);
    m.normalized_clearance = std::min(m.normalized_clearance, (d - config_.collision_distance_m) / margin);
    if (clearance < 0.0 && collision_row_[c] > k) collision_row_[c] = k;
  }
}

bool Evasion::may_be_chosen(std::size_t c, int rows) const {
  // More rows only lower a candidate's clearances and can only bring its collision (see pick()).
  const Manoeuvre& m = candidates_[c];
  const bool collides = collision_row_[c] <= rows;
  // A complete one that keeps the comfort clearance implies a free one.
  if (!collides) return !(bound_.comfortable && m.min_clearance_m < config_.comfort_clearance_m);
  if (bound_.free) return false;  // any free one beats it
  if (config_.passive_safety == 0) return !(m.normalized_clearance < bound_.normalized);
  // Passive safety: the best (latest collision) can still be it, or the best ending at rest that
  // is taken when the best's collision is at most a row later.
  const int row = collision_row_[c];
  return row >= bound_.latest_row || (row + 1 >= bound_.latest_row && row >= bound_.latest_rest_row);
}

void Evasion::set_route(const sim::CarState& robot, int rows, double end_heading_rad) {
  const auto r = static_cast<std::size_t>(rows);
  route_.resize(r + 1);
  route_length_.resize(route_.size());
  route_[0] = robot.position;
  route_length_[0] = 0.0;
  for (std::size_t k = 1; k <= r; ++k) {
    route_[k] = positions_[k - 1];
    route_length_[k] = route_length_[k - 1] + distance(route_[k], route_[k - 1]);
  }
  route_end_direction_ = {std::cos(end_heading_rad), std::sin(end_heading_rad)};
}

void Evasion::measure_deviations(std::size_t c, int rows) {
  // How far a manoeuvre strays from the preferred command's route: off its route, and behind or
  // ahead of it in time.
  if (c == 0) {
    route_deviation_[0] = 0.0;
    deviation_[0] = 0.0;
    return;
  }
  const auto r = static_cast<std::size_t>(rows);
  const Vec2* p = positions_.data() + c * r;
  route_deviation_[c] = route_deviation(p, route_, route_length_, route_end_direction_);
  deviation_[c] = 0.0;
  for (std::size_t row = 0; row < r; ++row) deviation_[c] += distance(p[row], positions_[row]) / rows;
}

void Evasion::tighten_bound(std::size_t c, int rows) {
  const Manoeuvre& m = candidates_[c];
  const int row = collision_row_[c];
  if (row > rows) {
    bound_.free = true;
    bound_.comfortable = bound_.comfortable || m.min_clearance_m >= config_.comfort_clearance_m;
  }
  bound_.normalized = std::max(bound_.normalized, m.normalized_clearance);
  bound_.latest_row = std::max(bound_.latest_row, row);
  if (m.ends_at_rest) bound_.latest_rest_row = std::max(bound_.latest_rest_row, row);
}

EvasionChoice Evasion::pick(const sim::Command& preferred, const sim::RobotLimits& limits, int rows) const {
  const double cap = config_.comfort_clearance_m;
  const std::size_t n = candidates_.size();
  // The lexicographic choice (see the header).
  const auto closer = [&](std::size_t a, std::size_t b) {
    if (deviation_[a] != deviation_[b]) return deviation_[a] < deviation_[b];
    return command_distance(candidates_[a].command, preferred, limits) <
           command_distance(candidates_[b].command, preferred, limits);
  };
  const auto free_better = [&](std::size_t a, std::size_t b) {
    const bool comfy_a = candidates_[a].min_clearance_m >= cap;
    const bool comfy_b = candidates_[b].min_clearance_m >= cap;
    if (comfy_a != comfy_b) return comfy_a;
    const bool on_route_a = route_deviation_[a] <= config_.route_tolerance_m;
    const bool on_route_b = route_deviation_[b] <= config_.route_tolerance_m;
    if (on_route_a != on_route_b) return on_route_a;
    if (deviation_[a] != deviation_[b]) return deviation_[a] < deviation_[b];
    if (candidates_[a].min_clearance_m != candidates_[b].min_clearance_m) {
      return candidates_[a].min_clearance_m > candidates_[b].min_clearance_m;
    }
    return closer(a, b);
  };
  const bool least_risk = config_.passive_safety == 0;
  const auto effort_better = [&](std::size_t a, std::size_t b) {
    const double na = candidates_[a].normalized_clearance;
    const double nb = candidates_[b].normalized_clearance;
    if (least_risk && na != nb) return na > nb;
    if (collision_row_[a] != collision_row_[b]) return collision_row_[a] > collision_row_[b];
    if (candidates_[a].min_clearance_m != candidates_[b].min_clearance_m) {
      return candidates_[a].min_clearance_m > candidates_[b].min_clearance_m;
    }
    return closer(a, b);
  };
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::size_t best_free = none;
  std::size_t best = none;
  std::size_t best_rest = none;
  for (std::size_t c = 0; c < n; ++c) {
    if (candidates_[c].pruned) continue;  // loses to a complete one
    if (collision_row_[c] > rows && (best_free == none || free_better(c, best_free))) best_free = c;
    if (best == none || effort_better(c, best)) best = c;
    if (candidates_[c].ends_at_rest && (best_rest == none || effort_better(c, best_rest))) best_rest = c;
  }
  if (best_free != none) return {candidates_[best_free], EvasionStatus::free};
  if (!least_risk && best_rest != none && collision_row_[best] - collision_row_[best_rest] <= 1) {
    return {candidates_[best_rest], EvasionStatus::best_effort};
  }
  return {candidates_[best], EvasionStatus::best_effort};
}

EvasionChoice choose_evasion(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                             const sim::Command& preferred, const EvasionConfig& config) {
  Evasion evasion(config);
  return evasion.choose(robot, limits, crowd, preferred);
}

}  // namespace dynchan::planners
