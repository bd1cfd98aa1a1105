// radiomap::median against its definition on sorted samples (random sizes, duplicates, both parities) and
// hand-computed values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "radiomap/statistics.hpp"

namespace {

TEST(Median, HandComputedValues) {
  EXPECT_DOUBLE_EQ(radiomap::median({5.0}), 5.0);
  EXPECT_DOUBLE_EQ(radiomap::median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(radiomap::median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_DOUBLE_EQ(radiomap::median({-1.0, 7.0}), 3.0);
  EXPECT_DOUBLE_EQ(radiomap::median({2.0, 2.0, 2.0, 9.0}), 2.0);
}

TEST(Median, EmptySampleGivesTheCallersValue) {
  EXPECT_TRUE(std::isnan(radiomap::median({})));
  EXPECT_EQ(radiomap::median({}, 0.0), 0.0);
  EXPECT_EQ(radiomap::median({1.0, 3.0}, 0.0), 2.0);  // the empty value does not touch a real sample
}

TEST(Median, EqualsTheMiddleOfTheSortedSample) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> size(1, 60), small(-5, 5);
  std::normal_distribution<double> value(0.0, 10.0);
  for (int trial = 0; trial < 500; ++trial) {
    const int n = size(rng);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = trial % 3 == 0 ? small(rng) : value(rng);  // every third sample full of duplicates
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    const std::size_t h = s.size() / 2;
    const double expected = s.size() % 2 ? s[h] : 0.5 * (s[h - 1] + s[h]);
    EXPECT_EQ(radiomap::median(v), expected) << "trial " << trial << ", n " << n;  // bit for bit
  }
}

}  // namespace
