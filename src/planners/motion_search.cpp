// SPDX-License-Identifier: MIT
// The motion search: a beam search over sequences of held commands, each stepped with the car
// model and checked against the predictions row by row (docs/design.md, section 11, "The car's
// own motions").
#include "dynchan/planners/motion_search.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dynchan::planners {

std::span<const ConfigField<MotionSearchConfig>> MotionSearchConfig::fields() {
  using C = MotionSearchConfig;
  static const std::array<ConfigField<C>, 6> f{{
      {"hold_s", &C::hold_s, "s", 0, true, 10, "how long each command of a sequence is held"},
      {"horizon_s", &C::horizon_s, "s", 0, true, 60, "look-ahead of the sequences"},
      {"beam_width", &C::beam_width, "1", 1, false, 1000, "sequences kept after each hold"},
      {"steering_levels", &C::steering_levels, "1", 1, false, 51, "steering angles sampled"},
      {"speed_levels", &C::speed_levels, "1", 1, false, 20, "forward speeds sampled besides braking"},
      {"cell_m", &C::cell_m, "m", 0, true, 100, "size of the cells within which only one sequence is kept"},
  }};
  return f;
}

void validate(const MotionSearchConfig& config) { validate_fields(config, "MotionSearchConfig"); }

std::optional<int> rows_per_hold(double hold_s, double dt_s) {
  if (!std::isfinite(hold_s) || !std::isfinite(dt_s) || dt_s <= 0.0) return std::nullopt;
  const double rows = hold_s / dt_s;
  const double whole = std::round(rows);
  if (whole < 1.0 || whole > std::numeric_limits<int>::max() || std::abs(rows - whole) > 1e-6) return std::nullopt;
  return static_cast<int>(whole);
}

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("MotionSearch: " + what); }

constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// horizon_s / hold_s within this of a whole number is that number.
constexpr double kRowRounding = 1e-9;
/// Heading bins of a cell (the beam keeps one sequence per cell, heading bin and speed level).
constexpr int kHeadingBins = 16;
/// The grid the table of held commands is stepped from: speed (m/s) and steering angle (rad), and
/// the most speed cells (a faster car gets a coarser grid; steering stays under pi/2).
constexpr double kTableSpeedStep = 0.05;
constexpr double kTableSteeringStep = 0.05;
constexpr int kMostSpeedCells = 65;
/// Guide segments searched behind and ahead of a sequence's parent's for the nearest point.
constexpr std::size_t kSegmentsBehind = 2;
constexpr std::size_t kSegmentsAhead = 8;


/// The length of the turn at radius r counter-clockwise from (0, 0), heading +x, then straight to
/// (x, y) along the circle's tangent; infinite when (x, y) is inside the circle about (0, r).
double left_then_straight_m(double x, double y, double r) {
  const double dy = y - r;
  const double d_sq = x * x + dy * dy;
  if (d_sq < r * r) return std::numeric_limits<double>::infinity();
  const double d = std::sqrt(d_sq);
  double arc = std::atan2(dy, x) - std::acos(std::min(1.0, r / d)) + 0.5 * std::numbers::pi;
  arc -= kTwoPi * std::floor(arc / kTwoPi);
  if (arc > kTwoPi - 1e-12) arc = 0.0;
  return r * arc + std::sqrt(std::max(0.0, d_sq - r * r));
}

/// turn_then_straight_m() with the heading given as its cosine and sine; `both_ways` false tries
/// only the turn towards the target's side (the other when the target is inside that circle).
double turn_then_straight(Vec2 position, double c, double s, Vec2 target, double r, bool both_ways) {
  const Vec2 offset = target - position;
  const double x = c * offset.x + s * offset.y;   // ahead
  const double y = -s * offset.x + c * offset.y;  // to the left
  if (both_ways) return std::min(left_then_straight_m(x, y, r), left_then_straight_m(x, -y, r));
  const double towards = left_then_straight_m(x, std::abs(y), r);
  return std::isfinite(towards) ? towards : left_then_straight_m(x, -std::abs(y), r);
}

}  // namespace

