// SPDX-License-Identifier: MIT
// Left/right asymmetry of the synthetic actor's body: each long bone of the right side
// lengthened or shortened by a few percent against its left twin, the joints and markers
// beyond it carried along. Set-up code on a Body (synth/body.hpp).
#pragma once

#include <array>
#include <cstddef>

#include "kiip/core/types.hpp"
#include "kiip/synth/body.hpp"
#include "kiip/synth/rng.hpp"

namespace kiip::synth {

/// Right-side long bones, proximal to distal: each with the joints and limbs beyond it.
struct AsymmetricBone {
  std::size_t limb, proximal, distal;
};

/// The four long bones whose right/left length ratio the asymmetry sets, in the order
/// rightToLeftRatio() numbers them: upper arm, lower arm, upper leg, lower leg.
inline constexpr std::array<AsymmetricBone, 4> asymmetric_bones{{
    {detail::Fb::upper_arm[1], detail::Fb::shoulder[1], detail::Fb::elbow[1]},
    {detail::Fb::lower_arm[1], detail::Fb::elbow[1], detail::Fb::wrist[1]},
    {detail::Fb::upper_leg[1], detail::Fb::hip[1], detail::Fb::knee[1]},
    {detail::Fb::lower_leg[1], detail::Fb::knee[1], detail::Fb::ankle[1]},
}};

/// The drawn right/left length ratio of asymmetric bone `i`: 1 + e, |e| uniform in
/// [asymmetry / 2, asymmetry), its sign a coin toss; exactly 1 without asymmetry.
inline double rightToLeftRatio(std::size_t i, double asymmetry, const CounterRng& rng) noexcept {
  if (asymmetry == 0.0) return 1.0;
  const double size = rng.uniform(0.5 * asymmetry, asymmetry, Stream::Realism, 1, i, 0);
  return rng.uniform(Stream::Realism, 1, i, 1) < 0.5 ? 1.0 - size : 1.0 + size;
}

/// Scales each right long bone of `body` by its ratio: the distal joint moves along the
/// bone; the bone's own markers move in proportion to how far along it they sit, and every
/// joint and marker beyond it moves with the distal joint, so every other limb keeps its
/// shape. The left side and the centre line are untouched. Set-up; no effect at 0.
inline void applyAsymmetry(Body& body, double asymmetry, const CounterRng& rng) {
  if (asymmetry == 0.0) return;
  using detail::Fb;
  // What lies beyond each bone's distal joint, on the right side (limb_count: none).
  constexpr std::size_t none = Fb::limb_count;
  const std::array<std::array<std::size_t, 2>, 4> beyond_limbs{{
      {Fb::lower_arm[1], Fb::hand[1]}, {Fb::hand[1], none},
      {Fb::lower_leg[1], Fb::foot[1]}, {Fb::foot[1], none}}};
  const std::array<std::size_t, 4> beyond_joint{Fb::wrist[1], none, Fb::ankle[1], none};
  auto markers_of = [](std::size_t limb) {
    const auto first = static_cast<std::size_t>(FullBodyTraits::markerOffset[limb]);
    return std::array<std::size_t, 2>{first,
                                      first + static_cast<std::size_t>(FullBodyTraits::limbMarkers[limb])};
  };
  for (std::size_t i = 0; i < asymmetric_bones.size(); ++i) {
    const AsymmetricBone& bone = asymmetric_bones[i];
    const Vec3d proximal = body.joints[bone.proximal];
    const Vec3d axis = body.joints[bone.distal] - proximal;
    const Vec3d shift = (rightToLeftRatio(i, asymmetry, rng) - 1.0) * axis;
    const auto own = markers_of(bone.limb);
    for (std::size_t m = own[0]; m < own[1]; ++m) {
      const double along = (body.markers[m] - proximal).dot(axis) / axis.squaredNorm();
      body.markers[m] += along * shift;
    }
    body.joints[bone.distal] += shift;
    if (beyond_joint[i] != none) body.joints[beyond_joint[i]] += shift;
    for (const std::size_t l : beyond_limbs[i]) {
      if (l == none) continue;
      const auto range = markers_of(l);
      for (std::size_t m = range[0]; m < range[1]; ++m) body.markers[m] += shift;
    }
  }
}

}  // namespace kiip::synth
