// SPDX-License-Identifier: MIT
// Build-time switches shared by every header: exceptions on or off, and the error hook
// that set-up code calls when exceptions are off (embedded builds, see docs/errors.md).
#pragma once

#ifndef KIIP_USE_EXCEPTIONS
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define KIIP_USE_EXCEPTIONS 1
#else
#define KIIP_USE_EXCEPTIONS 0
#endif
#endif

#include <atomic>
#include <string_view>

#if KIIP_USE_EXCEPTIONS
#include <stdexcept>
#include <string>
#else
#include <cstdio>
#include <cstdlib>
#endif

namespace kiip {

#if KIIP_USE_EXCEPTIONS
/// Thrown by set-up code (parsing, look-ups by name, calibration) on bad input.
/// Frame functions never throw: they return a Status or a quality flag instead.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
#endif

/// What a build without exceptions does with a set-up error: report it (a message on an
/// embedded display, a log line, a reset). kiip::fail calls it with the message; it should
/// not return (a set-up error there means the build or its input is wrong), and if it does,
/// kiip::fail aborts. Must not throw; called on the thread that made the failing call.
using FailHandler = void (*)(std::string_view message) noexcept;

namespace detail {
inline void printFailure(std::string_view message) noexcept {
#if !KIIP_USE_EXCEPTIONS
  std::fputs("kiip: ", stderr);
  std::fwrite(message.data(), 1, message.size(), stderr);
  std::fputc('\n', stderr);
#else
  (void)message;
#endif
}
inline std::atomic<FailHandler>& failHandler() noexcept {
  static std::atomic<FailHandler> handler{&printFailure};
  return handler;
}
}  // namespace detail

/// Installs the handler that kiip::fail calls when exceptions are off (the default prints
/// "kiip: message" to stderr) and returns the previous one; nullptr restores the default.
/// With exceptions the handler is never called: kiip::fail throws kiip::Error instead.
/// See docs/errors.md.
inline FailHandler setFailHandler(FailHandler handler) noexcept {
  return detail::failHandler().exchange(handler != nullptr ? handler : &detail::printFailure,
                                        std::memory_order_acq_rel);
}

/// Reports a set-up error. With exceptions it throws kiip::Error(message); without, it calls
/// the FailHandler (setFailHandler) and then aborts. Callers build the message only on the
/// failing path, so the successful path never allocates for it.
[[noreturn]] inline void fail(std::string_view message) {
#if KIIP_USE_EXCEPTIONS
  throw Error(std::string(message));
#else
  detail::failHandler().load(std::memory_order_acquire)(message);
  std::abort();
#endif
}

}  // namespace kiip
