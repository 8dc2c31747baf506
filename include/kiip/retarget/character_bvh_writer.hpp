// SPDX-License-Identifier: MIT
// The retargeted character as a BVH animation: the character's own hierarchy (names made
// valid for BVH, offsets as at rest) and, per frame, every joint's local rotation and the
// root's position from a CharacterPose. Export code; allocates.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/io/bvh.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/character_pose.hpp"

namespace kiip::retarget {

/// Writes a character's retargeted motion. Lengths in the character's units, Kiip's axes
/// (y up), every joint with three rotation channels in `order` and the root also with three
/// position channels. A joint's rest rotation (a character whose rest is not the BVH's
/// zero pose) is part of its local rotation, so a BVH reader's forward kinematics gives
/// CharacterPose::worldPosition.
class CharacterBvhWriter {
 public:
  CharacterBvhWriter(const Character& character, double frame_time,
                     io::BvhRotationOrder order = io::BvhRotationOrder::ZXY)
      : builder_(frame_time), rest_root_(character.joints.at(0).offset) {
    io::BvhFile names;
    for (const CharacterJoint& joint : character.joints) {
      io::BvhJoint j;
      j.name = joint.name;
      names.joints.push_back(j);
    }
    io::sanitizeBvhNames(names);
    for (std::size_t j = 0; j < character.size(); ++j) {
      const CharacterJoint& joint = character.joints[j];
      builder_.addJoint(names.joints[j].name, joint.parent, joint.offset, order);
      if (joint.hasEnd) builder_.setEndSite(static_cast<int>(j), joint.endOffset);
    }
    rotations_.resize(character.size());
  }

  /// Appends one frame. `pose` must come from a Retargeter of the same character.
  template <class S>
  void addFrame(const CharacterPose<S>& pose) {
    for (std::size_t j = 0; j < rotations_.size(); ++j)
      rotations_[j] = Eigen::Quaterniond(pose.localRotation[j].template cast<double>());
    builder_.addFrame(pose.localTranslation[0].template cast<double>() - rest_root_, rotations_);
  }

  [[nodiscard]] const io::BvhFile& file() const noexcept { return builder_.file(); }
  [[nodiscard]] io::BvhFile take() noexcept { return builder_.take(); }

 private:
  io::BvhBuilder builder_;
  Vec3d rest_root_;
  std::vector<Eigen::Quaterniond> rotations_;
};

}  // namespace kiip::retarget
