// SPDX-License-Identifier: MIT
// Decoding one C3D 3D-data frame: points as scaled int16 or float, the residual word that
// marks a point invalid, the all-zero convention for missing points, and the interleaved
// analog samples that follow each frame's points (skipped, never decoded).
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "kiip/core/types.hpp"
#include "kiip/io/detail/c3d_bytes.hpp"

namespace kiip::io::detail {

/// Everything needed to decode a frame; fixed once the header and parameters are read.
struct C3dFrameFormat {
  C3dProcessor processor = C3dProcessor::Intel;
  bool is_float = true;
  double scale = 1.0;             ///< multiplies int16 coordinates (POINT:SCALE, positive)
  std::size_t points = 0;
  std::size_t analog_words = 0;   ///< analog samples per frame, all channels, to skip
  bool keep_zero_points = false;

  [[nodiscard]] std::size_t wordBytes() const noexcept { return is_float ? 4 : 2; }
  [[nodiscard]] std::size_t frameBytes() const noexcept {
    return (points * 4 + analog_words) * wordBytes();
  }
};

/// Decodes point `i` of the frame starting at `frame` into xyz[0..2] (file units);
/// returns whether it is valid. Invalid points get NaN. Frame path: noexcept, no
/// allocation; the caller guarantees `frame` holds fmt.frameBytes() bytes.
inline bool decodeC3dPoint(const C3dFrameFormat& fmt, const std::uint8_t* frame, std::size_t i,
                           double* xyz) noexcept {
  bool valid = false;
  if (fmt.is_float) {
    const std::uint8_t* p = frame + i * 16;
    for (int a = 0; a < 3; ++a) xyz[a] = loadReal(p + 4 * a, fmt.processor);
    // The float holds the value of the 16-bit residual word, whose sign bit marks an
    // invalid point: -1.0, or 65535.0 from writers that store the word unsigned (every
    // float residual >= 32768 in the reference files sits on a (0, 0, 0) point).
    const double residual = loadReal(p + 12, fmt.processor);
    valid = residual >= 0.0 && residual < 32768.0;  // false for NaN too
  } else {
    const std::uint8_t* p = frame + i * 8;
    for (int a = 0; a < 3; ++a) xyz[a] = static_cast<double>(loadI16(p + 2 * a, fmt.processor)) * fmt.scale;
    valid = loadI16(p + 6, fmt.processor) >= 0;
  }
  if (valid && !(std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]))) valid = false;
  if (valid && !fmt.keep_zero_points && xyz[0] == 0.0 && xyz[1] == 0.0 && xyz[2] == 0.0) valid = false;
  if (!valid) xyz[0] = xyz[1] = xyz[2] = std::numeric_limits<double>::quiet_NaN();
  return valid;
}

namespace c3d_frame_impl {

/// Whether a decoded point is valid by the rules of decodeC3dPoint, given its residual test.
inline bool acceptPoint(bool residual_ok, double x, double y, double z, bool keep_zero) noexcept {
  // x - x is 0 for finite x and NaN for an infinity or NaN: one test for all three axes.
  const bool finite = (x - x) + (y - y) + (z - z) == 0.0;
  const bool zero = x == 0.0 && y == 0.0 && z == 0.0;
  return residual_ok && finite && (keep_zero || !zero);
}

/// The four IEEE singles of a float point, from little-endian (Intel) or big-endian
/// (MIPS) bytes.
template <bool BigEndian>
inline void loadFloats4(const std::uint8_t* p, float (&v)[4]) noexcept {
  std::uint32_t bits[4];
  std::memcpy(bits, p, 16);
  for (std::uint32_t& b : bits) {
    if constexpr (BigEndian != (std::endian::native == std::endian::big)) {
      b = ((b & 0xFFu) << 24) | ((b & 0xFF00u) << 8) | ((b >> 8) & 0xFF00u) | (b >> 24);
    }
  }
  std::memcpy(v, bits, 16);
}

template <bool BigEndian>
inline std::size_t decodeIeeeFloatFrame(const std::uint8_t* frame, std::size_t points,
                                        bool keep_zero, double* xyz) noexcept {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t valid_count = 0;
  for (std::size_t i = 0; i < points; ++i, frame += 16, xyz += 3) {
    float v[4];
    loadFloats4<BigEndian>(frame, v);
    const double x = v[0], y = v[1], z = v[2], residual = v[3];
    const bool valid = acceptPoint(residual >= 0.0 && residual < 32768.0, x, y, z, keep_zero);
    xyz[0] = valid ? x : nan;
    xyz[1] = valid ? y : nan;
    xyz[2] = valid ? z : nan;
    valid_count += valid ? 1 : 0;
  }
  return valid_count;
}

template <C3dProcessor P>
inline std::size_t decodeIntFrame(const std::uint8_t* frame, std::size_t points, double scale,
                                  bool keep_zero, double* xyz) noexcept {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t valid_count = 0;
  for (std::size_t i = 0; i < points; ++i, frame += 8, xyz += 3) {
    const double x = static_cast<double>(loadI16(frame, P)) * scale;
    const double y = static_cast<double>(loadI16(frame + 2, P)) * scale;
    const double z = static_cast<double>(loadI16(frame + 4, P)) * scale;
    const bool valid = acceptPoint(loadI16(frame + 6, P) >= 0, x, y, z, keep_zero);
    xyz[0] = valid ? x : nan;
    xyz[1] = valid ? y : nan;
    xyz[2] = valid ? z : nan;
    valid_count += valid ? 1 : 0;
  }
  return valid_count;
}

}  // namespace c3d_frame_impl

