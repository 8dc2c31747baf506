// SPDX-License-Identifier: MIT
// Per-frame outputs of the actor solve: one LimbState per limb, one JointState per joint.
#pragma once

#include "kiip/core/quality.hpp"
#include "kiip/core/types.hpp"

namespace kiip {

/// A limb in one frame.
/// - deltaRotation: R_l, the rotation from the base pose to now (docs/mathematics.md, "Limb
/// rotation").
/// - worldOrientation: R_l B_l, the anatomical frame (x along the bone) in the world.
/// - translation: d_l, so that a marker's world position is R_l t_p + d_l.
/// Values are meaningful only when quality == Calculated.
template <class S>
struct LimbState {
  Mat3<S> deltaRotation = Mat3<S>::Identity();
  Mat3<S> worldOrientation = Mat3<S>::Identity();
  Vec3<S> translation = Vec3<S>::Zero();
  Quality quality = Quality::NotCalculated;
  int visibleMarkers = 0;
  S length = S(0);     ///< metres, proximal to distal joint centre (0 for a leaf limb)
  S residual = S(0);   ///< RMS marker residual of the rigid fit, metres
};

/// A joint centre in one frame, in world coordinates (metres).
template <class S>
struct JointState {
  Vec3<S> position = Vec3<S>::Zero();
  Quality quality = Quality::NotCalculated;
};

}  // namespace kiip
