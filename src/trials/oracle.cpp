// SPDX-License-Identifier: MIT
// The omniscient oracle (oracle.hpp): the reachable set of a point robot of bounded speed through
// the replay's whole future, one control cycle at a time, on a grid that keeps one reachable point
// (a witness) per cell.
#include "dynchan/trials/oracle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace dynchan::sim {

std::span<const ConfigField<OracleConfig>> OracleConfig::fields() {
  static const std::array<ConfigField<OracleConfig>, 1> f{{
      {"cell_m", &OracleConfig::cell_m, "m", 0.001, false, 1.0, "grid cell size; one witness per cell"},
  }};
  return f;
}

void validate(const OracleConfig& config) { validate_fields(config, "oracle"); }

std::vector<NamedParam> oracle_params(const OracleConfig& config) { return config_params(config); }

OracleConfig oracle_config(std::span<const NamedParam> overrides) {
  return config_with<OracleConfig>(kOracleName, overrides);
}

OracleGrid oracle_grid(const Workspace& w, const TrialSpec& spec, const SimConfig& sim, const OracleConfig& config) {
  const double h = config.cell_m;
  const double grow = sim.collision_distance_m + kOracleMarginCells * h;
  const double reach = sim.goal_tolerance_m + kOracleMarginCells * h;
  const double x_lo = std::min({w.min.x - grow, spec.start.x - grow, spec.goal.x - reach});
  const double x_hi = std::max({w.max.x + grow, spec.start.x + grow, spec.goal.x + reach});
  const double y_lo = std::min({w.min.y - grow, spec.start.y - grow, spec.goal.y - reach});
  const double y_hi = std::max({w.max.y + grow, spec.start.y + grow, spec.goal.y + reach});
  const double nx = std::ceil((x_hi - x_lo) / h);
  const double ny = std::ceil((y_hi - y_lo) / h);
  if (!(nx * ny <= kOracleMaxCells)) {
    char text[200];
    std::snprintf(text, sizeof text, "oracle: a %.3g m x %.3g m grid of %g m cells has more than %.3g cells", x_hi - x_lo,
                  y_hi - y_lo, h, kOracleMaxCells);
    throw std::invalid_argument(text);
  }
  return {{x_lo, y_lo}, h, static_cast<int>(nx), static_cast<int>(ny)};
}

namespace {

/// Cells of size h over a rectangle; cell (ix, iy) is [x0 + ix h, x0 + (ix+1) h) x [...].
struct Grid {
  double x0 = 0.0, y0 = 0.0, h = 1.0;
  int nx = 0, ny = 0;
  explicit Grid(const OracleGrid& g) : x0(g.origin.x), y0(g.origin.y), h(g.cell_m), nx(g.columns), ny(g.rows) {}
  [[nodiscard]] int column(double x) const { return static_cast<int>(std::floor((x - x0) / h)); }
  [[nodiscard]] int row(double y) const { return static_cast<int>(std::floor((y - y0) / h)); }
  [[nodiscard]] Vec2 centre(int ix, int iy) const { return {x0 + (ix + 0.5) * h, y0 + (iy + 0.5) * h}; }
  [[nodiscard]] std::size_t cells() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
};

/// The pedestrians of one instant in square buckets of the collision distance, for "is this point
/// within collision distance of someone?".
class PedestrianIndex {
 public:
  PedestrianIndex(const Grid& grid, double collision_m)
      : x0_(grid.x0), y0_(grid.y0), size_(collision_m), d_sq_(collision_m * collision_m),
        bx_(static_cast<int>(std::ceil(grid.nx * grid.h / collision_m)) + 1),
        by_(static_cast<int>(std::ceil(grid.ny * grid.h / collision_m)) + 1),
        start_(static_cast<std::size_t>(bx_) * static_cast<std::size_t>(by_) + 1) {}

  void build(const std::vector<Pedestrian>& peds) {
    std::fill(start_.begin(), start_.end(), 0);
    bucket_of_.resize(peds.size());
    for (std::size_t i = 0; i < peds.size(); ++i) {
      bucket_of_[i] = bucket(peds[i].position);
      ++start_[bucket_of_[i] + 1];
    }
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    sorted_.resize(peds.size());
    fill_ = start_;
    for (std::size_t i = 0; i < peds.size(); ++i) sorted_[fill_[bucket_of_[i]]++] = peds[i].position;
  }