double turn_then_straight_m(Vec2 position, double heading_rad, Vec2 target, double radius_m) {
  return turn_then_straight(position, std::cos(heading_rad), std::sin(heading_rad), target, radius_m, true);
}

/// Every command of a search held for a hold from every speed and steering angle of a grid, stepped
/// with sim::step from the origin heading along +x: what a sequence does after its first hold.
struct MotionSearch::HeldTable {
  sim::RobotLimits limits;
  double dt_s = 0.0;
  int hold_rows = 0;
  std::vector<sim::Command> commands;
  int speed_cells = 0;
  int steering_cells = 0;
  double speed_step = kTableSpeedStep;
  std::vector<Vec2> rows;  // per entry, hold_rows positions
  struct End {
    Vec2 position;
    double turn_rad = 0.0, cos_turn = 1.0, sin_turn = 0.0;
    double speed_mps = 0.0, steering_rad = 0.0;
  };
  std::vector<End> ends;

  [[nodiscard]] bool made_for(const sim::RobotLimits& l, double dt, int rows_per_hold,
                              const std::vector<sim::Command>& cs) const {
    const auto same_command = [](const sim::Command& a, const sim::Command& b) {
      return a.speed_mps == b.speed_mps && a.steering_rad == b.steering_rad;
    };
    return limits.wheelbase_m == l.wheelbase_m && limits.max_speed_mps == l.max_speed_mps &&
           limits.max_accel_mps2 == l.max_accel_mps2 && limits.max_brake_mps2 == l.max_brake_mps2 &&
           limits.max_steering_rad == l.max_steering_rad && limits.max_steering_rate_radps == l.max_steering_rate_radps &&
           dt_s == dt && hold_rows == rows_per_hold && std::equal(commands.begin(), commands.end(), cs.begin(), cs.end(), same_command);
  }

  [[nodiscard]] std::size_t entry(double speed_mps, double steering_rad, std::size_t command) const {
    const int vi = std::clamp(static_cast<int>(std::lround(speed_mps / speed_step)), 0, speed_cells - 1);
    const int half = steering_cells / 2;
    const int si = std::clamp(static_cast<int>(std::lround(steering_rad / kTableSteeringStep)), -half, half) + half;
    return (static_cast<std::size_t>(vi) * static_cast<std::size_t>(steering_cells) + static_cast<std::size_t>(si)) *
               commands.size() + command;
  }

  HeldTable(const sim::RobotLimits& l, double dt, int rows_per_hold, std::vector<sim::Command> cs)
      : limits(l), dt_s(dt), hold_rows(rows_per_hold), commands(std::move(cs)) {
    speed_step = std::max(kTableSpeedStep, l.max_speed_mps / (kMostSpeedCells - 1));
    speed_cells = std::min(kMostSpeedCells, static_cast<int>(std::ceil(l.max_speed_mps / speed_step)) + 1);
    steering_cells = 2 * static_cast<int>(std::ceil(l.max_steering_rad / kTableSteeringStep)) + 1;
    const std::size_t n = static_cast<std::size_t>(speed_cells) * static_cast<std::size_t>(steering_cells) * commands.size();
    const auto r = static_cast<std::size_t>(hold_rows);
    rows.resize(n * r);
    ends.resize(n);
    const int half = steering_cells / 2;
    for (int vi = 0; vi < speed_cells; ++vi) {
      for (int si = 0; si < steering_cells; ++si) {
        for (std::size_t ci = 0; ci < commands.size(); ++ci) {
          sim::CarState s;
          s.speed_mps = std::min(vi * speed_step, l.max_speed_mps);
          s.steering_rad = std::clamp((si - half) * kTableSteeringStep, -l.max_steering_rad, l.max_steering_rad);
          const std::size_t e = entry(s.speed_mps, s.steering_rad, ci);
          for (std::size_t k = 0; k < r; ++k) {
            s = sim::step(s, commands[ci], l, dt);
            rows[e * r + k] = s.position;
          }
          ends[e] = {s.position, s.heading_rad, std::cos(s.heading_rad), std::sin(s.heading_rad), s.speed_mps, s.steering_rad};
        }
      }
    }
  }
};

