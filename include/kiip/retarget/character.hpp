// SPDX-License-Identifier: MIT
// The character to retarget onto: a joint hierarchy with rest (bind) transforms, each joint
// with a semantic role. Set-up data, built from a BVH file, a mapping file or by the host;
// the retargeter reads it once and keeps what the frame path needs.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"
#include "kiip/retarget/role.hpp"

namespace kiip::retarget {

/// One joint of a character, in the character's own axes and units.
struct CharacterJoint {
  std::string name;
  int parent = -1;                          ///< an earlier joint; -1 for the root
  SkeletonRole role = SkeletonRole::None;
  Vec3d offset = Vec3d::Zero();             ///< rest translation from the parent, parent's frame
  Mat3d rotation = Mat3d::Identity();       ///< rest rotation relative to the parent
  bool hasEnd = false;                      ///< a leaf with an end point (a BVH End Site)
  Vec3d endOffset = Vec3d::Zero();          ///< that end point, in this joint's frame
};

/// A character. Class invariant (checked by check(), and by validate() which fails on it):
/// joints[0] is the only root, every other joint's parent is an earlier joint, every
/// rotation is a rotation matrix, and each role other than Spine, Neck and None is carried
/// by one joint at most.
struct Character {
  std::vector<CharacterJoint> joints;

  [[nodiscard]] std::size_t size() const noexcept { return joints.size(); }

  /// The joint with this name, or -1.
  [[nodiscard]] int find(std::string_view name) const noexcept {
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].name == name) return static_cast<int>(j);
    return -1;
  }
  /// The first joint (closest to the root, in joint order) with this role, or -1.
  [[nodiscard]] int findRole(SkeletonRole role) const noexcept {
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].role == role) return static_cast<int>(j);
    return -1;
  }
  /// Every joint with this role, in joint order (for a chain: from the hips up).
  [[nodiscard]] std::vector<int> findAll(SkeletonRole role) const {
    std::vector<int> out;
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].role == role) out.push_back(static_cast<int>(j));
    return out;
  }
  /// Whether `ancestor` is `joint` or lies on the path from `joint` to the root.
  [[nodiscard]] bool isAncestor(int ancestor, int joint) const noexcept {
    for (int j = joint; j >= 0; j = joints[static_cast<std::size_t>(j)].parent)
      if (j == ancestor) return true;
    return false;
  }

  /// Rest world transforms (root's parent frame), by joint.
  [[nodiscard]] std::vector<Eigen::Isometry3d> restWorld() const {
    std::vector<Eigen::Isometry3d> out(joints.size(), Eigen::Isometry3d::Identity());
    for (std::size_t j = 0; j < joints.size(); ++j) {
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      local.linear() = joints[j].rotation;
      local.translation() = joints[j].offset;
      const int p = joints[j].parent;
      out[j] = p < 0 ? local : out[static_cast<std::size_t>(p)] * local;
    }
    return out;
  }

  /// The first broken invariant as InvalidInput ("character joint 'x': ..."), or Ok.
  /// noexcept and allocation-free, so builds without exceptions check the same things.
  [[nodiscard]] Status check() const noexcept {
    if (joints.empty()) return {StatusCode::InvalidInput, "character: no joints"};
    std::size_t unique_count[skeletonRoleCount + 1] = {};
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const CharacterJoint& joint = joints[j];
      const int n = static_cast<int>(std::min<std::size_t>(joint.name.size(), 60));
      auto broken = [&](const char* what) {
        return Status::formatted(StatusCode::InvalidInput, "character joint '%.*s': %s", n,
                                 joint.name.data(), what);
      };
      if (j == 0 ? joint.parent != -1 : (joint.parent < 0 || joint.parent >= static_cast<int>(j)))
        return broken(j == 0 ? "the first joint must be the root"
                             : "its parent must be an earlier joint");
      if (!joint.offset.allFinite() || !joint.rotation.allFinite() ||
          (joint.hasEnd && !joint.endOffset.allFinite()))
        return broken("a non-finite rest transform");
      if (!(joint.rotation.transpose() * joint.rotation).isIdentity(1e-6) ||
          joint.rotation.determinant() < 0.0)
        return broken("its rest rotation is not a rotation matrix");
      const auto r = static_cast<std::size_t>(joint.role);
      if (r > skeletonRoleCount) return broken("an unknown role");
      if (!isChainRole(joint.role) && joint.role != SkeletonRole::None && ++unique_count[r] > 1) {
        const std::string_view role = roleName(joint.role);
        return Status::formatted(StatusCode::InvalidInput,
                                 "character joint '%.*s': role '%.*s' is already given to "
                                 "another joint",
                                 n, joint.name.data(), static_cast<int>(role.size()), role.data());
      }
    }
    return Status::ok();
  }
  /// kiip::fail with check()'s reason when the character is broken.
  void validate() const {
    if (const Status status = check(); !status) fail(status.reason());
  }
};

}  // namespace kiip::retarget
