// SPDX-License-Identifier: MIT
// Fits every limb of a frame with a rotation method: the one place that chooses between the
// method's many-limbs-at-once form (Rotation::fitMany, with or without the templates'
// prepared References) and one fit after another. Calibration and the per-frame solve both
// call it.
#pragma once

#include <array>
#include <cstddef>

#include "kiip/rotation/concept.hpp"

namespace kiip {

namespace detail {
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
}  // namespace detail

/// Per-limb References of `Rotation` for limbs of up to N points (empty placeholders for a
/// method without them).
template <class Rotation, class S, int N, std::size_t Count>
using RotationReferences =
    std::array<typename detail::RotationReference<Rotation, S, N>::type, Count>;

/// Whether `Rotation` prepares a limb's template once (`Rotation::reference(points)`).
template <class Rotation, class S, int N>
inline constexpr bool hasRotationReference =
    requires(const LimbPoints<S, N>& points) { Rotation::reference(points); };

/// fits[l] = the rigid fit of points[l], for every limb at once where the rotation method
/// can (Rotation::fitMany overlaps the limbs' iterations; given `references`, made by
/// Rotation::reference from the same template points, a limb with every point visible skips
/// centring them), else one limb after another. noexcept, never allocates.
template <class Rotation, class S, int N, std::size_t Count>
void fitLimbs(const std::array<LimbPoints<S, N>, Count>& points,
              const RotationReferences<Rotation, S, N, Count>& references,
              std::array<RigidFit<S>, Count>& fits) noexcept {
  if constexpr (requires { Rotation::fitMany(points, references, fits); }) {
    Rotation::fitMany(points, references, fits);
  } else if constexpr (requires { Rotation::fitMany(points, fits); }) {
    Rotation::fitMany(points, fits);
  } else {
    for (std::size_t l = 0; l < Count; ++l) Rotation::fit(points[l], fits[l]);
  }
}

}  // namespace kiip
