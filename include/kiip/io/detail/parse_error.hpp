// SPDX-License-Identifier: MIT
// The error context every parser and loader returns through: the first error's whole
// message, and the two public forms built on one parse, `T parseX(...)` (kiip::fail) and
// `Status tryParseX(T& out, ...) noexcept` (a Status, with or without exceptions).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/io/detail/text_parse.hpp"

#if KIIP_USE_EXCEPTIONS
#include <exception>
#endif

namespace kiip::io::detail {

/// What went wrong in a parse. A parse function returns `error.at(...)` (which is false)
/// at its first error, and its callers pass the false up, so the message is built once,
/// on the failing path only, and nothing after the error runs.
class ParseError {
 public:
  /// Records "name:line: message" ("name: message" for line 0), the message joined from
  /// `parts` as in failWith. Returns false, for `return error.at(...)`.
  template <class... Parts>
  bool at(std::string_view name, std::size_t line, const Parts&... parts) {
    message_.assign(name);
    if (line > 0) {
      message_ += ':';
      appendNumber(message_, line);
    }
    message_ += ": ";
    appendParts(message_, parts...);
    code_ = StatusCode::InvalidInput;
    return false;
  }
  /// Records the message joined from `parts`, as it stands. Returns false.
  template <class... Parts>
  bool with(const Parts&... parts) {
    message_.clear();
    appendParts(message_, parts...);
    code_ = StatusCode::InvalidInput;
    return false;
  }
  /// As with(), for a file that cannot be opened or read (ReaderFailed, not InvalidInput).
  template <class... Parts>
  bool io(const Parts&... parts) {
    with(parts...);
    code_ = StatusCode::ReaderFailed;
    return false;
  }

  [[nodiscard]] bool failed() const noexcept { return code_ != StatusCode::Ok; }
  /// The whole message: what the throwing form passes to kiip::fail.
  [[nodiscard]] const std::string& message() const noexcept { return message_; }
  /// The message as a Status: InvalidInput (ReaderFailed for I/O), the reason cut to
  /// Status::kCapacity - 1 characters (the location comes first, so it is always kept).
  [[nodiscard]] Status status() const noexcept { return Status(code_, message_); }

 private:
  std::string message_;
  StatusCode code_ = StatusCode::Ok;
};

/// The throwing form of a parse: `out` as `parse(error, out)` leaves it, or kiip::fail with
/// the whole message. `parse` returns false exactly when it recorded an error.
template <class T, class Parse>
T valueOrFail(T out, Parse&& parse) {
  ParseError error;
  if (!std::forward<Parse>(parse)(error, out)) fail(error.message());
  return out;
}

/// The noexcept form of a parse that writes its own result: Ok when `parse(error)` returns
/// true, else the error's Status. With exceptions, an exception from below (an allocation
/// failure, or a kiip::Error from a helper without a Status form) becomes an InvalidInput
/// Status too, so the noexcept promise holds in both builds.
template <class Parse>
Status statusOf(Parse&& parse) noexcept {
#if KIIP_USE_EXCEPTIONS
  try {
#endif
    ParseError error;
    if (!std::forward<Parse>(parse)(error)) return error.status();
    return Status::ok();
#if KIIP_USE_EXCEPTIONS
  } catch (const std::exception& e) {
    return Status(StatusCode::InvalidInput, e.what());
  }
#endif
}

/// The noexcept form of `parse(error, value)`: Ok with `out` replaced by the value, or the
/// error's Status with `out` unchanged (the parse fills a default-constructed T).
template <class T, class Parse>
Status statusOf(T& out, Parse&& parse) noexcept {
  return statusOf([&](ParseError& error) {
    T value{};
    if (!std::forward<Parse>(parse)(error, value)) return false;
    out = std::move(value);
    return true;
  });
}

}  // namespace kiip::io::detail
