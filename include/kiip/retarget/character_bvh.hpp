// SPDX-License-Identifier: MIT
// A character from a BVH file's hierarchy: the joints, their rest transforms (the offsets,
// or one frame's pose), End Sites, and roles found from the names. Set-up code, run once
// before retargeting.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "kiip/config.hpp"
#include "kiip/io/bvh.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/role_detection.hpp"

namespace kiip::retarget {

/// How characterFromBvh builds the rest pose and the roles.
struct CharacterFromBvhOptions {
  /// -1: the rest is the hierarchy's offsets with zero rotations (the usual bind pose of a
  /// BVH). k >= 0: the rest is frame k's pose, every joint's rotation and position channels
  /// included (for files whose hierarchy pose is not a usable bind pose).
  int restFrame = -1;
  /// Find the roles from the names (detectRoles); false leaves every role None, for a
  /// mapping file (applyRoleMap) to set.
  bool detectRoles = true;
};

/// The character of a BVH file: one joint per BVH joint, in file order, with the same names
/// (unsanitised: "mixamorig:Hips" stays) and parents. Each joint's offset and rotation are
/// its rest transform relative to its parent, in the file's units and axes (no conversion:
/// the retargeter aligns the character's axes itself); for the root, the offset is its rest
/// position. With options.restFrame = k, restWorld() equals io::bvhWorldTransforms(file, k).
/// A joint's End Site becomes hasEnd / endOffset.
///
/// Errors (kiip::fail): a file without joints, a restFrame other than -1 or 0..frames-1
/// (the message gives the frame count), and a broken hierarchy (Character::validate).
/// Allocates.
///
/// **Example**
/// \code
/// auto walk = kiip::io::readBvh("131_01.bvh");
/// kiip::retarget::Character c = kiip::retarget::characterFromBvh(walk, {.restFrame = 0});
/// \endcode
inline Character characterFromBvh(const io::BvhFile& file,
                                  const CharacterFromBvhOptions& options = {}) {
  if (file.joints.empty()) fail("characterFromBvh: the BVH file has no joints");
  const int frame = options.restFrame;
  if (frame < -1 || (frame >= 0 && static_cast<std::size_t>(frame) >= file.frames))
    fail("characterFromBvh: rest frame " + std::to_string(frame) + " does not exist: the file has " +
         std::to_string(file.frames) + " frames, so use -1 (the hierarchy's offsets)" +
         (file.frames > 0 ? " or 0 to " + std::to_string(file.frames - 1) : std::string()));
  const std::size_t channels = file.channelCount();
  if (frame >= 0 && file.values.size() != file.frames * channels)
    fail("characterFromBvh: the motion table is not frames * channelCount() values");

  Character character;
  character.joints.reserve(file.joints.size());
  const double* values =
      frame >= 0 ? file.values.data() + static_cast<std::size_t>(frame) * channels : nullptr;
  for (const io::BvhJoint& bvh : file.joints) {
    CharacterJoint joint;
    joint.name = bvh.name;
    joint.parent = bvh.parent;
    if (values != nullptr) {
      const Eigen::Isometry3d local = io::bvhLocalTransform(bvh, values);
      values += bvh.channels.size();
      joint.offset = local.translation();
      joint.rotation = local.linear();
    } else {
      joint.offset = bvh.offset;
      joint.rotation = Mat3d::Identity();
    }
    joint.hasEnd = bvh.endSite;
    joint.endOffset = bvh.endOffset;
    character.joints.push_back(std::move(joint));
  }
  if (options.detectRoles) retarget::detectRoles(character);
  character.validate();
  return character;
}

/// Reads a BVH file (io::readBvh) and builds its character; see characterFromBvh. Errors
/// name the path.
inline Character readCharacterBvh(const std::string& path,
                                  const CharacterFromBvhOptions& options = {}) {
  return characterFromBvh(io::readBvh(path), options);
}

}  // namespace kiip::retarget
