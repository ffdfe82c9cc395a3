// SPDX-License-Identifier: MIT
// Optimal reciprocal collision avoidance for a robot among replayed (non-reacting) pedestrians,
// written from van den Berg, Guy, Lin and Manocha (ISRR 2011): one half-plane per neighbour, the
// 2-D linear program for the velocity nearest the preferred one, and the 3-D program that
// minimises the largest violation when the half-planes have no common point.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dynchan/planners/orca.hpp"

namespace dynchan::planners {

std::span<const ConfigField<OrcaConfig>> OrcaConfig::fields() {
  static const std::array<ConfigField<OrcaConfig>, 8> f{{
      {"time_horizon_s", &OrcaConfig::time_horizon_s, "s", 0, true, 1e3, "time horizon tau of the velocity obstacles"},
      {"neighbor_dist_m", &OrcaConfig::neighbor_dist_m, "m", 0, true, 1e4, "pedestrians farther are ignored"},
      {"max_neighbors", &OrcaConfig::max_neighbors, "1", 1, false, 10000, "nearest pedestrians considered"},
      {"radius_m", &OrcaConfig::radius_m, "m", 0, true, 1e3, "combined radius, centre to centre"},
      {"margin_m", &OrcaConfig::margin_m, "m", 0, false, 1e3, "margin added to radius_m"},
      {"time_step_s", &OrcaConfig::time_step_s, "s", 1e-3, false, 10, "time step for an already-colliding pedestrian"},
      {"steering_gain", &OrcaConfig::steering_gain, "rad/rad", 0, true, 1e3, "velocity tracking steering gain"},
      {"creep_speed_mps", &OrcaConfig::creep_speed_mps, "m/s", 0, false, 1e3,
       "velocity tracking speed when the velocity points behind"},
  }};
  return f;
}

void validate(const OrcaConfig& config) { validate_fields(config, "OrcaConfig"); }

namespace {

/// Two line directions (unit vectors) whose cross product is below this are parallel.
constexpr double parallel_cross = 1e-12;

/// Violation of a half-plane by v: how far v lies on the forbidden (right) side, < 0 inside.
double violation(const OrcaLine& line, Vec2 v) { return -cross(line.direction, v - line.point); }

/// Optimises on line i within the disc of radius r and the half-planes of lines [0, i).
/// Nearest `opt` when !direction_opt, else farthest along the unit vector `opt`.
/// False when that part of the line is empty.
bool solve_on_line(std::span<const OrcaLine> lines, std::size_t i, double r, Vec2 opt, bool direction_opt,
                   Vec2& result) {
  const OrcaLine& line = lines[i];
  // |point + t direction| <= r  <=>  t in [-b - s, -b + s].
  const double b = dot(line.point, line.direction);
  const double disc = b * b + r * r - norm_sq(line.point);
  if (disc < 0.0) return false;  // the line misses the speed disc
  const double s = std::sqrt(disc);
  double t_lo = -b - s;
  double t_hi = -b + s;
  for (std::size_t j = 0; j < i; ++j) {
    // Inside half-plane j: cross(d_j, point + t d - p_j) = c + t a >= 0.
    const double a = cross(lines[j].direction, line.direction);
    const double c = cross(lines[j].direction, line.point - lines[j].point);
    if (std::abs(a) <= parallel_cross) {
      if (c < 0.0) return false;  // parallel, and line i lies wholly outside half-plane j
      continue;
    }
    const double t = -c / a;
    if (a > 0.0) {
      t_lo = std::max(t_lo, t);
    } else {
      t_hi = std::min(t_hi, t);
    }
    if (t_lo > t_hi) return false;
  }
  double t = 0.0;
  if (direction_opt) {
    t = dot(opt, line.direction) > 0.0 ? t_hi : t_lo;
  } else {
    t = std::clamp(dot(line.direction, opt - line.point), t_lo, t_hi);
  }
  result = line.point + line.direction * t;
  return true;
}

/// The 2-D linear program, incrementally: the optimum over the disc, then each violated line in
/// turn moves it onto that line. Returns the number of lines handled: lines.size() when feasible,
/// else the index of the first line that could not be satisfied (result: the optimum before it).
std::size_t solve_2d(std::span<const OrcaLine> lines, double r, Vec2 opt, bool direction_opt, Vec2& result) {
  if (direction_opt) {
    result = opt * r;
  } else if (norm_sq(opt) > r * r) {
    result = normalized(opt) * r;
  } else {
    result = opt;
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (violation(lines[i], result) > 0.0) {
      const Vec2 before = result;
      if (!solve_on_line(lines, i, r, opt, direction_opt, result)) {
        result = before;
        return i;
      }
    }
  }
  return lines.size();
}

/// The 3-D program (velocity and largest violation), from the first line the 2-D one failed on:
/// whenever line i is violated by more than the depth so far, the best velocity with line i the
/// most violated is found by a 2-D program on the lines where "violation of j = violation of i"
/// (bisectors), pushing as far as possible into half-plane i.
void solve_3d(std::span<const OrcaLine> lines, std::size_t first, double r, Vec2& result) {
  double depth = 0.0;
  std::vector<OrcaLine> bisectors;
  for (std::size_t i = first; i < lines.size(); ++i) {
    if (violation(lines[i], result) <= depth) continue;
    bisectors.clear();
    for (std::size_t j = 0; j < i; ++j) {
      OrcaLine l;
      const double a = cross(lines[i].direction, lines[j].direction);
      if (std::abs(a) <= parallel_cross) {
        // Parallel. Same direction: j is the looser one (it was satisfied to within depth), skip.
        if (dot(lines[i].direction, lines[j].direction) > 0.0) continue;
        l.point = (lines[i].point + lines[j].point) * 0.5;  // equal violation half-way
      } else {
        // Where the two lines cross: both violations are zero there.
        l.point = lines[i].point +
                  lines[i].direction * (cross(lines[j].direction, lines[i].point - lines[j].point) / a);
      }
      // Left of d_j - d_i: violation of j <= violation of i.
      l.direction = normalized(lines[j].direction - lines[i].direction);
      bisectors.push_back(l);
    }
    const Vec2 before = result;
    if (solve_2d(bisectors, r, perp(lines[i].direction), true, result) < bisectors.size()) {
      result = before;  // only by rounding: the previous point is within the depth
    }
    depth = violation(lines[i], result);
  }
}

void check_line(const OrcaLine& l) {
  if (!is_finite(l.point) || !is_finite(l.direction) || std::abs(norm(l.direction) - 1.0) > 1e-6) {
    throw std::invalid_argument("solve_orca: every line needs a finite point and a unit direction");
  }
}

}  // namespace

OrcaLine orca_line(Vec2 robot_velocity, Vec2 p, Vec2 v, double radius, double tau, double time_step) {
  const double dist_sq = norm_sq(p);
  const double r_sq = radius * radius;
  OrcaLine line;
  Vec2 u;
  // The disc of the truncated cone's end (centre p / t_cut, radius R / t_cut): project v onto it.
  const auto onto_cutoff = [&](double t_cut) {
    const Vec2 w = v - p / t_cut;  // from the disc's centre to v
    const double w_len = norm(w);
    Vec2 unit_w = w_len > 0.0 ? w / w_len : normalized(-p);
    if (norm_sq(unit_w) == 0.0) unit_w = {1.0, 0.0};  // p = 0 and v = 0: any direction
    line.direction = {unit_w.y, -unit_w.x};
    u = unit_w * (radius / t_cut - w_len);
  };
  if (dist_sq > r_sq) {
    const Vec2 w = v - p / tau;
    const double w_dot_p = dot(w, p);
    if (w_dot_p < 0.0 && w_dot_p * w_dot_p > r_sq * norm_sq(w)) {
      onto_cutoff(tau);  // v is nearest the cut-off disc
    } else {
      // v is nearest a leg: the tangent from the origin to the disc (p, R), turned by
      // +-asin(R / |p|) from p. Left leg: outward; right leg: inward, so that the free side is left.
      const double leg = std::sqrt(dist_sq - r_sq);
      if (cross(p, w) > 0.0) {
        line.direction = Vec2{p.x * leg - p.y * radius, p.x * radius + p.y * leg} / dist_sq;
      } else {
        line.direction = -Vec2{p.x * leg + p.y * radius, -p.x * radius + p.y * leg} / dist_sq;
      }
      u = line.direction * dot(v, line.direction) - v;
    }
  } else {
    onto_cutoff(time_step);  // already too close: leave the disc within one time step
  }
  // Full responsibility: the pedestrians do not take their half of u.
  line.point = robot_velocity + u;
  return line;
}

OrcaSolution solve_orca(std::span<const OrcaLine> lines, double max_speed, Vec2 preferred) {
  if (!(std::isfinite(max_speed) && max_speed > 0.0)) throw std::invalid_argument("solve_orca: max_speed must be > 0");
  if (!is_finite(preferred)) throw std::invalid_argument("solve_orca: the preferred velocity must be finite");
  for (const OrcaLine& l : lines) check_line(l);
  OrcaSolution s;
  const std::size_t handled = solve_2d(lines, max_speed, preferred, false, s.velocity);
  if (handled < lines.size()) {
    s.feasible = false;
    solve_3d(lines, handled, max_speed, s.velocity);
  }
  return s;
}

OrcaSolution orca_velocity(Vec2 position, Vec2 velocity, Vec2 preferred, std::span<const Pedestrian> pedestrians,
                           double max_speed, const OrcaConfig& config) {
  validate(config);
  if (!is_finite(position) || !is_finite(velocity)) throw std::invalid_argument("orca_velocity: state must be finite");
  struct Near {
    double dist_sq;
    std::size_t index;
  };
  std::vector<Near> near;
  const double range_sq = config.neighbor_dist_m * config.neighbor_dist_m;
  for (std::size_t i = 0; i < pedestrians.size(); ++i) {
    const double d = norm_sq(pedestrians[i].position - position);
    if (!std::isfinite(d)) throw std::invalid_argument("orca_velocity: pedestrian state must be finite");
    if (d < range_sq) near.push_back({d, i});
  }
  std::stable_sort(near.begin(), near.end(), [](const Near& a, const Near& b) { return a.dist_sq < b.dist_sq; });
  if (near.size() > static_cast<std::size_t>(config.max_neighbors)) near.resize(config.max_neighbors);
  std::vector<OrcaLine> lines;
  lines.reserve(near.size());
  const double radius = config.radius_m + config.margin_m;
  for (const Near& n : near) {
    const Pedestrian& p = pedestrians[n.index];
    lines.push_back(orca_line(velocity, p.position - position, velocity - p.velocity, radius, config.time_horizon_s,
                              config.time_step_s));
  }
  return solve_orca(lines, max_speed, preferred);
}

OrcaPlanner::OrcaPlanner(OrcaConfig config) : config_(config) {
  validate(config_);
  validate(config_.tracking());
}

void OrcaPlanner::reset(std::uint64_t /*seed*/) { last_velocity_ = {}; }

Decision OrcaPlanner::decide(const Observation& obs) {
  validate(obs.limits);
  const double v_max = obs.limits.max_speed_mps;
  const Vec2 preferred = normalized(obs.goal - obs.robot.position) * v_max;
  // Each pedestrian's velocity as the predictor sees it over the time horizon tau (with constant
  // velocity: the observed one).
  with_effective_velocities(predictor_of(obs), obs.pedestrians, config_.time_horizon_s, modelled_);
  const OrcaSolution s = orca_velocity(obs.robot.position, car_velocity(obs.robot), preferred, modelled_, v_max, config_);
  last_velocity_ = s.velocity;
  Decision d;
  d.kind = Decision::Kind::command;
  d.command = track_velocity(obs.robot, s.velocity, obs.limits, config_.tracking());
  d.status = s.feasible ? DecisionStatus::ok : DecisionStatus::infeasible;
  return d;
}

}  // namespace dynchan::planners
