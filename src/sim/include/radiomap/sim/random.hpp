#pragma once
/// @file random.hpp
/// Deterministic random numbers for the simulator. Every draw goes through std::mt19937_64 (whose sequence the
/// standard fixes) and our own transforms (std::normal_distribution and friends are implementation-defined), so
/// the same seed gives the same survey on every platform. Seeds of independent streams (one per run, frame,
/// scan, access point) are derived from the survey seed by a fixed mixing function, never by sharing one engine
/// across threads. Not thread-safe: use one Rng per thread / per stream.
#include <cmath>
#include <cstdint>
#include <random>

#include "radiomap/angles.hpp"

namespace radiomap::sim {

/// SplitMix64 finaliser: a fixed bijection of 64-bit words with good avalanche (used to derive seeds).
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Seed of the stream named by (seed, a, b, c): e.g. derive_seed(seed, kStreamLidar, run, frame).
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
  return mix64(mix64(mix64(mix64(seed) ^ a) ^ b) ^ c);
}

/// Stream identifiers for derive_seed (fixed: changing them changes every output).
enum Stream : std::uint64_t {
  kStreamLidar = 1,
  kStreamWifiScan = 2,
  kStreamShadowing = 3,
  kStreamDrift = 4,
  kStreamGait = 5,
};

/// A seeded random stream with platform-independent uniform and normal draws.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// True with probability p.
  bool bernoulli(double p) { return uniform() < p; }
  /// Standard normal N(0, 1) by the Box-Muller transform (both values of a pair are used, in order).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * kPi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  /// N(mean, sigma^2).
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace radiomap::sim
