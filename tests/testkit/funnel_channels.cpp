// SPDX-License-Identifier: MIT
#include "testkit/funnel_channels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "testkit/testkit.hpp"

namespace dynchan::testkit {

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

std::string describe(const Channel& ch) {
  std::ostringstream out;
  out.precision(17);
  const auto vec = [&](Vec2 v) { out << '{' << v.x << ", " << v.y << '}'; };
  const auto circles = [&](const std::vector<Circle>& cs) {
    for (std::size_t i = 0; i < cs.size(); ++i) {
      out << "  [" << i << "] ";
      vec(cs[i].center);
      out << " r=" << cs[i].radius << '\n';
    }
  };
  out << "start ";
  vec(ch.start);
  out << "\ngoal ";
  vec(ch.goal);
  out << "\ncircles:\n";
  circles(ch.circles);
  out << "portals (left,right):";
  for (const Portal& p : ch.portals) out << " (" << p.left << ',' << p.right << ')';
  out << "\ncaps:\n";
  circles(ch.caps);
  return out.str();
}

std::string describe(const FunnelPath& path) {
  std::ostringstream out;
  out.precision(17);
  out << "path length " << path.length_m << ", " << path.pieces.size() << " pieces:\n";
  for (const PathPiece& p : path.pieces) {
    out << (p.kind == PathPiece::Kind::segment ? "  segment " : "  arc ") << '{' << p.from.x << ", "
        << p.from.y << "} -> {" << p.to.x << ", " << p.to.y << '}';
    if (p.kind == PathPiece::Kind::arc) {
      out << " circle " << p.circle << " r=" << p.radius << " sweep=" << p.sweep_rad;
    }
    out << '\n';
  }
  return out.str();
}

Channel random_corridor(std::uint64_t seed, const CorridorSpec& spec) {
  for (int attempt = 0;; ++attempt) {
    testkit::Random rng(seed * 1000003ULL + static_cast<std::uint64_t>(attempt));
    const double w = rng.uniform(0.8, 1.1);
    const double h = 0.4;
    const int steps = rng.integer(spec.min_steps, spec.max_steps);
    const double kappa_max = h / (1.3 * w);  // Turning radius >= 1.3 w: walls do not fold.
    const double heading0 = rng.uniform(-kPi, kPi);
    std::vector<Vec2> centre{{rng.uniform(-5, 5), rng.uniform(-5, 5)}};
    std::vector<double> seg_heading;  // Heading of the segment into station i (i >= 1).
    double rel = 0.0;
    double kappa = 0.0;
    for (int i = 1; i <= steps; ++i) {
      // Piecewise-constant bends, so that corridors make S-curves and U-turns.
      if (i == 1 || rng.uniform(0, 1) < 0.25) kappa = rng.uniform(-kappa_max, kappa_max);
      if (std::abs(rel + kappa) > spec.max_turn_rad) kappa = -kappa;
      rel += kappa;
      seg_heading.push_back(heading0 + rel);
      centre.push_back(centre.back() + Vec2{std::cos(heading0 + rel), std::sin(heading0 + rel)} * h);
    }
    const int stations = steps + 1;
    std::vector<Vec2> tangent_dir(static_cast<std::size_t>(stations));
    for (int i = 0; i < stations; ++i) {
      const double a = seg_heading[static_cast<std::size_t>(std::max(0, i - 1))];
      const double b = seg_heading[static_cast<std::size_t>(std::min(steps - 1, i))];
      tangent_dir[static_cast<std::size_t>(i)] = normalized(Vec2{std::cos(a) + std::cos(b), std::sin(a) + std::sin(b)});
    }
    Channel ch;
    const auto radius = [&]() {
      if (rng.uniform(0, 1) < spec.zero_radius_probability) return 0.0;
      if (rng.uniform(0, 1) < spec.oversize_probability) return rng.uniform(0.8, 1.6 * w);
      return rng.uniform(0.3, 0.6);
    };
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      for (int i = 0; i < stations; ++i) {
        const Vec2 n = perp(tangent_dir[static_cast<std::size_t>(i)]);
        Circle c{centre[static_cast<std::size_t>(i)] + n * (sign * w), radius()};
        if (spec.closed && i > 0) {
          const Circle& prev = ch.circles.back();
          c.radius = std::max(c.radius, distance(c.center, prev.center) - prev.radius + 0.05);
        }
        ch.circles.push_back(c);
      }
    }
    const auto left = [&](int i) { return i; };
    const auto right = [&](int i) { return stations + i; };
    int i = 0;
    int j = 0;
    ch.portals.push_back({left(0), right(0)});
    while (i < steps || j < steps) {
      const bool advance_left = j == steps || (i < steps && (i < j || (i == j && rng.uniform(0, 1) < 0.5)));
      (advance_left ? i : j) += 1;
      ch.portals.push_back({left(i), right(j)});
    }
    const Vec2 t0 = tangent_dir.front();
    const Vec2 tn = tangent_dir.back();
    const double r0 = std::max(ch.circles[static_cast<std::size_t>(left(0))].radius,
                               ch.circles[static_cast<std::size_t>(right(0))].radius);
    const double rn = std::max(ch.circles[static_cast<std::size_t>(left(steps))].radius,
                               ch.circles[static_cast<std::size_t>(right(steps))].radius);
    const double u0 = std::max(0.0, std::min(0.3 * w, w - r0 - 0.05));
    const double un = std::max(0.0, std::min(0.3 * w, w - rn - 0.05));
    ch.start = centre.front() - t0 * (0.05 * w) + perp(t0) * rng.uniform(-u0, u0);
    ch.goal = centre.back() + tn * (0.05 * w) + perp(tn) * rng.uniform(-un, un);
    if (spec.closed) {
      constexpr int kCap = 6;
      const double r_cap = 0.65 * 2.0 * w * std::sin(kPi / (2 * kCap));
      for (int k = 1; k < kCap; ++k) {
        const double phi = k * kPi / kCap;
        ch.caps.push_back({centre.front() + (perp(t0) * std::cos(phi) - t0 * std::sin(phi)) * w, r_cap});
        ch.caps.push_back({centre.back() + (perp(tn) * std::cos(phi) + tn * std::sin(phi)) * w, r_cap});
      }
    }
    make_circles_consistent(ch.start, ch.goal, ch.circles, ch.portals);

    // Reject corridors that fold onto themselves: no left circle may touch a right circle, caps
    // may only touch the walls near their own end, walls must stay solid, and start and goal
    // must be clear of the caps.
    bool ok = true;
    for (int a = 0; a < stations && ok; ++a) {
      for (int b = 0; b < stations && ok; ++b) {
        const Circle& l = ch.circles[static_cast<std::size_t>(left(a))];
        const Circle& r = ch.circles[static_cast<std::size_t>(right(b))];
        ok = distance(l.center, r.center) > l.radius + r.radius + 0.05;
      }
    }
    // No circle reaches into a triangle of the strip far from its own station (a fold: the
    // funnel, rightly, knows only the circles of the portals it crosses).
    const auto station = [&](int c) { return c < stations ? c : c - stations; };
    for (std::size_t k = 0; k + 1 < ch.portals.size() && ok; ++k) {
      const int a = ch.portals[k].left;
      const int b = ch.portals[k].right;
      const int c = ch.portals[k + 1].left != a ? ch.portals[k + 1].left : ch.portals[k + 1].right;
      const Vec2 pa = ch.circles[static_cast<std::size_t>(a)].center;
      const Vec2 pb = ch.circles[static_cast<std::size_t>(b)].center;
      const Vec2 pc = ch.circles[static_cast<std::size_t>(c)].center;
      const double orient = cross(pb - pa, pc - pa);
      for (int m = 0; m < 2 * stations && ok; ++m) {
        const int gap = std::min({std::abs(station(m) - station(a)), std::abs(station(m) - station(b)),
                                  std::abs(station(m) - station(c))});
        if (gap < 6) continue;
        const Circle& circle = ch.circles[static_cast<std::size_t>(m)];
        const Vec2 q = circle.center;
        const bool inside = cross(pb - pa, q - pa) * orient >= 0 && cross(pc - pb, q - pb) * orient >= 0 &&
                            cross(pa - pc, q - pc) * orient >= 0;
        const double d = std::min({distance_to_segment(q, pa, pb), distance_to_segment(q, pb, pc),
                                   distance_to_segment(q, pc, pa)});
        ok = !inside && d > circle.radius;
      }
    }
    if (spec.closed) {
      for (int side = 0; side < 2 && ok; ++side) {
        for (int a = 1; a < stations && ok; ++a) {
          const Circle& p = ch.circles[static_cast<std::size_t>(side * stations + a - 1)];
          const Circle& q = ch.circles[static_cast<std::size_t>(side * stations + a)];
          ok = distance(p.center, q.center) < p.radius + q.radius - 0.02;
        }
      }
      for (std::size_t k = 0; k < ch.caps.size() && ok; ++k) {
        const Circle& cap = ch.caps[k];
        const bool at_start = k % 2 == 0;
        ok = distance(cap.center, ch.start) > cap.radius + 0.05 && distance(cap.center, ch.goal) > cap.radius + 0.05;
        for (int a = 0; a < stations && ok; ++a) {
          const int station_gap = at_start ? a : steps - a;
          if (station_gap <= 1) continue;
          for (int side = 0; side < 2 && ok; ++side) {
            const Circle& c = ch.circles[static_cast<std::size_t>(side * stations + a)];
            ok = distance(cap.center, c.center) > cap.radius + c.radius + 0.05;
          }
        }
        for (std::size_t m = 0; m < ch.caps.size() && ok; ++m) {
          if (m % 2 != k % 2) ok = distance(cap.center, ch.caps[m].center) > 2 * cap.radius + 0.05;
        }
      }
    }
    if (ok) return ch;
    if (attempt > 200) throw std::runtime_error("random_corridor: no valid corridor for seed " + std::to_string(seed));
  }
}