  /// A pedestrian strictly closer than the collision distance to p (the simulator's collision
  /// test), or nullptr.
  [[nodiscard]] const Vec2* blocking(Vec2 p) const {
    const int cx = clamp_x(p.x), cy = clamp_y(p.y);
    for (int y = std::max(0, cy - 1); y <= std::min(by_ - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(bx_ - 1, cx + 1); ++x) {
        const std::size_t b = static_cast<std::size_t>(y) * static_cast<std::size_t>(bx_) + static_cast<std::size_t>(x);
        for (std::size_t i = start_[b]; i < start_[b + 1]; ++i)
          if (norm_sq(sorted_[i] - p) < d_sq_) return &sorted_[i];
      }
    }
    return nullptr;
  }

 private:
  // Out-of-grid positions go to the border buckets: one bucket is at least the collision distance,
  // so a pedestrian within it of a point in the grid stays within one bucket of that point's.
  [[nodiscard]] int clamp_x(double x) const {
    return static_cast<int>(std::clamp(std::floor((x - x0_) / size_), 0.0, static_cast<double>(bx_ - 1)));
  }
  [[nodiscard]] int clamp_y(double y) const {
    return static_cast<int>(std::clamp(std::floor((y - y0_) / size_), 0.0, static_cast<double>(by_ - 1)));
  }
  [[nodiscard]] std::size_t bucket(Vec2 p) const {
    return static_cast<std::size_t>(clamp_y(p.y)) * static_cast<std::size_t>(bx_) + static_cast<std::size_t>(clamp_x(p.x));
  }

  double x0_, y0_, size_, d_sq_;
  int bx_, by_;
  std::vector<std::size_t> start_, fill_, bucket_of_;
  std::vector<Vec2> sorted_;
};

/// What a cell's witness is kept closest to. One slot per aim: a reached cell holds up to one
/// witness for each. The centre keeps every direction of escape open; the goal keeps the points a
/// straight run to the goal passes (a lone centre witness lags the front by part of a cell each
/// cycle).
enum class Aim { centre, goal };
constexpr Aim kAims[] = {Aim::centre, Aim::goal};
constexpr std::size_t kSlots = std::size(kAims);

/// A witness: a point reached at cycle `cycle` and held since, reached from `parent`'s point.
struct Witness {
  Vec2 point;
  std::int32_t parent;
  std::int32_t cycle;
};

/// The search itself: the reached cells of the current cycle and what changes them. An entry is
/// one slot of one cell (cell * kSlots + slot).
class ReachableSet {
 public:
  /// `arrive_by`: only witnesses that can still reach the goal's tolerance disc by that cycle are
  /// kept (a point d from the disc needs d / step_m more cycles); INT_MAX keeps all of them.
  ReachableSet(const Grid& grid, double step_m, double collision_m, Vec2 goal, double tolerance_m, int arrive_by)
      : g_(grid), step_m_(step_m), step_sq_(step_m * step_m), collision_m_(collision_m), goal_(goal),
        tolerance_m_(tolerance_m), arrive_by_(arrive_by),
        reach_cells_(static_cast<int>(std::ceil(step_m / grid.h)) + 1), witness_of_(grid.cells() * kSlots, -1),
        point_(grid.cells() * kSlots), score_(grid.cells() * kSlots, kUnheld), settled_(grid.cells() * kSlots, 0),
        lost_at_(grid.cells() * kSlots, -1), offered_at_(grid.cells() * kSlots, -1), active_at_(grid.cells(), -1),
        offer_(grid.cells() * kSlots) {}

  void start(Vec2 p) {
    const std::size_t c = cell(g_.column(p.x), g_.row(p.y));
    for (std::size_t slot = 0; slot < kSlots; ++slot) {  // the start, once for every slot: each a root
      const std::size_t e = c * kSlots + slot;
      witness_of_[e] = static_cast<std::int32_t>(witnesses_.size());
      witnesses_.push_back({p, -1, 0});
      point_[e] = p;
      score_[e] = norm_sq(p - aim_of(c, slot));
      settled_[e] = p == best_point(c, slot);
      ++held_;
    }
    active_at_[c] = 1;
    active_.push_back(c);
  }

