// SPDX-License-Identifier: MIT
// The solved actor as a BVH animation: a skeleton built from the calibration (one BVH joint
// per topology joint, plus a root for the root limb) and, per solved frame, local rotations
// chosen so that the BVH bones' world positions reproduce the solved joint centres.
// Export code on top of the generic writer of kiip/io/bvh.hpp; allocates.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/calibration/calibration.hpp"
#include "kiip/config.hpp"
#include "kiip/core/quality.hpp"
#include "kiip/core/shortest_arc.hpp"
#include "kiip/core/types.hpp"
#include "kiip/io/bvh.hpp"
#include "kiip/rotation/detail/kabsch_svd.hpp"
#include "kiip/rotation/detail/qcp.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::io {

/// Writes a solved actor as BVH.
///
/// **Skeleton.** BVH joint 0, the ROOT, stands for the topology's root limb and is named
/// after it (`lower_torso` for FullBody; `<name>_root` if a joint already has that name).
/// Its origin is the one calibration's anatomy uses: the midpoint of the root limb's distal
/// joints after the first (for FullBody: between the hip centres, the pelvis centre); for a
/// root with fewer than two distal joints, the centroid of its marker templates. Every
/// topology joint j is a BVH joint named after it (`elbow_l`), at the joint centre, standing
/// for j's child limb; its parent is the BVH joint of j's parent limb. Rest offsets are the
/// calibrated joint centres in the parent limb's template (base-pose world) coordinates,
/// so the rest pose is the actor's base pose and every rest rotation is the identity. A
/// leaf limb's joint (wrist, ankle, neck for FullBody) gets an End Site along its
/// anatomical x axis at its calibrated limb length.
///
/// **Frame and units.** Kiip's frame: y-up, right-handed (what BVH importers expect),
/// lengths multiplied by `units_per_metre` (1000 writes millimetres). The root has
/// Xposition Yposition Zposition and every joint three rotation channels in `order`
/// (default ZXY: the local rotation is Rz * Rx * Ry), with continuous Euler angles.
///
/// **Rotations.** Each frame, root outwards, with W the BVH joint's world rotation and P
/// its world position by forward kinematics:
/// - a joint whose limb has one distal joint (a single-child bone): when both the joint and
///   its child were calculated, W is the limb's rotation R_l turned by the smallest rotation
///   that points the bone from P at the solved child joint; the twist about the bone comes
///   from R_l. The child's BVH position is then the solved one (the solver keeps bone
///   lengths, so P + W * offset lands on it exactly when P is the solved joint).
/// - a joint with several calculated children: the rotation that best points its bones at
///   them (least squares, origin fixed at P); the root, whose position is free, takes the
///   rigid fit (rotation and translation) of its calculated children when there are at
///   least three, otherwise R_root with the translation that best places them.
/// - otherwise R_l when the limb was calculated (a leaf limb, or children missing);
/// - otherwise (fallback) the joint keeps its previous frame's local rotation, the rest
///   pose (identity) before any; the root keeps its previous world position and rotation
///   (the base pose before any). Such a joint was not calculated: the joints CSV leaves its
///   cells empty, and its BVH position (and those of its descendants) is a hold, not data.
template <class S, class Topology>
class ActorBvhWriter {
 public:
  using Traits = TopologyTraitsOf<Topology>;
  static constexpr std::size_t limbCount = Traits::limbCapacity;
  static constexpr std::size_t jointCount = Traits::jointCapacity;
  /// BVH joints: the root, then one per topology joint (at most; bvhJoints() in use).
  static constexpr std::size_t bvhJointCount = jointCount + 1;

