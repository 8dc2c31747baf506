// SPDX-License-Identifier: MIT
// Markers a take does not have, for `kiip solve` and `kiip calibrate`: a label of the marker
// set that is not in the file, or is missing in every frame, is dropped from its limb with
// a warning when the limb keeps 3 markers (a RuntimeTopology's set: the skeleton is rebuilt
// with fewer markers there); otherwise the run fails naming the limb and the labels. With a
// loaded calibration the set's topology must stay the calibrated one: the labels the
// calibration dropped (its `# kiip dropped labels:` line) are dropped, and a label still
// absent from the take is a marker missing in every frame.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <kiip/io/absent_markers.hpp>
#include <kiip/io/detail/text_parse.hpp>
#include <kiip/io/marker_set.hpp>

#include "cli.hpp"

namespace kiip::cli {

template <class Topology>
struct TakeMarkers {
  io::MarkerSet<Topology> set;
  std::vector<int> columns;  ///< file column of each marker slot, -1: missing in every frame
};

/// Prints one "warning: ..." line per absent marker, ending with `what`.
template <class Topology>
void warnAbsent(const io::MarkerSet<Topology>& set, const std::vector<io::AbsentMarker>& absent,
                const std::string& where, const char* what) {
  const std::string text = io::describeAbsentMarkers(set, absent);
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::printf("warning: %s%s; %s\n", where.c_str(), text.substr(at, end - at).c_str(), what);
    at = end + 1;
  }
}

/// The marker set and columns for solving `in`: with `calibration_path` (a loaded
/// calibration) as described above, else with the absent markers dropped.
template <class Topology>
TakeMarkers<Topology> takeMarkers(const io::MarkerSet<Topology>& given, const InputFile& in,
                                  const std::optional<std::string>& calibration_path) {
  const std::string where = "'" + in.path + "': ";
  TakeMarkers<Topology> out;
  if (!calibration_path) {
    const std::vector<io::AbsentMarker> absent = io::absentMarkers(given, in.trajectories);
    out.set = io::withoutAbsentMarkers(given, absent, where);
    if (!absent.empty()) warnAbsent(given, absent, where, "dropped from it");
    out.columns = io::mapMarkers(out.set, in.trajectories.labels);
    return out;
  }
  const std::string text = io::detail::readTextFile(*calibration_path);
  const std::vector<io::AbsentMarker> dropped =
      io::markersLabelled(given, io::droppedLabels(text));
  out.set = io::withoutAbsentMarkers(given, dropped, "'" + *calibration_path + "': ");
  const std::vector<io::AbsentMarker> absent = io::absentMarkers(out.set, in.trajectories);
  out.columns = io::mapMarkersAllowingAbsent(out.set, in.trajectories.labels, absent, where);
  if (!absent.empty()) warnAbsent(out.set, absent, where, "missing in every frame of the solve");
  return out;
}

}  // namespace kiip::cli