  /// Cycle k -> k+1 with `index` holding the pedestrians of cycle k+1. Returns the witness within
  /// `tolerance_m` of the goal closest to it, or -1.
  std::int32_t advance(int next_cycle, const std::vector<Pedestrian>& peds, const PedestrianIndex& index, double tolerance_m) {
    find_lost(next_cycle, peds);
    offer_moves(next_cycle, index);
    return apply(next_cycle, tolerance_m);
  }

  /// Witnesses held (0: nothing is reachable).
  [[nodiscard]] std::size_t held() const { return held_; }
  [[nodiscard]] std::size_t witnesses_made() const { return made_; }
  /// The first witness lost in the last cycle and the pedestrian who blocked it.
  [[nodiscard]] const std::pair<Vec2, Pedestrian>& last_hit() const { return last_hit_; }

  /// The path to witness w: its point at every cycle 0..w's cycle (waiting between moves).
  [[nodiscard]] std::vector<Vec2> path_to(std::int32_t w) const {
    std::vector<std::int32_t> chain;
    for (std::int32_t i = w; i >= 0; i = witnesses_[static_cast<std::size_t>(i)].parent) chain.push_back(i);
    std::reverse(chain.begin(), chain.end());
    std::vector<Vec2> out;
    for (std::size_t j = 0; j < chain.size(); ++j) {
      const Witness& here = witnesses_[static_cast<std::size_t>(chain[j])];
      const int until = j + 1 < chain.size() ? witnesses_[static_cast<std::size_t>(chain[j + 1])].cycle : here.cycle + 1;
      while (static_cast<int>(out.size()) < until) out.push_back(here.point);
    }
    return out;
  }

  /// Drops the witnesses no held witness descends from, when they outnumber the held ones.
  void compact_if_large() {
    if (witnesses_.size() < std::max<std::size_t>(1u << 20, 4 * held_)) return;
    std::vector<std::int32_t> map(witnesses_.size(), -1);
    for (std::int32_t w : witness_of_) {
      for (std::int32_t i = w; i >= 0 && map[static_cast<std::size_t>(i)] < 0; i = witnesses_[static_cast<std::size_t>(i)].parent)
        map[static_cast<std::size_t>(i)] = 0;
    }
    // Parents come before their children, so one forward pass renumbers them.
    std::size_t kept = 0;
    for (std::size_t i = 0; i < witnesses_.size(); ++i) {
      if (map[i] < 0) continue;
      Witness w = witnesses_[i];
      if (w.parent >= 0) w.parent = map[static_cast<std::size_t>(w.parent)];
      map[i] = static_cast<std::int32_t>(kept);
      witnesses_[kept++] = w;
    }
    witnesses_.resize(kept);
    for (std::int32_t& w : witness_of_)
      if (w >= 0) w = map[static_cast<std::size_t>(w)];
  }

 private:
  struct Offer {
    Vec2 point;
    double score;
    bool settled;
    std::int32_t parent;
  };

  [[nodiscard]] std::size_t cell(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(g_.nx) + static_cast<std::size_t>(ix);
  }
  [[nodiscard]] int column_of(std::size_t c) const { return static_cast<int>(c % static_cast<std::size_t>(g_.nx)); }
  [[nodiscard]] int row_of(std::size_t c) const { return static_cast<int>(c / static_cast<std::size_t>(g_.nx)); }
  [[nodiscard]] Vec2 centre_of(std::size_t c) const { return g_.centre(column_of(c), row_of(c)); }
  [[nodiscard]] Vec2 aim_of(std::size_t c, std::size_t slot) const { return kAims[slot] == Aim::centre ? centre_of(c) : goal_; }
  /// The point of cell c's square closest to the slot's aim.
  [[nodiscard]] Vec2 best_point(std::size_t c, std::size_t slot) const {
    const Vec2 centre = centre_of(c), aim = aim_of(c, slot);
    const double half = 0.5 * g_.h;
    return {std::clamp(aim.x, centre.x - half, centre.x + half), std::clamp(aim.y, centre.y - half, centre.y + half)};
  }
  [[nodiscard]] bool cell_held(std::size_t c) const {
    for (std::size_t slot = 0; slot < kSlots; ++slot)
      if (witness_of_[c * kSlots + slot] >= 0) return true;
    return false;
  }

