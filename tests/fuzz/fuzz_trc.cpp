// SPDX-License-Identifier: MIT
// libFuzzer target for the TRC reader: any input either parses or fails with kiip::Error,
// tryParseTrc agrees (the same trajectories, or an error Status with the same message),
// and, line by line, the one-pass row parse (detail::parseTrcRowFast) gives what the
// cell-by-cell parse gives whenever it accepts a line, and the in-place number scan gives
// what std::from_chars gives whenever it accepts a number.
#include <kiip/io/trc.hpp>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace {

bool sameBits(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool sameTrajectories(const kiip::io::MarkerTrajectories& a, const kiip::io::MarkerTrajectories& b) {
  if (a.labels != b.labels || a.units != b.units || a.firstFrame != b.firstFrame || !sameBits(a.rate, b.rate) ||
      a.xyz.size() != b.xyz.size())
    return false;
  for (std::size_t i = 0; i < a.xyz.size(); ++i)
    if (!sameBits(a.xyz[i], b.xyz[i])) return false;
  return true;
}

void checkRows(std::string_view text, std::size_t markers) {
  std::vector<std::string> labels;
  for (std::size_t m = 0; m < markers; ++m) labels.push_back("M" + std::to_string(m));
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> fast(3 * markers), slow(3 * markers);
  std::vector<std::string_view> cells;
  kiip::io::detail::LineCursor lines(text);
  std::string_view line;
  while (lines.next(line)) {
    if (line.empty()) continue;
    std::fill(fast.begin(), fast.end(), nan);
    std::fill(slow.begin(), slow.end(), nan);
    std::int64_t fast_frame = 0, slow_frame = 0;
    if (!kiip::io::detail::parseTrcRowFast(line, markers, fast.data(), fast_frame)) continue;
    kiip::io::detail::ParseError error;
    if (!kiip::io::detail::parseTrcRow(error, "fuzz", 1, line, cells, labels, slow.data(), slow_frame) ||
        fast_frame != slow_frame)
      std::abort();
    for (std::size_t i = 0; i < fast.size(); ++i)
      if (!sameBits(fast[i], slow[i])) std::abort();
  }
}

void checkNumbers(std::string_view text) {
  const char* const end = text.data() + text.size();
  for (std::size_t at = 0; at < text.size() && at < 256; ++at) {
    double value = 0.0;
    const char* const stop = kiip::io::detail::scanPlainDecimal(text.data() + at, end, value);
    if (stop == nullptr) continue;
    // What it read is a number from_chars reads the same way, to the same place.
    double reference = 0.0;
    const auto [ptr, ec] = std::from_chars(text.data() + at, stop, reference);
    if (ec != std::errc() || ptr != stop || !sameBits(value, reference)) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  checkRows(text, size > 0 ? data[0] % 7 : 0);
  checkNumbers(text);
  kiip::io::MarkerTrajectories parsed, tried;
  const kiip::Status status = kiip::io::tryParseTrc(tried, text, "fuzz.trc");
  try {
    parsed = kiip::io::parseTrc(text, "fuzz.trc");
  } catch (const kiip::Error& e) {
    const std::string_view message = e.what(), reason = status.reason();
    const std::string_view shown = reason.substr(0, reason.find('\0'));
    if (status || reason.empty() || message.substr(0, shown.size()) != shown) std::abort();
    return 0;
  }
  if (!status || !sameTrajectories(parsed, tried)) std::abort();
  if (parsed.xyz.size() != parsed.frameCount() * parsed.markerCount() * 3) std::abort();
  return 0;
}
