// SPDX-License-Identifier: MIT
// BVH rotations and forward kinematics: one channel's rotation, an order's Euler rotation
// and its inverse (continuous from frame to frame), a joint's local transform, and every
// joint's world transform at a frame. Used by the reader's users, the writer and the builder.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/config.hpp"
#include "kiip/core/types.hpp"
#include "kiip/io/bvh/file.hpp"
#include "kiip/io/detail/text_parse.hpp"

namespace kiip::io {

/// The rotation by `degrees` about axis 0, 1 or 2, as BVH means it (right-handed).
inline Mat3d bvhAxisRotation(int axis, double degrees) noexcept {
  constexpr double to_radians = 3.14159265358979323846 / 180.0;
  return Eigen::AngleAxisd(degrees * to_radians, Vec3d::Unit(axis)).toRotationMatrix();
}

/// The rotation of three channels in `order`: for ZXY, Rz(d[0]) * Rx(d[1]) * Ry(d[2]).
inline Mat3d bvhRotation(BvhRotationOrder order, const Vec3d& degrees) noexcept {
  const auto axes = bvhOrderAxes(order);
  return bvhAxisRotation(axes[0], degrees[0]) * bvhAxisRotation(axes[1], degrees[1]) *
         bvhAxisRotation(axes[2], degrees[2]);
}

/// Euler angles (degrees, in channel order) with bvhRotation(order, angles) == R.
/// The middle angle lies in [-90, 90] unless `near` is given: then, of the two solutions and
/// their 360-degree turns, the one closest to `near` (the previous frame's angles), so that
/// curves stay continuous. In gimbal lock the third angle is kept at its `near` value (or 0).
/// \pre R is a rotation matrix.
inline Vec3d bvhEulerAngles(const Mat3d& R, BvhRotationOrder order,
                            const Vec3d* near = nullptr) noexcept {
  constexpr double to_degrees = 180.0 / 3.14159265358979323846;
  const auto axes = bvhOrderAxes(order);
  const int i = axes[0], j = axes[1], k = axes[2];
  // Even permutations of (x, y, z) have R(i, k) = sin(b); odd ones -sin(b).
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const double sin_b = std::clamp(s * R(i, k), -1.0, 1.0);
  const double cos_b = std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
  double a = 0.0, b = std::asin(sin_b), c = 0.0;
  if (cos_b > 1e-9) {
    a = std::atan2(-s * R(j, k), R(k, k));
    c = std::atan2(-s * R(i, j), R(i, i));
  } else {
    // Only a +- c is defined: keep c (at the previous value when known).
    c = near != nullptr ? (*near)[2] / to_degrees : 0.0;
    const Mat3d rest = R * bvhAxisRotation(k, -c * to_degrees) *
                       bvhAxisRotation(j, -b * to_degrees);  // = Ri(a)
    const int p = (i + 1) % 3, q = (i + 2) % 3;
    a = std::atan2(rest(q, p), rest(p, p));
  }
  Vec3d first(a * to_degrees, b * to_degrees, c * to_degrees);
  if (near == nullptr) return first;
  auto closest = [&](Vec3d v) {
    for (int n = 0; n < 3; ++n) v[n] += 360.0 * std::round(((*near)[n] - v[n]) / 360.0);
    return v;
  };
  const Vec3d one = closest(first);
  const Vec3d two = closest(Vec3d(first[0] + 180.0, 180.0 - first[1], first[2] + 180.0));
  return (one - *near).squaredNorm() <= (two - *near).squaredNorm() ? one : two;
}

/// The joint's transform relative to its parent for one frame: translate by offset plus
/// the position channels, then rotate by the rotation channels multiplied in channel order
/// (BVH convention: positions before rotations wherever they are listed; "Zrotation
/// Xrotation Yrotation" is Rz * Rx * Ry). `values` points at the joint's first channel.
inline Eigen::Isometry3d bvhLocalTransform(const BvhJoint& joint, const double* values) noexcept {
  Vec3d position = joint.offset;
  Mat3d rotation = Mat3d::Identity();
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    const BvhChannel channel = joint.channels[c];
    if (isBvhRotation(channel))
      rotation = rotation * bvhAxisRotation(bvhAxis(channel), values[c]);
    else
      position[bvhAxis(channel)] += values[c];
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation;
  out.translation() = position;
  return out;
}

/// World transforms (world_T_joint, file units) of every joint at `frame`, into `out`
/// (resized to joints.size()). An End Site sits at out[j] * joints[j].endOffset.
/// \pre the BvhFile invariant. A frame past the end is a kiip::fail.
inline void bvhWorldTransforms(const BvhFile& file, std::size_t frame,
                               std::vector<Eigen::Isometry3d>& out) {
  if (frame >= file.frames)
    detail::failWith("bvhWorldTransforms: frame ", frame, " of ", file.frames);
  const std::size_t channels = file.channelCount();
  if (file.values.size() != file.frames * channels)
    fail("bvhWorldTransforms: values.size() is not frames * channelCount()");
  out.resize(file.joints.size());
  const double* values = file.values.data() + frame * channels;
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const BvhJoint& joint = file.joints[j];
    const Eigen::Isometry3d local = bvhLocalTransform(joint, values);
    values += joint.channels.size();
    if (joint.parent < 0) {
      out[j] = local;
    } else {
      if (static_cast<std::size_t>(joint.parent) >= j)
        detail::failWith("bvhWorldTransforms: joint '", joint.name, "' comes before its parent");
      out[j] = out[static_cast<std::size_t>(joint.parent)] * local;
    }
  }
}

/// World transforms of every joint at `frame`; see the overload that fills a vector.
inline std::vector<Eigen::Isometry3d> bvhWorldTransforms(const BvhFile& file, std::size_t frame) {
  std::vector<Eigen::Isometry3d> out;
  bvhWorldTransforms(file, frame, out);
  return out;
}

namespace detail {

/// The rotation of a joint's rotation channels, multiplied in channel order.
inline Mat3d bvhChannelRotation(const BvhJoint& joint, const double* values) noexcept {
  Mat3d r = Mat3d::Identity();
  for (std::size_t c = 0; c < joint.channels.size(); ++c)
    if (isBvhRotation(joint.channels[c]))
      r = r * bvhAxisRotation(bvhAxis(joint.channels[c]), values[c]);
  return r;
}

}  // namespace detail

}  // namespace kiip::io
