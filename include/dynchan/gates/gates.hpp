// SPDX-License-Identifier: MIT
// Gates: the time windows in which two linearly moving pedestrians are far enough apart.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <stdexcept>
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

/// At most two intervals, stored in place: the feasible set of a gate between two linearly moving
/// points has no more (the narrow spell is one interval of an upward parabola), and the search
/// makes one per gate it looks at, so it must not allocate.
class IntervalList {
 public:
  IntervalList() = default;
  IntervalList(std::initializer_list<Interval> list) {
    for (const Interval& i : list) push_back(i);
  }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] const Interval& operator[](std::size_t i) const { return data_[i]; }
  [[nodiscard]] const Interval* begin() const { return data_.data(); }
  [[nodiscard]] const Interval* end() const { return data_.data() + size_; }
  /// Appends; throws std::length_error beyond two.
  void push_back(const Interval& i) {
    if (size_ == data_.size()) throw std::length_error("IntervalList holds at most two intervals");
    data_[size_++] = i;
  }
  bool operator==(const IntervalList& o) const {
    return size_ == o.size_ && std::equal(begin(), end(), o.begin());
  }

 private:
  std::array<Interval, 2> data_{};
  std::size_t size_ = 0;
};

/// A union of disjoint closed intervals within [0, +inf), sorted by time.
struct FeasibleSet {
  IntervalList intervals;  ///< Sorted, disjoint; at most two.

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
