// SPDX-License-Identifier: MIT
// Counter-based random numbers for the synthetic actor: every draw is a pure hash of
// (seed, stream, indices), so any frame can be generated on demand, in any order, by any
// thread, without state. splitmix64's finaliser does the mixing.
#pragma once

#include <cmath>
#include <cstdint>

namespace kiip::synth {

/// Independent purposes draw from independent streams, so that turning one knob (noise,
/// dropout, ...) never changes the numbers another knob sees.
enum class Stream : std::uint64_t {
  Motion = 1,     ///< amplitudes, frequencies and phases of the motion (set-up only)
  Noise = 2,      ///< per-coordinate Gaussian noise
  Dropout = 3,    ///< per-marker-per-frame dropout
  LeadIn = 4,     ///< which marker is hidden in each lead-in frame
  Occlusion = 5,  ///< where the occlusion bursts go (set-up only)
  Wobble = 6,     ///< soft-tissue wobble spline knots
  Path = 7,       ///< the performance's travel path (set-up only)
  LabelErrors = 8,  ///< where label errors go and what they do (synth/label_errors.hpp, set-up only)
  Realism = 9,    ///< cluster shapes, segment asymmetry and artefact maps (synth/realism.hpp, set-up only)
};

/// splitmix64's output function (Steele, Lea, Flood 2014): a bijection on 64-bit words
/// whose output bits each depend on every input bit.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// A stateless generator: a seed, and hashes of (stream, a, b, c) under it.
/// Class invariant: none beyond the seed; copies are interchangeable.
class CounterRng {
 public:
  constexpr explicit CounterRng(std::uint64_t seed = 1) noexcept : key_(splitmix64(seed)) {}

  /// A 64-bit word that depends on every argument; equal arguments give equal words.
  [[nodiscard]] constexpr std::uint64_t bits(Stream stream, std::uint64_t a = 0,
                                             std::uint64_t b = 0,
                                             std::uint64_t c = 0) const noexcept {
    std::uint64_t h = splitmix64(key_ ^ static_cast<std::uint64_t>(stream));
    h = splitmix64(h ^ a);
    h = splitmix64(h ^ (b + 0x632BE59BD9B4E019ULL));
    return splitmix64(h ^ (c + 0x8CB92BA72F3D8DD7ULL));
  }

  /// Uniform in [0, 1), 53 bits.
  [[nodiscard]] constexpr double uniform(Stream stream, std::uint64_t a = 0, std::uint64_t b = 0,
                                         std::uint64_t c = 0) const noexcept {
    return toUnit(bits(stream, a, b, c));
  }

  /// Uniform in [lo, hi).
  [[nodiscard]] constexpr double uniform(double lo, double hi, Stream stream, std::uint64_t a = 0,
                                         std::uint64_t b = 0, std::uint64_t c = 0) const noexcept {
    return lo + (hi - lo) * uniform(stream, a, b, c);
  }

  /// Two independent standard normal deviates for (stream, a, b, c).
  void gaussianPair(Stream stream, std::uint64_t a, std::uint64_t b, std::uint64_t c,
                    double& z0, double& z1) const noexcept {
    gaussianPairOf(bits(stream, a, b, c), z0, z1);
  }

  /// The index-th word of the sequence keyed by `key` (splitmix64 in counter mode): one
  /// mix per draw, for the frame path, where `key` is a bits() result hoisted out of a loop.
  static constexpr std::uint64_t at(std::uint64_t key, std::uint64_t index) noexcept {
    return splitmix64(key + index * 0x9E3779B97F4A7C15ULL);
  }

  /// Two independent standard normal deviates determined by a word: Marsaglia's polar
  /// method on its two 32-bit halves, re-mixing the word when the point falls outside the
  /// unit disc (21% of the time). Exact Gaussian tails, no trigonometry.
  static void gaussianPairOf(std::uint64_t h, double& z0, double& z1) noexcept {
    for (int attempt = 0; attempt < 64; ++attempt, h = splitmix64(h)) {
      const double u = static_cast<double>(h >> 32) * 0x1.0p-31 - 1.0 + 0x1.0p-32;
      const double v = static_cast<double>(h & 0xFFFFFFFFULL) * 0x1.0p-31 - 1.0 + 0x1.0p-32;
      const double s = u * u + v * v;
      if (s < 1.0 && s > 0.0) {
        const double f = std::sqrt(-2.0 * std::log(s) / s);
        z0 = u * f;
        z1 = v * f;
        return;
      }
    }
    z0 = z1 = 0.0;  // unreachable in practice: 64 misses in a row have probability 1e-43
  }

  /// Maps a word to [0, 1) with 53 bits of resolution.
  static constexpr double toUnit(std::uint64_t h) noexcept {
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  }

  [[nodiscard]] constexpr std::uint64_t key() const noexcept { return key_; }

 private:
  std::uint64_t key_;
};

}  // namespace kiip::synth
