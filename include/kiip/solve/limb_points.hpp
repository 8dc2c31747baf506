// SPDX-License-Identifier: MIT
// Gathers one limb's template and observed markers from a frame into the fixed-size
// LimbPoints a rotation method fits, and fits them all. Shared by calibration and the
// per-frame solve.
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

/// The rotation method's set-up of one limb's template, `Rotation::Reference<S, N>` where it
/// has one (SvdRotation), else an empty placeholder.
template <class Rotation, class S, int N>
struct RotationReference {
  struct type {};
};
template <class Rotation, class S, int N>
  requires requires { typename Rotation::template Reference<S, N>; }
struct RotationReference<Rotation, S, N> {
  using type = typename Rotation::template Reference<S, N>;
};

/// Fits every limb of `Topology` to a frame, all at once where the rotation method can
/// (Rotation::fitMany, with the templates prepared once per set of templates), else one
/// after another. Fixed-size: never allocates. A RuntimeTopology's unused limb slots have
/// no points (their fits are TooFewPoints).
template <class Rotation, class S, class Topology>
class AllLimbFits {
 public:
  using Traits = TopologyTraitsOf<Topology>;
  using Points = LimbPointsOf<S, Topology>;
  using Fits = std::array<RigidFit<S>, Traits::limbCapacity>;

  explicit AllLimbFits(const Traits& topology = {}) noexcept : topology_(topology) {}

  /// Call whenever the templates change (set-up, not the frame path).
  template <class Templates>
  void setTemplates(const Templates& templates) noexcept {
    if constexpr (requires { Rotation::reference(points_[0]); }) {
      for (std::size_t l = 0; l < topology_.limbCount; ++l) {
        Points& p = points_[l];
        p.size = topology_.limbMarkers[l];
        for (int i = 0; i < p.size; ++i)
          p.reference[static_cast<std::size_t>(i)] =
              templates[static_cast<std::size_t>(topology_.markerOffset[l] + i)].template cast<S>();
        references_[l] = Rotation::reference(p);
      }
    }
  }

  /// Fits every limb of `frame` against `templates` (the ones last given to setTemplates).
  template <class FrameScalar, std::size_t Capacity, class Templates>
  void fit(const MarkerFrame<FrameScalar, Capacity>& frame, const Templates& templates,
           Fits& fits) noexcept {
    for (std::size_t l = 0; l < topology_.limbCount; ++l)
      gatherLimbPoints<Topology, S>(topology_, l, frame, templates, points_[l]);
    if constexpr (requires { Rotation::fitMany(points_, references_, fits); }) {
      Rotation::fitMany(points_, references_, fits);
    } else if constexpr (requires { Rotation::fitMany(points_, fits); }) {
      Rotation::fitMany(points_, fits);
    } else {
      for (std::size_t l = 0; l < topology_.limbCount; ++l) Rotation::fit(points_[l], fits[l]);
    }
  }

  /// The points of the last fit, by limb.
  [[nodiscard]] const std::array<Points, Traits::limbCapacity>& points() const noexcept {
    return points_;
  }

 private:
  [[no_unique_address]] Traits topology_;
  std::array<Points, Traits::limbCapacity> points_{};
  std::array<typename RotationReference<Rotation, S, limbPointCapacity<Topology>>::type,
             Traits::limbCapacity>
      references_{};
};

}  // namespace kiip
