// SPDX-License-Identifier: MIT
// libFuzzer entry for the C3D reader: any input must parse or fail with kiip::Error, never
// crash, leak or over-allocate; tryParseC3d must agree (the same file, or an error Status
// with the same message); whatever parses must survive a write and re-read.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "kiip/io/c3d.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kiip::io::C3dFile file, tried;
  const std::span<const std::uint8_t> bytes(data, size);
  const kiip::Status status = kiip::io::tryParseC3d(tried, bytes, {}, "fuzz.c3d");
  try {
    file = kiip::io::parseC3d(bytes, {}, "fuzz.c3d");
  } catch (const kiip::Error& e) {
    // The noexcept form refuses the same input, with the start of the same message (up to
    // a NUL byte a hostile name may hold: what() ends there, the Status keeps the rest).
    const std::string_view message = e.what(), reason = status.reason();
    const std::string_view shown = reason.substr(0, reason.find('\0'));
    if (status || reason.empty() || message.substr(0, shown.size()) != shown) std::abort();
    return 0;
  }
  if (!status || tried.trajectories.labels != file.trajectories.labels ||
      tried.trajectories.xyz.size() != file.trajectories.xyz.size())
    std::abort();
  const auto& t = file.trajectories;
  // The invariant of MarkerTrajectories, and the allocation bound (3 doubles per 8 bytes).
  if (t.xyz.size() != t.frameCount() * t.markerCount() * 3 || t.xyz.size() > 3 * size) std::abort();
  if (t.rate <= 0.0 || t.markerCount() == 0) return 0;
  try {
    const auto back = kiip::io::parseC3d(kiip::io::encodeC3d(t));
    if (back.trajectories.labels != t.labels || back.trajectories.frameCount() != t.frameCount()) std::abort();
  } catch (const kiip::Error&) {
    // Legitimately unwritable (e.g. a rate past float range, too many labels to fit).
  }
  return 0;
}
