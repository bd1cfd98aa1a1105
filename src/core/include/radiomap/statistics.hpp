#pragma once
/// @file statistics.hpp
/// Order statistics shared by evaluation, checks and benchmarks (one definition of "the median" for every
/// figure radiomap reports).
#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace radiomap {

/// The median of a sample by the usual rule: the middle value of the sorted sample, the mean of the two middle
/// values for an even count. Returns `empty_value` for an empty sample (NaN unless the caller says otherwise,
/// e.g. 0 where a report prints "0 ms" for a stage that never ran). NaN values are not filtered.
inline double median(std::vector<double> v, double empty_value = std::numeric_limits<double>::quiet_NaN()) {
  if (v.empty()) return empty_value;
  const std::size_t n = v.size();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.end());
  const double upper = *mid;
  if (n % 2) return upper;
  return 0.5 * (*std::max_element(v.begin(), mid) + upper);
}

}  // namespace radiomap
