// SPDX-License-Identifier: MIT
// The one lexer of every text format (TRC, BVH, marker sets, role maps, calibration files):
// lines with numbers (LF, CRLF or lone CR), blank-separated words within a line, tokens
// across lines (BVH's hierarchy), trimming, locale-free number parsing and shortest
// round-trip formatting, and errors that name "file:line", built only when they happen.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "kiip/config.hpp"

namespace kiip::io::detail {

inline constexpr bool isBlank(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

/// `s` without leading and trailing spaces, tabs and line-ending characters.
inline constexpr std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

inline constexpr bool equalsIgnoringCase(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

/// Walks a text line by line. A line ends at "\n", "\r\n" or a lone "\r", so files with
/// mixed endings read the same as clean ones; the returned line excludes its ending.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) noexcept : text_(text) {}

  /// The next line, or false at the end of the text. `number()` is then its 1-based number.
  bool next(std::string_view& line) noexcept {
    if (at_ >= text_.size()) return false;
    const std::size_t start = at_;
    std::size_t end = start;
    while (end < text_.size() && text_[end] != '\n' && text_[end] != '\r') ++end;
    at_ = end;
    if (at_ < text_.size() && text_[at_] == '\r') ++at_;
    if (at_ < text_.size() && text_[at_] == '\n' && (at_ == end || text_[at_ - 1] == '\r')) ++at_;
    line = text_.substr(start, end - start);
    ++number_;
    return true;
  }
  [[nodiscard]] std::size_t number() const noexcept { return number_; }
  /// Bytes not read yet; bounds how much data the rest of the text can hold.
  [[nodiscard]] std::size_t remaining() const noexcept { return text_.size() - at_; }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
  std::size_t number_ = 0;
};

/// Cuts the first blank-separated word off the front of `rest` into `word`. False, with
/// `rest` emptied, when only blanks remain. The word splitter of every format.
inline constexpr bool nextWord(std::string_view& rest, std::string_view& word) noexcept {
  std::size_t at = 0;
  while (at < rest.size() && isBlank(rest[at])) ++at;
  if (at == rest.size()) {
    rest = {};
    return false;
  }
  std::size_t stop = at;
  while (stop < rest.size() && !isBlank(rest[stop])) ++stop;
  word = rest.substr(at, stop - at);
  rest.remove_prefix(stop);
  return true;
}

/// The blank-separated words of a line, into `words` (cleared first).
inline void splitBlanks(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  std::string_view word;
  while (nextWord(line, word)) words.push_back(word);
}

/// Tokens across lines, each with the number of its line: the LineCursor's lines cut into
/// blank-separated words, with '{' and '}' tokens of their own even when glued to others
/// ("}}", "Hips{"). BVH's hierarchy reads through it; the line-based formats use LineCursor
/// and nextWord directly, so every format counts lines the same way.
class TokenCursor {
 public:
  explicit TokenCursor(std::string_view text) noexcept
      : lines_(text),
        ends_with_break_(!text.empty() && (text.back() == '\n' || text.back() == '\r')) {}

  /// The next token; false at the end of the text. `tokenLine()` is then its line.
  bool next(std::string_view& token) noexcept {
    for (;;) {
      while (!rest_.empty() && isBlank(rest_.front())) rest_.remove_prefix(1);
      if (!rest_.empty()) break;
      if (!lines_.next(rest_)) {
        exhausted_ = true;
        return false;
      }
    }
    std::size_t stop = 1;
    if (rest_.front() != '{' && rest_.front() != '}')
      while (stop < rest_.size() && !isBlank(rest_[stop]) && rest_[stop] != '{' &&
             rest_[stop] != '}')
        ++stop;
    token = rest_.substr(0, stop);
    rest_.remove_prefix(stop);
    token_line_ = lines_.number();
    return true;
  }
  /// What is left of the current line, trimmed; the line counts as read.
  std::string_view restOfLine() noexcept {
    const std::string_view rest = trim(rest_);
    rest_ = {};
    return rest;
  }
  /// The next line not started yet, whole (after restOfLine(), the line after it); false at
  /// the end of the text. `line()` is then its number.
  bool nextLine(std::string_view& line) noexcept {
    rest_ = {};
    if (lines_.next(line)) return true;
    exhausted_ = true;
    return false;
  }
  [[nodiscard]] std::size_t tokenLine() const noexcept { return token_line_; }
  /// The line being read; at the end of the text, the line after the last line break.
  [[nodiscard]] std::size_t line() const noexcept {
    const std::size_t n = lines_.number() + (exhausted_ && ends_with_break_ ? 1 : 0);
    return n > 0 ? n : 1;
  }
  /// Bytes of the lines not started yet; bounds how much data the rest of the text holds.
  [[nodiscard]] std::size_t remaining() const noexcept { return lines_.remaining(); }

 private:
  LineCursor lines_;
  std::string_view rest_;
  std::size_t token_line_ = 1;
  bool ends_with_break_;
  bool exhausted_ = false;
};

/// Splits at every tab; empty cells are kept (in TRC an empty cell means "missing").
inline void splitTabs(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return;
    }
    cells.push_back(line.substr(start, tab - start));
    start = tab + 1;
  }
}