  void activate(std::size_t c, int cycle) {
    if (active_at_[c] == cycle || !cell_held(c)) return;
    active_at_[c] = cycle;
    active_.push_back(c);
  }

  /// The entries whose witness is within collision distance of a pedestrian at the next cycle:
  /// they are lost, and every reached cell that could move into them again offers its moves.
  void find_lost(int cycle, const std::vector<Pedestrian>& peds) {
    lost_.clear();
    const double d_sq = collision_m_ * collision_m_;
    for (const Pedestrian& p : peds) {
      const Vec2 q = p.position;
      const int x_lo = std::max(0, g_.column(q.x - collision_m_)), x_hi = std::min(g_.nx - 1, g_.column(q.x + collision_m_));
      const int y_lo = std::max(0, g_.row(q.y - collision_m_)), y_hi = std::min(g_.ny - 1, g_.row(q.y + collision_m_));
      for (int iy = y_lo; iy <= y_hi; ++iy) {
        for (int ix = x_lo; ix <= x_hi; ++ix) {
          for (std::size_t e = cell(ix, iy) * kSlots, end = e + kSlots; e < end; ++e) {
            if (witness_of_[e] < 0 || lost_at_[e] == cycle || !(norm_sq(point_[e] - q) < d_sq)) continue;
            lost_at_[e] = cycle;
            if (lost_.empty()) last_hit_ = {point_[e], p};
            lost_.push_back(e);
          }
        }
      }
    }
    for (std::size_t e : lost_) {
      const std::size_t c = e / kSlots;
      const int cx = column_of(c), cy = row_of(c);
      for (int iy = std::max(0, cy - reach_cells_); iy <= std::min(g_.ny - 1, cy + reach_cells_); ++iy)
        for (int ix = std::max(0, cx - reach_cells_); ix <= std::min(g_.nx - 1, cx + reach_cells_); ++ix) activate(cell(ix, iy), cycle);
    }
  }

  /// The point of cell c's square nearest `aim` within one step of w (c's square is within one
  /// step of w): `best` itself when in reach, else the step towards the aim, else the square's
  /// point nearest w. False when none is in reach.
  bool move_into(Vec2 w, Vec2 centre, Vec2 aim, Vec2 best, Vec2& out) const {
    if (norm_sq(best - w) <= step_sq_) {
      out = best;
      return true;
    }
    const double half = 0.5 * g_.h;
    const Vec2 v = aim - w;
    const double n = norm(v);
    Vec2 p = n > 0.0 ? w + v * (step_m_ / n) : w;
    if (!in_square(p, centre) || norm_sq(p - w) > step_sq_) {
      // The step's disc only cuts a corner or an edge of the square: the square's point nearest w.
      p = {std::clamp(w.x, centre.x - half, centre.x + half), std::clamp(w.y, centre.y - half, centre.y + half)};
      if (norm_sq(p - w) > step_sq_) return false;
    }
    out = p;
    return true;
  }

  /// p itself when no pedestrian is within collision distance of it; else p pushed radially out of
  /// the one that is, if that stays in the square and in reach of w and clear; false otherwise.
  bool clear_of_pedestrians(Vec2 w, Vec2 centre, const PedestrianIndex& index, Vec2& p) const {
    const Vec2* q = index.blocking(p);
    if (q == nullptr) return true;
    const double d = distance(p, *q);
    if (!(d > 0.0)) return false;
    p = *q + (p - *q) * (collision_m_ * (1.0 + 1e-12) / d);
    return in_square(p, centre) && norm_sq(p - w) <= step_sq_ && index.blocking(p) == nullptr;
  }

  /// True when no point of the square at `centre` reached at `cycle` can reach the goal's
  /// tolerance disc by arrive_by_.
  [[nodiscard]] bool too_late(Vec2 centre, int cycle) const {
    if (arrive_by_ == std::numeric_limits<int>::max()) return false;
    const double half = 0.5 * g_.h;
    const double gx = std::max(0.0, std::abs(goal_.x - centre.x) - half), gy = std::max(0.0, std::abs(goal_.y - centre.y) - half);
    const double left = std::sqrt(gx * gx + gy * gy) - tolerance_m_;
    return static_cast<double>(arrive_by_ - cycle) * step_m_ * (1.0 + 1e-9) < left;
  }

