#pragma once
// Internal helpers of src/reloc (not installed): deterministic fast math used by the range-image projection.
#include <cmath>

#include "radiomap/angles.hpp"

namespace radiomap::reloc::detail {

/// atan(x) for |x| <= 1, Abramowitz & Stegun 4.4.49-style minimax polynomial, |error| < 1e-7 rad.
inline float atan_unit(float x) {
  const float x2 = x * x;
  return x * (0.99997726f +
              x2 * (-0.33262347f + x2 * (0.19354346f + x2 * (-0.11643287f + x2 * (0.05265332f + x2 * -0.01172120f)))));
}

/// atan2(y, x) in (-pi, pi], |error| < 1e-6 rad; returns 0 for (0, 0).
inline float fast_atan2(float y, float x) {
  constexpr float kPi = static_cast<float>(radiomap::kPi);
  constexpr float kHalfPi = static_cast<float>(radiomap::kPi / 2);
  const float ax = std::fabs(x), ay = std::fabs(y);
  if (ax == 0.0f && ay == 0.0f) return 0.0f;
  float a;
  if (ax >= ay) {
    a = atan_unit(ay / ax);
  } else {
    a = kHalfPi - atan_unit(ax / ay);
  }
  if (x < 0.0f) a = kPi - a;
  return y < 0.0f ? -a : a;
}

}  // namespace radiomap::reloc::detail
