// SPDX-License-Identifier: MIT
// The BVH format's data: channels and rotation orders, joints, and a whole file (hierarchy
// plus motion table) as the reader returns it and the writer takes it. Every other BVH
// header (kinematics, names, reading, writing, the builder) works on these types.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/core/types.hpp"

namespace kiip::io {

/// One channel of a BVH joint: a translation along, or a rotation (degrees) about, a parent
/// axis.
enum class BvhChannel : std::uint8_t {
  Xposition,
  Yposition,
  Zposition,
  Xrotation,
  Yrotation,
  Zrotation
};

/// The order of a joint's three rotation channels, as written: ZXY means the channels are
/// "Zrotation Xrotation Yrotation" and the local rotation is Rz * Rx * Ry.
enum class BvhRotationOrder : std::uint8_t { XYZ, XZY, YXZ, YZX, ZXY, ZYX };

constexpr bool isBvhRotation(BvhChannel c) noexcept { return c >= BvhChannel::Xrotation; }
/// 0, 1 or 2 for a channel's axis (x, y, z).
constexpr int bvhAxis(BvhChannel c) noexcept { return static_cast<int>(c) % 3; }

constexpr std::string_view bvhChannelName(BvhChannel c) noexcept {
  constexpr std::string_view names[] = {"Xposition", "Yposition", "Zposition",
                                        "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}

/// The axes (0 = x, 1 = y, 2 = z) of an order, first applied-to-the-left first.
constexpr std::array<int, 3> bvhOrderAxes(BvhRotationOrder order) noexcept {
  switch (order) {
    case BvhRotationOrder::XYZ: return {0, 1, 2};
    case BvhRotationOrder::XZY: return {0, 2, 1};
    case BvhRotationOrder::YXZ: return {1, 0, 2};
    case BvhRotationOrder::YZX: return {1, 2, 0};
    case BvhRotationOrder::ZXY: return {2, 0, 1};
    case BvhRotationOrder::ZYX: return {2, 1, 0};
  }
  return {2, 0, 1};
}

constexpr std::string_view bvhOrderName(BvhRotationOrder order) noexcept {
  constexpr std::string_view names[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  return names[static_cast<int>(order)];
}

/// A joint of the hierarchy. End Sites are not joints: a joint records its End Site (at
/// most one, which has no channels) in `endSite` / `endOffset`.
struct BvhJoint {
  std::string name;
  int parent = -1;               ///< index in BvhFile::joints; -1 for the root
  Vec3d offset = Vec3d::Zero();  ///< from the parent joint, in the parent's frame, file units
  std::vector<BvhChannel> channels;  ///< in the order written (and applied)
  bool endSite = false;              ///< the joint has an End Site child
  Vec3d endOffset = Vec3d::Zero();   ///< the End Site's offset, in this joint's frame
};

/// A whole BVH file. Class invariant (as parseBvh returns it and encodeBvh requires it):
/// joints[0] is the only root, every other joint's parent has a smaller index, and
/// values.size() == frames * channelCount(). The parser lists joints in file order
/// (depth first), which is also the order of the channels in each motion line.
struct BvhFile {
  std::vector<BvhJoint> joints;
  double frameTime = 0.0;  ///< seconds per frame
  std::size_t frames = 0;
  /// Frame f's value for channel c at values[f * channelCount() + c]; channels are numbered
  /// joint by joint (in `joints` order), each joint's in its `channels` order. Positions in
  /// file units, rotations in degrees.
  std::vector<double> values;

  [[nodiscard]] std::size_t channelCount() const noexcept {
    std::size_t n = 0;
    for (const BvhJoint& j : joints) n += j.channels.size();
    return n;
  }
  /// Index of each joint's first channel within a frame.
  [[nodiscard]] std::vector<std::size_t> channelOffsets() const {
    std::vector<std::size_t> out(joints.size());
    std::size_t at = 0;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      out[j] = at;
      at += joints[j].channels.size();
    }
    return out;
  }
  /// The joint with this name, or -1.
  [[nodiscard]] int findJoint(std::string_view name) const noexcept {
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].name == name) return static_cast<int>(j);
    return -1;
  }
  [[nodiscard]] const double* frame(std::size_t f) const noexcept {
    return values.data() + f * channelCount();
  }
};

}  // namespace kiip::io
