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
#include "kiip/core/status.hpp"
#include "kiip/io/bvh.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/role_detection.hpp"

#if KIIP_USE_EXCEPTIONS
#include <exception>
#endif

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

namespace detail {
/// characterFromBvh's one implementation: Ok with the character in `out`, or the error.
inline Status buildCharacterFromBvh(Character& out, const io::BvhFile& file,
                                    const CharacterFromBvhOptions& options) {
  if (file.joints.empty())
    return Status(StatusCode::InvalidInput, "characterFromBvh: the BVH file has no joints");
  const int frame = options.restFrame;
  if (frame < -1 || (frame >= 0 && static_cast<std::size_t>(frame) >= file.frames))
    return Status(StatusCode::InvalidInput,
                  "characterFromBvh: rest frame " + std::to_string(frame) +
                      " does not exist: the file has " + std::to_string(file.frames) +
                      " frames, so use -1 (the hierarchy's offsets)" +
                      (file.frames > 0 ? " or 0 to " + std::to_string(file.frames - 1)
                                       : std::string()));
  const std::size_t channels = file.channelCount();
  if (frame >= 0 && file.values.size() != file.frames * channels)
    return Status(StatusCode::InvalidInput,
                  "characterFromBvh: the motion table is not frames * channelCount() values");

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
  if (Status status = character.check(); !status) return status;
  out = std::move(character);
  return Status::ok();
}
}  // namespace detail

/// The character of a BVH file: one joint per BVH joint, in file order, with the same names
/// (unsanitised: "mixamorig:Hips" stays) and parents. Each joint's offset and rotation are
/// its rest transform relative to its parent, in the file's units and axes (no conversion:
/// the retargeter aligns the character's axes itself); for the root, the offset is its rest
/// position. With options.restFrame = k, restWorld() equals io::bvhWorldTransforms(file, k).
/// A joint's End Site becomes hasEnd / endOffset.
///
/// Errors (kiip::fail; tryCharacterFromBvh returns them as a Status): a file without
/// joints, a restFrame other than -1 or 0..frames-1 (the message gives the frame count),
/// and a broken hierarchy (Character::check). Allocates.
///
/// **Example**
/// \code
/// auto walk = kiip::io::readBvh("131_01.bvh");
/// kiip::retarget::Character c = kiip::retarget::characterFromBvh(walk, {.restFrame = 0});
/// \endcode
inline Character characterFromBvh(const io::BvhFile& file,
                                  const CharacterFromBvhOptions& options = {}) {
  Character character;
  if (Status status = detail::buildCharacterFromBvh(character, file, options); !status)
    fail(status.reason());
  return character;
}

/// characterFromBvh without exceptions: Ok with the character in `out`, or InvalidInput
/// and `out` unchanged. Works the same with -fno-exceptions (docs/errors.md).
[[nodiscard]] inline Status tryCharacterFromBvh(Character& out, const io::BvhFile& file,
                                                const CharacterFromBvhOptions& options = {}) noexcept {
#if KIIP_USE_EXCEPTIONS
  try {
#endif
    return detail::buildCharacterFromBvh(out, file, options);
#if KIIP_USE_EXCEPTIONS
  } catch (const std::exception& e) {  // an allocation failure: still no exception out
    return Status(StatusCode::InvalidInput, e.what());
  }
#endif
}

/// Reads a BVH file (io::readBvh) and builds its character; see characterFromBvh. Errors
/// name the path.
inline Character readCharacterBvh(const std::string& path,
                                  const CharacterFromBvhOptions& options = {}) {
  return characterFromBvh(io::readBvh(path), options);
}

/// readCharacterBvh without exceptions (ReaderFailed when the file cannot be read).
[[nodiscard]] inline Status tryReadCharacterBvh(Character& out, const std::string& path,
                                                const CharacterFromBvhOptions& options = {}) noexcept {
  io::BvhFile file;
  if (Status status = io::tryReadBvh(file, path); !status) return status;
  return tryCharacterFromBvh(out, file, options);
}

}  // namespace kiip::retarget
