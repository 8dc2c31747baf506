// SPDX-License-Identifier: MIT
// How well each joint centre is known (docs/pipeline.md, "Calibration quality"): the joint's
// normal equations kept per block of consecutive frames, so that a delete-one-block jackknife
// measures the centre's spread including the soft-tissue motion that correlates neighbouring
// frames; the hinge case decided from that spread along the least-moved axis; a hinge centre
// placed along its axis from the anatomy (the neighbouring joint centres).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "kiip/calibration/joint_centres.hpp"
#include "kiip/core/types.hpp"

namespace kiip {

/// Blocks of consecutive frames each trial is cut into for the jackknife. Eight leave seven
/// degrees of freedom to the spread estimate and keep each block long enough (a tenth of a
/// second and more) that neighbouring blocks are not one soft-tissue wobble.
inline constexpr int kUncertaintyBlocks = 8;

/// `into += from` (both with the same origin and rotation-noise correction).
inline void accumulate(JointSystem& into, const JointSystem& from) noexcept {
  into.sumRelative += from.sumRelative;
  into.rhs += from.rhs;
  into.rhsSquaredNorm += from.rhsSquaredNorm;
  into.frames += from.frames;
  into.minCosRelativeAngle = std::min(into.minCosRelativeAngle, from.minCosRelativeAngle);
}

/// One joint's system, kept per block of frames. Fixed size, no allocation.
struct BlockedJointSystem {
  std::array<JointSystem, kUncertaintyBlocks> blocks{};

  void setOrigin(const Vec3d& origin) noexcept {
    for (auto& b : blocks) b.origin = origin;
  }
  /// JointSystem::setRotationNoise on every block (after setOrigin).
  void setRotationNoise(const Mat3d& parent_shrink, const Vec3d& parent_centroid,
                        const Mat3d& child_shrink, const Vec3d& child_centroid) noexcept {
    for (auto& b : blocks)
      b.setRotationNoise(parent_shrink, parent_centroid, child_shrink, child_centroid);
  }
  [[nodiscard]] JointSystem total() const noexcept {
    JointSystem sum = blocks[0].emptyLike();
    for (const auto& b : blocks) accumulate(sum, b);
    return sum;
  }
  /// The system without block `left_out` (its angle range is the whole one's).
  [[nodiscard]] JointSystem without(std::size_t left_out) const noexcept {
    JointSystem sum = blocks[0].emptyLike();
    for (std::size_t b = 0; b < blocks.size(); ++b)
      if (b != left_out) accumulate(sum, blocks[b]);
    sum.minCosRelativeAngle = std::min(sum.minCosRelativeAngle, blocks[left_out].minCosRelativeAngle);
    return sum;
  }
  void add(const BlockedJointSystem& other) noexcept {
    for (std::size_t b = 0; b < blocks.size(); ++b) accumulate(blocks[b], other.blocks[b]);
  }
};

/// The block of frame `k` of `n` consecutive frames.
constexpr std::size_t uncertaintyBlockOf(std::size_t k, std::size_t n) noexcept {
  return n == 0 ? 0 : k * static_cast<std::size_t>(kUncertaintyBlocks) / n;
}

/// A joint centre solved from its system: both limbs' centres relative to the system's
/// origin, and what the eigen-decomposition says about the motion.
struct CentreEstimate {
  using Vec6 = JointSystem::Vec6;
  Vec6 x = Vec6::Zero();               ///< (c_parent, c_child) − (origin, origin)
  Vec6 leastDirection = Vec6::Zero();  ///< eigen-direction of the least relative motion
  int rank = 0;
  double condition = 0.0;
  double rmsResidual = 0.0;      ///< metres
  double leastAxisMotion = 0.0;  ///< radians RMS, about the least-moved axis
  double mostAxisMotion = 0.0;   ///< radians RMS, about the most-moved axis
  JointSystem::Mat6 inverse = JointSystem::Mat6::Zero();  ///< N⁺ over the kept directions

