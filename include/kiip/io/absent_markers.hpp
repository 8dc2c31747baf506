// SPDX-License-Identifier: MIT
// Markers a take does not have: labels of a marker set that are not in the file, or are
// missing (NaN, or zeros read as missing) in every frame. Found before calibration so that
// the run names them instead of failing later with "no base pose". Set-up code.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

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
template <TopologyDescription Topology>
std::vector<AbsentMarker> absentMarkers(const MarkerSet<Topology>& set,
                                        const MarkerTrajectories& trajectories,
                                        bool ignore_prefix = true) {
  using T = TopologyTraits<Topology>;
  std::vector<AbsentMarker> out;
  for (std::size_t l = 0; l < T::limbCount; ++l)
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
template <TopologyDescription Topology>
std::string describeAbsentMarkers(const MarkerSet<Topology>& set,
                                  const std::vector<AbsentMarker>& absent) {
  using T = TopologyTraits<Topology>;
  std::string out;
  for (const AbsentMarker& a : absent) {
    std::size_t lost = 0;
    for (const AbsentMarker& b : absent) lost += b.limb == a.limb ? 1U : 0U;
    const std::size_t keeps = set.labels[a.limb].size() - lost;
    if (!out.empty()) out += '\n';
    out += '\'' + a.label + "' (" + std::string(T::limbName(a.limb)) + ") " +
           (a.inFile ? "is in the file but missing in every frame"
                     : "is not in the file") +
           "; its limb keeps " + std::to_string(keeps) + " of " +
           std::to_string(set.labels[a.limb].size()) + " markers" +
           (keeps >= 3 ? "" : ", fewer than the 3 a rigid fit needs");
  }
  return out;
}

}  // namespace kiip::io
