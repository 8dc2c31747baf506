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
/// after another.
template <class Rotation, class S, class Topology>
class AllLimbFits {
 public:
  using Traits = TopologyTraits<Topology>;
  using Points = LimbPointsOf<S, Topology>;
  using Fits = std::array<RigidFit<S>, Traits::limbCount>;

  /// Call whenever the templates change (set-up, not the frame path).
  template <class Templates>
  void setTemplates(const Templates& templates) noexcept {
    if constexpr (hasRotationReference<Rotation, S, limbPointCapacity<Topology>>) {
      for (std::size_t l = 0; l < Traits::limbCount; ++l) {
        Points& p = points_[l];
        p.size = Traits::limbMarkers[l];
        for (int i = 0; i < p.size; ++i)
          p.reference[static_cast<std::size_t>(i)] =
              templates[static_cast<std::size_t>(Traits::markerOffset[l] + i)].template cast<S>();
        references_[l] = Rotation::reference(p);
      }
    }
  }

  /// Fits every limb of `frame` against `templates` (the ones last given to setTemplates).
  template <class FrameScalar, std::size_t Capacity, class Templates>
  void fit(const MarkerFrame<FrameScalar, Capacity>& frame, const Templates& templates,
           Fits& fits) noexcept {
    for (std::size_t l = 0; l < Traits::limbCount; ++l)
      gatherLimbPoints<Topology, S>(l, frame, templates, points_[l]);
    fitLimbs<Rotation>(points_, references_, fits);
  }

  /// The points of the last fit, by limb.
  [[nodiscard]] const std::array<Points, Traits::limbCount>& points() const noexcept {
    return points_;
  }

 private:
  std::array<Points, Traits::limbCount> points_{};
  RotationReferences<Rotation, S, limbPointCapacity<Topology>, Traits::limbCount> references_{};
};

}  // namespace kiip::detail
