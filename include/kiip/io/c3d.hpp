// SPDX-License-Identifier: MIT
// C3D files in and out: the reader turns any of the three processor formats (Intel, DEC,
// MIPS), float or scaled-int points, into MarkerTrajectories in the file's own units and
// axes; a streaming reader does the same frame by frame in constant memory; the writer
// produces Intel float files. Hostile input fails with kiip::Error (or, from tryParseC3d
// and tryReadC3d, an error Status, also without exceptions), never a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"
#include "kiip/io/detail/c3d_bytes.hpp"
#include "kiip/io/detail/c3d_frame.hpp"
#include "kiip/io/detail/c3d_info.hpp"
#include "kiip/io/detail/c3d_parameters.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/trajectories.hpp"

namespace kiip::io {

// C3dReadOptions and C3dInfo are defined in kiip/io/detail/c3d_info.hpp.

/// A whole C3D file in memory.
struct C3dFile {
  C3dInfo info;
  /// Positions in the file's units (info.units) and axes; NaN where missing.
  MarkerTrajectories trajectories;
  C3dParameters parameters;

  /// The parameter GROUP:NAME (ASCII case-insensitive), or nullptr.
  [[nodiscard]] const C3dParameter* parameter(std::string_view group, std::string_view name) const noexcept {
    return parameters.find(group, name);
  }
};

/// \brief Parses a C3D image held in memory.
/// \param bytes  the whole file
/// \param name   used at the start of every error message
/// Set-up code: allocates (bounded by a small multiple of bytes.size()); throws
/// kiip::Error through kiip::fail on any malformed input, e.g.
/// "walk.c3d: truncated parameter section at byte 1234".
inline C3dFile parseC3d(std::span<const std::uint8_t> bytes, const C3dReadOptions& options = {},
                 std::string_view name = "<memory>");

/// parseC3d without exceptions: Ok with the file in `out`, or InvalidInput with parseC3d's
/// message (cut to Status::kCapacity - 1 characters) and `out` unchanged. The same with
/// -fno-exceptions (docs/errors.md).
[[nodiscard]] inline Status tryParseC3d(C3dFile& out, std::span<const std::uint8_t> bytes,
                                        const C3dReadOptions& options = {},
                                        std::string_view name = "<memory>") noexcept;

/// \brief Reads and parses a C3D file; errors as parseC3d, prefixed with the path.
///
/// **Example**
/// \code
/// const kiip::io::C3dFile f = kiip::io::readC3d("walk.c3d");
/// const double to_metres = f.trajectories.metresPerUnit();   // 0.001 for "mm"
/// \endcode
inline C3dFile readC3d(const std::string& path, const C3dReadOptions& options = {});

/// readC3d without exceptions, as tryParseC3d (ReaderFailed when the file cannot be
/// opened or read).
[[nodiscard]] inline Status tryReadC3d(C3dFile& out, const std::string& path,
                                       const C3dReadOptions& options = {}) noexcept;

/// Reads a file frame by frame in constant memory: the header and parameter section are
/// parsed on construction (same rules and errors as readC3d), then each next() reads one
/// frame. Class invariant: frameIndex() <= info().frames.
class C3dStreamReader {
 public:
  /// Opens `path`; errors (kiip::fail) as readC3d's.
  explicit C3dStreamReader(const std::string& path, const C3dReadOptions& options = {});

  /// The constructor without exceptions: Ok with the reader in `out`, or readC3d's Status
  /// (ReaderFailed when the file cannot be opened or read, else InvalidInput) with `out`
  /// unchanged. The same with -fno-exceptions. The frame reads below still report a file
  /// cut short through kiip::fail.
  [[nodiscard]] static Status tryOpen(std::optional<C3dStreamReader>& out, const std::string& path,
                                      const C3dReadOptions& options = {}) noexcept;

  [[nodiscard]] const C3dInfo& info() const noexcept { return info_; }
  [[nodiscard]] const C3dParameters& parameters() const noexcept { return parameters_; }

  /// \brief Reads the next frame.
  /// \param positions_in_file_units  info().points entries: positions in info().units, NaN where missing
  /// \param valid                    info().points entries
  /// \return false at the end (outputs untouched). Truncated data fail through kiip::fail.
  /// Allocation-free after construction.
  bool next(std::span<Vec3d> positions_in_file_units, std::span<bool> valid);

  /// \brief Reads the next frame as flat coordinates: point i at xyz[3 i .. 3 i + 2], in
  /// info().units, NaN where missing (the layout of MarkerTrajectories::xyz).
  /// \param xyz  3 * info().points entries
  /// \return false at the end (xyz untouched). Truncated data fail through kiip::fail.
  /// Allocation-free after construction; the file is read in blocks of many frames.
  bool next(std::span<double> xyz);

  /// \brief Reads the next frame's validity only: valid[i] whether point i is present, by
  /// the rules of next() (where next() gives NaN, this gives false), without decoding the
  /// coordinates: for counting gaps.
  /// \param valid  info().points entries
  /// \return false at the end (valid untouched). Truncated data fail through kiip::fail.
  /// Allocation-free after construction.
  bool nextValid(std::span<bool> valid);

  /// Positions the reader so that the next call to next() reads frame `index`
  /// (<= info().frames). Allocation-free.
  void seekFrame(std::size_t index);

  /// Index (0-based) of the frame the next call to next() reads.
  [[nodiscard]] std::size_t frameIndex() const noexcept { return frame_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const noexcept { std::fclose(f); }
  };
  struct Unopened {};
  explicit C3dStreamReader(Unopened) noexcept {}
  /// The constructor's work; false at the first error, recorded in `error`.
  bool open(detail::ParseError& error, const std::string& path, const C3dReadOptions& options);
  /// The bytes of frame frame_, reading the next block when the buffer is used up.
  const std::uint8_t* frameBytes();

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  C3dInfo info_;
  C3dParameters parameters_;
  detail::C3dFrameFormat format_;
  std::uint64_t data_offset_ = 0;
  std::size_t frame_ = 0;
  std::vector<std::uint8_t> buffer_;  // a block of whole frames
  std::size_t buffer_first_ = 0;      // the frame at buffer_[0]
  std::size_t buffer_frames_ = 0;     // frames held in buffer_
  std::vector<double> scratch_;       // one decoded frame, for next(positions, valid)
};

/// \brief Encodes trajectories as an Intel float C3D file image.
/// Valid samples get residual 0, missing ones (any NaN axis) (0, 0, 0) with residual −1.
/// Writes POINT:USED, LABELS (LABELS2, … past 255 points), DESCRIPTIONS, SCALE, RATE,
/// UNITS, DATA_START, FRAMES, X_SCREEN/Y_SCREEN only when given, ANALOG:USED = 0, and
/// TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD whenever the frame numbers pass 65535.
/// Values are stored as float32, so doubles that are floats round-trip bit-identically.
/// Fails (kiip::fail) on labels longer than 255 characters, more than 65535 markers, a
/// non-positive rate, or a parameter section that would pass 255 blocks.
inline std::vector<std::uint8_t> encodeC3d(const MarkerTrajectories& trajectories);

/// \brief encodeC3d, written to `path`; fails (kiip::fail) when the file cannot be written.
inline void writeC3d(const std::string& path, const MarkerTrajectories& trajectories);

}  // namespace kiip::io

#include "kiip/io/detail/c3d_read.hpp"
#include "kiip/io/detail/c3d_write.hpp"
