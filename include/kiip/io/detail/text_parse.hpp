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

#if defined(__GNUC__) || defined(__clang__)
/// The number scanner's hot pieces, inlined into the row loops that call them once per cell
/// (a call per number costs a tenth of a TRC read).
#define KIIP_DETAIL_HOT_INLINE [[gnu::always_inline]] inline
#else
#define KIIP_DETAIL_HOT_INLINE inline
#endif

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

/// For eight bytes loaded little-endian: 0x80 in each byte that is not an ASCII digit.
inline constexpr std::uint64_t nonDigitBytes(std::uint64_t w) noexcept {
  const std::uint64_t x = w ^ 0x3030303030303030u;  // digits become 0..9
  // A byte above 9 reaches the high bit when 0x76 is added (its own high bit masked off
  // first, so that no byte carries into the next).
  return (((x & 0x7F7F7F7F7F7F7F7Fu) + 0x7676767676767676u) | x) & 0x8080808080808080u;
}

/// The value of the ASCII digits (or zero bytes, as leading zeros) of eight bytes loaded
/// little-endian, the first byte the most significant digit.
inline constexpr std::uint64_t eightDigitsValue(std::uint64_t v) noexcept {
  v = ((v & 0x0F0F0F0F0F0F0F0Fu) * 2561u) >> 8;
  v = ((v & 0x00FF00FF00FF00FFu) * 6553601u) >> 16;
  return ((v & 0x0000FFFF0000FFFFu) * 42949672960001u) >> 32;
}

#if defined(__SIZEOF_INT128__)
__extension__ typedef unsigned __int128 PlainDecimalWide;

/// 5^k and its normalised reciprocal floor(2^(63 + bits(5^k)) / 5^k), in [2^63, 2^64),
/// for k = 1..26 (5^26 < 2^61): exact division by 5^k with one multiplication.
struct FivePower {
  std::uint64_t power;
  std::uint64_t reciprocal;
  int bits;
};
inline constexpr auto kFivePowers = [] {
  struct Table {
    FivePower at[27];
  } table{};
  std::uint64_t p = 1;
  for (int k = 1; k <= 26; ++k) {
    p *= 5;
    int bits = 0;
    while (bits < 64 && (p >> bits) != 0) ++bits;
    table.at[k] = {p, static_cast<std::uint64_t>((PlainDecimalWide{1} << (63 + bits)) / p), bits};
  }
  return table;
}();

/// m / 10^k correctly rounded, for 1 <= k <= 26 and 1 <= m < 2^64, in integers: false
/// when m has too many bits for the quotient's scale (m >= 2^(55 + bits(5^k))).
/// With s = 55 - bits(m) + bits(5^k), the quotient X = m 2^s / 5^k lies in [2^54, 2^56).
/// The reciprocal R = 2^e / 5^k - eps (e = 63 + bits(5^k), 0 <= eps < 1) gives
/// m R / 2^(e - s) = X - m eps / 2^(e - s), and m / 2^(e - s) < X / 2^63 < 1: floor(X) is
/// the estimate or one more, and the remainder m 2^s - floor(X) 5^k (below 2 * 5^k < 2^62,
/// so exact modulo 2^64) tells which. floor(X) and whether the remainder is zero round it
/// to 53 bits exactly; the 2^-s and 2^-k go into the exponent.
inline bool quotientByPowerOfTen(std::uint64_t m, int k, bool negative, double& value) noexcept {
  const FivePower& five = kFivePowers.at[k];
  const int m_bits = 64 - std::countl_zero(m);
  const int s = 55 - m_bits + five.bits;
  if (s < 0) return false;
  const PlainDecimalWide product = static_cast<PlainDecimalWide>(m) * five.reciprocal;
  std::uint64_t q = static_cast<std::uint64_t>(product >> (8 + m_bits));  // e - s = 8 + bits(m)
  const std::uint64_t scaled_low = s >= 64 ? 0 : m << s;
  std::uint64_t remainder = scaled_low - q * five.power;
  if (remainder >= five.power) {
    ++q;
    remainder -= five.power;
  }
  const int sh = (64 - std::countl_zero(q)) - 53;  // 2 or 3: q has 55 or 56 bits
  std::uint64_t mantissa = q >> sh;
  const std::uint64_t dropped = q & ((std::uint64_t{1} << sh) - 1);
  const std::uint64_t half = std::uint64_t{1} << (sh - 1);
  const bool up = (dropped > half) | ((dropped == half) & ((remainder != 0) | ((mantissa & 1) != 0)));
  mantissa += up ? 1 : 0;
  int exponent = sh - s - k + 52;
  if (mantissa == (std::uint64_t{1} << 53)) {
    mantissa >>= 1;
    ++exponent;
  }
  value = std::bit_cast<double>((static_cast<std::uint64_t>(negative) << 63) |
                                (static_cast<std::uint64_t>(exponent + 1023) << 52) |
                                (mantissa & ((std::uint64_t{1} << 52) - 1)));
  return true;
}

