// SPDX-License-Identifier: MIT
// The text readers' number parser (detail::parseDouble) takes an exact fast path for
// plain decimals; it must give what std::from_chars gives, bit for bit, on every input:
// shortest round-trip output of random doubles and floats, fixed-point text with any
// number of decimals, values next to halfway points between doubles, and junk.
#include <boost/test/unit_test.hpp>

#include <kiip/io/detail/text_parse.hpp>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <system_error>

namespace {

// from_chars itself, with parseDouble's handling of a leading '+'.
bool reference(std::string_view s, double& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+' || s.front() == ' ') return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

int mismatches = 0;
int scan_mismatches = 0;
std::mt19937_64 terminator_rng(3);

// scanPlainDecimal as the TRC row parser calls it: the number in place in a longer text,
// here followed by a terminator and then digits (which must not be read as part of it),
// so that its eight-byte path runs on short numbers too. Whatever it accepts must be what
// from_chars gives, and it must accept exactly what parsePlainDecimal (the same scan on
// the number alone, byte by byte for short ones) accepts.
void checkInPlace(const std::string& text) {
  static const char terminators[] = {'\t', '\n', '\r', ' ', 'x', 'e', '.', '-', '+', '\0'};
  const char terminator = terminators[terminator_rng() % sizeof terminators];
  std::string buffer = text;
  buffer += terminator;
  buffer += "1234567890123456789012345678901234567890123456789";
  const char* const cell_end = buffer.data() + text.size();
  double value = 7.0;
  const char* const stop = kiip::io::detail::scanPlainDecimal(buffer.data(), buffer.data() + buffer.size(), value);
  double alone = 7.0;
  const bool plain = kiip::io::detail::parsePlainDecimal(text, alone);
  bool ok = true;
  if (stop == cell_end) {
    double slow = 7.0;
    ok = reference(text, slow) && std::bit_cast<std::uint64_t>(value) == std::bit_cast<std::uint64_t>(slow) && plain &&
         std::bit_cast<std::uint64_t>(alone) == std::bit_cast<std::uint64_t>(slow);
  } else {
    // A terminator that can continue a number ('.' after digits, a digit) may be taken
    // in; otherwise the scan did not accept the text as a whole number.
    const bool can_continue = terminator == '.' || (terminator >= '0' && terminator <= '9');
    ok = !plain || can_continue;
  }
  if (!ok && ++scan_mismatches <= 10)
    BOOST_ERROR("in place '" << text << "' + '" << terminator << "': stop at " << (stop == nullptr ? -1 : stop - buffer.data())
                             << ", value " << value << ", alone " << plain << " " << alone);
}

void check(const std::string& text) {
  double fast = 7.0, slow = 7.0;
  const bool a = kiip::io::detail::parseDouble(text, fast);
  const bool b = reference(text, slow);
  const bool same = a == b && (!a || std::bit_cast<std::uint64_t>(fast) == std::bit_cast<std::uint64_t>(slow) ||
                               (std::isnan(fast) && std::isnan(slow)));
  if (!same && ++mismatches <= 10) BOOST_ERROR("'" << text << "': " << a << " " << fast << " vs " << b << " " << slow);
  checkInPlace(text);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(number_parse)

BOOST_AUTO_TEST_CASE(fast_path_agrees_with_from_chars_bit_for_bit) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  char buffer[64];
  for (int i = 0; i < 300000; ++i) {
    // Magnitudes from 1e-8 to 1e8, as marker coordinates in m, mm or um would be.
    const double v = unit(rng) * std::pow(10.0, static_cast<double>(static_cast<int>(rng() % 17) - 8));
    auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    check(std::string(buffer, r.ptr));
    r = std::to_chars(buffer, buffer + sizeof buffer, static_cast<double>(static_cast<float>(v)));
    check(std::string(buffer, r.ptr));
    r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, static_cast<int>(rng() % 24));
    check(std::string(buffer, r.ptr));
    // Halfway between two adjacent doubles, printed exactly (fixed, enough digits), and a
    // digit either side of it: where a double rounding would go wrong.
    const double next = std::nextafter(v, 2.0 * v + 1.0);
    const long double mid = (static_cast<long double>(v) + static_cast<long double>(next)) / 2.0L;
    std::snprintf(buffer, sizeof buffer, "%.25Lf", mid);
    std::string text(buffer);
    check(text);
    for (std::size_t cut = 12; cut < text.size(); cut += 3) check(text.substr(0, cut));
  }
  for (const char* text : {"0", "-0", "0.0", "-0.0", ".5", "5.", ".", "-", "", "+1", "++1", "1e5", "1E-3",
                           "nan", "inf", "-inf", "1.2.3", "12a", " 1", "0000000000000000000001.5",
                           "9007199254740993", "18446744073709551615", "18446744073709551616",
                           "9999999999999999999", "0.0000000000000000000000000001", "123456789012345678.9",
                           "1.7976931348623157e308", "4.9e-324", "-9223372036854775808"})
    check(text);
  BOOST_TEST(mismatches == 0);
  BOOST_TEST(scan_mismatches == 0);
}

// The shapes of TRC cells one by one: every integer-part length (the eight-byte path
// takes 1 to 7 digits), every digit count up to and past 19, signs, -0, leading zeros,
// 17-digit mantissas past 2^53 (the reciprocal division) and values next to halfway
// points between doubles, each checked whole and in place.
BOOST_AUTO_TEST_CASE(cells_of_every_shape_agree_with_from_chars) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200000; ++i) {
    const int whole = static_cast<int>(rng() % 9);       // 0..8 integer digits
    const int fraction = static_cast<int>(rng() % 24);   // 0..23 decimals
    std::string text;
    if (rng() % 2 == 0) text += '-';
    for (int d = 0; d < whole; ++d) text += static_cast<char>('0' + (d == 0 && rng() % 4 != 0 ? 1 + rng() % 9 : rng() % 10));
    if (fraction > 0 || rng() % 8 == 0) text += '.';
    for (int d = 0; d < fraction; ++d) text += static_cast<char>('0' + rng() % 10);
    check(text);
  }
  // Doubles just either side of the midpoint between two neighbours, printed with up to
  // 19 significant digits: the rounding direction decides.
  std::uniform_real_distribution<double> unit(1.0, 10.0);
  char buffer[64];
  for (int i = 0; i < 100000; ++i) {
    const double v = unit(rng) * std::pow(10.0, static_cast<double>(static_cast<int>(rng() % 8) - 2));
    const long double mid = (static_cast<long double>(v) + static_cast<long double>(std::nextafter(v, 1e300))) / 2.0L;
    for (int digits : {17, 18, 19}) {
      std::snprintf(buffer, sizeof buffer, "%.*Lg", digits, mid);
      check(buffer);
    }
  }
  for (const char* text : {"0.5", "-0.5", "-0", "-0.0", "0.0000000000000000000000", "00000001.25", "1234567.1234567",
                           "12345678.1", "9007199254740993.0", "9007199254740992.5", "1.8446744073709551615",
                           "18446744073709551615.0", "9999999999999999999.9", "0.9999999999999999999",
                           "0.00000000000000000000000001", "123.456787109375", "-7.0000000000000000001"})
    check(text);
  BOOST_TEST(mismatches == 0);
  BOOST_TEST(scan_mismatches == 0);
}

BOOST_AUTO_TEST_SUITE_END()
