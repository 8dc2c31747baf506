// SPDX-License-Identifier: MIT
// File playback as a reader policy for Kiip<>: a C3D or TRC file, loaded at set-up and
// mapped onto the topology's marker slots by a marker set, streamed as fast as polled or
// paced at its recorded rate. The frame path only converts samples already in memory.
// Set-up errors go through kiip::fail, or come back as a Status from tryOpen / tryMake.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kiip/core/status.hpp"
#include "kiip/io/c3d.hpp"
#include "kiip/io/detail/pacer.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/frames.hpp"
#include "kiip/io/marker_set.hpp"
#include "kiip/io/reader_concept.hpp"
#include "kiip/io/trc.hpp"

namespace kiip::io {

/// Plays MarkerTrajectories (a loaded C3D or TRC) into a Kiip<> pipeline.
/// Class invariant: columns_.size() == markerCount, every column < the file's markers.
template <class S, class Topology>
class FileReader {
 public:
  /// The frames' capacity (a RuntimeTopology's: its frames carry columns.size() markers).
  static constexpr std::size_t markerCount = TopologyTraitsOf<Topology>::markerCapacity;
  using Frame = MarkerFrame<S, markerCount>;

  /// Set-up: `columns` maps each marker slot to a file column (mapMarkers); `axes` says
  /// how the file's axes map onto Kiip's. `paced` plays at the file's rate. Errors
  /// (kiip::fail): those of check(); tryMake is the noexcept form.
  FileReader(MarkerTrajectories trajectories, std::vector<int> columns, AxisMapping axes,
             bool paced = false)
      : FileReader(Unchecked{}, std::move(trajectories), std::move(columns), axes, paced) {
    if (const Status s = check(trajectories_, columns_); !s) fail(s.reason());
  }

  /// The constructor's checks: InvalidInput when the file's units are not mm, cm or m,
  /// the mapping has the wrong size (a RuntimeTopology's: more columns than its capacity),
  /// the frame rate is not positive, or a column is past the file's markers; else Ok.
  /// noexcept, allocation-free.
  [[nodiscard]] static Status check(const MarkerTrajectories& trajectories,
                                    const std::vector<int>& columns) noexcept {
    if (!(trajectories.metresPerUnit() > 0.0))
      return Status::formatted(
          StatusCode::InvalidInput,
          "the file's units '%.*s' are not known to Kiip (expected mm, cm "
          "or m)",
          static_cast<int>(std::min<std::size_t>(trajectories.units.size(), 40)),
          trajectories.units.data());
    if (TopologyTraitsOf<Topology>::isRuntime ? columns.size() > markerCount
                                              : columns.size() != markerCount)
      return Status(StatusCode::InvalidInput, "file reader: the marker mapping has the wrong size");
    if (!(trajectories.rate > 0.0))
      return Status(StatusCode::InvalidInput, "file reader: the file's frame rate is not positive");
    for (const int c : columns)
      if (c >= static_cast<int>(trajectories.markerCount()))
        return Status(StatusCode::InvalidInput,
                      "file reader: the marker mapping names a column the file does not have");
    return Status::ok();
  }

  /// The constructor without exceptions: Ok with the reader in `out`, or check()'s Status
  /// with `out` unchanged. The same with -fno-exceptions (docs/errors.md).
  [[nodiscard]] static Status tryMake(std::optional<FileReader>& out,
                                      MarkerTrajectories trajectories, std::vector<int> columns,
                                      AxisMapping axes, bool paced = false) noexcept {
    if (const Status s = check(trajectories, columns); !s) return s;
    out.emplace(FileReader(Unchecked{}, std::move(trajectories), std::move(columns), axes, paced));
    return Status::ok();
  }

  /// Set-up: loads `path` (.c3d or .trc, by extension) and maps it with `marker_set`
  /// (errors name the missing labels). `up` overrides the file's up axis. Errors
  /// (kiip::fail): those of readC3d or readTrc, mapMarkers and the constructor.
  static FileReader open(const std::string& path, const MarkerSet<Topology>& marker_set,
                         bool paced = false, std::optional<UpAxis> up = std::nullopt) {
    std::optional<FileReader> out;
    detail::ParseError error;
    if (!open(error, out, path, marker_set, paced, up)) fail(error.message());
    return std::move(*out);
  }

  /// open() without exceptions: Ok with the reader in `out`, or the Status of the first
  /// error (ReaderFailed when the file cannot be read, else InvalidInput; open()'s message
  /// cut to Status::kCapacity - 1 characters) with `out` unchanged. The same with
  /// -fno-exceptions (docs/errors.md).
  [[nodiscard]] static Status tryOpen(std::optional<FileReader>& out, const std::string& path,
                                      const MarkerSet<Topology>& marker_set, bool paced = false,
                                      std::optional<UpAxis> up = std::nullopt) noexcept {
    return detail::statusOf([&](detail::ParseError& error) {
      std::optional<FileReader> reader;
      if (!open(error, reader, path, marker_set, paced, up)) return false;
      out = std::move(reader);
      return true;
    });
  }

  ReadResult poll(Frame& frame) noexcept {
    if (next_ >= trajectories_.frameCount()) return ReadResult::End;
    if (!pacer_.due(next_)) return ReadResult::NoData;
    markerFrame(trajectories_, next_++, std::span<const int>(columns_), coordinates_, frame);
    return ReadResult::Frame;
  }
  [[nodiscard]] std::string_view error() const noexcept { return {}; }

  [[nodiscard]] const MarkerTrajectories& trajectories() const noexcept { return trajectories_; }
  [[nodiscard]] const FileCoordinates& coordinates() const noexcept { return coordinates_; }
  /// Index of the frame the next poll returns.
  [[nodiscard]] std::size_t position() const noexcept { return next_; }

 private:
  struct Unchecked {};
  FileReader(Unchecked, MarkerTrajectories trajectories, std::vector<int> columns, AxisMapping axes,
             bool paced) noexcept
      : trajectories_(std::move(trajectories)),
        columns_(std::move(columns)),
        coordinates_{axes, trajectories_.metresPerUnit()},
        pacer_(paced ? trajectories_.rate : 0.0) {}

  /// open()'s load, map and checks, into `out`; false at the first error.
  static bool open(detail::ParseError& error, std::optional<FileReader>& out,
                   const std::string& path, const MarkerSet<Topology>& marker_set, bool paced,
                   std::optional<UpAxis> up) {
    const auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? std::string() : path.substr(dot + 1);
    for (char& ch : ext) ch = static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
    MarkerTrajectories trajectories;
    AxisMapping axes = trcAxisMapping();
    if (ext == "c3d") {
      C3dFile file;
      if (!detail::readC3d(error, file, path, {})) return false;
      axes = c3dAxisMapping(file.info);
      trajectories = std::move(file.trajectories);
    } else if (ext == "trc") {
      if (!detail::readTrc(error, trajectories, path, nullptr)) return false;
    } else {
      return error.with("file reader: '", path, "' is neither .c3d nor .trc");
    }
    if (up) axes = AxisMapping{*up};
    std::vector<int> columns;
    if (!detail::mapMarkers(error, columns, marker_set, trajectories.labels, true)) return false;
    if (const Status s = check(trajectories, columns); !s) return error.with(s.reason());
    out.emplace(FileReader(Unchecked{}, std::move(trajectories), std::move(columns), axes, paced));
    return true;
  }

  MarkerTrajectories trajectories_;
  std::vector<int> columns_;
  FileCoordinates coordinates_;
  kiip::detail::Pacer pacer_;
  std::size_t next_ = 0;
};

}  // namespace kiip::io
