// SPDX-License-Identifier: MIT
// The sample statistics of the results against their definitions, computed directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dynchan/stats.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::stats {
namespace {

std::string show(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += std::to_string(x) + " ";
  return s;
}

TEST(Stats, AnEmptySampleHasZeroMeanSpreadAndQuantiles) {
  const Moments m;
  EXPECT_EQ(m.mean(), 0.0);
  EXPECT_EQ(m.std(), 0.0);
  std::vector<double> none;
  EXPECT_EQ(quantile(none, 0.99), 0.0);
  const Summary s = summarize({});
  EXPECT_EQ(s.mean, 0.0);
  EXPECT_EQ(s.std, 0.0);
  EXPECT_EQ(s.p50, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

TEST(Stats, AConstantSampleHasAlmostNoSpreadAndNeverANaN) {
  // sum_sq / n - mean^2 of equal values rounds to a tiny number of either sign: the spread is that
  // rounding's square root or 0, never the NaN of a negative variance.
  std::mt19937_64 rng(testkit::test_seed(2));
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  for (int c = 0; c < testkit::test_count(500); ++c) {
    const double x = value(rng);
    Moments m;
    for (int i = 0; i < 1 + c; ++i) m.add(x);
    ASSERT_NEAR(m.mean(), x, 1e-12 * std::abs(x)) << x << " x " << 1 + c;
    ASSERT_TRUE(std::isfinite(m.std())) << x << " x " << 1 + c;
    ASSERT_GE(m.std(), 0.0) << x << " x " << 1 + c;
    ASSERT_LE(m.std(), 1e-6 * std::abs(x)) << x << " x " << 1 + c;
  }
}

TEST(Stats, QuantilesAreTheSortedValueAtTheRoundedDownRank) {
  EXPECT_EQ(quantile_index(1, 0.99), 0u);
  EXPECT_EQ(quantile_index(4, 0.5), 2u) << "the upper median of an even count";
  EXPECT_EQ(quantile_index(5, 0.5), 2u);
  EXPECT_EQ(quantile_index(100, 0.99), 99u);
  EXPECT_EQ(quantile_index(200, 0.99), 198u);
  EXPECT_EQ(quantile_index(10, 1.0), 9u) << "never past the last value";
}

TEST(Stats, MomentsQuantilesAndSummariesAgreeWithTheirDefinitionsOnRandomSamples) {
  std::mt19937_64 rng(testkit::test_seed(1));
  std::uniform_int_distribution<int> size(1, 300);
  std::lognormal_distribution<double> value(3.0, 1.0);
  for (int c = 0; c < testkit::test_count(200); ++c) {
    std::vector<double> v(static_cast<std::size_t>(size(rng)));
    for (double& x : v) x = value(rng);
    double sum = 0.0;
    for (double x : v) sum += x;
    const double n = static_cast<double>(v.size());
    const double mean = sum / n;
    double ss = 0.0;
    for (double x : v) ss += (x - mean) * (x - mean);
    const double std = std::sqrt(ss / n);  // two-pass, against the running one-pass
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());

    Moments m;
    for (double x : v) m.add(x);
    ASSERT_EQ(m.n, v.size());
    ASSERT_NEAR(m.mean(), mean, 1e-12 * mean) << show(v);
    ASSERT_NEAR(m.std(), std, 1e-9 * mean) << show(v);
    for (double q : {0.0, 0.5, 0.9, 0.99, 1.0}) {
      std::vector<double> w = v;
      const auto k = static_cast<std::size_t>(std::min(n - 1.0, std::floor(q * n)));
      ASSERT_EQ(quantile(w, q), sorted[k]) << "q = " << q << ": " << show(v);
    }
    const Summary s = summarize(v);
    ASSERT_EQ(s.mean, m.mean());
    ASSERT_EQ(s.std, m.std());
    ASSERT_EQ(s.p50, sorted[v.size() / 2]) << show(v);
    ASSERT_EQ(s.max, sorted.back());
  }
}

}  // namespace
}  // namespace dynchan::stats
