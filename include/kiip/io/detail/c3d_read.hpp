// SPDX-License-Identifier: MIT
// Bodies of the C3D readers declared in kiip/io/c3d.hpp: the in-memory parser, the file
// reader, and the constant-memory streaming reader. The 3D data are decoded a frame at a
// time by one loop per format (decodeC3dFrame) and the file is read in large blocks, so
// that reading runs at the speed of memory rather than of per-value calls.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/io/c3d.hpp"
#include "kiip/io/detail/c3d_layout.hpp"

namespace kiip::io {

namespace detail {

/// parseC3d's parse, into `out` (a default one); false at the first error.
inline bool parseC3d(ParseError& error, C3dFile& out, std::span<const std::uint8_t> bytes,
                     const C3dReadOptions& options, std::string_view name) {
  C3dLayout layout;
  if (!readC3dLayout(error, layout, bytes, bytes.size(), options, name)) return false;
  out.info = std::move(layout.info);
  out.parameters = std::move(layout.parameters);
  MarkerTrajectories& t = out.trajectories;
  t.rate = out.info.rate;
  t.firstFrame = out.info.firstFrame;
  t.labels = out.info.labels;
  t.units = out.info.units;
  if (t.labels.empty()) return true;  // no points: nothing to decode (frameCount() is 0)
  // readC3dLayout checked that every frame is in `bytes`, so this allocation is bounded
  // by 3 doubles per 8 file bytes at most.
  const C3dFrameFormat& fmt = layout.format;
  const std::size_t frame_bytes = fmt.frameBytes();
  const std::size_t values = fmt.points * 3;
  // Each frame is decoded into a small buffer that stays in cache and then appended, so
  // the large array is written once (not filled with NaN first and overwritten).
  std::vector<double> frame_xyz(values);
  t.xyz.reserve(out.info.frames * values);
  for (std::size_t f = 0; f < out.info.frames; ++f) {
    decodeC3dFrame(fmt, bytes.data() + layout.data_offset + f * frame_bytes, frame_xyz.data());
    t.xyz.insert(t.xyz.end(), frame_xyz.begin(), frame_xyz.end());
  }
  return true;
}

inline bool seekC3dFile(std::FILE* file, std::uint64_t offset) noexcept {
#if defined(_WIN32)
  return _fseeki64(file, static_cast<long long>(offset), SEEK_SET) == 0;
#else
  return fseeko(file, static_cast<off_t>(offset), SEEK_SET) == 0;
#endif
}

/// Opens `path` for binary reading and sets its size; false (ReaderFailed) with a clear
/// message when it cannot.
inline bool openC3dFile(ParseError& error, const std::string& path, std::FILE*& file,
                        std::uint64_t& file_size) {
  file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return error.io(path, ": cannot open file");
#if defined(_WIN32)
  const bool at_end = _fseeki64(file, 0, SEEK_END) == 0;
  const long long size = at_end ? _ftelli64(file) : -1;
#else
  const bool at_end = fseeko(file, 0, SEEK_END) == 0;
  const off_t size = at_end ? ftello(file) : -1;
#endif
  if (size < 0 || !seekC3dFile(file, 0)) {
    std::fclose(file);
    file = nullptr;
    return error.io(path, ": cannot determine the file size");
  }
  file_size = static_cast<std::uint64_t>(size);
  return true;
}

/// Reads n bytes at `offset`; false (ReaderFailed) naming the offset when fewer arrive.
inline bool readC3dBytes(ParseError& error, std::FILE* file, const std::string& path,
                         std::uint64_t offset, std::uint8_t* to, std::size_t n) {
  if (!seekC3dFile(file, offset) || std::fread(to, 1, n, file) != n)
    return error.io(path, ": read error: ", n, " bytes at byte ", offset);
  return true;
}

/// Owns a FILE* for the scope of a reader function.
struct C3dFileGuard {
  std::FILE* file = nullptr;
  ~C3dFileGuard() {
    if (file != nullptr) std::fclose(file);
  }
};

/// readC3d's read and parse, into `out` (a default one); false at the first error.
inline bool readC3d(ParseError& error, C3dFile& out, const std::string& path,
                    const C3dReadOptions& options) {
  C3dFileGuard guard;
  std::uint64_t size = 0;
  if (!openC3dFile(error, path, guard.file, size)) return false;
  // Not value-initialised: every byte is overwritten by the read (or the read fails).
  const std::size_t n = static_cast<std::size_t>(size);
  const std::unique_ptr<std::uint8_t[]> bytes = std::make_unique_for_overwrite<std::uint8_t[]>(n);
  if (n > 0 && !readC3dBytes(error, guard.file, path, 0, bytes.get(), n)) return false;
  std::fclose(guard.file);
  guard.file = nullptr;
  return parseC3d(error, out, std::span<const std::uint8_t>(bytes.get(), n), options, path);
}

}  // namespace detail

inline C3dFile parseC3d(std::span<const std::uint8_t> bytes, const C3dReadOptions& options,
                        std::string_view name) {
  return detail::valueOrFail(C3dFile(), [&](detail::ParseError& error, C3dFile& file) {
    return detail::parseC3d(error, file, bytes, options, name);
  });
}

inline Status tryParseC3d(C3dFile& out, std::span<const std::uint8_t> bytes,
                          const C3dReadOptions& options, std::string_view name) noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, C3dFile& file) {
    return detail::parseC3d(error, file, bytes, options, name);
  });
}

inline C3dFile readC3d(const std::string& path, const C3dReadOptions& options) {
  return detail::valueOrFail(C3dFile(), [&](detail::ParseError& error, C3dFile& file) {
    return detail::readC3d(error, file, path, options);
  });
}