namespace {

/// The tables made so far in this process, shared by every search that needs the same one.
std::shared_ptr<const MotionSearch::HeldTable> shared_table(const sim::RobotLimits& limits, double dt, int hold_rows,
                                                            const std::vector<sim::Command>& commands) {
  static std::mutex mutex;
  static std::vector<std::shared_ptr<const MotionSearch::HeldTable>> tables;
  const std::lock_guard<std::mutex> lock(mutex);
  for (const auto& t : tables) {
    if (t->made_for(limits, dt, hold_rows, commands)) return t;
  }
  constexpr std::size_t kMostTables = 16;  // a process changing its car often keeps the latest
  if (tables.size() >= kMostTables) tables.erase(tables.begin());
  tables.push_back(std::make_shared<const MotionSearch::HeldTable>(limits, dt, hold_rows, commands));
  return tables.back();
}

}  // namespace

MotionSearch::MotionSearch(MotionSearchConfig config) : config_(config) { validate(config_); }
MotionSearch::~MotionSearch() = default;
MotionSearch::MotionSearch(MotionSearch&&) noexcept = default;
MotionSearch& MotionSearch::operator=(MotionSearch&&) noexcept = default;

void MotionSearch::prepare(const sim::RobotLimits& limits, double dt_s) {
  validate(limits);
  if (!std::isfinite(dt_s) || dt_s <= 0.0) fail("the time step must be finite and > 0");
  const std::optional<int> hold_rows = rows_per_hold(config_.hold_s, dt_s);
  if (!hold_rows) {
    fail("hold_s = " + std::to_string(config_.hold_s) + " s is not a whole number of rows of " + std::to_string(dt_s) + " s");
  }
  // The commands: braking and each forward speed level, at each steering angle.
  commands_.clear();
  const int ns = config_.steering_levels;
  for (int i = 0; i < ns; ++i) {
    const double delta = ns == 1 ? 0.0 : limits.max_steering_rad * (2 * i - (ns - 1)) / (ns - 1);
    for (int j = 0; j <= config_.speed_levels; ++j) commands_.push_back({limits.max_speed_mps * j / config_.speed_levels, delta});
  }
  if (!table_ || !table_->made_for(limits, dt_s, *hold_rows, commands_)) table_ = shared_table(limits, dt_s, *hold_rows, commands_);
}

Vec2 MotionSearch::point_at(double s_m, std::size_t from_segment) const {
  std::size_t i = std::min(from_segment, guide_.size() - 2);
  while (i + 2 < guide_.size() && guide_s_[i + 1] < s_m) ++i;
  const double span = guide_s_[i + 1] - guide_s_[i];
  const double u = span > 0.0 ? std::clamp((s_m - guide_s_[i]) / span, 0.0, 1.0) : 0.0;
  return guide_[i] + (guide_[i + 1] - guide_[i]) * u;
}