/// m / 10^k correctly rounded, for 1 <= k <= 26 and m >= 1, with one multiplication and
/// no remainder: false (rarely, about 2 in 1024) when the quotient lies too near a midpoint
/// between two doubles for it to decide, and quotientByPowerOfTen does.
/// With M = m 2^z normalised (z leading zeros, M in [2^63, 2^64)) and the reciprocal R of
/// 5^k as in quotientByPowerOfTen (R = 2^(63 + b) / 5^k - eps, b = bits(5^k)), the high
/// half H of M R is floor(X - delta) for X = M 2^(b-1) / 5^k (in (2^62, 2^64)) and
/// delta = M eps / 2^64 in [0, 1): X lies in [H, H + 2). Rounded to 53 bits, every X in
/// that interval gives the same double unless the bits dropped from H are the midpoint's or
/// one below it; then this declines. The value is the rounded X times 2^(1 - b - z - k).
KIIP_DETAIL_HOT_INLINE bool reciprocalQuotient(std::uint64_t m, int k, bool negative, double& value) noexcept {
  const FivePower& five = kFivePowers.at[k];
  const int z = std::countl_zero(m);
  const std::uint64_t high = static_cast<std::uint64_t>(
      (static_cast<PlainDecimalWide>(m << z) * five.reciprocal) >> 64);
  if ((high >> 62) == 0) return false;  // X next to 2^62: the scale could change
  const int top = static_cast<int>(high >> 63);  // H has 63 + top bits
  const int shift = 10 + top;                    // bits dropped for 53
  const std::uint64_t half = std::uint64_t{1} << (shift - 1);
  const std::uint64_t dropped = high & ((std::uint64_t{1} << shift) - 1);
  if (dropped - (half - 1) <= 1) return false;  // dropped is half - 1 or half
  const std::uint64_t mantissa = (high >> shift) + (dropped > half ? 1 : 0);  // in [2^52, 2^53]
  // value = mantissa 2^e with e = shift + 1 - b - z - k; adding the mantissa (its
  // leading bit included) to the biased exponent less one carries 2^53 into it.
  const int exponent = shift + 1 - five.bits - z - k + 52 + 1023 - 1;
  value = std::bit_cast<double>(((static_cast<std::uint64_t>(exponent) << 52) + mantissa) |
                                (static_cast<std::uint64_t>(negative) << 63));
  return true;
}
#endif

/// plainDecimalValue's rare cases: an integer past 2^53, more than 26 decimals, or a
/// quotient the reciprocal division does not scale (x87 extended precision where there is
/// one, as before the reciprocal division existed).
inline bool plainDecimalValueRare(std::uint64_t m, int fraction, bool negative, double& value) noexcept {
#if defined(__x86_64__) || defined(__i386__)
  if constexpr (std::numeric_limits<long double>::digits == 64) {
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
    const double v = static_cast<double>(q);
    value = negative ? -v : v;
    return true;
  }
#endif
  (void)m;
  (void)fraction;
  (void)negative;
  (void)value;
  return false;
}

/// scanPlainDecimal's conversion of the digits read: the integer m (below 10^19) over
/// 10^fraction, negated when `negative`, into `value`; false when it is not exact here.
KIIP_DETAIL_HOT_INLINE bool plainDecimalValue(std::uint64_t m, int fraction, bool negative, double& value) noexcept {
  static constexpr double pow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                     1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                     1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
#if defined(__SIZEOF_INT128__)
  if (m != 0 && fraction >= 1 && fraction <= 26 && reciprocalQuotient(m, fraction, negative, value)) return true;
#endif
  if (m <= (std::uint64_t{1} << 53) && fraction <= 22) {
    // The sign as a bit, not a branch (signs of coordinates are random): -0 for "-0".
    const double v = static_cast<double>(m) / pow10[fraction];
    value = std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) | (static_cast<std::uint64_t>(negative) << 63));
    return true;
  }
#if defined(__SIZEOF_INT128__)
  if (m != 0 && fraction >= 1 && fraction <= 26 && quotientByPowerOfTen(m, fraction, negative, value)) return true;
#endif
  return plainDecimalValueRare(m, fraction, negative, value);
}

