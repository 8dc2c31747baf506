// SPDX-License-Identifier: MIT
// How far the synthetic actor departs from its generous defaults towards a real capture:
// a smaller gym, small marker clusters on stand-offs, limbs with 3 markers, left/right
// asymmetry and a soft-tissue artefact that moves whole clusters with the joints' angles.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kiip/config.hpp"
#include "kiip/synth/body.hpp"

namespace kiip::synth {

/// Bit of limb `l` in a limb mask (Realism::clusterLimbs, Realism::threeMarkerLimbs).
constexpr std::uint32_t limbBit(std::size_t limb) noexcept { return std::uint32_t{1} << limb; }

/// The realism knobs of ActorOptions. Every default leaves the actor as it always was, bit
/// for bit; `harder()` is the preset of issue 12. Lengths in millimetres.
struct Realism {
  /// Every joint's gym angles times this (range and centre: the T-pose stays zero), so the
  /// gym's range of motion is this fraction of the anatomical one. The root's sway and the
  /// performance keep theirs.
  double gymRangeScale = 1.0;
  /// Limbs (limbBit masks) that wear a small rigid cluster instead of anatomical markers
  /// spread along the bone; each cluster's size is drawn in [clusterMinMm, clusterMaxMm].
  std::uint32_t clusterLimbs = 0;
  double clusterMinMm = 30.0;  ///< "across": the largest marker-to-marker distance
  double clusterMaxMm = 80.0;
  double standoffMm = 0.0;     ///< each cluster's markers stand this far off its skin base
  /// 4-marker limbs whose marker absentMarkerInLimb never shows: missing in every frame,
  /// base pose included, as a label of the marker set that the capture never saw.
  std::uint32_t threeMarkerLimbs = 0;
  /// Each long bone (upper and lower arm, upper and lower leg) of the right side is
  /// 1 + e times its left twin's length, |e| drawn in [asymmetry / 2, asymmetry], sign too.
  double asymmetry = 0.0;
  /// Soft-tissue artefact: every cluster limb's markers move together, rigidly, by a
  /// translation of at most artefactMm and a rotation of at most artefactDeg about the
  /// cluster's centre, both smooth, bounded functions of the nearest joint's rotation.
  double artefactMm = 0.0;
  double artefactDeg = 0.0;

  /// The marker a three-marker limb leaves out: its second, index 1 (a long bone's
  /// mid-shaft marker), so that its three others keep the limb's widest spread.
  static constexpr std::size_t absentMarkerInLimb = 1;

  [[nodiscard]] constexpr bool clusters() const noexcept { return clusterLimbs != 0; }
  [[nodiscard]] constexpr bool artefact() const noexcept {
    return clusterLimbs != 0 && (artefactMm > 0.0 || artefactDeg > 0.0);
  }

  /// Issue 12's harder actor: the gym's range a third of the default's; 3-8 cm clusters
  /// on 15 mm stand-offs on every paired limb (clavicles, arms, hands, legs, feet; the
  /// pelvis, thorax and head keep their wide anatomical sets); forearms and shanks with 3
  /// markers; right long bones 1.5-3 % longer or shorter than the left; a 3 mm, 1 degree
  /// cluster artefact. Noise is not part of it (ActorOptions::noiseMm).
  static constexpr Realism harder() noexcept {
    using F = detail::Fb;
    Realism r;
    r.gymRangeScale = 1.0 / 3.0;
    for (std::size_t side = 0; side < 2; ++side) {
      r.clusterLimbs |= limbBit(F::clavicle[side]) | limbBit(F::upper_arm[side]) |
                        limbBit(F::lower_arm[side]) | limbBit(F::hand[side]) |
                        limbBit(F::upper_leg[side]) | limbBit(F::lower_leg[side]) |
                        limbBit(F::foot[side]);
      r.threeMarkerLimbs |= limbBit(F::lower_arm[side]) | limbBit(F::lower_leg[side]);
    }
    r.clusterMinMm = 30.0;
    r.clusterMaxMm = 80.0;
    r.standoffMm = 15.0;
    r.asymmetry = 0.03;
    r.artefactMm = 3.0;
    r.artefactDeg = 1.0;
    return r;
  }

  /// kiip::fail with the reason on a bad combination; set-up.
  void validate() const {
    if (!(gymRangeScale > 0.0 && gymRangeScale <= 1.0))
      fail("synthetic actor: realism.gymRangeScale must be in (0, 1]");
    constexpr std::uint32_t all = (std::uint32_t{1} << detail::Fb::limb_count) - 1;
    if ((clusterLimbs & ~all) != 0 || (threeMarkerLimbs & ~all) != 0)
      fail("synthetic actor: realism limb masks name a limb FullBody does not have");
    if (clusters() && !(clusterMinMm > 0.0 && clusterMinMm <= clusterMaxMm && clusterMaxMm < 500.0))
      fail("synthetic actor: realism cluster sizes must satisfy 0 < min <= max < 500 mm");
    if (!(standoffMm >= 0.0 && standoffMm < 200.0))
      fail("synthetic actor: realism.standoffMm must be in [0, 200) mm");
    for (std::size_t l = 0; l < detail::Fb::limb_count; ++l)
      if ((threeMarkerLimbs & limbBit(l)) != 0 && FullBodyTraits::limbMarkers[l] != 4)
        fail("synthetic actor: realism.threeMarkerLimbs names a limb that has 3 markers already");
    if (!(asymmetry >= 0.0 && asymmetry < 0.3))
      fail("synthetic actor: realism.asymmetry must be in [0, 0.3)");
    if (!(artefactMm >= 0.0 && artefactMm < 100.0 && artefactDeg >= 0.0 && artefactDeg < 30.0))
      fail("synthetic actor: realism artefact must be in [0, 100) mm and [0, 30) degrees");
  }
};

}  // namespace kiip::synth
