// SPDX-License-Identifier: MIT
// The soft-tissue artefact of the synthetic actor's clusters: each cluster moves as a
// whole, rigidly, relative to its bone, by a smooth bounded function of the nearest joint's
// rotation, so that the error follows the motion instead of averaging out like noise.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Geometry>

#include "kiip/core/types.hpp"
#include "kiip/synth/body.hpp"
#include "kiip/synth/realism.hpp"
#include "kiip/synth/rng.hpp"

namespace kiip::synth {

/// Where an artefact has moved a cluster: a rigid point of the cluster at base-pose
/// position p (the limb's base-pose frame) is at centre + R (p - centre) + t.
struct ClusterDisplacement {
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();
};

/// The artefact of every cluster limb. Set up once from the body (after the clusters are
/// placed); displacement() is then a pure function of the driving joint's local rotation.
/// Class invariant: fixed after construction.
///
/// The model: v is the rotation vector (radians) of the driving joint's local rotation
/// (R_parent^T R_child), the joint of the limb nearest its cluster's centre. Then
/// t_i = artefactMm / sqrt(3) * tanh((W_t v)_i / v0) and the rotation vector of R is
/// r_i = artefactDeg / sqrt(3) * tanh((W_r v)_i / v0), with v0 = 20 degrees and W_t, W_r
/// random matrices with unit rows, drawn per limb. So |t| < artefactMm and the angle of R
/// < artefactDeg in every frame; both are zero in the base pose (v = 0), grow about
/// linearly with the joint angle and saturate beyond some 20-40 degrees.
class ClusterArtefact {
 public:
  static constexpr double saturation_radians = 20.0 * 0.017453292519943295;  // v0

  ClusterArtefact() = default;
  ClusterArtefact(const Body& body, const Realism& realism, const CounterRng& rng) {
    if (!realism.artefact()) return;
    using T = FullBodyTraits;
    translation_axis_ = 1e-3 * realism.artefactMm / std::sqrt(3.0);
    rotation_axis_ = realism.artefactDeg * 0.017453292519943295 / std::sqrt(3.0);
    for (std::size_t l = 0; l < detail::Fb::limb_count; ++l) {
      if ((realism.clusterLimbs & limbBit(l)) == 0) continue;
      moves_[l] = true;
      const auto first = static_cast<std::size_t>(T::markerOffset[l]);
      const auto count = static_cast<std::size_t>(T::limbMarkers[l]);
      Vec3d centre = Vec3d::Zero();
      std::size_t shown = 0;
      for (std::size_t i = 0; i < count; ++i) {
        if ((realism.threeMarkerLimbs & limbBit(l)) != 0 && i == Realism::absentMarkerInLimb)
          continue;
        centre += body.markers[first + i];
        ++shown;
      }
      centre_[l] = centre / static_cast<double>(shown);
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < detail::Fb::joint_count; ++j) {
        if (static_cast<std::size_t>(T::jointParent[j]) != l &&
            static_cast<std::size_t>(T::jointChild[j]) != l)
          continue;
        const double distance = (body.joints[j] - centre_[l]).norm();
        if (distance < nearest) {
          nearest = distance;
          joint_[l] = j;
        }
      }
      for (std::size_t map = 0; map < 2; ++map) {
        Mat3d& w = map == 0 ? translation_map_[l] : rotation_map_[l];
        for (int row = 0; row < 3; ++row) {
          for (int col = 0; col < 3; ++col)
            w(row, col) = rng.uniform(-1.0, 1.0, Stream::Realism, 3, l,
                                      9 * map + static_cast<std::size_t>(3 * row + col));
          w.row(row).normalize();
        }
      }
    }
  }

  /// True when some cluster moves.
  [[nodiscard]] bool active() const noexcept { return translation_axis_ > 0.0 || rotation_axis_ > 0.0; }
  /// True when limb `limb` wears a moving cluster.
  [[nodiscard]] bool moves(std::size_t limb) const noexcept { return active() && moves_[limb]; }
  /// The joint whose rotation drives limb `limb`'s cluster.
  [[nodiscard]] std::size_t drivingJoint(std::size_t limb) const noexcept { return joint_[limb]; }
  /// The cluster's centre (its shown markers' centroid) in the base pose, world metres.
  [[nodiscard]] const Vec3d& centre(std::size_t limb) const noexcept { return centre_[limb]; }

  /// The displacement of limb `limb`'s cluster when its driving joint's local rotation is
  /// `joint_local`; the identity for a limb without a moving cluster. noexcept, no allocation.
  [[nodiscard]] ClusterDisplacement displacement(std::size_t limb,
                                                 const Mat3d& joint_local) const noexcept {
    ClusterDisplacement d;
    if (!moves(limb)) return d;
    const Eigen::AngleAxisd joint(joint_local);
    const Vec3d v = joint.angle() * joint.axis() / saturation_radians;
    const Vec3d wt = translation_map_[limb] * v, wr = rotation_map_[limb] * v;
    Vec3d r;
    for (int i = 0; i < 3; ++i) {
      d.t[i] = translation_axis_ * std::tanh(wt[i]);
      r[i] = rotation_axis_ * std::tanh(wr[i]);
    }
    const double angle = r.norm();
    if (angle > 0.0) d.R = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
    return d;
  }

  /// Where a base-pose point `rest` of limb `limb`'s cluster is after `d`.
  [[nodiscard]] Vec3d apply(std::size_t limb, const ClusterDisplacement& d,
                            const Vec3d& rest) const noexcept {
    return centre_[limb] + d.R * (rest - centre_[limb]) + d.t;
  }

 private:
  std::array<bool, detail::Fb::limb_count> moves_{};
  std::array<std::size_t, detail::Fb::limb_count> joint_{};
  std::array<Vec3d, detail::Fb::limb_count> centre_{};
  std::array<Mat3d, detail::Fb::limb_count> translation_map_{};
  std::array<Mat3d, detail::Fb::limb_count> rotation_map_{};
  double translation_axis_ = 0.0;  // metres per axis
  double rotation_axis_ = 0.0;     // radians per axis
};

}  // namespace kiip::synth