  /// \param frame_time       seconds per frame (1 / the input rate), > 0
  /// \param units_per_metre  scale of every length written (1000: millimetres), > 0
  ActorBvhWriter(const Calibration<S, Topology>& calibration, double frame_time,
                 double units_per_metre = 1.0, BvhRotationOrder order = BvhRotationOrder::ZXY)
      : calibration_(calibration.template cast<double>()),
        scale_(units_per_metre),
        builder_(frame_time) {
    if (!(units_per_metre > 0.0) || !std::isfinite(units_per_metre))
      fail("ActorBvhWriter: units_per_metre must be positive");
    const Calibration<double, Topology>& c = calibration_;
    const Traits& T = c.topology;
    bvhJoints_ = T.jointCount + 1;
    // Origins of each limb in its own template coordinates.
    for (std::size_t l = 0; l < T.limbCount; ++l) {
      const int proximal = T.proximalJoint[l];
      if (proximal >= 0) {
        origin_[l] = c.jointInChild[static_cast<std::size_t>(proximal)];
        continue;
      }
      Vec3d sum = Vec3d::Zero();
      int n = 0;
      const int first = T.firstDistalJoint[l];
      if (T.distalJointCount[l] >= 2) {
        for (std::size_t j = 0; j < T.jointCount; ++j)
          if (T.jointParent[j] == static_cast<int>(l) && static_cast<int>(j) != first) {
            sum += c.jointInParent[j];
            ++n;
          }
      } else {
        for (int i = 0; i < T.limbMarkers[l]; ++i) {
          sum += c.markerTemplate[static_cast<std::size_t>(T.markerOffset[l] + i)];
          ++n;
        }
      }
      origin_[l] = sum / n;
    }
    // BVH joints: 0 the root limb, then the topology joints root outwards (jointOrder),
    // so that every parent precedes its children.
    const auto root = static_cast<std::size_t>(T.root);
    std::string root_name(T.limbName(root));
    if (T.findJoint(root_name)) root_name += "_root";
    bvhOfLimb_[root] = 0;
    limbOfBvh_[0] = root;
    jointOfBvh_[0] = -1;
    builder_.addJoint(root_name, -1, origin_[root] * scale_, order);
    restRootPosition_ = origin_[root];
    for (std::size_t i = 0; i < T.jointCount; ++i) {
      const auto j = static_cast<std::size_t>(T.jointOrder[i]);
      const auto parent_limb = static_cast<std::size_t>(T.jointParent[j]);
      const auto child_limb = static_cast<std::size_t>(T.jointChild[j]);
      const int b = static_cast<int>(i + 1);
      bvhOfJoint_[j] = b;
      bvhOfLimb_[child_limb] = b;
      limbOfBvh_[static_cast<std::size_t>(b)] = child_limb;
      jointOfBvh_[static_cast<std::size_t>(b)] = static_cast<int>(j);
      const int parent = bvhOfLimb_[parent_limb];
      offset_[static_cast<std::size_t>(b)] = c.jointInParent[j] - origin_[parent_limb];
      builder_.addJoint(T.jointName(j), parent, offset_[static_cast<std::size_t>(b)] * scale_,
                        order);
    }
    for (std::size_t b = 0; b < bvhJoints_; ++b) {
      const std::size_t l = limbOfBvh_[b];
      if (T.distalJointCount[l] == 0)
        builder_.setEndSite(static_cast<int>(b),
                            c.anatomicalFrame[l].col(0) * (c.limbLength[l] * scale_));
    }
    for (auto& r : previousLocal_) r.setIdentity();
    previousRootPosition_ = restRootPosition_;
  }

  /// Index of the BVH joint of topology joint `j` (0 is the root limb's).
  [[nodiscard]] int bvhJointOf(std::size_t j) const noexcept { return bvhOfJoint_[j]; }

