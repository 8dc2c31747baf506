// SPDX-License-Identifier: MIT
// The one lexer of every text format (TRC, BVH, marker sets, role maps, calibration files):
// lines with numbers (LF, CRLF or lone CR), blank-separated words within a line, tokens
// across lines (BVH's hierarchy), trimming, locale-free number parsing and shortest
// round-trip formatting, and the pieces of error messages (appendParts, joined by failWith
// and by the parsers' error context, parse_error.hpp), built only when they happen.
#pragma once

#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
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
    // The line feed by memchr, then any carriage return before it: two vectorised scans
    // instead of a byte-by-byte loop (text readers spend most of their time here).
    // The next line feed is remembered, so text with lone CR endings is scanned once.
    const char* const base = text_.data();
    if (next_lf_ < start || !lf_found_) {
      lf_found_ = true;
      const void* lf = std::memchr(base + start, '\n', text_.size() - start);
      next_lf_ = lf != nullptr ? static_cast<std::size_t>(static_cast<const char*>(lf) - base) : text_.size();
    }
    std::size_t end = next_lf_;
    if (const void* cr = std::memchr(base + start, '\r', end - start); cr != nullptr)
      end = static_cast<std::size_t>(static_cast<const char*>(cr) - base);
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
  bool lf_found_ = false;
  std::size_t next_lf_ = 0;  // the first '\n' at or after it was searched from (or the end)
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

/// If p[0..8) are eight ASCII digits, their value (SWAR, little-endian only) and true.
inline bool takeEightDigits(const char* p, std::uint64_t& value) noexcept {
  if constexpr (std::endian::native != std::endian::little) {
    return false;
  } else {
    std::uint64_t v = 0;
    std::memcpy(&v, p, 8);
    // Every byte 0x30..0x39: its high nibble 3, and adding 6 does not carry into it.
    if ((((v & 0xF0F0F0F0F0F0F0F0u) | (((v + 0x0606060606060606u) & 0xF0F0F0F0F0F0F0F0u) >> 4)) !=
         0x3333333333333333u))
      return false;
    v = ((v & 0x0F0F0F0F0F0F0F0Fu) * 2561u) >> 8;
    v = ((v & 0x00FF00FF00FF00FFu) * 6553601u) >> 16;
    value = ((v & 0x0000FFFF0000FFFFu) * 42949672960001u) >> 32;
    return true;
  }
}

/// The common case of a decimal without exponent, `-?digits[.digits]` with at most 19
/// significant digits, converted exactly (correctly rounded, as from_chars does) without
/// from_chars: true and `value` set, or false for anything else (the caller falls back).
/// Exact by construction: the digits form an integer m < 2^64 and the value is
/// m / 10^k. Within 2^53 and k <= 22 both are exact doubles and one division rounds
/// correctly (Clinger's fast path). Past 2^53 (the 17-digit numbers of shortest
/// round-trip output), on x86 where long double is the x87 64-bit-significand format: m and 10^k (k <= 27)
/// are exact in it, the quotient is correctly rounded to 64 bits, and rounding that to
/// double is correct unless it lies next to a halfway point between two doubles
/// (its 11 low bits near 0x400), which is left to from_chars.
inline bool parsePlainDecimal(std::string_view s, double& value) noexcept {
  const char* p = s.data();
  const char* const end = p + s.size();
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  std::uint64_t m = 0;
  int digits = 0, fraction = 0;
  bool any = false, point = false;
  for (; p != end; ++p) {
    const char c = *p;
    // Eight digits at a time once the first significant digit is in (the long tails of
    // round-trip output), while they keep m within 19 digits.
    if (point && m != 0 && digits <= 11 && end - p >= 8) {
      std::uint64_t eight = 0;
      if (takeEightDigits(p, eight)) {
        m = m * 100000000u + eight;
        digits += 8;
        fraction += 8;
        p += 7;
        continue;
      }
    }
    if (c >= '0' && c <= '9') {
      any = true;
      if (m != 0 || c != '0') {
        if (++digits > 19) return false;
      }
      m = m * 10 + static_cast<std::uint64_t>(c - '0');
      if (point) ++fraction;
    } else if (c == '.' && !point) {
      point = true;
    } else {
      return false;  // an exponent, inf, nan, a second point, junk: from_chars decides
    }
  }
  if (!any) return false;
  static constexpr double pow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                     1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                     1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  double v = 0.0;
  if (m <= (std::uint64_t{1} << 53) && fraction <= 22) {
    v = static_cast<double>(m) / pow10[fraction];
#if defined(__x86_64__) || defined(__i386__)
  } else if constexpr (std::numeric_limits<long double>::digits == 64) {
    if (fraction > 27) return false;
    // Exact: 10^k = 2^k 5^k and 5^27 < 2^64.
    static constexpr long double pow10_extended[] = {
        1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
        1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
        1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
    const long double q = static_cast<long double>(m) / pow10_extended[fraction];
    // The x87 extended format: the 64-bit significand is the first 8 bytes (little-endian).
    std::uint64_t bits = 0;
    std::memcpy(&bits, &q, sizeof bits);
    const std::uint64_t low = bits & 0x7FFu;
    if (low >= 0x3FFu && low <= 0x401u) return false;
    v = static_cast<double>(q);
#endif
  } else {
    return false;
  }
  value = negative ? -v : v;
  return true;
}

/// Parses all of `s` (already trimmed) as a double, accepting an optional leading '+',
/// ".5"-style numbers, and "nan"/"inf" (callers decide whether those are allowed).
/// Locale-independent. False if anything is left over or the value is out of range.
/// Plain decimals take parsePlainDecimal's exact fast path, everything else from_chars.
inline bool parseDouble(std::string_view s, double& value) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+' || s.front() == ' ') return false;
  if (parsePlainDecimal(s, value)) return true;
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

}  // namespace kiip::io::detail
