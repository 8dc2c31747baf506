// SPDX-License-Identifier: MIT
// The log-policy concept (docs/logging.md, "Your own policy or sink"): what a pipeline calls on its
// Log member, with a static_assert per member so a wrong user policy gets a readable error.
#pragma once

#include <concepts>
#include <string_view>

#include "kiip/log/level.hpp"

namespace kiip {

namespace detail {

template <class L>
concept LogHasPost = requires(L& log) {
  { log.post(LogLevel::Warning, "kiip %d %s %g", 1, "x", 0.5) } noexcept;
};
template <class L>
concept LogHasPostText = requires(L& log, std::string_view text) {
  { log.postText(LogLevel::Warning, text) } noexcept;
};
template <class L>
concept LogHasWrite = requires(L& log, std::string_view text) {
  log.write(LogLevel::Info, text);
  log.write(LogLevel::Info, "kiip %d %s", 1, text);
};
template <class L>
concept LogHasFlush = requires(L& log) { log.flush(); };
template <class L>
concept LogHasLevels = requires(L& log, const L& clog) {
  { clog.enabled(LogLevel::Info) } noexcept -> std::convertible_to<bool>;
  { log.setLevel(LogLevel::Info) } noexcept;
  { clog.level() } noexcept -> std::same_as<LogLevel>;
};

}  // namespace detail

/// A log policy: the pipeline holds one as a member and calls
///   post(LogLevel, LogFormat<Args...>, const Args&...) noexcept   frame path, ≤ 4 args
///   postText(LogLevel, std::string_view) noexcept                frame path
///   write(LogLevel, std::string_view) and write(LogLevel, fmt, args...)   set-up path
///   flush()                                                      off the frame thread
///   enabled(LogLevel) const noexcept, setLevel(LogLevel) noexcept, level() const noexcept
/// FileLog, StreamLog and NullLog are models.
template <class L>
concept LogPolicy = detail::LogHasPost<L> && detail::LogHasPostText<L> &&
                    detail::LogHasWrite<L> && detail::LogHasFlush<L> && detail::LogHasLevels<L>;

namespace detail {

template <class L>
constexpr bool checkLogPolicy() {
  static_assert(LogHasPost<L>,
                "kiip: a log policy needs `template <class... Args> void post(kiip::LogLevel, "
                "kiip::LogFormat<Args...>, const Args&...) noexcept` (the frame-path call)");
  static_assert(LogHasPostText<L>,
                "kiip: a log policy needs `void postText(kiip::LogLevel, std::string_view) "
                "noexcept`");
  static_assert(LogHasWrite<L>,
                "kiip: a log policy needs `void write(kiip::LogLevel, std::string_view)` and "
                "`void write(kiip::LogLevel, kiip::LogFormat<A, Rest...>, const A&, const "
                "Rest&...)` (the set-up calls)");
  static_assert(LogHasFlush<L>, "kiip: a log policy needs `flush()`");
  static_assert(LogHasLevels<L>,
                "kiip: a log policy needs `bool enabled(kiip::LogLevel) const noexcept`, "
                "`void setLevel(kiip::LogLevel) noexcept` and `kiip::LogLevel level() const "
                "noexcept`");
  return LogPolicy<L>;
}

}  // namespace detail

}  // namespace kiip
