// SPDX-License-Identifier: MIT
// Markers a take does not have: labels of a marker set that are not in the file, or are
// missing (NaN, or zeros read as missing) in every frame. Found before calibration so that
// the run names them instead of failing later with "no base pose"; a limb that keeps 3 or
// more markers without them goes on without them (withoutAbsentMarkers, or a column of -1:
// mapMarkersAllowingAbsent), a limb that keeps fewer is an error naming it. Set-up code.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"

#include "kiip/io/detail/text_parse.hpp"
#include "kiip/io/marker_set.hpp"
#include "kiip/io/trajectories.hpp"

namespace kiip::io {

struct AbsentMarker {
  std::size_t limb = 0;   ///< topology limb index
  std::size_t marker = 0; ///< the marker's index within the limb
  std::string label;
  bool inFile = false;    ///< true: a column exists but holds no sample in any frame
};

/// Every label of `set` that `trajectories` lacks or never samples, limb by limb.
/// Matching as mapMarkers (exact, then after a "Subject:" prefix when `ignore_prefix`).
template <KiipTopology Topology>
std::vector<AbsentMarker> absentMarkers(const MarkerSet<Topology>& set,
                                        const MarkerTrajectories& trajectories,
                                        bool ignore_prefix = true) {
  std::vector<AbsentMarker> out;
  for (std::size_t l = 0; l < set.topology.limbCount; ++l)
    for (std::size_t m = 0; m < set.labels[l].size(); ++m) {
      const std::string_view want = detail::trim(set.labels[l][m]);
      int column = -1;
      for (std::size_t c = 0; c < trajectories.labels.size() && column < 0; ++c)
        if (detail::trim(trajectories.labels[c]) == want) column = static_cast<int>(c);
      for (std::size_t c = 0; c < trajectories.labels.size() && column < 0 && ignore_prefix; ++c) {
        const std::string_view have = detail::trim(trajectories.labels[c]);
        const std::size_t colon = have.rfind(':');
        if (colon != std::string_view::npos && detail::trim(have.substr(colon + 1)) == want)
          column = static_cast<int>(c);
      }
      bool sampled = false;
      for (std::size_t f = 0; column >= 0 && f < trajectories.frameCount() && !sampled; ++f)
        sampled = trajectories.valid(f, static_cast<std::size_t>(column));
      if (!sampled) out.push_back({l, m, std::string(want), column >= 0});
    }
  return out;
}

/// One line per absent marker: what is missing, and how many markers its limb keeps without
/// its absent ones: "'SACR' (lower_torso) is in the file but missing in every frame; its
/// limb keeps 4 of 5 markers" or "...; its limb keeps 2 of 3 markers, fewer than the 3 a
/// rigid fit needs".
template <KiipTopology Topology>
std::string describeAbsentMarkers(const MarkerSet<Topology>& set,
                                  const std::vector<AbsentMarker>& absent) {
  std::string out;
  for (const AbsentMarker& a : absent) {
    std::size_t lost = 0;
    for (const AbsentMarker& b : absent) lost += b.limb == a.limb ? 1U : 0U;
    const std::size_t keeps = set.labels[a.limb].size() - lost;
    if (!out.empty()) out += '\n';
    out += '\'' + a.label + "' (" + std::string(set.topology.limbName(a.limb)) + ") " +
           (a.inFile ? "is in the file but missing in every frame"
                     : "is not in the file") +
           "; its limb keeps " + std::to_string(keeps) + " of " +
           std::to_string(set.labels[a.limb].size()) + " markers" +
           (keeps >= 3 ? "" : ", fewer than the 3 a rigid fit needs");
  }
  return out;
}

/// Fails (kiip::fail) when a limb keeps fewer than 3 markers without its absent ones,
/// naming the limb and each absent label: "limb 'thigh_l' keeps 2 of 5 markers without
/// 'LF04' (not in the file), 'LF05' (missing in every frame); a rigid fit needs 3".
/// `where` prefixes the message ("'walk.c3d': ").
template <KiipTopology Topology>
void checkAbsentMarkers(const MarkerSet<Topology>& set, const std::vector<AbsentMarker>& absent,
                        std::string_view where = {}) {
  for (std::size_t l = 0; l < set.topology.limbCount; ++l) {
    std::string names;
    std::size_t lost = 0;
    for (const AbsentMarker& a : absent)
      if (a.limb == l) {
        if (!names.empty()) names += ", ";
        names += '\'';
        names += a.label;
        names += a.inFile ? "' (missing in every frame)" : "' (not in the file)";
        ++lost;
      }
    const std::size_t keeps = set.labels[l].size() - lost;
    if (lost > 0 && keeps < 3)
      fail(std::string(where) + "limb '" + std::string(set.topology.limbName(l)) + "' keeps " +
           std::to_string(keeps) + " of " + std::to_string(set.labels[l].size()) +
           " markers without " + names + "; a rigid fit needs 3");
  }
}

/// `set` without the `absent` labels: a RuntimeTopology's set whose topology has that many
/// fewer markers on those limbs (names, joints and hinges kept). Fails as
/// checkAbsentMarkers does when a limb would keep fewer than 3; a compile-time topology's
/// limbs cannot lose markers, so any absent label is then an error naming it.
template <KiipTopology Topology>
MarkerSet<Topology> withoutAbsentMarkers(const MarkerSet<Topology>& set,
                                         const std::vector<AbsentMarker>& absent,
                                         std::string_view where = {}) {
  using Traits = TopologyTraitsOf<Topology>;
  if (absent.empty()) return set;
  checkAbsentMarkers(set, absent, where);
  if constexpr (!Traits::isRuntime) {
    fail(std::string(where) + describeAbsentMarkers(set, absent).substr(
             0, describeAbsentMarkers(set, absent).find('\n')) +
         "; the marker set's topology puts a fixed number of markers on each limb: give the "
         "marker set 'joint' lines (its own skeleton) to go on without it");
  } else {
    const Traits& t = set.topology;
    MarkerSet<Topology> out;
    out.source = set.source;
    // The names outlive the specs: copied, since make() reads them while `out` is rebuilt.
    std::vector<std::string> limb_names, joint_names;
    for (std::size_t l = 0; l < t.limbCount; ++l) limb_names.emplace_back(t.limbName(l));
    for (std::size_t j = 0; j < t.jointCount; ++j) joint_names.emplace_back(t.jointName(j));
    std::vector<LimbSpec> limbs;
    for (std::size_t l = 0; l < t.limbCount; ++l) {
      for (std::size_t m = 0; m < set.labels[l].size(); ++m) {
        bool gone = false;
        for (const AbsentMarker& a : absent) gone = gone || (a.limb == l && a.marker == m);
        if (!gone) out.labels[l].push_back(set.labels[l][m]);
      }
      limbs.push_back({limb_names[l], static_cast<int>(out.labels[l].size())});
    }
    std::vector<JointSpec> joints;
    for (std::size_t j = 0; j < t.jointCount; ++j)
      joints.push_back({joint_names[j], limb_names[static_cast<std::size_t>(t.jointParent[j])],
                        limb_names[static_cast<std::size_t>(t.jointChild[j])], t.jointHinge[j]});
    const Status status = Traits::make(limbs, joints, out.topology);
    if (!status) fail(std::string(where) + "topology: " + std::string(status.reason()));
    return out;
  }
}

/// As mapMarkers, but an `absent` label gets column -1 (its marker missing in every frame)
/// instead of being an error; fails as checkAbsentMarkers when a limb keeps fewer than 3
/// (unless `check_limbs` is false: one calibration trial of several may lack a limb).
/// For a solve with a loaded calibration, whose topology must stay the calibrated one.
template <KiipTopology Topology>
std::vector<int> mapMarkersAllowingAbsent(const MarkerSet<Topology>& set,
                                          const std::vector<std::string>& file_labels,
                                          const std::vector<AbsentMarker>& absent,
                                          std::string_view where = {}, bool check_limbs = true) {
  if (check_limbs) checkAbsentMarkers(set, absent, where);
  MarkerSet<Topology> present = set;
  // A stand-in label for the absent ones, so that mapMarkers checks every other label
  // (missing, ambiguous) as usual; its column is replaced by -1.
  std::vector<std::string> labels = file_labels;
  const std::string stand_in = "\x01kiip absent marker";
  labels.push_back(stand_in);
  for (const AbsentMarker& a : absent) present.labels[a.limb][a.marker] = stand_in;
  // Each stand-in would be ambiguous with the others only through their equal labels:
  // number them.
  for (std::size_t i = 0; i < absent.size(); ++i) {
    const std::string label = stand_in + " " + std::to_string(i);
    present.labels[absent[i].limb][absent[i].marker] = label;
    labels.push_back(label);
  }
  std::vector<int> column = mapMarkers(present, labels);
  for (const AbsentMarker& a : absent)
    column[static_cast<std::size_t>(set.topology.markerOffset[a.limb]) + a.marker] = -1;
  return column;
}

/// The comment line a calibration file carries for the labels its marker set lost
/// (`# kiip dropped labels: SACR LF05`, written through saveCalibration's comment as
/// droppedLabelsLine gives it), and its reader: labels listed there are dropped from the
/// marker set before the calibration is loaded, so that the set's topology is the
/// calibrated one.
inline constexpr std::string_view droppedLabelsKey = "kiip dropped labels:";

inline std::vector<std::string> droppedLabels(std::string_view calibration_text) {
  std::vector<std::string> out;
  std::size_t at = 0;
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (at < calibration_text.size()) {
    std::size_t end = calibration_text.find('\n', at);
    if (end == std::string_view::npos) end = calibration_text.size();
    std::string_view line = calibration_text.substr(at, end - at);
    at = end + 1;
    if (line.empty() || line.front() != '#') continue;
    line.remove_prefix(1);
    while (!line.empty() && blank(line.front())) line.remove_prefix(1);
    if (line.substr(0, droppedLabelsKey.size()) != droppedLabelsKey) continue;
    line.remove_prefix(droppedLabelsKey.size());
    // Labels are written quoted when they hold blanks.
    for (;;) {
      while (!line.empty() && blank(line.front())) line.remove_prefix(1);
      if (line.empty()) break;
      if (line.front() == '"') {
        std::size_t close = line.find('"', 1);
        if (close == std::string_view::npos) close = line.size();
        out.emplace_back(line.substr(1, close - 1));
        line.remove_prefix(std::min(close + 1, line.size()));
        continue;
      }
      std::size_t stop = 0;
      while (stop < line.size() && !blank(line[stop])) ++stop;
      out.emplace_back(line.substr(0, stop));
      line.remove_prefix(stop);
    }
  }
  return out;
}

/// The dropped-labels comment for `absent` (without the '#' and line break), "" when none.
inline std::string droppedLabelsLine(const std::vector<AbsentMarker>& absent) {
  if (absent.empty()) return {};
  std::string out(droppedLabelsKey);
  for (const AbsentMarker& a : absent) {
    out += ' ';
    if (detail::isBareLabel(a.label)) {
      out += a.label;
    } else {
      out += '"';
      out += a.label;
      out += '"';
    }
  }
  return out;
}

/// The markers of `set` whose labels are in `labels` (as AbsentMarker, inFile false).
template <KiipTopology Topology>
std::vector<AbsentMarker> markersLabelled(const MarkerSet<Topology>& set,
                                          const std::vector<std::string>& labels) {
  std::vector<AbsentMarker> out;
  for (std::size_t l = 0; l < set.topology.limbCount; ++l)
    for (std::size_t m = 0; m < set.labels[l].size(); ++m)
      for (const std::string& label : labels)
        if (detail::trim(set.labels[l][m]) == label) out.push_back({l, m, label, false});
  return out;
}

}  // namespace kiip::io