std::optional<double> first_crossing(const FunnelPath& path, Vec2 a, Vec2 b) {
  constexpr double kEps = 1e-12;
  double before = 0.0;
  const Vec2 d = b - a;
  for (const PathPiece& p : path.pieces) {
    const double len = p.length();
    std::optional<double> best;
    if (p.kind == PathPiece::Kind::segment) {
      const Vec2 e = p.to - p.from;
      const double denom = cross(e, d);
      if (std::abs(denom) > kEps * std::max(1.0, norm(e) * norm(d))) {
        const double t = cross(a - p.from, d) / denom;
        const double u = cross(a - p.from, e) / denom;
        if (t >= -1e-9 && t <= 1 + 1e-9 && u >= -1e-9 && u <= 1 + 1e-9) best = std::clamp(t, 0.0, 1.0) * len;
      }
    } else {
      const Vec2 f = a - p.center;
      const double qa = dot(d, d);
      const double qb = 2 * dot(f, d);
      const double qc = dot(f, f) - p.radius * p.radius;
      const double disc = qb * qb - 4 * qa * qc;
      if (qa > 0 && disc >= -1e-9 * std::max(1.0, qb * qb)) {
        const double root = std::sqrt(std::max(0.0, disc));
        for (double u : {(-qb - root) / (2 * qa), (-qb + root) / (2 * qa)}) {
          if (u < -1e-9 || u > 1 + 1e-9) continue;
          const Vec2 x = a + d * u - p.center;
          const Vec2 r0 = p.from - p.center;
          const double sign = p.sweep_rad > 0 ? 1.0 : -1.0;
          double phi = std::atan2(sign * cross(r0, x), dot(r0, x));
          if (phi < -1e-9) phi += 2 * kPi;
          phi = std::max(phi, 0.0);
          if (phi <= std::abs(p.sweep_rad) + 1e-9) {
            const double s = std::min(phi * p.radius, len);
            if (!best || s < *best) best = s;
          }
        }
      }
    }
    if (best) return before + *best;
    before += len;
  }
  return std::nullopt;
}