  /// Midpoint of the two limbs' centres, relative to the origin.
  [[nodiscard]] Vec3d centre() const noexcept { return 0.5 * (x.head<3>() + x.tail<3>()); }
  /// The least-moved axis in the parent limb's template coordinates (a hinge's axis).
  [[nodiscard]] Vec3d axis() const noexcept {
    const Vec3d a = leastDirection.head<3>();
    return a.norm() > 1e-12 ? Vec3d(a.normalized()) : Vec3d::UnitX();
  }
};

/// Solves `system` relative to `prior`, keeping every eigen-direction that moved at all
/// (more than 0.05 deg RMS: below that the direction is rounding), except the least-moved one
/// when `hinge` (its component then stays at the prior's, to be placed by the caller).
/// A template for the reason solveJointSystem is one.
template <class System = JointSystem>
CentreEstimate solveCentre(const System& system, const Vec3d& prior, bool hinge) noexcept {
  using Mat6 = JointSystem::Mat6;
  using Vec6 = JointSystem::Vec6;
  constexpr double kNoMotion = 0.05 * 3.14159265358979323846 / 180.0;
  CentreEstimate out;
  const Vec3d relative_prior = prior - system.origin;
  out.x << relative_prior, relative_prior;
  if (system.frames == 0) return out;
  const double n = system.frames;
  const Mat6 normal = system.normal();
  const Eigen::SelfAdjointEigenSolver<typename System::Mat6> eigen(normal);
  const Vec6& values = eigen.eigenvalues();
  out.leastDirection = eigen.eigenvectors().col(0);
  const double cut = n * (1.0 - std::cos(kNoMotion));
  const Vec6 g = system.correctedRhs() - normal * out.x;
  double smallest_kept = 0.0;
  for (int i = hinge ? 1 : 0; i < 6; ++i) {
    if (values[i] <= cut) continue;
    const auto v = eigen.eigenvectors().col(i);
    out.x += v * (v.dot(g) / values[i]);
    out.inverse += v * v.transpose() / values[i];
    if (out.rank == 0) smallest_kept = values[i];
    ++out.rank;
  }
  out.condition = smallest_kept > 0.0 ? values[5] / smallest_kept : 0.0;
  auto motion = [n](double value) {
    return std::acos(std::clamp(1.0 - std::max(value, 0.0) / n, -1.0, 1.0));
  };
  out.leastAxisMotion = motion(values[0]);
  out.mostAxisMotion = motion(values[2]);
  const double squared =
      out.x.dot(system.rawNormal() * out.x) - 2.0 * system.rhs.dot(out.x) +
      system.rhsSquaredNorm;
  out.rmsResidual = std::sqrt(std::max(squared, 0.0) / n);
  return out;
}

/// Moves a hinge estimate along its axis so that its centre is at the point of the axis
/// nearest `target` (origin-relative): the motion leaves that component undetermined.
inline void placeAlongAxis(CentreEstimate& estimate, const Vec3d& target) noexcept {
  const Vec3d head = estimate.leastDirection.head<3>();
  const Vec3d tail = estimate.leastDirection.tail<3>();
  const double along = (head + tail).norm();
  if (!(along > 1e-9)) return;
  const Vec3d u = (head + tail) / along;
  const double shift = u.dot(target - estimate.centre());
  // The centre moves by (head + tail) / 2 per unit of the direction.
  estimate.x += estimate.leastDirection * (2.0 * shift / along);
}

/// The point of the line through `centre` along `axis` nearest the line through `from` and
/// `to`; `centre` itself when the lines are (nearly) parallel.
inline Vec3d nearestOnAxis(const Vec3d& centre, const Vec3d& axis, const Vec3d& from,
                           const Vec3d& to) noexcept {
  const Vec3d u = axis.normalized();
  const Vec3d d = to - from;
  const Vec3d w = centre - from;
  const double b = u.dot(d), c = d.dot(d), e = u.dot(w), f = d.dot(w);
  const double denominator = c - b * b;
  if (!(denominator > 1e-6 * c)) return centre;
  const double t = (b * f - c * e) / denominator;
  return centre + t * u;
}

/// Spread of a centre: the covariance (metres²) of the midpoint of the two limbs' centres.
struct CentreSpread {
  Mat3d covariance = Mat3d::Zero();
  int replicates = 0;

  /// One-sigma radius: sqrt of the covariance's trace, in millimetres.
  [[nodiscard]] double radiusMm() const noexcept {
    return std::sqrt(std::max(covariance.trace(), 0.0)) * 1e3;
  }
  /// One sigma along `direction`, millimetres.
  [[nodiscard]] double alongMm(const Vec3d& direction) const noexcept {
    const Vec3d u = direction.normalized();
    return std::sqrt(std::max(u.dot(covariance * u), 0.0)) * 1e3;
  }
};

/// The delete-one-block jackknife of the centre (midpoint of both limbs' estimates), each
/// replicate solved as `solve(system)` returns it, plus the error a systematic residual
/// would cause: s² (N/n)⁺ / independent, s² the residual's variance per coordinate. A
/// soft-tissue artefact follows the pose, so it repeats through a trial instead of averaging
/// out over its frames: the residual counts as `independent` samples (a few per trial), not
/// as one per frame. The jackknife sees what changes between blocks; this term the part of
/// the residual the blocks share.
template <class Solve>
CentreSpread centreSpread(const BlockedJointSystem& blocked, const CentreEstimate& full,
                          double independent, Solve&& solve) noexcept {
  CentreSpread out;
  std::array<Vec3d, kUncertaintyBlocks> replicate;
  Vec3d mean = Vec3d::Zero();
  int k = 0;
  for (std::size_t b = 0; b < blocked.blocks.size(); ++b) {
    if (blocked.blocks[b].frames == 0) continue;
    const CentreEstimate e = solve(blocked.without(b));
    replicate[static_cast<std::size_t>(k)] = e.centre();
    mean += e.centre();
    ++k;
  }
  if (k >= 2) {
    mean /= k;
    for (int i = 0; i < k; ++i) {
      const Vec3d d = replicate[static_cast<std::size_t>(i)] - mean;
      out.covariance += d * d.transpose();
    }
    out.covariance *= static_cast<double>(k - 1) / k;
  }
  out.replicates = k;
  Eigen::Matrix<double, 3, 6> midpoint;
  midpoint << 0.5 * Mat3d::Identity(), 0.5 * Mat3d::Identity();
  const double s2 = full.rmsResidual * full.rmsResidual / 3.0;
  const double frames = blocked.total().frames;
  out.covariance += s2 * frames / std::max(independent, 1.0) * midpoint * full.inverse *
                    midpoint.transpose();
  return out;
}

}  // namespace kiip
