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

void check(const std::string& text) {
  double fast = 7.0, slow = 7.0;
  const bool a = kiip::io::detail::parseDouble(text, fast);
  const bool b = reference(text, slow);
  const bool same = a == b && (!a || std::bit_cast<std::uint64_t>(fast) == std::bit_cast<std::uint64_t>(slow) ||
                               (std::isnan(fast) && std::isnan(slow)));
  if (!same && ++mismatches <= 10) BOOST_ERROR("'" << text << "': " << a << " " << fast << " vs " << b << " " << slow);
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
}

BOOST_AUTO_TEST_SUITE_END()