std::string check_path_properties(const Channel& ch, const FunnelPath& path) {
  std::ostringstream err;
  err.precision(17);
  if (path.pieces.empty()) return "no pieces";
  if (!(path.pieces.front().from == ch.start)) return "does not start at start";
  if (!(path.pieces.back().to == ch.goal)) return "does not end at goal";
  double sum = 0.0;
  for (std::size_t k = 0; k < path.pieces.size(); ++k) {
    const PathPiece& p = path.pieces[k];
    if (!is_finite(p.from) || !is_finite(p.to) || !std::isfinite(p.length())) {
      err << "piece " << k << " is not finite";
      return err.str();
    }
    if (k > 0 && distance(path.pieces[k - 1].to, p.from) > 1e-12) {
      err << "piece " << k << " does not start where piece " << k - 1 << " ends";
      return err.str();
    }
    if (p.kind == PathPiece::Kind::arc) {
      if (p.circle < 0 || p.circle >= static_cast<int>(ch.circles.size())) return "arc around an unknown circle";
      const Circle& c = ch.circles[static_cast<std::size_t>(p.circle)];
      if (!(c.center == p.center) || c.radius != p.radius) return "arc does not match its circle";
      if (std::abs(distance(p.from, p.center) - p.radius) > 1e-9 ||
          std::abs(distance(p.to, p.center) - p.radius) > 1e-9) {
        err << "arc " << k << " ends are not on its circle";
        return err.str();
      }
      if (distance(p.point_at(p.length()), p.to) > 1e-9) {
        err << "arc " << k << " sweep does not reach its end point";
        return err.str();
      }
      if (!(std::abs(p.sweep_rad) < 2 * kPi)) return "arc sweep out of range";
    }
    sum += p.length();
  }
  if (!std::isfinite(path.length_m) || std::abs(sum - path.length_m) > 1e-9 * std::max(1.0, sum)) {
    return "length_m is not the sum of the pieces";
  }
  if (path.length_m < distance(ch.start, ch.goal) - 1e-9) return "shorter than the straight line";
  const std::vector<Vec2> samples = sample_path(path, 0.01);
  for (std::size_t k = 1; k < samples.size(); ++k) {
    if (distance(samples[k - 1], samples[k]) > 0.01 + 1e-9) return "samples further apart than the step";
  }
  for (const Vec2& s : samples) {
    if (!is_finite(s)) return "sample is not finite";
    for (std::size_t c = 0; c < ch.circles.size(); ++c) {
      const Circle& circle = ch.circles[c];
      if (distance(s, circle.center) < circle.radius - 1e-9) {
        err << "sample {" << s.x << ", " << s.y << "} enters circle " << c << " by "
            << circle.radius - distance(s, circle.center);
        return err.str();
      }
    }
  }
  double last = -1.0;
  for (std::size_t k = 0; k < ch.portals.size(); ++k) {
    const Circle& l = ch.circles[static_cast<std::size_t>(ch.portals[k].left)];
    const Circle& r = ch.circles[static_cast<std::size_t>(ch.portals[k].right)];
    const std::optional<double> s = first_crossing(path, l.center, r.center);
    if (!s) {
      err << "path does not cross portal " << k;
      return err.str();
    }
    if (*s < last - 1e-9) {
      err << "portal " << k << " is crossed before portal " << k - 1;
      return err.str();
    }
    last = *s;
    // Where along the path it crossed, find the point and check it lies between the circles.
    double before = 0.0;
    Vec2 x = path.pieces.back().to;
    for (const PathPiece& p : path.pieces) {
      if (*s <= before + p.length()) {
        x = p.point_at(*s - before);
        break;
      }
      before += p.length();
    }
    if (distance(x, l.center) < l.radius - 1e-7 || distance(x, r.center) < r.radius - 1e-7) {
      err << "portal " << k << " is crossed inside one of its circles";
      return err.str();
    }
  }
  return {};
}

