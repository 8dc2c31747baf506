// SPDX-License-Identifier: MIT
// Bodies of the C3D writer declared in kiip/io/c3d.hpp: MarkerTrajectories to an Intel
// float C3D image (header, POINT/ANALOG/TRIAL parameters, 3D data), and to a file.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/io/c3d.hpp"
#include "kiip/io/detail/c3d_bytes.hpp"

namespace kiip::io {
namespace detail {

/// Builds the parameter records of the section, each with its next offset.
class C3dParameterWriter {
 public:
  C3dByteWriter out;

  void group(std::int8_t id, std::string_view name) {
    header(static_cast<std::int8_t>(-id), name, 2 + 1);
    out.u8(0);  // no description
  }
  /// Writes a parameter and returns the byte offset of its first data byte.
  std::size_t parameter(std::int8_t id, std::string_view name, std::int8_t type, const std::vector<int>& dims,
                        const std::vector<std::uint8_t>& data) {
    const std::size_t rest = 2 + 1 + 1 + dims.size() + data.size() + 1;
    if (rest > 32767) fail("kiip: C3D parameter " + std::string(name) + " too large to write");
    header(id, name, static_cast<std::int16_t>(rest));
    out.i8(type);
    out.u8(static_cast<std::uint8_t>(dims.size()));
    for (const int d : dims) out.u8(static_cast<std::uint8_t>(d));
    const std::size_t at = out.bytes.size();
    out.bytes.insert(out.bytes.end(), data.begin(), data.end());
    out.u8(0);  // no description
    return at;
  }
  std::size_t int16(std::int8_t id, std::string_view name, std::vector<std::uint16_t> values, bool array = false) {
    C3dByteWriter w;
    for (const auto v : values) w.u16(v);
    return parameter(id, name, 2, array ? std::vector<int>{static_cast<int>(values.size())} : std::vector<int>{},
                     w.bytes);
  }
  void real(std::int8_t id, std::string_view name, float value) {
    C3dByteWriter w;
    w.f32(value);
    parameter(id, name, 4, {}, w.bytes);
  }
  void text(std::int8_t id, std::string_view name, std::string_view value) {
    parameter(id, name, -1, {static_cast<int>(value.size())}, std::vector<std::uint8_t>(value.begin(), value.end()));
  }
  /// A char array [length, count] of space-padded strings.
  void texts(std::int8_t id, std::string_view name, const std::vector<std::string>& values, std::size_t length) {
    std::vector<std::uint8_t> data;
    data.reserve(values.size() * length);
    for (const auto& v : values) {
      data.insert(data.end(), v.begin(), v.end());
      data.insert(data.end(), length - v.size(), static_cast<std::uint8_t>(' '));
    }
    parameter(id, name, -1, {static_cast<int>(length), static_cast<int>(values.size())}, data);
  }
  /// Ends the chain: the last record's next offset becomes 0.
  void finish() {
    if (last_offset_at_ != npos) out.putI16At(last_offset_at_, 0);
  }

 private:
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  void header(std::int8_t id, std::string_view name, std::int16_t next) {
    out.u8(static_cast<std::uint8_t>(name.size()));
    out.i8(id);
    out.text(name);
    last_offset_at_ = out.bytes.size();
    out.i16(next);
  }
  std::size_t last_offset_at_ = npos;
};

/// Writes a list of strings as NAME, NAME2, ... so that no record passes the int16 offset.
inline void writeC3dTextList(C3dParameterWriter& w, std::int8_t id, const std::string& base,
                             const std::vector<std::string>& values, std::size_t length) {
  const std::size_t per = std::min<std::size_t>(255, std::max<std::size_t>(1, 32000 / length));
  std::size_t k = 1;
  for (std::size_t at = 0; at < values.size() || at == 0; at += per, ++k) {
    const std::size_t end = std::min(values.size(), at + per);
    const std::vector<std::string> chunk(values.begin() + static_cast<std::ptrdiff_t>(at),
                                         values.begin() + static_cast<std::ptrdiff_t>(end));
    w.texts(id, k == 1 ? base : base + std::to_string(k), chunk, length);
    if (values.empty()) break;
  }
}

}  // namespace detail

inline std::vector<std::uint8_t> encodeC3d(const MarkerTrajectories& t) {
  using detail::C3dByteWriter;
  const std::size_t markers = t.markerCount();
  const std::size_t frames = t.frameCount();
  if (markers > 65535) fail("kiip: C3D can hold at most 65535 points");
  if (markers > 0 && t.xyz.size() != frames * markers * 3) fail("kiip: MarkerTrajectories xyz size is not frames x markers x 3");
  if (!(std::isfinite(t.rate) && t.rate > 0.0 && t.rate < 3.0e38)) fail("kiip: C3D writer needs a positive frame rate");
  if (t.firstFrame < 0) fail("kiip: C3D frame numbers cannot be negative");
  const std::uint64_t first = static_cast<std::uint64_t>(t.firstFrame);
  const std::uint64_t last = first + frames - 1;  // first - 1 when empty
  if (frames > 0 && last > 0xFFFFFFFFu) fail("kiip: C3D frame numbers must fit in 32 bits");
  std::size_t label_length = 1;
  for (const auto& l : t.labels) label_length = std::max(label_length, l.size());
  if (label_length > 255) fail("kiip: C3D labels are at most 255 characters");

  // Largest coordinate, for a scale that would also serve an int16 conversion.
  double max_abs = 0.0;
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < markers; ++m)
      if (t.valid(f, m)) {
        const Vec3d p = t.point(f, m);
        if (!(p.cwiseAbs().maxCoeff() <= 3.0e38)) fail("kiip: C3D coordinate not representable as float");
        max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
      }
  float scale = -static_cast<float>(max_abs / 32000.0);
  if (!std::isnormal(scale)) scale = -1.0f;

