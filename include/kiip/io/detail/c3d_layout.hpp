// SPDX-License-Identifier: MIT
// Interpreting a C3D file's header and parameters: where each section is, which
// processor format, how many frames and points, how to decode and how many analog words
// to skip, and the labels, units and screen axes. Header and parameters often disagree
// in real files; the rules for which one wins are here and in docs/formats.md.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/io/detail/c3d_bytes.hpp"
#include "kiip/io/detail/c3d_frame.hpp"
#include "kiip/io/detail/c3d_info.hpp"
#include "kiip/io/detail/c3d_parameters.hpp"

namespace kiip::io::detail {

inline constexpr std::size_t c3d_block = 512;
inline constexpr std::uint8_t c3d_key = 0x50;

/// How many leading bytes of a file of `file_size` bytes the layout needs, given the
/// `available` ones read so far: the header, the parameter section's 4-byte header, then
/// everything up to the end of the parameter section. Never more than file_size. The
/// stream reader calls it until it asks for no more than it has.
[[nodiscard]] inline std::uint64_t c3dPrefixSize(std::span<const std::uint8_t> available,
                                                 std::uint64_t file_size) noexcept {
  const auto cap = [&](std::uint64_t n) { return n < file_size ? n : file_size; };
  if (available.size() < c3d_block) return cap(c3d_block);
  const std::uint64_t pb = available[0];
  if (pb < 2) return cap(c3d_block);
  const std::uint64_t param_at = (pb - 1) * c3d_block;
  if (available.size() < param_at + 4) return cap(param_at + 4);
  const auto proc_byte = available[param_at + 3];
  if (proc_byte < 84 || proc_byte > 86) return cap(param_at + 4);
  const auto proc = static_cast<C3dProcessor>(proc_byte);
  // The section runs to the 3D data when they follow it, or to the end of its declared
  // blocks when that is further (some writers overlap the two); to the end of the file
  // when the data pointer is unusable.
  const std::uint64_t data_block = loadU16(available.data() + 16, proc);
  if (data_block <= pb || (data_block - 1) * c3d_block > file_size) return file_size;
  const std::uint64_t declared_end = param_at + std::uint64_t{available[param_at + 2]} * c3d_block;
  return cap(std::max((data_block - 1) * c3d_block, declared_end));
}

/// The result of reading the header and the parameter section.
struct C3dLayout {
  C3dInfo info;
  C3dParameters parameters;
  C3dFrameFormat format;
  std::uint64_t data_offset = 0;
};

/// Reads the layout from the first bytes of a file (at least c3dPrefixSize of them) into
/// `out` (a default one); false at the first error, recorded in `error`.
inline bool readC3dLayout(ParseError& error, C3dLayout& out, std::span<const std::uint8_t> prefix,
                          std::uint64_t file_size, const C3dReadOptions& options,
                          std::string_view name) {
  C3dInfo& info = out.info;
  std::vector<std::string>& warnings = info.warnings;
  if (file_size == 0) return error.at(name, 0, "empty file (0 bytes)");
  if (file_size < c3d_block || prefix.size() < c3d_block)
    return error.at(name, 0,
                    "truncated header: the file has " + std::to_string(file_size) +
                        " bytes, a C3D header alone has 512");
  if (prefix[1] != c3d_key)
    return error.at(
        name, 0,
        "not a C3D file: header byte 2 is " + std::to_string(prefix[1]) + ", expected 80 (0x50)");
  const std::size_t pb = prefix[0];
  if (pb < 2)
    return error.at(
        name, 0,
        "parameter section pointer (block " + std::to_string(pb) + ") points into the header");
  const std::uint64_t param_at = static_cast<std::uint64_t>(pb - 1) * c3d_block;
  if (param_at + 4 > file_size || param_at + 4 > prefix.size())
    return error.at(name, 0,
                    "parameter section pointer (block " + std::to_string(pb) + ", byte " +
                        std::to_string(param_at) + ") is past the end of the file (" +
                        std::to_string(file_size) + " bytes)");
  const std::uint8_t proc_byte = prefix[static_cast<std::size_t>(param_at) + 3];
  if (proc_byte < 84 || proc_byte > 86)
    return error.at(name, 0,
                    "unknown processor type " + std::to_string(proc_byte) + " at byte " +
                        std::to_string(param_at + 3) + " (expected 84 Intel, 85 DEC or 86 MIPS)");
  const auto proc = static_cast<C3dProcessor>(proc_byte);
  info.processor = c3dProcessorName(proc);
  info.parameterBlock = pb;
  info.parameterBlocks = prefix[static_cast<std::size_t>(param_at) + 2];

  const C3dBytes in(prefix, proc, name, error);
  constexpr const char* hdr = "header";
  // Within the 512 bytes checked above, so these loads only fail if that check is lost.
  std::uint16_t points = 0, analog_words = 0, first_frame = 0, last_frame = 0, gap = 0,
                data_block_word = 0, analog_per_frame = 0;
  double h_scale = 0.0, h_rate = 0.0;
  if (!in.u16(2, c3d_block, hdr, points) || !in.u16(4, c3d_block, hdr, analog_words) ||
      !in.u16(6, c3d_block, hdr, first_frame) || !in.u16(8, c3d_block, hdr, last_frame) ||
      !in.u16(10, c3d_block, hdr, gap) || !in.real(12, c3d_block, hdr, h_scale) ||
      !in.u16(16, c3d_block, hdr, data_block_word) ||
      !in.u16(18, c3d_block, hdr, analog_per_frame) || !in.real(20, c3d_block, hdr, h_rate))
    return false;
  const std::size_t h_points = points;
  const std::size_t h_analog_words = analog_words;
  const std::size_t h_first = first_frame;
  const std::size_t h_last = last_frame;
  info.maxInterpolationGap = gap;
  const std::size_t h_data_block = data_block_word;
  const std::size_t h_analog_per_frame = analog_per_frame;

  const std::uint64_t section_end = c3dPrefixSize(prefix, file_size);
  if (section_end > prefix.size())
    return error.at(
        name, 0,
        "internal: parameter section not read (" + std::to_string(section_end) + " bytes needed)");
  if (!parseParameterSection(in, static_cast<std::size_t>(param_at),
                             static_cast<std::size_t>(section_end), warnings, out.parameters))
    return false;
  const C3dParameters& params = out.parameters;
  const auto find = [&](const char* group, const char* param) { return params.find(group, param); };

  // Points: the header's count sizes the data, so it wins; POINT:USED is checked.
  info.points = h_points;
  if (const auto* used = find("POINT", "USED"); used != nullptr) {
    const auto n = used->count();
    if (n && *n != h_points)
      warn(warnings, "POINT:USED is " + std::to_string(*n) + " but the header says " + std::to_string(h_points) +
                         " points; the header is used");
  }

  // Scale and rate: the header's, which the data were written with (c3d.org's
  // MACsample has a POINT:SCALE 2.6 times too small, its header the right one);
  // POINT:SCALE and POINT:RATE only stand in for an unusable header value.
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double scale = h_scale;
  const C3dParameter* point_scale = find("POINT", "SCALE");
  const double ps = point_scale != nullptr ? point_scale->number().value_or(nan) : nan;
  if (!(std::isfinite(h_scale) && h_scale != 0.0)) {
    if (std::isfinite(ps) && ps != 0.0) {
      warn(warnings, "header scale unusable; POINT:SCALE " + std::to_string(ps) + " is used");
      scale = ps;
    } else {
      return error.at(name, 0, "no usable point scale (header " + std::to_string(h_scale) + ")");
    }
  } else if (std::isfinite(ps) && std::fabs(ps - h_scale) > 1e-6 * std::fabs(h_scale)) {
    warn(warnings, "POINT:SCALE " + std::to_string(ps) + " differs from the header's " + std::to_string(h_scale) +
                       "; the header is used");
  }
  info.scale = scale;
  info.isFloat = scale < 0.0;

  double rate = h_rate;
  const C3dParameter* point_rate = find("POINT", "RATE");
  const double pr = point_rate != nullptr ? point_rate->number().value_or(nan) : nan;
  const bool pr_usable = std::isfinite(pr) && pr > 0.0;
  if (!(std::isfinite(h_rate) && h_rate > 0.0)) {
    rate = pr_usable ? pr : 0.0;
    warn(warnings, pr_usable ? "header frame rate unusable; POINT:RATE " + std::to_string(pr) + " is used"
                             : std::string("no usable frame rate; 0 reported"));
  } else if (pr_usable && std::fabs(pr - h_rate) > 1e-6 * h_rate) {
    warn(warnings, "POINT:RATE " + std::to_string(pr) + " differs from the header's " + std::to_string(h_rate) +
                       "; the header is used");
  }
  info.rate = rate;

  // Where the 3D data start: the header pointer, else POINT:DATA_START.
  const auto usable_block = [&](std::uint64_t block) {
    return block >= 2 && block != pb && (block - 1) * c3d_block <= file_size;
  };
  std::uint64_t data_block = h_data_block;
  if (!usable_block(data_block)) {
    const auto* ds = find("POINT", "DATA_START");
    const auto v = ds != nullptr ? ds->count() : std::nullopt;
    if (!v || !usable_block(*v))
      return error.at(name, 0,
                      "3D data pointer (header block " + std::to_string(h_data_block) +
                          ") is not in the file and POINT:DATA_START gives no usable block");
    warn(warnings, "header 3D data pointer " + std::to_string(h_data_block) + " unusable; POINT:DATA_START " +
                       std::to_string(*v) + " is used");
    data_block = *v;
  } else if (const auto* ds = find("POINT", "DATA_START"); ds != nullptr) {
    const auto v = ds->count();
    if (v && *v != data_block)
      warn(warnings, "POINT:DATA_START " + std::to_string(*v) + " differs from the header's " +
                         std::to_string(data_block) + "; the header is used");
  }
  info.dataStartBlock = data_block;
  out.data_offset = (data_block - 1) * c3d_block;

  // Analog: header word 3 is what is interleaved after each frame's points.
  info.analogSamplesPerFrame = h_analog_words;
  info.analogChannels = h_analog_per_frame > 0 ? h_analog_words / h_analog_per_frame : 0;
  info.analogRate = rate * static_cast<double>(h_analog_per_frame);
  if (const auto* au = find("ANALOG", "USED"); au != nullptr)
    if (const auto n = au->count()) info.analogChannels = *n;
  if (const auto* ar = find("ANALOG", "RATE"); ar != nullptr)
    if (const auto v = ar->number(); v && std::isfinite(*v) && *v >= 0.0) info.analogRate = *v;
  if (h_analog_words == 0 && info.analogChannels > 0 && rate > 0.0 && info.analogRate > 0.0) {
    // A header without analog words but parameters with channels: trust the parameters
    // only when their sample count per frame is a whole number.
    const double per = info.analogRate / rate;
    const double whole = std::round(per);
    if (whole >= 1.0 && std::fabs(per - whole) < 1e-6 && whole * static_cast<double>(info.analogChannels) < 65536.0) {
      info.analogSamplesPerFrame = info.analogChannels * static_cast<std::size_t>(whole);
      warn(warnings, "header has no analog words per frame; ANALOG:USED x ANALOG:RATE/POINT:RATE = " +
                         std::to_string(info.analogSamplesPerFrame) + " used");
    }
  }

  // Frames: the header's 16-bit first/last, extended to 32 bits by TRIAL:ACTUAL_*_FIELD
  // (two 16-bit words, low first) when they agree with the header modulo 65536 or the
  // header saturated at 65535.
  std::uint64_t first = h_first;
  std::uint64_t frames = h_last >= h_first ? h_last - h_first + 1 : 0;
  if (h_last + 1 < h_first)
    warn(warnings, "header last frame " + std::to_string(h_last) + " is before its first frame " +
                       std::to_string(h_first));
  const auto field = [&](const char* pname) -> std::optional<std::uint64_t> {
    const auto* p = find("TRIAL", pname);
    if (p == nullptr || p->type != C3dType::Int16 || p->ints.empty()) return std::nullopt;
    std::uint64_t v = static_cast<std::uint16_t>(p->ints[0]);
    if (p->ints.size() > 1) v |= static_cast<std::uint64_t>(static_cast<std::uint16_t>(p->ints[1])) << 16;
    return v;
  };
  const auto t_start = field("ACTUAL_START_FIELD");
  const auto t_end = field("ACTUAL_END_FIELD");
  if (t_start && t_end && *t_end >= *t_start) {
    const bool start_agrees = (*t_start & 0xFFFFu) == h_first;
    const bool end_agrees = (*t_end & 0xFFFFu) == h_last || h_last == 0xFFFFu;
    if (start_agrees && end_agrees) {
      first = *t_start;
      frames = *t_end - *t_start + 1;
    } else {
      warn(warnings, "TRIAL:ACTUAL_START_FIELD/END_FIELD " + std::to_string(*t_start) + ".." + std::to_string(*t_end) +
                         " disagree with the header's frames " + std::to_string(h_first) + ".." +
                         std::to_string(h_last) + "; the header is used");
    }
  }

  out.format.processor = proc;
  out.format.is_float = info.isFloat;
  out.format.scale = std::fabs(scale);
  out.format.points = info.points;
  out.format.analog_words = info.analogSamplesPerFrame;
  out.format.keep_zero_points = options.keepZeroPoints;
  const std::uint64_t frame_bytes = out.format.frameBytes();
  if (frame_bytes > 0) {
    const std::uint64_t avail = file_size >= out.data_offset ? file_size - out.data_offset : 0;
    if (frames > avail / frame_bytes && options.allowTruncatedData) {
      warn(warnings, "truncated 3D data: " + std::to_string(frames) + " frames declared, " +
                         std::to_string(avail / frame_bytes) + " complete frames read");
      frames = avail / frame_bytes;
    }
    if (frames > avail / frame_bytes)
      return error.at(name, 0,
                      "truncated 3D data: " + std::to_string(frames) + " frames of " +
                          std::to_string(frame_bytes) + " bytes need " +
                          std::to_string(frames * frame_bytes) + " bytes from byte " +
                          std::to_string(out.data_offset) + ", the file has " +
                          std::to_string(avail));
  }
  info.frames = static_cast<std::size_t>(frames);
  info.firstFrame = static_cast<std::int64_t>(first);
  info.lastFrame = static_cast<std::int64_t>(first + frames) - 1;

  // Text parameters.
  const auto first_text = [&](const char* group, const char* pname) -> std::string {
    const auto* p = find(group, pname);
    if (p == nullptr) return {};
    for (auto& s : p->strings())
      if (!s.empty()) return s;
    return {};
  };
  info.units = first_text("POINT", "UNITS");
  if (info.units.empty() && info.points > 0) warn(warnings, "POINT:UNITS absent; units unknown");
  info.xScreen = first_text("POINT", "X_SCREEN");
  info.yScreen = first_text("POINT", "Y_SCREEN");

  // Labels and descriptions: NAME, NAME2, NAME3, ... until there are enough.
  const auto gather = [&](const std::string& base) {
    std::vector<std::string> all;
    for (int k = 1; all.size() < info.points; ++k) {
      const std::string pname = k == 1 ? base : base + std::to_string(k);
      const auto* p = params.find("POINT", pname);
      if (p == nullptr) break;
      auto strings = p->strings();
      if (strings.empty()) break;  // an empty continuation ends the list (and bounds the search)
      for (auto& s : strings) {
        if (all.size() == info.points) break;
        all.push_back(std::move(s));
      }
    }
    return all;
  };
  info.labels = gather("LABELS");
  std::size_t generated = 0;
  for (std::size_t i = 0; i < info.points; ++i) {
    if (i >= info.labels.size()) info.labels.emplace_back();
    if (info.labels[i].empty()) {
      info.labels[i] = "*" + std::to_string(i);
      ++generated;
    }
  }
  if (generated > 0)
    warn(warnings, std::to_string(generated) + " of " + std::to_string(info.points) +
                       " point labels missing or blank; named *<index>");
  info.descriptions = gather("DESCRIPTIONS");
  info.descriptions.resize(info.points);
  return true;
}

}  // namespace kiip::io::detail
