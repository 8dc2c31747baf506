// SPDX-License-Identifier: MIT
// The limb fits' input: one limb's template and observed markers gathered from a frame into
// the fixed-size LimbPoints a rotation method fits. Below calibration and the per-frame
// solve, which both fit every limb of every frame they see.
#pragma once

#include <array>
#include <cstddef>

#include "kiip/core/marker.hpp"
#include "kiip/rotation/concept.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

/// Slots for the largest limb's markers: every rigid fit of markers alone uses these. (A
/// fit that adds neighbouring joints uses the solver's larger RescuePoints.)
template <class Topology>
inline constexpr int limbPointCapacity = TopologyTraitsOf<Topology>::limbMarkerCapacity;

template <class S, class Topology>
using LimbPointsOf = LimbPoints<S, limbPointCapacity<Topology>>;

/// Fills `points` with limb `limb`'s markers: reference from `templates` (indexed by marker),
/// observed from `frame`, visible where the frame's marker is visible. Converts scalars, so
/// that calibration can fit float frames in double. Never allocates.
template <class Topology, class S, class FrameScalar, std::size_t Capacity, class Templates>
void gatherLimbPoints(const TopologyTraitsOf<Topology>& topology, std::size_t limb,
                      const MarkerFrame<FrameScalar, Capacity>& frame, const Templates& templates,
                      LimbPointsOf<S, Topology>& points) noexcept {
  const int first = topology.markerOffset[limb];
  const int count = topology.limbMarkers[limb];
  points.size = count;
  for (int i = 0; i < count; ++i) {
    const auto m = static_cast<std::size_t>(first + i);
    const auto slot = static_cast<std::size_t>(i);
    const Marker<FrameScalar>& marker = frame.markers[m];
    points.reference[slot] = templates[m].template cast<S>();
    points.visible[slot] = m < frame.count && marker.visible();
    points.observed[slot] = marker.position.template cast<S>();
  }
}

}  // namespace kiip
