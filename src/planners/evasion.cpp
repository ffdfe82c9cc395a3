// SPDX-License-Identifier: MIT
// Evasive manoeuvres: constant commands held over the horizon, simulated once each (independent of
// the crowd), then tested against the predicted pedestrians near them.
#include "dynchan/planners/evasion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dynchan::planners {

std::span<const ConfigField<EvasionConfig>> EvasionConfig::fields() {
  static const std::array<ConfigField<EvasionConfig>, 10> f{{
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
  sample_commands(preferred, limits, config_, candidates_);
  trunk_.assign(candidates_.size(), kNoTrunk);
  const int switch_row = static_cast<int>(std::lround(config_.switch_s / crowd.dt_s));
  const bool switching = config_.switch_s > 0.0 && switch_row >= 1 && switch_row < rows;
  score(robot, limits, crowd, rows, switching ? switch_row : 0, 0);
  const bool none_free = std::none_of(collision_row_.begin(), collision_row_.end(), [&](int r) { return r > rows; });
  if (switching && none_free) {
    // The constant candidates keep their scores; only the switching ones are added and scored.
    const std::size_t constant = candidates_.size();
    add_switching(switch_row * crowd.dt_s, limits, candidates_, trunk_);
    score(robot, limits, crowd, rows, switch_row, constant);
  }
  return pick(preferred, limits, rows);
}

void Evasion::score(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd, int rows,
                    int switch_row, std::size_t first) {
  roll_out(robot, limits, crowd.dt_s, rows, switch_row, first);
  measure_deviations(robot, rows, first);
  check_crowd(crowd, rows, first);
}

void Evasion::roll_out(const sim::CarState& robot, const sim::RobotLimits& limits, double dt, int rows, int switch_row,
                       std::size_t first) {
  const double cap = config_.comfort_clearance_m;
  const std::size_t n = candidates_.size();
  const auto r = static_cast<std::size_t>(rows);

  // One rollout per candidate, independent of the crowd; a switching one continues its trunk's
  // state at the switch.
  positions_.resize(r * n);
  at_switch_.resize(n);
  for (std::size_t c = first; c < n; ++c) {
    Manoeuvre& m = candidates_[c];
    const std::size_t trunk = trunk_[c];
    // Braking at rest: sim::step would move the car by exactly zero, whatever the steering does.
    const bool stays_put = robot.speed_mps <= 0.0 && m.command.speed_mps == 0.0 &&
                           (trunk == kNoTrunk || m.then.speed_mps == 0.0);
    sim::CarState s = trunk == kNoTrunk ? robot : at_switch_[trunk];
    Vec2* out = positions_.data() + c * r;
    for (int k = 1; k <= rows; ++k) {
      const auto row = static_cast<std::size_t>(k - 1);
      if (trunk != kNoTrunk && k <= switch_row) {
        out[row] = positions_[trunk * r + row];
        continue;
      }
      if (!stays_put) s = step(s, trunk == kNoTrunk ? m.command : m.then, limits, dt);
      out[row] = s.position;
      // Standing still, the wheels still turn towards the command's steering angle.
      if (k == switch_row) at_switch_[c] = stays_put ? step(robot, m.command, limits, k * dt) : s;
    }
    if (c == 0) preferred_end_heading_ = s.heading_rad;
    m.ends_at_rest = stays_put || s.speed_mps == 0.0;
    m.min_clearance_m = cap;
    m.normalized_clearance = 1.0;
  }
}

void Evasion::measure_deviations(const sim::CarState& robot, int rows, std::size_t first) {
  const std::size_t n = candidates_.size();
  const auto r = static_cast<std::size_t>(rows);
  // The preferred command's route (candidate 0), and how far each manoeuvre strays from it: off its
  // route, and behind or ahead of it in time.
  if (first == 0) {
    route_.resize(r + 1);
    route_length_.resize(route_.size());
    route_[0] = robot.position;
    route_length_[0] = 0.0;
    for (std::size_t k = 1; k <= r; ++k) {
      route_[k] = positions_[k - 1];
      route_length_[k] = route_length_[k - 1] + distance(route_[k], route_[k - 1]);
    }
  }
  const Vec2 route_end_direction{std::cos(preferred_end_heading_), std::sin(preferred_end_heading_)};
  route_deviation_.resize(n, 0.0);
  deviation_.resize(n, 0.0);
  for (std::size_t c = std::max<std::size_t>(first, 1); c < n; ++c) {
    const Vec2* p = positions_.data() + c * r;
    route_deviation_[c] = route_deviation(p, route_, route_length_, route_end_direction);
    deviation_[c] = 0.0;
    for (std::size_t row = 0; row < r; ++row) deviation_[c] += distance(p[row], positions_[row]) / rows;
  }
}

void Evasion::check_crowd(const PredictedCrowd& crowd, int rows, std::size_t first) {
  const double cap = config_.comfort_clearance_m;
  const std::size_t n = candidates_.size();
  const auto r = static_cast<std::size_t>(rows);
  // Each row's pedestrians near any of the candidates from `first` on, against each of them.
  collision_row_.resize(first);
  collision_row_.resize(n, rows + 1);
  for (int k = 1; k <= rows; ++k) {
    const double required = required_distance_m(config_, crowd.time_s(k));
    const double reach = required + cap;
    const double margin = margin_at_m(config_, crowd.time_s(k));
    const auto row = static_cast<std::size_t>(k - 1);
    Vec2 lo = positions_[first * r + row];
    Vec2 hi = lo;
    for (std::size_t c = first + 1; c < n; ++c) {
      const Vec2 p = positions_[c * r + row];
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    lo -= Vec2{reach, reach};
    hi += Vec2{reach, reach};
    for (const Vec2& q : crowd.row(k)) {
      if (!(q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y)) {
        if (!is_finite(q)) fail("the prediction holds a non-finite position at row " + std::to_string(k));
        continue;
      }
      for (std::size_t c = first; c < n; ++c) {
        const Vec2 offset = positions_[c * r + row] - q;
        const double d2 = dot(offset, offset);
        if (d2 >= reach * reach) continue;
        const double d = std::sqrt(d2);
        const double clearance = d - required;
        Manoeuvre& m = candidates_[c];
        m.min_clearance_m = std::min(m.min_clearance_m, clearance);
        m.normalized_clearance = std::min(m.normalized_clearance, (d - config_.collision_distance_m) / margin);
        if (clearance < 0.0 && collision_row_[c] > rows) collision_row_[c] = k;
      }
    }
  }
  for (std::size_t c = first; c < n; ++c) {
    candidates_[c].time_to_collision_s =
        collision_row_[c] > rows ? std::numeric_limits<double>::infinity() : crowd.time_s(collision_row_[c]);
  }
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
