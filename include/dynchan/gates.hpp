// SPDX-License-Identifier: MIT
// Gates: the time windows in which two linearly moving pedestrians are far enough apart.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "dynchan/geometry.hpp"

namespace dynchan {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A closed time interval [lo, hi] in seconds from now; hi may be +infinity.
struct Interval {
  double lo = 0.0;
  double hi = kInfinity;
  constexpr bool operator==(const Interval&) const = default;
};

/// A union of disjoint closed intervals within [0, +inf), sorted by time.
struct FeasibleSet {
  std::vector<Interval> intervals;  ///< Sorted, disjoint.

  /// True when t lies in one of the intervals.
  [[nodiscard]] bool contains(double t) const;
  /// True when there is no feasible time at all.
  [[nodiscard]] bool empty() const { return intervals.empty(); }
  /// The whole future [0, +inf).
  static FeasibleSet always();
};

/// Exact feasible set {tau >= 0 : |dp + dv * tau| >= d_min} for two points with relative position dp
/// and relative velocity dv, solved in closed form from the quadratic |dp + dv tau|^2 = d_min^2.
/// d_min <= 0 gives the whole future.
FeasibleSet gate_feasible_set(Vec2 dp, Vec2 dv, double d_min);

/// Human-readable form, e.g. "[0, 1.5] u [3.2, inf)".
std::string to_string(const FeasibleSet& set);

}  // namespace dynchan
