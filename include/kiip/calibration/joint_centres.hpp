// SPDX-License-Identifier: MIT
// The functional joint-centre method (docs/mathematics.md, "Joint centres"; SCoRE): the 6x6 normal
// equations of R_a c_a + d_a = R_b c_b + d_b accumulated over the gym frames in constant memory,
// solved with a pseudo-inverse truncated relative to a prior, so a hinge gets the point on its axis
// nearest the prior; corrected for the bias that noisy limb rotations put into the sums.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "kiip/core/types.hpp"

namespace kiip {

/// Normal equations of one joint: N = Σ MᵀM, g = Σ Mᵀr with M = [R_a  −R_b], r = d_b − d_a.
/// Accumulated in double whatever the solver's scalar: a sum over tens of thousands of
/// frames loses the millimetres in float.
struct JointSystem {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;

  /// The unknowns are solved relative to this point (set it near the joint, e.g. the
  /// prior): the sums then stay small and the residual keeps its digits.
  Vec3d origin = Vec3d::Zero();
  /// Σ Ra^T Rb. N = [[n I, -ΣQ], [-ΣQᵀ, n I]] follows from it and the frame count, so
  /// each frame adds 9 numbers instead of a 6x6 block.
  Mat3d sumRelative = Mat3d::Zero();
  Vec6 rhs = Vec6::Zero();
  double rhsSquaredNorm = 0.0;  ///< Σ |r|², for the residual
  int frames = 0;
  /// Smallest cos of the rotation of b relative to a seen (1 + 2 cos θ = tr Q): one acos at
  /// the end instead of one per frame.
  double minCosRelativeAngle = 1.0;

  /// The rotation noise of each limb's fits (docs/mathematics.md, "Rotation noise"): a noisy
  /// fit R̂ = R exp([ω]) has E[R̂] = R (I − S) with S = (tr Σ I − Σ) / 2, Σ the covariance of
  /// ω in the limb's template frame, so Σ Q shrinks and the centres are pulled towards the
  /// limbs' marker centroids, by far more than the noise when the joint moved little. With S
  /// and the offsets u = origin − centroid set (setRotationNoise), normal() and
  /// correctedRhs() are the noise-free system's estimates. Zero: no correction.
  Mat3d parentShrink = Mat3d::Zero();
  Mat3d childShrink = Mat3d::Zero();
  Vec3d parentOffset = Vec3d::Zero();
  Vec3d childOffset = Vec3d::Zero();

  /// Adds one frame in which both limbs have a transform (parent a, child b). noexcept,
  /// no allocation.
  template <class S>
  void add(const Mat3<S>& parent_rotation, const Vec3<S>& parent_translation,
           const Mat3<S>& child_rotation, const Vec3<S>& child_translation) noexcept {
    const Mat3d Ra = parent_rotation.template cast<double>();
    const Mat3d Rb = child_rotation.template cast<double>();
    const Vec3d r = (child_translation.template cast<double>() + Rb * origin) -
                    (parent_translation.template cast<double>() + Ra * origin);
    const Mat3d Q = Ra.transpose() * Rb;
    sumRelative += Q;
    rhs.head<3>() += Ra.transpose() * r;
    rhs.tail<3>() -= Rb.transpose() * r;
    rhsSquaredNorm += r.squaredNorm();
    ++frames;
    minCosRelativeAngle = std::min(minCosRelativeAngle, (Q.trace() - 1.0) / 2.0);
  }

  /// Sets the correction (both shrinks and the limbs' template centroids; see parentShrink).
  void setRotationNoise(const Mat3d& parent_shrink, const Vec3d& parent_centroid,
                        const Mat3d& child_shrink, const Vec3d& child_centroid) noexcept {
    parentShrink = parent_shrink;
    childShrink = child_shrink;
    parentOffset = origin - parent_centroid;
    childOffset = origin - child_centroid;
  }

  /// The sums cleared, the origin and the correction kept.
  [[nodiscard]] JointSystem emptyLike() const noexcept {
    JointSystem out;
    out.origin = origin;
    out.parentShrink = parentShrink;
    out.childShrink = childShrink;
    out.parentOffset = parentOffset;
    out.childOffset = childOffset;
    return out;
  }

  /// N = Σ MᵀM as accumulated: for the residual at a solution.
  [[nodiscard]] Mat6 rawNormal() const noexcept { return normalOf(sumRelative); }

