#pragma once
// Internal helpers of src/descriptors (not installed): deterministic fast math used by the range-image projection.
// The 4-lane versions (SSE2, every x86-64) evaluate the very same IEEE operations in the same order as the scalar
// ones (no fused multiply-add, no reassociation), so a point gets the same bits whichever path computes it.
#include <cmath>

#include "radiomap/angles.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#define RADIOMAP_FASTMATH_SSE2 1
#endif

namespace radiomap::reloc::detail {

// Coefficients of atan_unit(), highest power last.
inline constexpr float kAtan0 = 0.99997726f, kAtan1 = -0.33262347f, kAtan2 = 0.19354346f, kAtan3 = -0.11643287f,
                       kAtan4 = 0.05265332f, kAtan5 = -0.01172120f;

/// atan(x) for |x| <= 1, Abramowitz & Stegun 4.4.49-style minimax polynomial, |error| < 1e-7 rad.
inline float atan_unit(float x) {
  const float x2 = x * x;
  return x * (kAtan0 + x2 * (kAtan1 + x2 * (kAtan2 + x2 * (kAtan3 + x2 * (kAtan4 + x2 * kAtan5)))));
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

#if defined(RADIOMAP_FASTMATH_SSE2)
/// where(mask, a, b): a in the lanes whose mask is all ones, else b.
inline __m128 select4(__m128 mask, __m128 a, __m128 b) {
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

/// a * b per 32-bit lane (the low 32 bits; SSE2 has no pmulld), for products below 2^31.
inline __m128i mullo_epi32(__m128i a, __m128i b) {
  const __m128i even = _mm_mul_epu32(a, b);
  const __m128i odd = _mm_mul_epu32(_mm_srli_si128(a, 4), _mm_srli_si128(b, 4));
  return _mm_unpacklo_epi32(_mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0)),
                            _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0)));
}

/// fast_atan2() on 4 lanes, bit for bit (for finite inputs; a NaN lane gives an unspecified value).
inline __m128 fast_atan2_4(__m128 y, __m128 x) {
  const __m128 sign = _mm_set1_ps(-0.0f), zero = _mm_setzero_ps();
  const __m128 ax = _mm_andnot_ps(sign, x), ay = _mm_andnot_ps(sign, y);
  // ax >= ay: atan_unit(ay / ax); else: pi/2 - atan_unit(ax / ay). min / max pick the same quotient.
  const __m128 t = _mm_div_ps(_mm_min_ps(ax, ay), _mm_max_ps(ax, ay));
  const __m128 t2 = _mm_mul_ps(t, t);
  __m128 p = _mm_mul_ps(t2, _mm_set1_ps(kAtan5));
  p = _mm_mul_ps(t2, _mm_add_ps(_mm_set1_ps(kAtan4), p));
  p = _mm_mul_ps(t2, _mm_add_ps(_mm_set1_ps(kAtan3), p));
  p = _mm_mul_ps(t2, _mm_add_ps(_mm_set1_ps(kAtan2), p));
  p = _mm_mul_ps(t2, _mm_add_ps(_mm_set1_ps(kAtan1), p));
  __m128 a = _mm_mul_ps(t, _mm_add_ps(_mm_set1_ps(kAtan0), p));
  a = select4(_mm_cmplt_ps(ax, ay), _mm_sub_ps(_mm_set1_ps(static_cast<float>(radiomap::kPi / 2)), a), a);
  a = select4(_mm_cmplt_ps(x, zero), _mm_sub_ps(_mm_set1_ps(static_cast<float>(radiomap::kPi)), a), a);
  a = select4(_mm_cmplt_ps(y, zero), _mm_xor_ps(sign, a), a);
  return _mm_andnot_ps(_mm_and_ps(_mm_cmpeq_ps(ax, zero), _mm_cmpeq_ps(ay, zero)), a);  // (0, 0) -> +0
}
#endif

}  // namespace radiomap::reloc::detail