double MotionSearch::score(Node& n, double t_s, const sim::RobotLimits& limits) const {
  if (n.arrived) return n.arrival_s;
  // The guide point nearest to the car, searched a few segments either side of the parent's.
  const Vec2 p = n.state.position;
  const std::size_t lo = n.segment >= kSegmentsBehind ? n.segment - kSegmentsBehind : 0;
  const std::size_t hi = std::min(guide_.size() - 1, n.segment + kSegmentsAhead);
  double best_d_sq = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  for (std::size_t i = lo; i < hi; ++i) {
    const Vec2 a = guide_[i];
    const Vec2 ab = guide_[i + 1] - a;
    const double len_sq = norm_sq(ab);
    const double u = len_sq > 0.0 ? std::clamp(dot(p - a, ab) / len_sq, 0.0, 1.0) : 0.0;
    const double d_sq = norm_sq(p - (a + ab * u));
    if (d_sq < best_d_sq) {
      best_d_sq = d_sq;
      best_s = guide_s_[i] + u * (guide_s_[i + 1] - guide_s_[i]);
      n.segment = i;
    }
  }
  // The car's way to the guide a look-ahead on (two full-lock turning radii; the goal, when that
  // is nearer), turning first as its heading needs, then the rest of the guide, at full speed; and
  // the time still to be lost speeding up to full speed.
  const double v_max = limits.max_speed_mps;
  const double s_ahead = std::min(guide_s_.back(), best_s + 2.0 * radius_m_);
  double rest_m = guide_s_.back() - s_ahead;
  if (rest_m <= 0.0) {
    rest_m = std::max(0.0, turn_then_straight(p, n.cos_heading, n.sin_heading, goal_, radius_m_, false) - goal_tolerance_m_);
  } else {
    rest_m += turn_then_straight(p, n.cos_heading, n.sin_heading, point_at(s_ahead, n.segment), radius_m_, false);
  }
  const double dv = v_max - std::clamp(n.state.speed_mps, 0.0, v_max);
  return t_s + rest_m / v_max + dv * dv / (2.0 * limits.max_accel_mps2 * v_max);
}

void MotionSearch::step_from_table(Node& n, std::size_t command) {
  const HeldTable& t = *table_;
  const std::size_t e = t.entry(n.state.speed_mps, n.state.steering_rad, command);
  const auto r = static_cast<std::size_t>(t.hold_rows);
  const double c = n.cos_heading;
  const double s = n.sin_heading;
  const Vec2 origin = n.state.position;
  const auto to_world = [&](Vec2 q) { return origin + Vec2{c * q.x - s * q.y, s * q.x + c * q.y}; };
  for (std::size_t k = 0; k < r; ++k) rows_[k] = to_world(t.rows[e * r + k]);
  const HeldTable::End& end = t.ends[e];
  n.state.position = to_world(end.position);
  n.state.heading_rad += end.turn_rad;
  n.cos_heading = c * end.cos_turn - s * end.sin_turn;
  n.sin_heading = s * end.cos_turn + c * end.sin_turn;
  n.state.speed_mps = end.speed_mps;
  n.state.steering_rad = end.steering_rad;
}