/// The common case of a decimal without exponent, `-?digits[.digits]` with at most 19
/// significant digits, converted exactly (correctly rounded, as from_chars does) without
/// from_chars, read from `p` up to the first character that cannot continue it (or `end`):
/// that character's address, with `value` set, or nullptr for anything this path does not
/// convert (no digit, more than 19 significant digits, a value it cannot round here).
/// The text readers scan cells with it in place: a cell is a plain decimal exactly when the
/// address returned is its end. parsePlainDecimal is the same on a whole string.
/// Exact by construction: the digits form an integer m < 10^19 and the value is m / 10^k,
/// rounded by plainDecimalValue (reciprocalQuotient, Clinger's division, the exact
/// quotientByPowerOfTen, x87 extended precision; each exact where it answers). Bytes up to
/// `end` may be read past the number (eight at a time), never past `end`.
KIIP_DETAIL_HOT_INLINE const char* scanPlainDecimal(const char* p, const char* const end, double& value) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    // The shape of most cells, `-?d{1,7}.d*` with at most 19 digits in all, read eight
    // bytes at a time without a branch per character, when the bytes of the longest such
    // number are there to load: the digits and their count are those the loop below
    // finds, so the value is the same. Anything else goes to the loop.
    if (end - p >= 40) {
      const char* q = p;
      const bool negative = *q == '-';
      q += negative ? 1 : 0;
      std::uint64_t w = 0;
      std::memcpy(&w, q, 8);
      std::uint64_t non_digits = nonDigitBytes(w);
      const int whole = std::countr_zero(non_digits) >> 3;  // digits before the point (8: none)
      if (whole > 0 && whole <= 3 && q[whole] == '.') {
        // At most 3 + 16 digits: the decimals as if padded with zeros to 16 (the same
        // number: m 10^(16 - f) / 10^16 = m / 10^f, so every exact conversion gives the
        // same double), from two words read at once, without a loop.
        const char* const point = q + whole;
        std::uint64_t w1 = 0, w2 = 0;
        std::memcpy(&w1, point + 1, 8);
        std::memcpy(&w2, point + 9, 8);
        const std::uint64_t nd1 = nonDigitBytes(w1), nd2 = nonDigitBytes(w2);
        const char* stop = nullptr;
        if (nd1 != 0) {
          stop = point + 1 + (std::countr_zero(nd1) >> 3);
          w1 &= ((nd1 & (0 - nd1)) >> 7) - 1;  // the bytes before the first non-digit
          w2 = 0;
        } else if (nd2 != 0) {
          stop = point + 9 + (std::countr_zero(nd2) >> 3);
          w2 &= ((nd2 & (0 - nd2)) >> 7) - 1;
        }
        if (stop != nullptr) {
          const std::uint64_t m = eightDigitsValue(w << (64 - 8 * whole)) * 10000000000000000u +
                                  eightDigitsValue(w1) * 100000000u + eightDigitsValue(w2);
          return plainDecimalValue(m, 16, negative, value) ? stop : nullptr;
        }
      }
      if (whole > 0 && whole < 8 && q[whole] == '.') {
        std::uint64_t m = eightDigitsValue(w << (64 - 8 * whole));
        int digits = whole, fraction = 0;
        q += whole + 1;
        bool fits = true;
        for (;;) {
          std::memcpy(&w, q, 8);
          non_digits = nonDigitBytes(w);
          if (non_digits == 0) {
            if (digits + 8 > 19) {
              fits = false;
              break;
            }
            m = m * 100000000u + eightDigitsValue(w);
            digits += 8;
            fraction += 8;
            q += 8;
            continue;
          }
          const int n = std::countr_zero(non_digits) >> 3;
          if (n > 0) {
            static constexpr std::uint64_t scale[] = {1u, 10u, 100u, 1000u, 10000u, 100000u,
                                                      1000000u, 10000000u};
            if (digits + n > 19) {
              fits = false;
              break;
            }
            m = m * scale[n] + eightDigitsValue(w << (64 - 8 * n));
            fraction += n;
            q += n;
          }
          break;
        }
        if (fits) return plainDecimalValue(m, fraction, negative, value) ? q : nullptr;
      }
    }
  }
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  std::uint64_t m = 0;
  int digits = 0, fraction = 0;
  bool any = false;
  // One digit into m; false past 19 significant digits (leading zeros are not significant).
  auto take_digit = [&](unsigned d) {
    any = true;
    if (m != 0 || d != 0) {
      if (++digits > 19) return false;
    }
    m = m * 10 + d;
    return true;
  };
  // The integer part, one digit at a time.
  for (; p != end; ++p) {
    const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(*p)) - '0';
    if (d > 9) break;
    if (!take_digit(d)) return nullptr;
  }
  if (p != end && *p == '.') {
    ++p;
    for (; p != end; ++p) {
      // Eight digits at a time once the first significant digit is in (the long tails of
      // round-trip output), while they keep m within 19 digits. Eight digits are all
      // within the number, whatever follows it.
      if (m != 0 && digits <= 11 && end - p >= 8) {
        std::uint64_t eight = 0;
        if (takeEightDigits(p, eight)) {
          m = m * 100000000u + eight;
          digits += 8;
          fraction += 8;
          p += 7;
          continue;
        }
      }
      const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(*p)) - '0';
      if (d > 9) break;
      if (!take_digit(d)) return nullptr;
      ++fraction;
    }
  }
  if (!any) return nullptr;
  return plainDecimalValue(m, fraction, negative, value) ? p : nullptr;
}

/// scanPlainDecimal on all of `s`: true and `value` set when `s` is a plain decimal it
/// converts, false for anything else (the caller falls back to from_chars).
inline bool parsePlainDecimal(std::string_view s, double& value) noexcept {
  const char* const end = s.data() + s.size();
  double v = 0.0;
  if (scanPlainDecimal(s.data(), end, v) != end) return false;
  value = v;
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
