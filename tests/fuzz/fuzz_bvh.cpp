// SPDX-License-Identifier: MIT
// libFuzzer target for the BVH reader: any input either parses or fails with kiip::Error,
// tryParseBvh agrees (the same file, or an error Status with the same message), and
// whatever parses survives forward kinematics and an encode/parse round trip.
#include <kiip/io/bvh.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  kiip::io::BvhFile file, tried;
  const kiip::Status status = kiip::io::tryParseBvh(tried, text, "fuzz.bvh");
  try {
    file = kiip::io::parseBvh(text, "fuzz.bvh");
  } catch (const kiip::Error& e) {
    // The noexcept form refuses the same input, with the start of the same message (up to
    // a NUL byte a hostile name may hold: what() ends there, the Status keeps the rest).
    const std::string_view message = e.what(), reason = status.reason();
    const std::string_view shown = reason.substr(0, reason.find('\0'));
    if (status || reason.empty() || message.substr(0, shown.size()) != shown) std::abort();
    return 0;
  }
  if (!status || tried.values != file.values || tried.joints.size() != file.joints.size())
    std::abort();
  if (file.values.size() != file.frames * file.channelCount()) std::abort();
  if (file.frames > 0) {
    (void)kiip::io::bvhWorldTransforms(file, 0);
    (void)kiip::io::bvhWorldTransforms(file, file.frames - 1);
  }
  kiip::io::sanitizeBvhNames(file);
  std::string encoded;
  try {
    encoded = kiip::io::encodeBvh(file);
  } catch (const kiip::Error&) {
    return 0;  // e.g. a frame time the writer refuses; never a crash
  }
  // The writer's output must always read back, with the same shape.
  const kiip::io::BvhFile back = kiip::io::parseBvh(encoded, "fuzz-roundtrip.bvh");
  if (back.joints.size() != file.joints.size() || back.frames != file.frames) std::abort();
  if (kiip::io::encodeBvh(back) != encoded) std::abort();
  return 0;
}