MotionPlan MotionSearch::search(const sim::CarState& robot, const sim::RobotLimits& limits, const PredictedCrowd& crowd,
                                const GrowingClearance& clearance, std::span<const Vec2> guide, Vec2 goal,
                                double goal_tolerance_m, std::span<const std::size_t> previous, bool only_previous) {
  if (!std::isfinite(crowd.dt_s) || crowd.dt_s <= 0.0) fail("crowd.dt_s must be finite and > 0");
  if (crowd.steps < 0 || crowd.positions.size() != (static_cast<std::size_t>(crowd.steps) + 1) * crowd.count) {
    fail("crowd.positions does not hold (steps + 1) x count positions");
  }
  // The limits, the hold and the table of held commands for them.
  prepare(limits, crowd.dt_s);
  const int hold_rows = *rows_per_hold(config_.hold_s, crowd.dt_s);
  const int holds = std::max(1, static_cast<int>(std::ceil(config_.horizon_s / config_.hold_s - kRowRounding)));
  const int rows = holds * hold_rows;
  if (crowd.steps < rows) {
    fail("the prediction ends at " + std::to_string(crowd.steps * crowd.dt_s) + " s, before the horizon " +
         std::to_string(rows * crowd.dt_s) + " s");
  }
  if (!is_finite(goal) || !std::isfinite(goal_tolerance_m) || goal_tolerance_m < 0.0) {
    fail("the goal must be finite and its tolerance finite and >= 0");
  }
  if (!is_finite(robot.position) || !std::isfinite(robot.heading_rad) || !std::isfinite(robot.speed_mps) ||
      !std::isfinite(robot.steering_rad)) {
    fail("the robot state must be finite");
  }

  // The guide, from the robot to the goal.
  guide_.assign(1, robot.position);
  for (const Vec2& q : guide) {
    if (!is_finite(q)) fail("the guide holds a non-finite point");
    if (q != guide_.back()) guide_.push_back(q);
  }
  if (guide_.back() != goal) guide_.push_back(goal);
  if (guide_.size() < 2) guide_.push_back(goal);  // the robot on its goal: a guide of no length
  guide_s_.assign(1, 0.0);
  for (std::size_t i = 1; i < guide_.size(); ++i) guide_s_.push_back(guide_s_.back() + distance(guide_[i - 1], guide_[i]));
  goal_ = goal;
  goal_tolerance_m_ = goal_tolerance_m;
  radius_m_ = limits.wheelbase_m / std::tan(limits.max_steering_rad);

  // The pedestrians within reach of any sequence, row by row.
  near_.clear();
  near_begin_.assign(1, 0);
  const double v0 = std::clamp(robot.speed_mps, 0.0, limits.max_speed_mps);
  for (int k = 1; k <= rows; ++k) {
    const double t = crowd.time_s(k);
    const double radius = sim::farthest_travel_m(v0, limits, t) + clearance.at(t) + 1e-6 * (1.0 + norm(robot.position));
    for (const Vec2& q : crowd.row(k)) {
      if (!is_finite(q)) fail("the prediction holds a non-finite position at row " + std::to_string(k));
      if (norm_sq(q - robot.position) < radius * radius) near_.push_back(q);
    }
    near_begin_.push_back(near_.size());
  }

  const bool has_previous = previous.size() >= static_cast<std::size_t>(holds) &&
                            std::all_of(previous.begin(), previous.begin() + holds,
                                        [&](std::size_t c) { return c < commands_.size(); });
  if (only_previous && !has_previous) return {};
  rows_.resize(static_cast<std::size_t>(hold_rows));
  levels_.resize(static_cast<std::size_t>(holds) + 1);
  Node root;
  root.state = robot;
  root.state.speed_mps = v0;
  root.state.steering_rad = std::clamp(robot.steering_rad, -limits.max_steering_rad, limits.max_steering_rad);
  root.cos_heading = std::cos(robot.heading_rad);
  root.sin_heading = std::sin(robot.heading_rad);
  root.previous = has_previous;
  levels_[0].assign(1, root);
  const double dt = crowd.dt_s;
  for (int h = 0; h < holds; ++h) {
    const std::vector<Node>& parents = levels_[static_cast<std::size_t>(h)];
    children_.clear();
    keys_.clear();
    for (std::size_t pi = 0; pi < parents.size(); ++pi) {
      const Node& parent = parents[pi];
      // Each command of the grid, and the previous sequence's next command when the parent follows
      // it; a sequence at the goal stays there.
      const std::size_t grid = parent.arrived || only_previous ? 0 : commands_.size();
      const std::size_t variants = parent.arrived ? 1 : grid + (parent.previous ? 1 : 0);
      for (std::size_t ci = 0; ci < variants; ++ci) {
        Node n = parent;
        n.parent = pi;
        n.previous = !parent.arrived && parent.previous && ci == grid;
        if (parent.arrived) {
          n.command = {0.0, parent.state.steering_rad};
          std::fill(rows_.begin(), rows_.end(), n.state.position);
        } else {
          const std::size_t command = n.previous ? previous[static_cast<std::size_t>(h)] : ci;
          n.command = commands_[command];
          n.command_index = command;
          step_from_table(n, command);
        }
        bool conflict = false;
        for (int r = 1; r <= hold_rows && !conflict; ++r) {
          const int k = h * hold_rows + r;
          const Vec2 p = rows_[static_cast<std::size_t>(r - 1)];
          const double need = clearance.at(crowd.time_s(k));
          const double need_sq = need * need;
          const auto end = near_begin_[static_cast<std::size_t>(k)];
          for (std::size_t i = near_begin_[static_cast<std::size_t>(k - 1)]; i < end; ++i) {
            if (norm_sq(p - near_[i]) < need_sq) {
              conflict = true;
              break;
            }
          }
          if (!n.arrived && distance(p, goal_) <= goal_tolerance_m_) {
            n.arrived = true;
            n.arrival_s = crowd.time_s(k);
            n.state.position = p;
          }
        }
        if (conflict) continue;
        // One per cell, heading bin and speed level, the first come (from the better parent); the
        // previous sequence always.
        const std::uint64_t key = cell_of(n, limits);
        const bool taken = std::find(keys_.begin(), keys_.end(), key) != keys_.end();
        if (taken && !n.previous) continue;
        if (!taken) keys_.push_back(key);
        n.score = score(n, crowd.time_s((h + 1) * hold_rows), limits);
        children_.push_back(n);
      }
    }
    keep_best(levels_[static_cast<std::size_t>(h) + 1]);
    if (levels_[static_cast<std::size_t>(h) + 1].empty()) return {};
  }
  return trace_back(hold_rows, holds, dt);
}