  [[nodiscard]] bool in_square(Vec2 p, Vec2 centre) const {
    const double half = 0.5 * g_.h;
    return std::abs(p.x - centre.x) <= half && std::abs(p.y - centre.y) <= half;
  }

  /// Every witness of an active cell offers each slot of the cells within one step of it its move
  /// there, when that brings the slot closer to its aim; a cell stays active while an entry within
  /// its step is unsettled.
  void offer_moves(int cycle, const PedestrianIndex& index) {
    offered_.clear();
    next_active_.clear();
    const double half = 0.5 * g_.h;
    for (std::size_t s : active_) {
      bool keep = false;
      for (std::size_t from = s * kSlots; from < s * kSlots + kSlots; ++from) {
        if (witness_of_[from] < 0) continue;
        const Vec2 w = point_[from];
        const int x_lo = std::max(0, g_.column(w.x - step_m_)), x_hi = std::min(g_.nx - 1, g_.column(w.x + step_m_));
        const int y_lo = std::max(0, g_.row(w.y - step_m_)), y_hi = std::min(g_.ny - 1, g_.row(w.y + step_m_));
        for (int iy = y_lo; iy <= y_hi; ++iy) {
          for (int ix = x_lo; ix <= x_hi; ++ix) {
            const Vec2 centre = g_.centre(ix, iy);
            const double dx = std::max(0.0, std::abs(w.x - centre.x) - half), dy = std::max(0.0, std::abs(w.y - centre.y) - half);
            if (dx * dx + dy * dy > step_sq_ || too_late(centre, cycle)) continue;
            const std::size_t c = cell(ix, iy);
            for (std::size_t slot = 0; slot < kSlots; ++slot) {
              const std::size_t e = c * kSlots + slot;
              const bool held = witness_of_[e] >= 0 && lost_at_[e] != cycle;
              if (held && settled_[e]) continue;
              keep = true;
              const Vec2 aim = aim_of(c, slot), best = best_point(c, slot);
              // Only a move that would improve the entry is checked against the crowd.
              const double to_beat = std::min(held ? score_[e] : kUnheld, offered_at_[e] == cycle ? offer_[e].score : kUnheld);
              Vec2 p;
              if (!move_into(w, centre, aim, best, p) || !(norm_sq(p - aim) < to_beat)) continue;
              if (!clear_of_pedestrians(w, centre, index, p)) continue;
              const double score = norm_sq(p - aim);
              if (!(score < to_beat)) continue;
              if (offered_at_[e] != cycle) {
                offered_at_[e] = cycle;
                offered_.push_back(e);
              }
              offer_[e] = {p, score, p == best, witness_of_[from]};
            }
          }
        }
      }
      if (keep) next_active_.push_back(s);
    }
  }

  std::int32_t apply(int cycle, double tolerance_m) {
    for (std::size_t e : lost_) {
      if (offered_at_[e] == cycle) continue;  // replaced below
      witness_of_[e] = -1;
      score_[e] = kUnheld;
      settled_[e] = 0;
      --held_;
    }
    std::int32_t best = -1;
    double best_sq = tolerance_m * tolerance_m;
    for (std::size_t e : offered_) {
      if (witness_of_[e] < 0) ++held_;
      const Offer& o = offer_[e];
      witness_of_[e] = static_cast<std::int32_t>(witnesses_.size());
      witnesses_.push_back({o.point, o.parent, cycle});
      point_[e] = o.point;
      score_[e] = o.score;
      settled_[e] = o.settled;
      ++made_;
      if (const double g = norm_sq(o.point - goal_); g <= best_sq) {
        best_sq = g;
        best = witness_of_[e];
      }
    }
    // The next cycle's active cells: those that stay active, and every cell with a new witness.
    active_.swap(next_active_);
    for (std::size_t c : active_) active_at_[c] = cycle + 1;
    for (std::size_t e : offered_) activate(e / kSlots, cycle + 1);
    return best;
  }