  /// Appends one solved frame. Never fails on a pose with missing joints or limbs (see the
  /// class comment for the fallback); NaN values of a pose are never read unless flagged
  /// Calculated.
  void addFrame(const ActorPose<S, Topology>& pose) {
    std::array<Mat3d, bvhJointCount> world;
    std::array<Vec3d, bvhJointCount> position;
    std::array<Eigen::Quaterniond, bvhJointCount> local_rotation;
    auto joint_ok = [&](int j) {
      return j >= 0 && pose.joints[static_cast<std::size_t>(j)].quality == Quality::Calculated &&
             pose.joints[static_cast<std::size_t>(j)].position.allFinite();
    };
    auto joint_at = [&](int j) -> Vec3d {
      return pose.joints[static_cast<std::size_t>(j)].position.template cast<double>();
    };
    auto limb_rotation = [&](std::size_t l, Mat3d& r) {
      const auto& limb = pose.limbs[l];
      if (limb.quality != Quality::Calculated || !limb.deltaRotation.allFinite()) return false;
      r = limb.deltaRotation.template cast<double>();
      if (!(r.determinant() > 0.0)) return false;
      // Re-orthonormalise: a float pose's rotation is orthonormal only to float precision.
      // Through the unit quaternion, not an SVD (a per-limb SVD per frame was most of the
      // writer's time): for a matrix this close to a rotation both give the same rotation
      // to the input's own precision.
      r = Eigen::Quaterniond(r).normalized().toRotationMatrix();
      return true;
    };

    const Traits& T = calibration_.topology;
    for (std::size_t b = 0; b < bvhJoints_; ++b) {
      const std::size_t l = limbOfBvh_[b];
      // The calculated distal joints of this limb: their rest offsets and solved positions.
      std::array<Vec3d, jointCount> rest;
      std::array<Vec3d, jointCount> solved;
      for (std::size_t i = 0; i < jointCount; ++i) {
        rest[i].setZero();
        solved[i].setZero();
      }
      std::size_t n = 0;
      for (std::size_t j = 0; j < T.jointCount; ++j)
        if (T.jointParent[j] == static_cast<int>(l) && joint_ok(static_cast<int>(j))) {
          rest[n] = offset_[static_cast<std::size_t>(bvhOfJoint_[j])];
          solved[n] = joint_at(static_cast<int>(j));
          ++n;
        }
      Mat3d r_limb;
      const bool have_limb = limb_rotation(l, r_limb);
      if (b == 0) {
        Mat3d w;
        Vec3d p;
        if (n >= 3 && rigidFit(rest, solved, n, w, p)) {
          // p is where the origin goes.
        } else if (have_limb) {
          w = r_limb;
          if (n > 0) {
            p.setZero();
            for (std::size_t i = 0; i < n; ++i) p += solved[i] - w * rest[i];
            p /= static_cast<double>(n);
          } else {
            p = r_limb * origin_[l] + pose.limbs[l].translation.template cast<double>();
            if (!p.allFinite()) p = previousRootPosition_;
          }
        } else {
          w = previousLocal_[0];
          p = previousRootPosition_;
        }
        world[0] = w;
        position[0] = p;
        previousLocal_[0] = w;
        previousRootPosition_ = p;
        local_rotation[0] = Eigen::Quaterniond(w);
        continue;
      }
      const auto parent = static_cast<std::size_t>(builder_.file().joints[b].parent);
      position[b] = position[parent] + world[parent] * offset_[b];
      const bool origin_ok = joint_ok(jointOfBvh_[b]);
      // The twist reference: the limb's rotation, or the held pose.
      const Mat3d reference = have_limb ? r_limb : Mat3d(world[parent] * previousLocal_[b]);
      Mat3d w = reference;
      bool aimed = false;
      if (origin_ok && n >= 2) aimed = aimFit(rest, solved, n, position[b], w);
      if (origin_ok && !aimed && n >= 1) {
        const Vec3d from = reference * rest[0];
        const Vec3d to = solved[0] - position[b];
        if (from.norm() > 1e-12 && to.norm() > 1e-12) {
          w = shortestArc<double>(from, to).toRotationMatrix() * reference;
          aimed = true;
        }
      }
      if (!aimed && !have_limb) w = world[parent] * previousLocal_[b];
      world[b] = w;
      const Mat3d local = world[parent].transpose() * w;
      previousLocal_[b] = local;
      local_rotation[b] = Eigen::Quaterniond(local);
    }
    rotations_.assign(local_rotation.begin(),
                      local_rotation.begin() + static_cast<std::ptrdiff_t>(bvhJoints_));
    builder_.addFrame((position[0] - restRootPosition_) * scale_, rotations_);
  }

  [[nodiscard]] const BvhFile& file() const noexcept { return builder_.file(); }
  [[nodiscard]] BvhFile take() noexcept { return builder_.take(); }

