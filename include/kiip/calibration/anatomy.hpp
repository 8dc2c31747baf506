// SPDX-License-Identifier: MIT
// Anatomical frames and lengths from the calibrated joint centres (docs/mathematics.md, "Templates,
// offsets, lengths"): x along each bone from its proximal to its distal joint, lengths between
// joint centres.
#pragma once

#include <cmath>

#include <Eigen/Eigenvalues>

#include "kiip/calibration/calibration.hpp"

namespace kiip::detail {

/// A right-handed frame with x along `axis`; y and z from the template (base-pose world)
/// axes, so that at the base pose every anatomical frame is as close to the world's as its
/// bone allows. Deterministic for any input.
inline Mat3d frameAlong(Vec3d axis) noexcept {
  if (!(axis.norm() > 1e-12)) axis = Vec3d::UnitX();
  const Vec3d x = axis.normalized();
  const Vec3d helper = std::abs(x.z()) < 0.95 ? Vec3d::UnitZ() : Vec3d::UnitY();
  const Vec3d y = helper.cross(x).normalized();
  Mat3d frame;
  frame.col(0) = x;
  frame.col(1) = y;
  frame.col(2) = x.cross(y);
  return frame;
}

/// Fills boneLength, anatomicalFrame and limbLength from the joint centres and templates.
template <class Topology>
void computeAnatomy(Calibration<double, Topology>& c) noexcept {
  const auto& T = c.topology;
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    const auto parent = static_cast<std::size_t>(T.jointParent[j]);
    const int grand = T.proximalJoint[parent];
    c.boneLength[j] =
        grand < 0 ? 0.0
                  : (c.jointInParent[j] - c.jointInChild[static_cast<std::size_t>(grand)]).norm();
  }
  for (std::size_t l = 0; l < T.limbCount; ++l) {
    const int first = T.markerOffset[l];
    const int count = T.limbMarkers[l];
    Vec3d centroid = Vec3d::Zero();
    for (int i = 0; i < count; ++i) centroid += c.markerTemplate[static_cast<std::size_t>(first + i)];
    centroid /= count;

    const int proximal = T.proximalJoint[l];
    const int distal = T.firstDistalJoint[l];
    Vec3d from = centroid;
    if (proximal >= 0) {
      from = c.jointInChild[static_cast<std::size_t>(proximal)];
    } else if (T.distalJointCount[l] >= 2) {
      // The root: from the middle of its other distal joints (the hips) to the first.
      Vec3d sum = Vec3d::Zero();
      int n = 0;
      for (std::size_t j = 0; j < T.jointCount; ++j)
        if (T.jointParent[j] == static_cast<int>(l) && static_cast<int>(j) != distal) {
          sum += c.jointInParent[j];
          ++n;
        }
      from = sum / n;
    }
    Vec3d axis;
    if (distal >= 0) {
      axis = c.jointInParent[static_cast<std::size_t>(distal)] - from;
      c.limbLength[l] = axis.norm();
    } else {
      // A leaf: its markers' principal axis, pointing away from the proximal joint.
      Mat3d scatter = Mat3d::Zero();
      for (int i = 0; i < count; ++i) {
        const Vec3d a = c.markerTemplate[static_cast<std::size_t>(first + i)] - centroid;
        scatter += a * a.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Mat3d> eigen(scatter);
      axis = eigen.eigenvectors().col(2);
      if (axis.dot(centroid - from) < 0.0) axis = -axis;
      double extent = 0.0;
      for (int i = 0; i < count; ++i)
        extent = std::max(extent, (c.markerTemplate[static_cast<std::size_t>(first + i)] - from)
                                      .dot(axis.normalized()));
      c.limbLength[l] = extent;
    }
    c.anatomicalFrame[l] = frameAlong(axis);
  }
}

}  // namespace kiip::detail