  Grid g_;
  double step_m_, step_sq_, collision_m_;
  Vec2 goal_;
  double tolerance_m_;
  int arrive_by_;
  int reach_cells_;
  std::vector<Witness> witnesses_;
  static constexpr double kUnheld = std::numeric_limits<double>::infinity();
  std::vector<std::int32_t> witness_of_;  // per entry: its witness, or -1 when not reached
  std::vector<Vec2> point_;               // per entry: its witness's point
  std::vector<double> score_;             // per entry: its witness's squared distance to the aim (kUnheld: none)
  std::vector<char> settled_;             // per entry: its witness is the square's best point for the aim
  std::vector<int> lost_at_, offered_at_;  // per entry: the cycle it was last lost, offered a move
  std::vector<int> active_at_;             // per cell: the cycle it was last made active
  std::vector<Offer> offer_;
  std::vector<std::size_t> lost_, offered_, active_, next_active_;
  std::size_t held_ = 0;
  std::size_t made_ = kSlots;
  std::pair<Vec2, Pedestrian> last_hit_;
};

std::string fixed(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[240];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

}  // namespace

namespace {

/// One search at `cell_m`. With `arrive_by` < INT_MAX it looks only for arrivals by that cycle
/// (an empty reachable set then means "none by then", not a collision).
OracleSolution search(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim, double cell_m, int arrive_by) {
  const double dt = 1.0 / sim.control_hz;
  const bool bounded = arrive_by < std::numeric_limits<int>::max();
  const int max_cycles = bounded ? arrive_by : trial_cycles(spec, sim);
  OracleConfig config;
  config.cell_m = cell_m;
  const Grid grid(oracle_grid(crowd.workspace(), spec, sim, config));
  OracleSolution out;
  out.grid_cells = grid.cells();
  std::vector<Pedestrian> present;
  crowd.observe(spec.start_time_s + 0 * dt, present);
  PedestrianIndex index(grid, sim.collision_distance_m);
  index.build(present);
  if (const Vec2* q = index.blocking(spec.start)) {
    out.outcome = Outcome::collision;
    out.reason = fixed("start blocked: a pedestrian is within %.3f m of the start at t = 0", distance(*q, spec.start));
    out.hit_point = spec.start;
    out.hit_pedestrian = *std::min_element(present.begin(), present.end(), [&](const Pedestrian& a, const Pedestrian& b) {
      return distance(a.position, spec.start) < distance(b.position, spec.start);
    });
    return out;
  }
  if (distance(spec.start, spec.goal) <= sim.goal_tolerance_m) {
    out.outcome = Outcome::success;
    out.positions = {spec.start};
    return out;
  }
  ReachableSet set(grid, sim.robot.max_speed_mps * dt, sim.collision_distance_m, spec.goal, sim.goal_tolerance_m, arrive_by);
  set.start(spec.start);
  for (int cycle = 1; cycle <= max_cycles; ++cycle) {
    const double t = cycle * dt;  // the simulator's instants, computed as it computes them
    crowd.observe(spec.start_time_s + t, present);
    index.build(present);
    const std::int32_t arrived = set.advance(cycle, present, index, sim.goal_tolerance_m);
    out.witnesses = set.witnesses_made();
    if (arrived >= 0) {
      out.outcome = Outcome::success;
      out.cycles = cycle;
      out.positions = set.path_to(arrived);
      return out;
    }
    if (set.held() == 0) {
      out.outcome = bounded ? Outcome::timeout : Outcome::collision;
      out.cycles = cycle;
      std::tie(out.hit_point, out.hit_pedestrian) = set.last_hit();
      out.reason = fixed("unavoidable: at t = %.2f s every point a robot of %.2f m/s can reach is within %.2f m of a pedestrian",
                         t, sim.robot.max_speed_mps, sim.collision_distance_m);
      return out;
    }
    set.compact_if_large();
  }
  out.outcome = Outcome::timeout;
  out.cycles = max_cycles;
  out.reason = fixed("no collision-free path comes within %.2f m of the goal in %.1f s", sim.goal_tolerance_m, max_cycles * dt);
  return out;
}

}  // namespace

OracleSolution solve_oracle(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim, const OracleConfig& config) {
  validate(sim);
  validate(config);
  if (!is_finite(spec.start) || !is_finite(spec.goal)) throw std::invalid_argument("oracle: the start and goal must be finite");
  oracle_grid(crowd.workspace(), spec, sim, config);  // refuses a grid beyond the cell limit first
  // Searches on cells 4 and 2 times as large (a sixty-fourth and an eighth of the work) find a real
  // path first when there is one; each arrival bounds the next finer search to the points that can
  // still arrive earlier, a lens between start and goal instead of the whole workspace. The
  // fastest path wins; the finest search alone decides when no coarser one succeeds.
  const int none = std::numeric_limits<int>::max();
  std::optional<OracleSolution> best;
  for (int level = kOracleCoarseLevels; level >= 0; --level) {
    const double cell_m = config.cell_m * std::ldexp(1.0, level);
    if (cell_m > kOracleCoarsestCellM && level > 0) continue;
    OracleSolution s = search(crowd, spec, sim, cell_m, best ? best->cycles - 1 : none);
    if (s.outcome == Outcome::success || !best) {
      if (best) s.witnesses += best->witnesses;
      best = std::move(s);
      if (best->outcome == Outcome::success && best->cycles == 0) break;
    } else {
      best->grid_cells = s.grid_cells;
      best->witnesses += s.witnesses;
    }
    if (best->outcome != Outcome::success && level > 0) {
      // No coarse path: the finest search decides alone.
      return search(crowd, spec, sim, config.cell_m, none);
    }
  }
  return *best;
}

TrialResult oracle_trial(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim, const OracleConfig& config) {
  const OracleSolution solution = solve_oracle(crowd, spec, sim, config);
  const double dt = 1.0 / sim.control_hz;
  TrialResult r;
  r.spec = spec;
  r.outcome = solution.outcome;
  r.reason = solution.reason;
  r.travel_time_s = solution.cycles * dt;
  r.cycles = solution.cycles;
  r.final_state.heading_rad = spec.heading_rad;
  r.final_state.position = solution.outcome == Outcome::success   ? solution.positions.back()
                           : solution.outcome == Outcome::collision ? solution.hit_point
                                                                    : spec.start;
  r.min_distance_m = -1.0;  // no path to measure along, unless it succeeds (or the start is blocked)
  std::vector<Pedestrian> present;
  if (solution.outcome == Outcome::collision) {
    if (solution.cycles == 0) r.min_distance_m = distance(solution.hit_pedestrian.position, spec.start);
    CarState standing;
    standing.position = solution.hit_point;
    standing.heading_rad = spec.heading_rad;
    r.collision = classify_collision(crowd, CollisionEvent{spec.start_time_s, spec.start, solution.cycles * dt, dt, standing,
                                                           solution.hit_pedestrian});
  }
  if (solution.outcome != Outcome::success) return r;

  // The path checked again against the crowd, cycle by cycle, as the simulator scores a trial.
  const std::vector<Vec2>& path = solution.positions;
  if (path.size() != static_cast<std::size_t>(solution.cycles) + 1 || path.front() != spec.start ||
      !(distance(path.back(), spec.goal) <= sim.goal_tolerance_m)) {
    throw std::logic_error("oracle: its path does not run from the start to the goal");
  }
  const double step_m = sim.robot.max_speed_mps * dt;
  r.min_distance_m = std::numeric_limits<double>::infinity();
  double peds_sum = 0.0;
  for (int cycle = 0; cycle <= solution.cycles; ++cycle) {
    const Vec2 p = path[static_cast<std::size_t>(cycle)];
    crowd.observe(spec.start_time_s + cycle * dt, present);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Pedestrian& q : present) nearest = std::min(nearest, distance(q.position, p));
    if (nearest < sim.collision_distance_m) {
      throw std::logic_error(fixed("oracle: its path comes within %.3f m of a pedestrian at t = %.2f s", nearest, cycle * dt));
    }
    r.min_distance_m = std::min(r.min_distance_m, nearest);
    if (cycle == solution.cycles) break;
    if (nearest < sim.personal_space_m) r.personal_space_s += dt;
    peds_sum += static_cast<double>(present.size());
    r.peds_per_cycle.push_back(static_cast<int>(present.size()));
    const double moved = distance(p, path[static_cast<std::size_t>(cycle) + 1]);
    if (moved > step_m * (1.0 + 1e-9)) {
      throw std::logic_error(fixed("oracle: its path moves %.4f m in one cycle at t = %.2f s", moved, cycle * dt));
    }
    r.path_length_m += moved;
  }
  if (!std::isfinite(r.min_distance_m)) r.min_distance_m = -1.0;
  r.peds_mean = solution.cycles > 0 ? peds_sum / solution.cycles : 0.0;
  const double straight = distance(spec.start, spec.goal);
  r.spl = straight / std::max(straight, r.path_length_m);
  return r;
}

}  // namespace dynchan::sim