 private:
  /// Rotation w (and origin p) with w * rest[i] + p ~ solved[i], least squares; false when
  /// the points are (nearly) collinear.
  static bool rigidFit(const std::array<Vec3d, jointCount>& rest,
                       const std::array<Vec3d, jointCount>& solved, std::size_t n, Mat3d& w,
                       Vec3d& p) {
    Vec3d rest_mean = Vec3d::Zero(), solved_mean = Vec3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      rest_mean += rest[i];
      solved_mean += solved[i];
    }
    rest_mean /= static_cast<double>(n);
    solved_mean /= static_cast<double>(n);
    Mat3d h = Mat3d::Zero();
    double e0 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d a = rest[i] - rest_mean, b = solved[i] - solved_mean;
      h += a * b.transpose();
      e0 += 0.5 * (a.squaredNorm() + b.squaredNorm());
    }
    if (!rotationFrom(h, e0, w)) return false;
    p = solved_mean - w * rest_mean;
    return true;
  }
  /// Rotation w about the fixed origin `at` with w * rest[i] ~ solved[i] - at.
  static bool aimFit(const std::array<Vec3d, jointCount>& rest,
                     const std::array<Vec3d, jointCount>& solved, std::size_t n,
                     const Vec3d& at, Mat3d& w) {
    Mat3d h = Mat3d::Zero();
    double e0 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d b = solved[i] - at;
      h += rest[i] * b.transpose();
      e0 += 0.5 * (rest[i].squaredNorm() + b.squaredNorm());
    }
    return rotationFrom(h, e0, w);
  }
  /// The rotation maximising trace(w h) (Kabsch), when h has rank >= 2; `e0` is
  /// (sum |rest_i|^2 + sum |solved_i - origin|^2) / 2, the bound QCP starts from.
  ///
  /// Rank: with s0 >= s1 >= s2 the singular values of h, the second invariant of h^T h,
  /// I2 = s0^2 s1^2 + s0^2 s2^2 + s1^2 s2^2, over tr(h^T h)^2 is s1^2 / s0^2 within a
  /// factor of 9; below 1e-12 (s1 / s0 about 1e-6) the points are taken as collinear.
  /// The rotation is QCP's (kiip/rotation/detail/qcp.hpp), with the fixed-size SVD when
  /// QCP cannot vouch for its result.
  static bool rotationFrom(const Mat3d& h, double e0, Mat3d& w) {
    if (!h.allFinite()) return false;
    const Mat3d g = h.transpose() * h;
    const double tr = g.trace();
    const double i2 = g(0, 0) * g(1, 1) - g(0, 1) * g(0, 1) + g(0, 0) * g(2, 2) -
                      g(0, 2) * g(0, 2) + g(1, 1) * g(2, 2) - g(1, 2) * g(1, 2);
    if (!(tr > 0.0) || !(i2 >= 1e-12 * tr * tr)) return false;
    if (!kiip::detail::qcpRotation(h, e0, w)) kiip::detail::kabschSvd(h, w);
    return true;
  }

  Calibration<double, Topology> calibration_;
  std::size_t bvhJoints_ = 0;  ///< the topology's joints + 1
  double scale_ = 1.0;
  BvhBuilder builder_;
  std::array<Vec3d, limbCount> origin_{};
  std::array<int, limbCount> bvhOfLimb_{};
  std::array<int, jointCount> bvhOfJoint_{};
  std::array<std::size_t, bvhJointCount> limbOfBvh_{};
  std::array<int, bvhJointCount> jointOfBvh_{};
  std::array<Vec3d, bvhJointCount> offset_{};  ///< rest offsets, metres
  std::array<Mat3d, bvhJointCount> previousLocal_{};  ///< [0]: the root's world rotation
  Vec3d restRootPosition_ = Vec3d::Zero();
  Vec3d previousRootPosition_ = Vec3d::Zero();
  std::vector<Eigen::Quaterniond> rotations_;  ///< addFrame's, kept to reuse its storage
};

/// A whole solved take as BVH; see ActorBvhWriter for the skeleton, frame and fallbacks.
///
/// **Example**
/// \code
/// std::vector<kiip::ActorPose<double, kiip::FullBody>> poses = ...;  // solved frames
/// kiip::io::writeBvh("take.bvh", kiip::io::actorBvh(calibration, poses, 1.0 / 120, 1000.0));
/// \endcode
template <class S, class Topology>
BvhFile actorBvh(const Calibration<S, Topology>& calibration,
                 std::span<const ActorPose<S, Topology>> poses, double frame_time,
                 double units_per_metre = 1.0, BvhRotationOrder order = BvhRotationOrder::ZXY) {
  ActorBvhWriter<S, Topology> writer(calibration, frame_time, units_per_metre, order);
  for (const auto& pose : poses) writer.addFrame(pose);
  return writer.take();
}

}  // namespace kiip::io
