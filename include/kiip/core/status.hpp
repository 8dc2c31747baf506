// SPDX-License-Identifier: MIT
// Status: whether a pipeline step is healthy, with a reason that a host can show.
// Fixed-size so that frame functions can return it without allocating.
#pragma once

#include <algorithm>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string_view>

namespace kiip {

enum class StatusCode : std::uint8_t {
  Ok,
  EndOfStream,     ///< the reader has no more frames (not a failure of the reader)
  ReaderFailed,    ///< the reader reported an error; see the message
  InvalidInput,    ///< the input cannot be used (wrong marker set, NaN where a value is required)
  NotCalibrated,   ///< a step needs a calibration that is not there yet
  CalibrationFailed,
  Busy,            ///< a request was refused because another step is running
};

constexpr std::string_view toString(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::Ok: return "ok";
    case StatusCode::EndOfStream: return "end of stream";
    case StatusCode::ReaderFailed: return "reader failed";
    case StatusCode::InvalidInput: return "invalid input";
    case StatusCode::NotCalibrated: return "not calibrated";
    case StatusCode::CalibrationFailed: return "calibration failed";
    case StatusCode::Busy: return "busy";
  }
  return "unknown";
}

/// A status code and a reason. Copying it never allocates; the reason is truncated to
/// kCapacity - 1 characters.
class Status {
 public:
  static constexpr std::size_t kCapacity = 160;

  constexpr Status() noexcept = default;
  Status(StatusCode code, std::string_view reason = {}) noexcept : code_(code) {  // NOLINT
    const std::size_t n = std::min(reason.size(), kCapacity - 1);
    std::copy_n(reason.data(), n, reason_);
    reason_[n] = '\0';
    size_ = static_cast<std::uint8_t>(n);
  }

  static Status ok() noexcept { return {}; }

  /// A status whose reason is printf-formatted into the status itself (truncated like any
  /// reason): how a `check() const noexcept` validator names what is wrong without
  /// allocating. Strings that may be long are best passed as "%.*s" with a bound.
#if defined(__GNUC__) || defined(__clang__)
  __attribute__((format(printf, 2, 3)))
#endif
  static Status formatted(StatusCode code, const char* format, ...) noexcept {
    Status out;
    out.code_ = code;
    std::va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(out.reason_, kCapacity, format, args);
    va_end(args);
    out.size_ = static_cast<std::uint8_t>(n < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(n), kCapacity - 1));
    out.reason_[out.size_] = '\0';
    return out;
  }

  [[nodiscard]] constexpr bool isOk() const noexcept { return code_ == StatusCode::Ok; }
  constexpr explicit operator bool() const noexcept { return isOk(); }
  [[nodiscard]] constexpr StatusCode code() const noexcept { return code_; }
  /// The reason given when the status was made; empty for Ok.
  [[nodiscard]] std::string_view reason() const noexcept { return {reason_, size_}; }

  friend bool operator==(const Status& a, const Status& b) noexcept {
    return a.code_ == b.code_ && a.reason() == b.reason();
  }

 private:
  StatusCode code_ = StatusCode::Ok;
  std::uint8_t size_ = 0;
  char reason_[kCapacity] = {};
};

}  // namespace kiip
