// SPDX-License-Identifier: MIT
// C3D byte-level decoding: the three processor formats (Intel little-endian IEEE, DEC
// little-endian words with VAX F-floats, MIPS big-endian IEEE), range-checked loads that
// report "truncated ..." through an error context (parse_error.hpp), and the little-endian
// writer the encoder uses.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/io/detail/parse_error.hpp"

namespace kiip::io {

/// Byte 4 of the parameter section: how every word and float in the file is encoded.
enum class C3dProcessor : std::uint8_t { Intel = 84, Dec = 85, Mips = 86 };

/// "Intel", "DEC" or "MIPS".
[[nodiscard]] inline const char* c3dProcessorName(C3dProcessor p) noexcept {
  switch (p) {
    case C3dProcessor::Intel: return "Intel";
    case C3dProcessor::Dec: return "DEC";
    case C3dProcessor::Mips: return "MIPS";
  }
  return "?";
}

namespace detail {

/// The writer's and the stream reader's errors go through here so that each message
/// starts with the file's name, as the parser's (ParseError::at with line 0) do.
[[noreturn]] inline void c3dFail(std::string_view file, const std::string& what) {
  std::string message(file);
  message += ": ";
  message += what;
  fail(message);
}

[[nodiscard]] inline std::uint16_t loadU16(const std::uint8_t* p, C3dProcessor proc) noexcept {
  if (proc == C3dProcessor::Mips) return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

[[nodiscard]] inline std::int16_t loadI16(const std::uint8_t* p, C3dProcessor proc) noexcept {
  return static_cast<std::int16_t>(loadU16(p, proc));  // modular since C++20
}

/// A VAX F-float: two little-endian 16-bit words, the first holding sign, an exponent
/// biased by 128 and the high fraction bits, with the binary point before the hidden bit
/// (0.1f × 2^(e−128)). Decoded straight to double, so the conversion is exact even where
/// the IEEE single result would be subnormal. Exponent 0 is zero (DEC has no
/// subnormals); with the sign set it is the "reserved operand", returned as NaN.
[[nodiscard]] inline double decodeDecFloat(const std::uint8_t* p) noexcept {
  const std::uint32_t bits = (std::uint32_t{p[1]} << 24) | (std::uint32_t{p[0]} << 16) |
                             (std::uint32_t{p[3]} << 8) | std::uint32_t{p[2]};
  const int exponent = static_cast<int>((bits >> 23) & 0xFFu);
  const bool negative = (bits >> 31) != 0;
  if (exponent == 0) return negative ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  const double mantissa = 1.0 + static_cast<double>(bits & 0x7FFFFFu) / 8388608.0;
  const double magnitude = std::ldexp(mantissa, exponent - 129);
  return negative ? -magnitude : magnitude;
}

/// A 4-byte real in the file's processor format, widened exactly to double.
[[nodiscard]] inline double loadReal(const std::uint8_t* p, C3dProcessor proc) noexcept {
  std::uint32_t bits = 0;
  switch (proc) {
    case C3dProcessor::Dec: return decodeDecFloat(p);
    case C3dProcessor::Mips:
      bits = (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
             (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
      break;
    case C3dProcessor::Intel:
      bits = (std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) |
             (std::uint32_t{p[1]} << 8) | std::uint32_t{p[0]};
      break;
  }
  return static_cast<double>(std::bit_cast<float>(bits));
}

/// Range-checked view of the file's bytes. `what` names the section in error messages.
/// A load out of range records "file: truncated <what> at byte N" in the error context and
/// returns false, leaving its output untouched; callers return the false up.
class C3dBytes {
 public:
  C3dBytes(std::span<const std::uint8_t> bytes, C3dProcessor proc, std::string_view file,
           ParseError& error) noexcept
      : bytes_(bytes), proc_(proc), file_(file), error_(&error) {}

  [[nodiscard]] std::size_t size() const noexcept { return bytes_.size(); }
  [[nodiscard]] C3dProcessor processor() const noexcept { return proc_; }
  [[nodiscard]] std::string_view file() const noexcept { return file_; }
  [[nodiscard]] const std::uint8_t* data() const noexcept { return bytes_.data(); }
  [[nodiscard]] ParseError& error() const noexcept { return *error_; }

  /// True when [offset, offset + n) lies within `limit` (and the file); else the error.
  [[nodiscard]] bool require(std::size_t offset, std::size_t n, std::size_t limit,
                             const char* what) const {
    const std::size_t end = limit < bytes_.size() ? limit : bytes_.size();
    if (offset > end || n > end - offset)
      return error_->at(file_, 0, "truncated ", what, " at byte ", offset);
    return true;
  }
  [[nodiscard]] bool u8(std::size_t offset, std::size_t limit, const char* what,
                        std::uint8_t& value) const {
    if (!require(offset, 1, limit, what)) return false;
    value = bytes_[offset];
    return true;
  }
  [[nodiscard]] bool i8(std::size_t offset, std::size_t limit, const char* what,
                        std::int8_t& value) const {
    std::uint8_t byte = 0;
    if (!u8(offset, limit, what, byte)) return false;
    value = static_cast<std::int8_t>(byte);
    return true;
  }
  [[nodiscard]] bool u16(std::size_t offset, std::size_t limit, const char* what,
                         std::uint16_t& value) const {
    if (!require(offset, 2, limit, what)) return false;
    value = loadU16(bytes_.data() + offset, proc_);
    return true;
  }
  [[nodiscard]] bool i16(std::size_t offset, std::size_t limit, const char* what,
                         std::int16_t& value) const {
    if (!require(offset, 2, limit, what)) return false;
    value = loadI16(bytes_.data() + offset, proc_);
    return true;
  }
  [[nodiscard]] bool real(std::size_t offset, std::size_t limit, const char* what,
                          double& value) const {
    if (!require(offset, 4, limit, what)) return false;
    value = loadReal(bytes_.data() + offset, proc_);
    return true;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  C3dProcessor proc_;
  std::string_view file_;
  ParseError* error_;
};

/// Little-endian (Intel) output, as the writer always produces.
class C3dByteWriter {
 public:
  std::vector<std::uint8_t> bytes;

  void u8(std::uint8_t v) { bytes.push_back(v); }
  void i8(std::int8_t v) { bytes.push_back(static_cast<std::uint8_t>(v)); }
  void u16(std::uint16_t v) {
    bytes.push_back(static_cast<std::uint8_t>(v & 0xFFu));
    bytes.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void f32(float v) {
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int shift = 0; shift < 32; shift += 8)
      bytes.push_back(static_cast<std::uint8_t>((bits >> shift) & 0xFFu));
  }
  void text(std::string_view s) { bytes.insert(bytes.end(), s.begin(), s.end()); }
  /// Pads with zeros to the next multiple of 512 (C3D's block size).
  void padToBlock() { bytes.resize((bytes.size() + 511) / 512 * 512, 0); }
  void putU16At(std::size_t offset, std::uint16_t v) {
    bytes[offset] = static_cast<std::uint8_t>(v & 0xFFu);
    bytes[offset + 1] = static_cast<std::uint8_t>(v >> 8);
  }
  void putI16At(std::size_t offset, std::int16_t v) {
    putU16At(offset, static_cast<std::uint16_t>(v));
  }
};

}  // namespace detail
}  // namespace kiip::io
