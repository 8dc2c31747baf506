// SPDX-License-Identifier: MIT
// Plain-array copies of the pipeline's outputs, for hosts without Eigen (the original's
// "u" structs). Values are in the host convention; a 3x3 matrix is stored row by row as the
// host writes it (m[3 * row + column]), so a row-vector host gets its own layout.
#pragma once

#include <cstdint>

#include "kiip/retarget/role.hpp"  // SkeletonRole, for addSkeletonJoint

namespace kiip {

struct UserMarker {
  float position[3];  ///< host axes and units
  std::int32_t quality;  ///< MarkerQuality: 0 good, 1 bad, 2 unknown
};

struct UserLimb {
  float deltaRotation[9];     ///< base pose to now
  float worldOrientation[9];  ///< anatomical frame in the world
  float translation[3];
  float length;               ///< host units
  std::int32_t quality;       ///< Quality: 0 calculated, 1 not calculated, 2 impossible, 3 predicted
  std::int32_t visibleMarkers;
};

struct UserJoint {
  float position[3];
  std::int32_t quality;  ///< Quality: 0 calculated, 1 not calculated, 2 impossible, 3 predicted
};

/// Which transform getSkeletonJoints returns: in the world, or relative to the parent joint.
enum class SkeletonSpace : std::uint8_t { World, Local };

}  // namespace kiip
