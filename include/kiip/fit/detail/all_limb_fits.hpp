// SPDX-License-Identifier: MIT
// Calibration's fitter: gathers every limb of a frame against a set of templates and fits
// them all (fitLimbs), keeping the gathered points and the templates' References between
// frames. Fixed-size: never allocates.
#pragma once

#include <array>
#include <cstddef>

#include "kiip/core/marker.hpp"
#include "kiip/fit/fit_limbs.hpp"
#include "kiip/fit/limb_points.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::detail {

/// Fits every limb of `Topology` to a frame, all at once where the rotation method can
/// (Rotation::fitMany, with the templates prepared once per set of templates), else one
/// after another. A RuntimeTopology's unused limb slots have no points (their fits are
/// TooFewPoints).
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
    if constexpr (hasRotationReference<Rotation, S, limbPointCapacity<Topology>>) {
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
    fitLimbs<Rotation>(points_, references_, fits);
  }

  /// The points of the last fit, by limb.
  [[nodiscard]] const std::array<Points, Traits::limbCapacity>& points() const noexcept {
    return points_;
  }

 private:
  [[no_unique_address]] Traits topology_;
  std::array<Points, Traits::limbCapacity> points_{};
  RotationReferences<Rotation, S, limbPointCapacity<Topology>, Traits::limbCapacity> references_{};
};

}  // namespace kiip::detail