std::string check_sampled_like_the_planner(const Channel& ch, const FunnelPath& path) {
  const std::vector<Vec2> pts = sample_path(path, 0.25);
  const auto crossing = [&](Vec2 a, Vec2 b) {
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const Vec2 p = pts[i - 1];
      const Vec2 q = pts[i];
      const double d1 = cross(b - a, p - a);
      const double d2 = cross(b - a, q - a);
      const double d3 = cross(q - p, a - p);
      const double d4 = cross(q - p, b - p);
      if (((d1 <= 0 && d2 >= 0) || (d1 >= 0 && d2 <= 0)) && ((d3 <= 0 && d4 >= 0) || (d3 >= 0 && d4 <= 0)) &&
          !(d1 == 0 && d2 == 0)) {
        return static_cast<double>(i - 1) + (d1 != d2 ? d1 / (d1 - d2) : 0.0);
      }
    }
    return -1.0;
  };
  double last = -1.0;
  for (std::size_t k = 0; k < ch.portals.size(); ++k) {
    const double at = crossing(ch.circles[static_cast<std::size_t>(ch.portals[k].left)].center,
                               ch.circles[static_cast<std::size_t>(ch.portals[k].right)].center);
    if (at < 0.0) return "portal " + std::to_string(k) + " is not crossed";
    if (at < last - 1e-9) return "portal " + std::to_string(k) + " is crossed out of order";
    last = at;
  }
  for (std::size_t c = 0; c < ch.circles.size(); ++c) {
    for (const Vec2& p : pts) {
      if (distance(p, ch.circles[c].center) < ch.circles[c].radius - 1e-6) {
        return "a sample enters circle " + std::to_string(c);
      }
    }
  }
  return {};
}

void expect_planner_properties(const Channel& ch, const FunnelPath& path) {
  EXPECT_EQ(check_sampled_like_the_planner(ch, path), "") << describe(ch) << describe(path);
  EXPECT_EQ(check_path_properties(ch, path), "") << describe(ch) << describe(path);
}

std::vector<Circle> expect_consistent_planner_properties(Vec2 start, Vec2 goal, std::vector<Circle> circles,
                                                         const std::vector<Portal>& portals) {
  make_circles_consistent(start, goal, circles, portals);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
  return circles;
}

}  // namespace dynchan::testkit
