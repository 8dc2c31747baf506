// SPDX-License-Identifier: MIT
// CharacterPose: the retargeter's per-frame output, every character joint's local and world
// transform with a quality flag, plus each foot's contact state. Sized once at set-up.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "kiip/core/quality.hpp"
#include "kiip/core/types.hpp"
#include "kiip/retarget/foot_phase.hpp"

namespace kiip::retarget {

template <class S>
struct FootState {
  bool contact = false;       ///< the actor's foot is on the floor (a pivot or flat)
  FootPhase phase = FootPhase::Swing;  ///< which: heel pivot, flat, toe pivot (or swing)
  S planting = S(0);          ///< 0 free ... 1 pinned (blends in and out)
  Vec3<S> pin = Vec3<S>::Zero();  ///< where the character's ankle is pinned, world (along
                                  ///< the floor: its height follows the free foot)
};

/// Joint j's local transform is (localRotation[j], localTranslation[j]) in its parent's
/// frame (for the root: the world); its world transform is (worldRotation[j],
/// worldPosition[j]). Lengths in the character's units, Kiip's axes (y up).
/// quality[j] is Calculated when every actor limb that drives j was solved this frame;
/// otherwise j holds its last driven orientation (NotCalculated).
template <class S>
struct CharacterPose {
  std::vector<Mat3<S>> localRotation;
  std::vector<Vec3<S>> localTranslation;
  std::vector<Mat3<S>> worldRotation;
  std::vector<Vec3<S>> worldPosition;
  std::vector<Quality> quality;
  std::array<FootState<S>, 2> feet{};  ///< [0] left, [1] right
  double time = 0.0;                   ///< of the actor frame, seconds

  CharacterPose() = default;
  /// Set-up: sized for `joints` joints, every transform the identity.
  explicit CharacterPose(std::size_t joints)
      : localRotation(joints, Mat3<S>::Identity()),
        localTranslation(joints, Vec3<S>::Zero()),
        worldRotation(joints, Mat3<S>::Identity()),
        worldPosition(joints, Vec3<S>::Zero()),
        quality(joints, Quality::NotCalculated) {}

  [[nodiscard]] std::size_t size() const noexcept { return quality.size(); }
};

}  // namespace kiip::retarget
