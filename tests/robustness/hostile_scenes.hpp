// SPDX-License-Identifier: MIT
// Hostile crowds for the robustness tests: seeded scenes built to hit the planner's degenerate
// cases (coincident and collinear pedestrians, huge crowds, far coordinates, nanometre spacings,
// start or goal on a pedestrian, goal inside a closed ring, zero and huge velocities), and a
// checker that says what, if anything, is wrong with a result (status, reason, non-finite numbers).
#pragma once

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/planner/plan.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::testkit::hostile {

/// The families of hostile scenes, cycled through by case index.
enum class Kind {
  coincident,      ///< Duplicated pedestrians (same position, maybe same velocity), distinct ids.
  collinear,       ///< Every pedestrian (and often start and goal) on one line.
  far_away,        ///< Everything offset by about 1e6 m.
  nanometre,       ///< Pedestrians (and sometimes start and goal) about 1e-9 m apart.
  on_pedestrian,   ///< Start or goal exactly on a pedestrian.
  ring,            ///< Goal (or start) inside a closed ring of pedestrians.
  velocities,      ///< Zero, tiny and huge (up to 1e9 m/s) velocities.
  mixed,           ///< A little of everything in one scene.
  count_,          ///< Number of kinds (not a kind).
};

inline const char* to_string(Kind k) {
  switch (k) {
    case Kind::coincident: return "coincident";
    case Kind::collinear: return "collinear";
    case Kind::far_away: return "far_away";
    case Kind::nanometre: return "nanometre";
    case Kind::on_pedestrian: return "on_pedestrian";
    case Kind::ring: return "ring";
    case Kind::velocities: return "velocities";
    case Kind::mixed: return "mixed";
    case Kind::count_: break;
  }
  return "?";
}

namespace detail {

inline Vec2 random_velocity(Random& rng) {
  switch (rng.integer(0, 5)) {
    case 0: return {};                                                     // standing
    case 1: return {rng.uniform(-1e-12, 1e-12), rng.uniform(-1e-12, 1e-12)};  // almost standing
    case 2: {                                                              // huge
      const double s = std::pow(10.0, rng.uniform(3.0, 9.0));
      const double a = rng.uniform(-M_PI, M_PI);
      return {s * std::cos(a), s * std::sin(a)};
    }
    default: {                                                             // walking
      const double s = rng.uniform(0.0, 2.5);
      const double a = rng.uniform(-M_PI, M_PI);
      return {s * std::cos(a), s * std::sin(a)};
    }
  }
}

inline void add(Scene& s, Vec2 p, Vec2 v) {
  s.pedestrians.push_back({PedId{static_cast<std::int64_t>(s.pedestrians.size()) + 1}, p, v});
}

/// Start and goal may not coincide (plan() rejects that as misuse): nudge the goal if they do.
inline void separate_start_and_goal(Scene& s) {
  if (s.robot.position == s.goal) s.goal.x = std::nextafter(s.goal.x, s.goal.x + 1.0);
}

}  // namespace detail

/// True for the cases with 10,000 pedestrians: one case of each kind in every 1000 (cases 992 to 999,
/// 1992 to 1999, ...).
inline bool is_large(std::uint64_t index) { return index % 1000 >= 1000 - static_cast<std::uint64_t>(Kind::count_); }

/// Pedestrian count of case `index`: 10,000 for the large cases, else 0 to 60.
inline int crowd_size(std::uint64_t index, Random& rng) {
  if (is_large(index)) return 10000;
  return rng.integer(0, rng.integer(0, 1) == 0 ? 12 : 60);
}

/// The hostile scene of case `index` (its kind is index modulo the number of kinds).
inline Scene hostile_scene(std::uint64_t seed, std::uint64_t index) {
  using detail::add;
  Random rng(seed ^ (0x9e3779b97f4a7c15ULL * (index + 1)));
  const auto kind = static_cast<Kind>(index % static_cast<std::uint64_t>(Kind::count_));
  const int n = crowd_size(index, rng);
  Scene s;
  const double side = std::max(4.0, std::sqrt(static_cast<double>(n) / 0.2));
  s.robot.position = {0.0, side / 2};
  s.goal = {side, side / 2};
  s.robot.heading_rad = rng.uniform(-10.0, 10.0);
  s.robot.speed_mps = rng.integer(0, 2) == 0 ? 0.0 : rng.uniform(0.0, rng.integer(0, 3) == 0 ? 1e6 : 2.0);
  const auto random_point = [&]() { return Vec2{rng.uniform(0.0, side), rng.uniform(0.0, side)}; };
  if (rng.integer(0, 1) == 0) s.workspace = Workspace{{-1.0, -1.0}, {side + 1.0, side + 1.0}};

  switch (kind) {
    case Kind::coincident: {
      std::vector<Vec2> spots(static_cast<std::size_t>(std::max(1, n / 3)));
      for (Vec2& p : spots) p = random_point();
      for (int i = 0; i < n; ++i) {
        const Vec2 p = spots[static_cast<std::size_t>(rng.integer(0, static_cast<int>(spots.size()) - 1))];
        add(s, p, rng.integer(0, 1) == 0 ? Vec2{0.3, -0.2} : detail::random_velocity(rng));
      }
      if (rng.integer(0, 3) == 0) s.goal = spots[0];
      break;
    }
    case Kind::collinear: {
      const double a = rng.integer(0, 2) == 0 ? 0.0 : rng.uniform(-M_PI, M_PI);
      const Vec2 dir{std::cos(a), std::sin(a)};
      const Vec2 o{side / 2, side / 2};
      for (int i = 0; i < n; ++i) {
        add(s, o + dir * rng.uniform(-side, side), rng.integer(0, 1) == 0 ? Vec2{} : dir * rng.uniform(-2, 2));
      }
      if (rng.integer(0, 1) == 0) {  // start and goal on the line too
        s.robot.position = o - dir * (side + 1.0);
        s.goal = o + dir * (side + 1.0);
        s.workspace.reset();
      }
      break;
    }
    case Kind::far_away: {
      const Vec2 off{rng.uniform(-2e6, 2e6), rng.uniform(-2e6, 2e6)};
      s.robot.position += off;
      s.goal += off;
      if (s.workspace) s.workspace = Workspace{s.workspace->min + off, s.workspace->max + off};
      for (int i = 0; i < n; ++i) add(s, random_point() + off, detail::random_velocity(rng));
      break;
    }
    case Kind::nanometre: {
      const Vec2 o = random_point();
      for (int i = 0; i < n; ++i) {
        add(s, o + Vec2{rng.uniform(-1e-9, 1e-9) * rng.integer(0, 3), rng.uniform(-1e-9, 1e-9) * rng.integer(0, 3)},
            rng.integer(0, 1) == 0 ? Vec2{} : detail::random_velocity(rng));
      }
      if (rng.integer(0, 2) == 0) {  // start and goal a nanometre apart, near the cluster
        s.robot.position = o + Vec2{rng.uniform(-3e-9, 3e-9), rng.uniform(-3e-9, 3e-9)};
        s.goal = s.robot.position + Vec2{rng.uniform(-2e-9, 2e-9), 1e-9};
      }
      break;
    }
    case Kind::on_pedestrian: {
      for (int i = 0; i < std::max(n, 1); ++i) add(s, random_point(), detail::random_velocity(rng));
      const Vec2 p = s.pedestrians[static_cast<std::size_t>(rng.integer(0, static_cast<int>(s.pedestrians.size()) - 1))].position;
      const int which = rng.integer(0, 2);
      if (which != 1) s.robot.position = p;
      if (which != 0) s.goal = s.pedestrians.back().position;
      break;
    }
    case Kind::ring: {
      const Vec2 c = random_point();
      const double r = rng.uniform(0.5, 6.0);
      // Neighbours 0.3 m to 3 m apart: mostly a closed ring (gaps below d_thresh = 2.2 m), sometimes open.
      const int m = std::max(3, static_cast<int>(std::ceil(2 * M_PI * r / rng.uniform(0.3, 3.0))));
      const bool moving = rng.integer(0, 1) == 0;
      for (int i = 0; i < m; ++i) {
        const double a = 2 * M_PI * i / m;
        add(s, c + Vec2{std::cos(a), std::sin(a)} * r, moving ? detail::random_velocity(rng) : Vec2{});
      }
      for (int i = 0; i < n; ++i) add(s, random_point(), detail::random_velocity(rng));
      if (rng.integer(0, 3) == 0) s.robot.position = c;
      else s.goal = c + Vec2{rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)} * r;
      break;
    }
    case Kind::velocities: {
      for (int i = 0; i < n; ++i) add(s, random_point(), detail::random_velocity(rng));
      break;
    }
    case Kind::mixed:
    case Kind::count_: {
      for (int i = 0; i < n; ++i) {
        Vec2 p = random_point();
        if (!s.pedestrians.empty() && rng.integer(0, 3) == 0) {
          p = s.pedestrians.back().position + Vec2{rng.uniform(-1e-9, 1e-9), 0.0};
        }
        add(s, p, detail::random_velocity(rng));
      }
      if (rng.integer(0, 4) == 0) {
        const Vec2 off{1e6, -1e6};
        s.robot.position += off;
        s.goal += off;
        if (s.workspace) s.workspace = Workspace{s.workspace->min + off, s.workspace->max + off};
        for (Pedestrian& p : s.pedestrians) p.position += off;
      }
      break;
    }
  }
  detail::separate_start_and_goal(s);
  return s;
}