/// Decodes every point of the frame starting at `frame` into xyz[0 .. 3 * fmt.points)
/// (file units), exactly as decodeC3dPoint does point by point, and returns how many are
/// valid. One loop per format, chosen once per frame rather than once per coordinate: the
/// readers' hot path. Frame path: noexcept, no allocation; the caller guarantees `frame`
/// holds fmt.frameBytes() bytes.
inline std::size_t decodeC3dFrame(const C3dFrameFormat& fmt, const std::uint8_t* frame,
                                  double* xyz) noexcept {
  using namespace c3d_frame_impl;
  const bool keep = fmt.keep_zero_points;
  if (fmt.is_float) {
    switch (fmt.processor) {
      case C3dProcessor::Intel: return decodeIeeeFloatFrame<false>(frame, fmt.points, keep, xyz);
      case C3dProcessor::Mips: return decodeIeeeFloatFrame<true>(frame, fmt.points, keep, xyz);
      case C3dProcessor::Dec: break;  // VAX floats: rare, decoded point by point
    }
  } else {
    switch (fmt.processor) {
      case C3dProcessor::Intel: return decodeIntFrame<C3dProcessor::Intel>(frame, fmt.points, fmt.scale, keep, xyz);
      case C3dProcessor::Dec: return decodeIntFrame<C3dProcessor::Dec>(frame, fmt.points, fmt.scale, keep, xyz);
      case C3dProcessor::Mips: return decodeIntFrame<C3dProcessor::Mips>(frame, fmt.points, fmt.scale, keep, xyz);
    }
  }
  std::size_t valid_count = 0;
  for (std::size_t i = 0; i < fmt.points; ++i) valid_count += decodeC3dPoint(fmt, frame, i, xyz + 3 * i) ? 1 : 0;
  return valid_count;
}

/// Which points of the frame starting at `frame` are valid, by exactly the rules of
/// decodeC3dFrame, without handing out their coordinates: valid[i] for i < fmt.points;
/// returns how many are valid. For readers that need only the gaps (`kiip info`). Frame
/// path: noexcept, no allocation; the caller guarantees `frame` holds fmt.frameBytes() bytes.
inline std::size_t decodeC3dValidity(const C3dFrameFormat& fmt, const std::uint8_t* frame,
                                     bool* valid) noexcept {
  using namespace c3d_frame_impl;
  const bool keep = fmt.keep_zero_points;
  std::size_t valid_count = 0;
  if (fmt.is_float && fmt.processor != C3dProcessor::Dec) {
    // decodeIeeeFloatFrame's tests on the IEEE single bits: residual >= 0 and < 32768 is
    // +-0 or a positive bit pattern below 32768.0f's (NaNs lie above it); finite is an
    // exponent that is not all ones; (0, 0, 0) is every bit but the signs clear.
    constexpr std::uint32_t exponent = 0x7F800000u, magnitude = 0x7FFFFFFFu;
    const bool big = fmt.processor == C3dProcessor::Mips;
    for (std::size_t i = 0; i < fmt.points; ++i, frame += 16) {
      std::uint32_t b[4];
      std::memcpy(b, frame, 16);
      if (big != (std::endian::native == std::endian::big))
        for (std::uint32_t& w : b)
          w = ((w & 0xFFu) << 24) | ((w & 0xFF00u) << 8) | ((w >> 8) & 0xFF00u) | (w >> 24);
      const bool residual_ok = b[3] < 0x47000000u || (b[3] & magnitude) == 0;
      const bool finite = (b[0] & exponent) != exponent && (b[1] & exponent) != exponent &&
                          (b[2] & exponent) != exponent;
      const bool zero = ((b[0] | b[1] | b[2]) & magnitude) == 0;
      valid[i] = residual_ok && finite && (keep || !zero);
      valid_count += valid[i] ? 1 : 0;
    }
    return valid_count;
  }
  // Integers and DEC floats: the point decoder (the same rules), into a scratch point.
  for (std::size_t i = 0; i < fmt.points; ++i) {
    double xyz[3];
    valid[i] = decodeC3dPoint(fmt, frame, i, xyz);
    valid_count += valid[i] ? 1 : 0;
  }
  return valid_count;
}

}  // namespace kiip::io::detail
