// SPDX-License-Identifier: MIT
// File playback as a reader policy for Kiip<>: a C3D or TRC file, loaded at set-up and
// mapped onto the topology's marker slots by a marker set, streamed as fast as polled or
// paced at its recorded rate. The frame path only converts samples already in memory.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kiip/io/c3d.hpp"
#include "kiip/io/detail/pacer.hpp"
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
  /// how the file's axes map onto Kiip's. `paced` plays at the file's rate.
  FileReader(MarkerTrajectories trajectories, std::vector<int> columns, AxisMapping axes,
             bool paced = false)
      : trajectories_(std::move(trajectories)),
        columns_(std::move(columns)),
        coordinates_(fileCoordinates(trajectories_, axes)),
        pacer_(paced ? trajectories_.rate : 0.0) {
    if (TopologyTraitsOf<Topology>::isRuntime ? columns_.size() > markerCount
                                              : columns_.size() != markerCount)
      fail("file reader: the marker mapping has the wrong size");
    if (!(trajectories_.rate > 0.0)) fail("file reader: the file's frame rate is not positive");
    for (const int c : columns_)
      if (c >= static_cast<int>(trajectories_.markerCount()))
        fail("file reader: the marker mapping names a column the file does not have");
  }

  /// Set-up: loads `path` (.c3d or .trc, by extension) and maps it with `marker_set`
  /// (errors name the missing labels). `up` overrides the file's up axis.
  static FileReader open(const std::string& path, const MarkerSet<Topology>& marker_set,
                         bool paced = false, std::optional<UpAxis> up = std::nullopt) {
    const auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? std::string() : path.substr(dot + 1);
    for (char& ch : ext) ch = static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
    MarkerTrajectories trajectories;
    AxisMapping axes = trcAxisMapping();
    if (ext == "c3d") {
      C3dFile file = readC3d(path);
      axes = c3dAxisMapping(file.info);
      trajectories = std::move(file.trajectories);
    } else if (ext == "trc") {
      trajectories = readTrc(path);
    } else {
      fail("file reader: '" + path + "' is neither .c3d nor .trc");
    }
    if (up) axes = AxisMapping{*up};
    std::vector<int> columns = mapMarkers(marker_set, trajectories.labels);
    return FileReader(std::move(trajectories), std::move(columns), axes, paced);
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
  MarkerTrajectories trajectories_;
  std::vector<int> columns_;
  FileCoordinates coordinates_;
  kiip::detail::Pacer pacer_;
  std::size_t next_ = 0;
};

}  // namespace kiip::io