  /// N with Σ Q corrected for the rotation noise, (I + S_a) Σ Q (I + S_b): for the solve.
  [[nodiscard]] Mat6 normal() const noexcept {
    return normalOf(sumRelative + parentShrink * sumRelative + sumRelative * childShrink);
  }

  /// g corrected likewise. The noise is independent of each limb's marker centroid, not of
  /// the origin, so the correction applies to the equations relative to the centroids
  /// (x + u): g_c = diag(I + S_a, I + S_b) (g + N u) − N_c u.
  [[nodiscard]] Vec6 correctedRhs() const noexcept {
    Vec6 u;
    u << parentOffset, childOffset;
    Vec6 centred = rhs + rawNormal() * u;
    centred.head<3>() += parentShrink * centred.head<3>();
    centred.tail<3>() += childShrink * centred.tail<3>();
    return centred - normal() * u;
  }

  /// Radians: the largest rotation of b relative to a seen.
  [[nodiscard]] double maxRelativeAngle() const noexcept {
    return std::acos(std::clamp(minCosRelativeAngle, -1.0, 1.0));
  }

 private:
  [[nodiscard]] Mat6 normalOf(const Mat3d& sum_relative) const noexcept {
    Mat6 n = Mat6::Identity() * static_cast<double>(frames);
    n.topRightCorner<3, 3>() = -sum_relative;
    n.bottomLeftCorner<3, 3>() = -sum_relative.transpose();
    return n;
  }
};

struct JointSolution {
  Vec3d inParent = Vec3d::Zero();
  Vec3d inChild = Vec3d::Zero();
  int rank = 0;                  ///< eigen-directions kept (6 = fully determined)
  double condition = 0.0;        ///< largest / smallest kept eigenvalue
  double rmsResidual = 0.0;      ///< metres, RMS distance between the two limbs' estimates
  double leastAxisMotion = 0.0;  ///< radians, RMS relative motion about the least-moved axis
};

/// Solves the system relative to `prior` (the same point for both limbs; template
/// coordinates): x = x0 + N⁺(g − N x0), cutting eigen-directions of N whose relative motion
/// is below `min_axis_motion` radians RMS, and for a `hinge` (a joint the topology marks so)
/// always the least-moved one, its axis: the centre stays at the prior along it. Never
/// allocates. A template only so that a translation unit that never solves a joint does not
/// instantiate the 6x6 eigen solver (seconds of compile time in each).
template <class System = JointSystem>
JointSolution solveJointSystem(const System& system, const Vec3d& prior, double min_axis_motion,
                               bool hinge = false) noexcept {
  using Mat6 = JointSystem::Mat6;
  using Vec6 = JointSystem::Vec6;
  JointSolution out;
  out.inParent = prior;
  out.inChild = prior;
  if (system.frames == 0) return out;
  const Vec3d relative_prior = prior - system.origin;
  const double n = system.frames;
  // N/n = [[I, −Q̄], [−Q̄ᵀ, I]] has eigenvalues 1 ± σ_i(Q̄): the small three measure how far
  // the joint moved about each axis (1 − σ ≈ 1 − cos θ_rms).
  const Mat6 normal = system.normal();
  const Eigen::SelfAdjointEigenSolver<typename System::Mat6> eigen(normal);
  const Vec6& values = eigen.eigenvalues();  // ascending
  const double cut = n * (1.0 - std::cos(min_axis_motion));
  Vec6 x0;
  x0 << relative_prior, relative_prior;
  const Vec6 g = system.correctedRhs() - normal * x0;
  Vec6 x = x0;
  double smallest_kept = 0.0;
  for (int i = 0; i < 6; ++i) {
    if (values[i] <= cut || (hinge && i == 0)) continue;
    const auto v = eigen.eigenvectors().col(i);
    x += v * (v.dot(g) / values[i]);
    if (out.rank == 0) smallest_kept = values[i];
    ++out.rank;
  }
  out.condition = smallest_kept > 0.0 ? values[5] / smallest_kept : 0.0;
  out.leastAxisMotion = std::acos(std::clamp(1.0 - std::max(values[0], 0.0) / n, -1.0, 1.0));
  const double squared = x.dot(system.rawNormal() * x) - 2.0 * system.rhs.dot(x) +
                         system.rhsSquaredNorm;
  out.rmsResidual = std::sqrt(std::max(squared, 0.0) / n);
  out.inParent = x.head<3>() + system.origin;
  out.inChild = x.tail<3>() + system.origin;
  return out;
}

}  // namespace kiip