inline Status tryReadC3d(C3dFile& out, const std::string& path,
                         const C3dReadOptions& options) noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, C3dFile& file) {
    return detail::readC3d(error, file, path, options);
  });
}

inline C3dStreamReader::C3dStreamReader(const std::string& path, const C3dReadOptions& options) {
  detail::ParseError error;
  if (!open(error, path, options)) fail(error.message());
}

inline Status C3dStreamReader::tryOpen(std::optional<C3dStreamReader>& out, const std::string& path,
                                       const C3dReadOptions& options) noexcept {
  return detail::statusOf([&](detail::ParseError& error) {
    C3dStreamReader reader{Unopened{}};
    if (!reader.open(error, path, options)) return false;
    out.emplace(std::move(reader));
    return true;
  });
}

inline bool C3dStreamReader::open(detail::ParseError& error, const std::string& path,
                                  const C3dReadOptions& options) {
  path_ = path;
  std::FILE* file = nullptr;
  std::uint64_t size = 0;
  if (!detail::openC3dFile(error, path_, file, size)) return false;
  file_.reset(file);
  // Read just the header and parameter section, growing as c3dPrefixSize asks.
  std::vector<std::uint8_t> prefix;
  while (true) {
    const std::uint64_t need = detail::c3dPrefixSize(prefix, size);
    if (need <= prefix.size()) break;
    const std::size_t had = prefix.size();
    prefix.resize(static_cast<std::size_t>(need));
    if (!detail::readC3dBytes(error, file_.get(), path_, had, prefix.data() + had,
                              prefix.size() - had))
      return false;
  }
  detail::C3dLayout layout;
  if (!detail::readC3dLayout(error, layout, prefix, size, options, path_)) return false;
  info_ = std::move(layout.info);
  parameters_ = std::move(layout.parameters);
  format_ = layout.format;
  data_offset_ = layout.data_offset;
  // Blocks of about 256 KiB of whole frames (at least one): few reads, and the block
  // stays in the cache while it is decoded.
  const std::size_t frame_bytes = format_.frameBytes();
  if (frame_bytes > 0) {
    std::size_t block_frames = (std::size_t{1} << 18) / frame_bytes;
    if (block_frames == 0) block_frames = 1;
    if (block_frames > info_.frames) block_frames = info_.frames;
    buffer_.resize(block_frames * frame_bytes);
  }
  scratch_.resize(format_.points * 3);
  return true;
}

inline const std::uint8_t* C3dStreamReader::frameBytes() {
  const std::size_t frame_bytes = format_.frameBytes();
  if (frame_ < buffer_first_ || frame_ >= buffer_first_ + buffer_frames_) {
    const std::size_t capacity = buffer_.size() / frame_bytes;
    const std::size_t left = info_.frames - frame_;
    const std::size_t want = left < capacity ? left : capacity;
    const std::uint64_t at = data_offset_ + static_cast<std::uint64_t>(frame_) * frame_bytes;
    buffer_frames_ = 0;
    const std::size_t got = detail::seekC3dFile(file_.get(), at)
                                ? std::fread(buffer_.data(), 1, want * frame_bytes, file_.get())
                                : 0;
    buffer_first_ = frame_;
    buffer_frames_ = got / frame_bytes;
    if (buffer_frames_ == 0)
      detail::c3dFail(path_, "truncated 3D data: frame " + std::to_string(frame_) + " at byte " + std::to_string(at));
  }
  return buffer_.data() + (frame_ - buffer_first_) * frame_bytes;
}

inline bool C3dStreamReader::next(std::span<double> xyz) {
  if (frame_ >= info_.frames) return false;
  if (xyz.size() != format_.points * 3)
    detail::c3dFail(path_, "next() needs " + std::to_string(format_.points * 3) + " coordinates, got " +
                               std::to_string(xyz.size()));
  if (format_.points > 0) detail::decodeC3dFrame(format_, frameBytes(), xyz.data());
  ++frame_;
  return true;
}

inline bool C3dStreamReader::next(std::span<Vec3d> positions_in_file_units, std::span<bool> valid) {
  if (frame_ >= info_.frames) return false;
  if (positions_in_file_units.size() != format_.points || valid.size() != format_.points)
    detail::c3dFail(path_, "next() needs spans of " + std::to_string(format_.points) + " points, got " +
                               std::to_string(positions_in_file_units.size()) + " and " +
                               std::to_string(valid.size()));
  if (!next(std::span<double>(scratch_))) return false;
  for (std::size_t i = 0; i < format_.points; ++i) {
    const double* p = scratch_.data() + 3 * i;
    positions_in_file_units[i] = Vec3d(p[0], p[1], p[2]);
    valid[i] = p[0] == p[0];  // decodeC3dFrame gives NaN on all three axes or none
  }
  return true;
}

inline bool C3dStreamReader::nextValid(std::span<bool> valid) {
  if (frame_ >= info_.frames) return false;
  if (valid.size() != format_.points)
    detail::c3dFail(path_, "nextValid() needs " + std::to_string(format_.points) + " entries, got " +
                               std::to_string(valid.size()));
  if (format_.points > 0) detail::decodeC3dValidity(format_, frameBytes(), valid.data());
  ++frame_;
  return true;
}

inline void C3dStreamReader::seekFrame(std::size_t index) {
  if (index > info_.frames)
    detail::c3dFail(path_, "seekFrame(" + std::to_string(index) + ") past the last frame (" +
                               std::to_string(info_.frames) + " frames)");
  frame_ = index;
}

}  // namespace kiip::io