/// Parses all of `s` (already trimmed) as a double, accepting an optional leading '+',
/// ".5"-style numbers, and "nan"/"inf" (callers decide whether those are allowed).
/// Locale-independent. False if anything is left over or the value is out of range.
inline bool parseDouble(std::string_view s, double& value) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+' || s.front() == ' ') return false;
  const char* first = s.data();
  const char* last = first + s.size();
  const auto [end, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && end == last;
}

/// Parses all of `s` as a non-negative decimal integer that fits in std::uint64_t.
inline bool parseCount(std::string_view s, std::uint64_t& value) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

/// Parses all of `s` as a decimal integer (sign allowed).
inline bool parseInteger(std::string_view s, std::int64_t& value) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

/// Appends the shortest decimal form that reads back as exactly `value` ("0.1", "1e-09").
inline void appendNumber(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? static_cast<std::size_t>(end - buffer) : 0);
}

inline void appendNumber(std::string& out, std::int64_t value) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? static_cast<std::size_t>(end - buffer) : 0);
}

inline void appendNumber(std::string& out, std::size_t value) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? static_cast<std::size_t>(end - buffer) : 0);
}

/// A cell or token for an error message: quoted, and cut to 40 characters so that a
/// binary file does not produce a megabyte of message.
inline std::string quoted(std::string_view s) {
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += c < 0x20 || c == 0x7f ? '?' : s[i];
  }
  if (s.size() > 40) out += "...";
  out += '\'';
  return out;
}

/// Appends the pieces of a message: text (anything a std::string_view is made from) and
/// integers (in decimal).
template <class... Parts>
void appendParts(std::string& out, const Parts&... parts) {
  auto one = [&out](const auto& part) {
    using Part = std::remove_cvref_t<decltype(part)>;
    if constexpr (std::is_integral_v<Part> && !std::is_same_v<Part, char> &&
                  !std::is_same_v<Part, bool>) {
      if constexpr (std::is_signed_v<Part>)
        appendNumber(out, static_cast<std::int64_t>(part));
      else
        appendNumber(out, static_cast<std::size_t>(part));
    } else if constexpr (std::is_same_v<Part, char>) {
      out += part;
    } else {
      out += std::string_view(part);
    }
  };
  (one(parts), ...);
}

/// Reports an error: kiip::fail with the pieces joined ("joint '", name, "' has ", 3, ...).
/// The message is built here, so a caller pays for it only when it fails.
template <class... Parts>
[[noreturn]] void failWith(const Parts&... parts) {
  std::string text;
  appendParts(text, parts...);
  fail(text);
}

/// Reports an error in the input: "name:line: message" (or "name: message" for line 0),
/// the message joined from `parts` as in failWith.
template <class... Parts>
[[noreturn]] void failAt(std::string_view name, std::size_t line, const Parts&... parts) {
  std::string text(name);
  if (line > 0) {
    text += ':';
    appendNumber(text, line);
  }
  text += ": ";
  appendParts(text, parts...);
  fail(text);
}

}  // namespace kiip::io::detail