/// The first gate of r's channel that its path does not cross in order (walking along the path
/// from where it crossed the gate before: the segment between the gate's two ends, ends
/// included), or -1 when it crosses them all. Written here, not taken from the library, so that
/// the check does not rest on the code it checks.
inline long first_gate_missed(const PlanResult& r) {
  const auto position = [&](PedId id) {
    for (const ChannelVertex& v : r.vertices) {
      if (v.id == id) return v.position;
    }
    return Vec2{std::nan(""), std::nan("")};
  };
  const auto straddle = [](double u, double v) { return (u <= 0.0 && v >= 0.0) || (u >= 0.0 && v <= 0.0); };
  const std::vector<Vec2>& pts = r.path.points;
  std::size_t seg = 0;
  double at = 0.0;
  for (std::size_t k = 0; k < r.gates.size(); ++k) {
    const Vec2 a = position(r.gates[k].a);
    const Vec2 b = position(r.gates[k].b);
    bool found = false;
    for (std::size_t i = seg; i + 1 < pts.size() && !found; ++i) {
      const Vec2 p = pts[i];
      const Vec2 q = pts[i + 1];
      const double d1 = cross(b - a, p - a);
      const double d2 = cross(b - a, q - a);
      if (!straddle(d1, d2) || !straddle(cross(q - p, a - p), cross(q - p, b - p)) || (d1 == 0.0 && d2 == 0.0)) {
        continue;
      }
      const double s = std::isfinite(d1 / (d1 - d2)) ? d1 / (d1 - d2) : 0.0;
      if (i > seg || s >= at) {
        seg = i;
        at = s;
        found = true;
      }
    }
    if (!found) return static_cast<long>(k);
  }
  return -1;
}

