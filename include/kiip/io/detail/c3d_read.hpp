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

inline C3dFile parseC3d(std::span<const std::uint8_t> bytes, const C3dReadOptions& options, std::string_view name) {
  detail::C3dLayout layout = detail::readC3dLayout(bytes, bytes.size(), options, name);
  C3dFile out;
  out.info = std::move(layout.info);
  out.parameters = std::move(layout.parameters);
  MarkerTrajectories& t = out.trajectories;
  t.rate = out.info.rate;
  t.firstFrame = out.info.firstFrame;
  t.labels = out.info.labels;
  t.units = out.info.units;
  if (t.labels.empty()) return out;  // no points: nothing to decode (frameCount() is 0)
  // readC3dLayout checked that every frame is in `bytes`, so this allocation is bounded
  // by 3 doubles per 8 file bytes at most.
  const detail::C3dFrameFormat& fmt = layout.format;
  const std::size_t frame_bytes = fmt.frameBytes();
  const std::size_t values = fmt.points * 3;
  // Each frame is decoded into a small buffer that stays in cache and then appended, so
  // the large array is written once (not filled with NaN first and overwritten).
  std::vector<double> frame_xyz(values);
  t.xyz.reserve(out.info.frames * values);
  for (std::size_t f = 0; f < out.info.frames; ++f) {
    detail::decodeC3dFrame(fmt, bytes.data() + layout.data_offset + f * frame_bytes, frame_xyz.data());
    t.xyz.insert(t.xyz.end(), frame_xyz.begin(), frame_xyz.end());
  }
  return out;
}

namespace detail {

inline bool seekC3dFile(std::FILE* file, std::uint64_t offset) noexcept {
#if defined(_WIN32)
  return _fseeki64(file, static_cast<long long>(offset), SEEK_SET) == 0;
#else
  return fseeko(file, static_cast<off_t>(offset), SEEK_SET) == 0;
#endif
}

/// Opens `path` for binary reading and returns its size; fails with a clear message.
inline std::uint64_t openC3dFile(const std::string& path, std::FILE*& file) {
  file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) c3dFail(path, "cannot open file");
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
    c3dFail(path, "cannot determine the file size");
  }
  return static_cast<std::uint64_t>(size);
}

/// Reads n bytes at `offset`; fails naming the offset when fewer arrive.
inline void readC3dBytes(std::FILE* file, const std::string& path, std::uint64_t offset, std::uint8_t* to,
                         std::size_t n) {
  if (!seekC3dFile(file, offset) || std::fread(to, 1, n, file) != n)
    c3dFail(path, "read error: " + std::to_string(n) + " bytes at byte " + std::to_string(offset));
}

/// Owns a FILE* for the scope of a reader function.
struct C3dFileGuard {
  std::FILE* file = nullptr;
  ~C3dFileGuard() {
    if (file != nullptr) std::fclose(file);
  }
};

}  // namespace detail

inline C3dFile readC3d(const std::string& path, const C3dReadOptions& options) {
  detail::C3dFileGuard guard;
  const std::uint64_t size = detail::openC3dFile(path, guard.file);
  // Not value-initialised: every byte is overwritten by the read (or the read fails).
  const std::size_t n = static_cast<std::size_t>(size);
  const std::unique_ptr<std::uint8_t[]> bytes = std::make_unique_for_overwrite<std::uint8_t[]>(n);
  if (n > 0) detail::readC3dBytes(guard.file, path, 0, bytes.get(), n);
  std::fclose(guard.file);
  guard.file = nullptr;
  return parseC3d(std::span<const std::uint8_t>(bytes.get(), n), options, path);
}

inline C3dStreamReader::C3dStreamReader(const std::string& path, const C3dReadOptions& options) : path_(path) {
  std::FILE* file = nullptr;
  const std::uint64_t size = detail::openC3dFile(path_, file);
  file_.reset(file);
  // Read just the header and parameter section, growing as c3dPrefixSize asks.
  std::vector<std::uint8_t> prefix;
  while (true) {
    const std::uint64_t need = detail::c3dPrefixSize(prefix, size);
    if (need <= prefix.size()) break;
    const std::size_t had = prefix.size();
    prefix.resize(static_cast<std::size_t>(need));
    detail::readC3dBytes(file_.get(), path_, had, prefix.data() + had, prefix.size() - had);
  }
  detail::C3dLayout layout = detail::readC3dLayout(prefix, size, options, path_);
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
