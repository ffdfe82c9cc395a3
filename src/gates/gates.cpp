// SPDX-License-Identifier: MIT
#include "dynchan/gates/gates.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dynchan/tolerances.hpp"

namespace dynchan {

bool FeasibleSet::contains(double t) const {
  return std::any_of(intervals.begin(), intervals.end(),
                     [t](const Interval& i) { return t >= i.lo && t <= i.hi; });
}

FeasibleSet FeasibleSet::always() { return FeasibleSet{{Interval{0.0, kInfinity}}}; }

FeasibleSet gate_feasible_set(Vec2 dp, Vec2 dv, double d_min) {
  // |dp + dv t|^2 - d^2 = a t^2 + 2 b t + c, an upward parabola (or a constant when dv = 0).
  const double a = norm_sq(dv);
  const double b = dot(dp, dv);
  const double c = norm_sq(dp) - d_min * d_min;
  if (d_min <= 0.0) return FeasibleSet::always();
  if (a <= tol::speed_sq) {
    // Equal velocities: the width never changes (|b| <= |dp||dv| is negligible too).
    return c >= 0.0 ? FeasibleSet::always() : FeasibleSet{};
  }
  const double disc = b * b - a * c;  // quarter discriminant
  if (disc <= 0.0) return FeasibleSet::always();  // never narrower than d_min (touching at most)
  // Stable roots: q = -(b + sign(b) sqrt(disc)); roots q / a and c / q.
  const double sq = std::sqrt(disc);
  const double q = -(b + std::copysign(sq, b));
  double t1 = q / a;
  double t2 = (q != 0.0) ? c / q : -t1;
  if (t1 > t2) std::swap(t1, t2);
  if (t2 <= 0.0) return FeasibleSet::always();  // the narrow spell is over (or ends now)
  if (t1 < 0.0) return FeasibleSet{{Interval{t2, kInfinity}}};  // narrow now, opening at t2
  return FeasibleSet{{Interval{0.0, t1}, Interval{t2, kInfinity}}};  // closing at t1, reopening at t2
}

std::string to_string(const FeasibleSet& set) {
  if (set.empty()) return "{}";
  std::ostringstream out;
  for (std::size_t i = 0; i < set.intervals.size(); ++i) {
    if (i > 0) out << " u ";
    out << '[' << set.intervals[i].lo << ", ";
    if (std::isinf(set.intervals[i].hi)) {
      out << "inf)";
    } else {
      out << set.intervals[i].hi << ']';
    }
  }
  return out.str();
}

}  // namespace dynchan
