#pragma once
/// @file colormap.hpp
/// The colour scales of the radio views (deterministic tables; no dependency).
#include <array>
#include <cstdint>

namespace radiomap::render {

using Rgb = std::array<std::uint8_t, 3>;

/// Viridis (matplotlib's anchors at t = k/8, linearly interpolated, sampled at 256 levels); t is clamped to [0, 1].
/// A value v on a scale [lo, hi] is drawn as viridis((v - lo) / (hi - lo)).
Rgb viridis(double t);
/// The value in [lo, hi] whose viridis level is nearest to rgb (the inverse colour map, 1/255 of the range).
double viridis_inverse(const Rgb& rgb, double lo, double hi);
/// Ten distinct categorical colours (Tableau 10); the index wraps.
Rgb category(int k);

/// Fixed colours of the map views.
struct MapColours {
  static constexpr Rgb kUnknown = {250, 250, 250};  ///< outside the mapped space
  static constexpr Rgb kFree = {214, 214, 214};     ///< free, not interpolated (no fingerprint reaches it)
  static constexpr Rgb kOccupied = {60, 60, 60};    ///< walls
  static constexpr Rgb kCovered = {0, 158, 115};    ///< coverage mask: at or above the threshold (Okabe-Ito)
  static constexpr Rgb kNotCovered = {213, 94, 0};  ///< coverage mask: below (Okabe-Ito vermillion)
  static constexpr Rgb kGap = {230, 60, 60};        ///< coverage gap
};

}  // namespace radiomap::render
