// SPDX-License-Identifier: MIT
// Sample statistics of the results (internal, not installed): the trial summaries (sim) and the
// bench's cells use these, so that a mean, a standard deviation or a percentile means one thing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace dynchan::stats {

/// Running mean and population standard deviation (divided by n, not n - 1) of a sample.
struct Moments {
  double sum = 0.0, sum_sq = 0.0;
  std::size_t n = 0;
  void add(double x) {
    sum += x;
    sum_sq += x * x;
    ++n;
  }
  /// 0 for an empty sample.
  [[nodiscard]] double mean() const { return n > 0 ? sum / static_cast<double>(n) : 0.0; }
  /// 0 for an empty sample; never NaN from rounding (a tiny negative variance is taken as 0).
  [[nodiscard]] double std() const {
    if (n == 0) return 0.0;
    const double m = mean();
    return std::sqrt(std::max(0.0, sum_sq / static_cast<double>(n) - m * m));
  }
};

/// The position of the q-quantile among n > 0 sorted values: floor(q · n), the last for q · n >= n
/// (so q = 0.5 is the upper median of an even count, q = 0.99 of 100 values the 100th).
inline std::size_t quantile_index(std::size_t n, double q) {
  return std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n)));
}

/// The q-quantile of a sample (quantile_index of the sorted values); 0 for an empty one. Reorders `v`.
inline double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = quantile_index(v.size(), q);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Mean, population standard deviation, median (quantile 0.5) and maximum; all 0 for an empty sample.
struct Summary {
  double mean = 0.0, std = 0.0, p50 = 0.0, max = 0.0;
};

inline Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  Moments m;
  for (double x : v) m.add(x);
  s.mean = m.mean();
  s.std = m.std();
  s.max = *std::max_element(v.begin(), v.end());
  s.p50 = quantile(v, 0.5);
  return s;
}

}  // namespace dynchan::stats
