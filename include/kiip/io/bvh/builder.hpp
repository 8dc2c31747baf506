// SPDX-License-Identifier: MIT
// BvhBuilder: a BvhFile from a skeleton and per-frame local rotations, the way the solve
// and retargeting exports (ActorBvhWriter, the character writer) make their animation.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/config.hpp"
#include "kiip/core/types.hpp"
#include "kiip/io/bvh/file.hpp"
#include "kiip/io/bvh/kinematics.hpp"
#include "kiip/io/bvh/names.hpp"
#include "kiip/io/detail/text_parse.hpp"

namespace kiip::io {

/// Builds a BvhFile from a skeleton and per-frame local rotations (a solved or retargeted
/// animation): each joint gets three rotation channels in its chosen order, the root also
/// three position channels. Euler angles are chosen continuous from frame to frame.
/// Set-up / export code: allocates; errors through kiip::fail.
///
/// **Example**
/// \code
/// kiip::io::BvhBuilder b(1.0 / 120.0);
/// int hips = b.addJoint("Hips", -1, kiip::Vec3d::Zero());
/// int knee = b.addJoint("LeftKnee", hips, {10, -40, 0}, kiip::io::BvhRotationOrder::ZXY);
/// b.setEndSite(knee, {0, -40, 0});
/// b.addFrame({0, 90, 0}, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()});
/// kiip::io::writeBvh("take.bvh", b.file());
/// \endcode
class BvhBuilder {
 public:
  /// \param frame_time seconds per frame (> 0)
  explicit BvhBuilder(double frame_time) {
    if (!(frame_time > 0.0) || !std::isfinite(frame_time))
      fail("BvhBuilder: the frame time must be positive");
    file_.frameTime = frame_time;
  }

  /// Adds a joint and returns its index. The first joint is the root (parent -1); every
  /// later one names an earlier joint as its parent. `offset` is from the parent, in the
  /// parent's frame (for the root: its rest position, added to every frame's position).
  /// Names must satisfy isValidBvhName and be unique. Joints cannot be added after frames.
  int addJoint(std::string_view name, int parent, const Vec3d& offset,
               BvhRotationOrder order = BvhRotationOrder::ZXY) {
    if (file_.frames > 0) fail("BvhBuilder: add every joint before the first frame");
    if (!isValidBvhName(name))
      detail::failWith("BvhBuilder: joint name ", detail::quoted(name),
                       " must be letters, digits, '_' or '-' (see sanitizeBvhName)");
    if (file_.findJoint(name) >= 0)
      detail::failWith("BvhBuilder: a joint is already named '", name, '\'');
    const int index = static_cast<int>(file_.joints.size());
    if (index == 0 ? parent != -1 : (parent < 0 || parent >= index))
      detail::failWith("BvhBuilder: joint '", name,
                       index == 0 ? "' is the first joint and must be the root (parent -1)"
                                  : "' needs the index of an earlier joint as its parent");
    if (!offset.allFinite()) fail("BvhBuilder: a non-finite offset");
    BvhJoint joint;
    joint.name = std::string(name);
    joint.parent = parent;
    joint.offset = offset;
    if (index == 0)
      joint.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
    for (int axis : bvhOrderAxes(order)) joint.channels.push_back(static_cast<BvhChannel>(3 + axis));
    file_.joints.push_back(std::move(joint));
    orders_.push_back(order);
    previous_.emplace_back(Vec3d::Zero());
    return index;
  }

  /// Gives a joint an End Site at `offset` in its frame (leaves without one get a default
  /// when encoded; see encodeBvh).
  void setEndSite(int joint, const Vec3d& offset) {
    if (joint < 0 || static_cast<std::size_t>(joint) >= file_.joints.size())
      fail("BvhBuilder::setEndSite: no such joint");
    file_.joints[static_cast<std::size_t>(joint)].endSite = true;
    file_.joints[static_cast<std::size_t>(joint)].endOffset = offset;
  }

  /// Appends a frame: the root's position (parent frame of the root, file units, relative
  /// to its rest offset) and every joint's local rotation parent_R_joint, in joint index
  /// order (rotations.size() == joint count).
  void addFrame(const Vec3d& root_position, const std::vector<Eigen::Quaterniond>& rotations) {
    if (rotations.size() != file_.joints.size())
      detail::failWith("BvhBuilder::addFrame: ", rotations.size(), " rotations for ",
                       file_.joints.size(), " joints");
    if (!root_position.allFinite()) fail("BvhBuilder::addFrame: a non-finite root position");
    for (int a = 0; a < 3; ++a) file_.values.push_back(root_position[a]);
    for (std::size_t j = 0; j < rotations.size(); ++j) {
      const Eigen::Quaterniond& q = rotations[j];
      if (!q.coeffs().allFinite() || q.norm() < 1e-12)
        fail("BvhBuilder::addFrame: a rotation is not a finite non-zero quaternion");
      const Vec3d angles = bvhEulerAngles(q.normalized().toRotationMatrix(), orders_[j],
                                          file_.frames > 0 ? &previous_[j] : nullptr);
      previous_[j] = angles;
      for (int a = 0; a < 3; ++a) file_.values.push_back(angles[a]);
    }
    ++file_.frames;
  }

  [[nodiscard]] const BvhFile& file() const noexcept { return file_; }
  [[nodiscard]] BvhFile take() noexcept { return std::move(file_); }

 private:
  BvhFile file_;
  std::vector<BvhRotationOrder> orders_;
  std::vector<Vec3d> previous_;
};

}  // namespace kiip::io
