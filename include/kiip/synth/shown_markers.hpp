// SPDX-License-Identifier: MIT
// The synthetic actor as a host would see a take whose three-marker limbs lack a label:
// FullBody rebuilt at run time with only the markers the actor ever shows, and its frames
// narrowed to them, so that the pipeline calibrates and solves it on those markers alone.
#pragma once

#include <array>
#include <cstddef>

#include "kiip/core/marker.hpp"
#include "kiip/synth/actor.hpp"
#include "kiip/topology/presets.hpp"
#include "kiip/topology/runtime.hpp"

namespace kiip::synth {

/// FullBody's limbs and joints (same names, same order) with room for its sizes: a limb
/// that lost a marker has 3.
using ShownTopology = RuntimeTopology<17, 62, 4>;

/// The topology of the markers `actor` shows: FullBody itself when it shows all 62.
/// Set-up (kiip::fail cannot happen: every limb keeps at least 3).
inline ShownTopology shownTopology(const Actor& actor) {
  std::array<LimbSpec, FullBody::limbs.size()> limbs = FullBody::limbs;
  for (std::size_t l = 0; l < limbs.size(); ++l) {
    int shown = 0;
    for (int i = 0; i < FullBodyTraits::limbMarkers[l]; ++i)
      shown += actor.markerShown(static_cast<std::size_t>(FullBodyTraits::markerOffset[l] + i)) ? 1 : 0;
    limbs[l].markers = shown;
  }
  return ShownTopology::from(limbs, FullBody::joints);
}

/// `full` (an Actor frame) with the never-shown markers left out, in the same order;
/// out.count = actor.shownMarkerCount(). noexcept, no allocation.
template <class S>
void shownFrame(const Actor& actor, const MarkerFrame<S, 62>& full,
                MarkerFrame<S, ShownTopology::markerCapacity>& out) noexcept {
  std::size_t n = 0;
  for (std::size_t m = 0; m < Actor::markerCount; ++m)
    if (actor.markerShown(m)) out.markers[n++] = full.markers[m];
  out.count = n;
  out.time = full.time;
}

}  // namespace kiip::synth