std::uint64_t MotionSearch::cell_of(const Node& n, const sim::RobotLimits& limits) const {
  // Cells are counted from the robot's (within 2^20 cells either way of a 60 s horizon's reach).
  const Vec2 p = n.state.position - levels_[0][0].state.position;
  const double turns = n.state.heading_rad / kTwoPi;
  const auto bin = static_cast<std::uint64_t>((turns - std::floor(turns)) * kHeadingBins) % kHeadingBins;
  const auto level = static_cast<std::uint64_t>(std::lround(n.state.speed_mps / limits.max_speed_mps * config_.speed_levels));
  const auto cell = [&](double v) {
    return static_cast<std::uint64_t>(std::clamp(std::floor(v / config_.cell_m) + 524288.0, 0.0, 1048575.0));
  };
  return (((cell(p.x) << 20 | cell(p.y)) << 4 | bin) << 5 | level) << 1 | (n.arrived ? 1U : 0U);
}

void MotionSearch::keep_best(std::vector<Node>& kept) const {
  // The best first, at most beam_width of them; the previous sequence always.
  order_.resize(children_.size());
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
  std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) { return children_[a].score < children_[b].score; });
  kept.clear();
  for (const std::size_t i : order_) {
    if (children_[i].previous || static_cast<int>(kept.size()) < config_.beam_width) kept.push_back(children_[i]);
  }
}

MotionPlan MotionSearch::trace_back(int hold_rows, int holds, double dt) {
  const std::vector<Node>& last = levels_.back();
  std::size_t best = 0;
  for (std::size_t i = 1; i < last.size(); ++i) {
    if (last[i].score < last[best].score) best = i;
  }
  MotionPlan out;
  out.found = true;
  out.reaches_goal = last[best].arrived;
  out.arrival_s = last[best].score;
  std::vector<const Node*> chain(static_cast<std::size_t>(holds));
  std::size_t at = best;
  for (int h = holds; h >= 1; --h) {
    const Node& n = levels_[static_cast<std::size_t>(h)][at];
    chain[static_cast<std::size_t>(h - 1)] = &n;
    at = n.parent;
  }
  out.command = chain.front()->command;
  // The car's positions along it (from the table), up to the goal, for replays; the commands.
  Node n = levels_[0][0];
  out.path.points.assign(1, n.state.position);
  out.path.times_s.assign(1, 0.0);
  for (int h = 0; h < holds; ++h) {
    const Node& c = *chain[static_cast<std::size_t>(h)];
    out.commands.push_back(c.command);
    out.command_indices.push_back(c.command_index);
    if (n.arrived) continue;
    step_from_table(n, c.command_index);
    for (int r = 0; r < hold_rows && !n.arrived; ++r) {
      const Vec2 p = rows_[static_cast<std::size_t>(r)];
      out.path.points.push_back(p);
      out.path.times_s.push_back((h * hold_rows + r + 1) * dt);
      n.arrived = distance(p, goal_) <= goal_tolerance_m_;
    }
  }
  out.path.duration_s = out.path.times_s.back();
  for (std::size_t i = 1; i < out.path.points.size(); ++i) out.path.length_m += distance(out.path.points[i - 1], out.path.points[i]);
  return out;
}

}  // namespace dynchan::planners