  // Parameters.
  const bool wide = frames > 0 && (last > 0xFFFFu || first > 0xFFFFu);
  detail::C3dParameterWriter pw;
  pw.group(1, "POINT");
  pw.int16(1, "USED", {static_cast<std::uint16_t>(markers)});
  if (frames <= 0xFFFFu) {
    pw.int16(1, "FRAMES", {static_cast<std::uint16_t>(frames)});
  } else {
    pw.real(1, "FRAMES", static_cast<float>(frames));
  }
  const std::size_t data_start_at = pw.int16(1, "DATA_START", {0});
  pw.real(1, "SCALE", scale);
  pw.real(1, "RATE", static_cast<float>(t.rate));
  if (!t.units.empty()) {
    if (t.units.size() > 255) fail("kiip: C3D units are at most 255 characters");
    pw.text(1, "UNITS", t.units);
  }
  detail::writeC3dTextList(pw, 1, "LABELS", t.labels, label_length);
  detail::writeC3dTextList(pw, 1, "DESCRIPTIONS", std::vector<std::string>(markers), 1);
  pw.group(2, "ANALOG");
  pw.int16(2, "USED", {0});
  pw.real(2, "RATE", static_cast<float>(t.rate));
  if (wide) {
    pw.group(3, "TRIAL");
    pw.int16(3, "ACTUAL_START_FIELD", {static_cast<std::uint16_t>(first & 0xFFFFu), static_cast<std::uint16_t>(first >> 16)},
             true);
    pw.int16(3, "ACTUAL_END_FIELD", {static_cast<std::uint16_t>(last & 0xFFFFu), static_cast<std::uint16_t>(last >> 16)},
             true);
  }
  pw.finish();
  const std::size_t section = 4 + pw.out.bytes.size();
  const std::size_t blocks = (section + 511) / 512;
  if (blocks > 255) fail("kiip: C3D parameter section would pass 255 blocks (too many or too long labels)");
  const std::size_t data_block = 2 + blocks + 0;  // header is block 1, parameters from block 2
  pw.out.putU16At(data_start_at, static_cast<std::uint16_t>(data_block));

  C3dByteWriter w;
  w.bytes.reserve(512 * (1 + blocks) + frames * markers * 16);
  // Header (block 1).
  w.u8(2);
  w.u8(0x50);
  w.u16(static_cast<std::uint16_t>(markers));
  w.u16(0);  // analog words per frame
  w.u16(frames == 0 ? 1 : static_cast<std::uint16_t>(first & 0xFFFFu));
  w.u16(frames == 0 ? 0 : wide ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(last));
  w.u16(0);  // max interpolation gap
  w.f32(scale);
  w.u16(static_cast<std::uint16_t>(data_block));
  w.u16(0);  // analog samples per frame
  w.f32(static_cast<float>(t.rate));
  w.padToBlock();
  // Parameter section (blocks 2 ..).
  w.u8(1);
  w.u8(0x50);
  w.u8(static_cast<std::uint8_t>(blocks));
  w.u8(static_cast<std::uint8_t>(C3dProcessor::Intel));
  w.bytes.insert(w.bytes.end(), pw.out.bytes.begin(), pw.out.bytes.end());
  w.padToBlock();
  // 3D data.
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < markers; ++m) {
      if (t.valid(f, m)) {
        const Vec3d p = t.point(f, m);
        w.f32(static_cast<float>(p.x()));
        w.f32(static_cast<float>(p.y()));
        w.f32(static_cast<float>(p.z()));
        w.f32(0.0f);
      } else {
        for (int a = 0; a < 3; ++a) w.f32(0.0f);
        w.f32(-1.0f);
      }
    }
  w.padToBlock();
  return std::move(w.bytes);
}

inline void writeC3d(const std::string& path, const MarkerTrajectories& trajectories) {
  const std::vector<std::uint8_t> bytes = encodeC3d(trajectories);
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (out == nullptr) detail::c3dFail(path, "cannot open for writing");
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), out) == bytes.size();
  const bool closed = std::fclose(out) == 0;
  if (!wrote || !closed) detail::c3dFail(path, "write failed");
}

}  // namespace kiip::io