/// What is wrong with `r` as an answer to `scene`; empty when nothing is: the status is ok,
/// no_path or stray_path, each but ok with a reason, every number in the result is finite (a feasible interval may
/// end at +infinity), and an ok path has matching points and non-decreasing times and crosses
/// every gate of its channel, in order.
inline std::string check_result(const PlanResult& r) {
  std::ostringstream bad;
  const auto fin = [&](double x, const char* what, std::size_t i) {
    if (!std::isfinite(x)) bad << what << "[" << i << "] is " << x << "; ";
  };
  const auto fin2 = [&](Vec2 v, const char* what, std::size_t i) {
    fin(v.x, what, i);
    fin(v.y, what, i);
  };
  if (r.status != PlanStatus::ok && r.status != PlanStatus::no_path && r.status != PlanStatus::stray_path)
    bad << "unknown status; ";
  if (r.status != PlanStatus::ok && r.reason.empty()) bad << to_string(r.status) << " without a reason; ";
  for (std::size_t i = 0; i < r.vertices.size(); ++i) fin2(r.vertices[i].position, "vertices", i);
  for (std::size_t i = 0; i < r.gates.size(); ++i) {
    const GateCrossing& g = r.gates[i];
    fin(g.eta_s, "gates.eta_s", i);
    fin2(g.point, "gates.point", i);
    for (const Interval& iv : g.feasible.intervals) {
      if (!std::isfinite(iv.lo) || std::isnan(iv.hi) || iv.hi < iv.lo) bad << "gates[" << i << "].feasible is bad; ";
    }
  }
  for (std::size_t i = 0; i < r.circles.size(); ++i) {
    fin2(r.circles[i].center, "circles.center", i);
    fin(r.circles[i].radius, "circles.radius", i);
  }
  for (std::size_t i = 0; i < r.funnel.pieces.size(); ++i) {
    const PathPiece& p = r.funnel.pieces[i];
    fin2(p.from, "funnel.from", i);
    fin2(p.to, "funnel.to", i);
    fin2(p.center, "funnel.center", i);
    fin(p.radius, "funnel.radius", i);
    fin(p.sweep_rad, "funnel.sweep", i);
  }
  fin(r.funnel.length_m, "funnel.length_m", 0);
  for (std::size_t i = 0; i < r.path.points.size(); ++i) fin2(r.path.points[i], "path.points", i);
  for (std::size_t i = 0; i < r.path.times_s.size(); ++i) {
    fin(r.path.times_s[i], "path.times_s", i);
    if (i > 0 && r.path.times_s[i] < r.path.times_s[i - 1]) bad << "path.times_s decreases at " << i << "; ";
  }
  fin(r.path.length_m, "path.length_m", 0);
  fin(r.path.duration_s, "path.duration_s", 0);
  if (r.local_free_circle) {
    fin2(r.local_free_circle->center, "local_free_circle.center", 0);
    fin(r.local_free_circle->radius, "local_free_circle.radius", 0);
  }
  fin(r.timing.triangulation_us, "timing.triangulation_us", 0);
  fin(r.timing.search_us, "timing.search_us", 0);
  fin(r.timing.funnel_us, "timing.funnel_us", 0);
  fin(r.timing.total_us, "timing.total_us", 0);
  if (r.status == PlanStatus::ok) {
    if (r.path.points.size() < 2) bad << "ok with fewer than two path points; ";
    if (r.path.points.size() != r.path.times_s.size()) bad << "path points and times differ in number; ";
    if (r.gates.size() + 1 != r.channel.size()) bad << "gates and channel faces do not match; ";
    if (const long k = first_gate_missed(r); k >= 0) bad << "the path misses gate " << k << " of the channel; ";
  }
  return bad.str();
}

}  // namespace dynchan::testkit::hostile
