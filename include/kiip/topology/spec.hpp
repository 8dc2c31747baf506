// SPDX-License-Identifier: MIT
// The pieces a topology is written with: a limb (name, marker count) and a joint (name,
// parent limb, child limb). A topology is a struct with two constexpr arrays of them.
#pragma once

#include <string_view>

namespace kiip {

/// A rigid segment that carries markers.
struct LimbSpec {
  std::string_view name;  ///< snake_case, unique in the topology
  int markers = 0;        ///< markers on this limb; at least 3
};

/// A joint joins exactly two limbs: the parent (closer to the root) and the child.
/// Limbs are named, not numbered, so that a topology reads like its drawing.
struct JointSpec {
  std::string_view name;    ///< snake_case, unique in the topology
  std::string_view parent;  ///< name of the parent limb
  std::string_view child;   ///< name of the child limb
  /// One rotation axis (a knee, an elbow): calibration then fixes the centre along that
  /// axis rather than following noise there. Optional; a ball joint by default.
  bool hinge = false;
};

}  // namespace kiip
