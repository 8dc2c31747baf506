// SPDX-License-Identifier: MIT
// The joint-constrained refinement of the per-frame solve (issue 12, opt-in through
// SolveOptions::refineSkeleton): after every limb has been fitted on its own, a few
// Gauss-Newton steps over all limb poses at once pull neighbouring fits together at their
// shared joints, so that each joint is placed from every marker of its limbs' chain.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include <Eigen/Cholesky>

#include "kiip/calibration/calibration.hpp"
#include "kiip/core/skew.hpp"
#include "kiip/rotation/concept.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

/// The weights of one refinement, in units of 1 / (1 mm)² so that the normal equations stay
/// near 1 whatever the scalar: a limb's markers weigh (1 mm)² / σ_m², a joint's gap
/// (1 mm)² / σ_j² (0: the joint has no term).
template <class S, std::size_t LimbCapacity, std::size_t JointCapacity>
struct SkeletonWeights {
  std::array<S, LimbCapacity> marker{};
  std::array<S, JointCapacity> joint{};
};

namespace detail {

/// exp([w]x): Rodrigues' formula, with its series below an angle where sin θ / θ rounds.
template <class S>
Mat3<S> rotationExp(const Vec3<S>& w) noexcept {
  const S theta2 = w.squaredNorm();
  const Mat3<S> k = skew(w);
  S a, b;
  if (theta2 < S(1e-8)) {
    a = S(1) - theta2 / S(6);
    b = S(0.5) - theta2 / S(24);
  } else {
    const S theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (S(1) - std::cos(theta)) / theta2;
  }
  return Mat3<S>::Identity() + a * k + b * (k * k);
}

/// J^T J and J^T r of one point term with Jacobian J = [-[a]x, I] (a: the point's offset
/// from its limb's pivot, r its residual), weighted: what a marker or one side of a joint
/// gap adds to its limb's 6x6 block.
template <class S>
void addPointTerm(const Vec3<S>& a, const Vec3<S>& r, S w, Eigen::Matrix<S, 6, 6>& h,
                  Eigen::Matrix<S, 6, 1>& rhs) noexcept {
  const Mat3<S> ax = skew(a);
  h.template topLeftCorner<3, 3>() += w * (Mat3<S>::Identity() * a.squaredNorm() - a * a.transpose());
  h.template topRightCorner<3, 3>() += w * ax;
  h.template bottomLeftCorner<3, 3>() -= w * ax;
  h.template bottomRightCorner<3, 3>() += w * Mat3<S>::Identity();
  rhs.template head<3>() -= w * a.cross(r);
  rhs.template tail<3>() -= w * r;
}

}  // namespace detail

/// Refines `fits` (in and out) of the limbs marked `active` by Gauss-Newton on
///   Σ_limbs Σ_visible markers w_l |R_l t_i + d_l − z_i|² + Σ_joints w_j |R_p c_p + d_p − R_c c_c − d_c|²
/// (a soft joint constraint; w_j large makes it nearly hard), started from the fits given.
/// Each step moves every active limb by a small rotation about its pivot (its template
/// centroid, as fitted) and a translation: 6 unknowns per limb. The normal matrix has one
/// 6x6 block per limb and one off-diagonal block per joint term, the tree of the topology,
/// so it is factorised without fill-in by eliminating each limb into its parent, leaves
/// first (block Cholesky in the reverse of limbOrder), then solved root first. A joint term
/// needs both its limbs active, the joint calibrated and w_j > 0; a limb whose proximal
/// joint has no term starts a subtree of its own. A limb needs no marker of its own when its
/// joint terms hold it (`damping` on each step keeps a direction nothing holds, such as a
/// marker-less limb's spin about its bone, where it is).
/// \return the steps taken (at most `iterations`; fewer once a step moves no point by more
///   than `tolerance` metres), or -1 when a block was not positive definite (the fits are
///   then as given). Noise-free data with a consistent calibration: every fit is already the
///   optimum, the first step is zero and the fits do not change. noexcept, never allocates.
template <class S, class Topology, int N, std::size_t L, std::size_t J>
int refineSkeleton(const TopologyTraitsOf<Topology>& topology,
                   const Calibration<S, Topology>& calibration,
                   const std::array<LimbPoints<S, N>, L>& points,
                   const SkeletonWeights<S, L, J>& weights, const std::array<bool, L>& active,
                   std::array<RigidFit<S>, L>& fits, int iterations, S tolerance = S(1e-9),
                   S damping = S(1e-6)) noexcept {
  using Mat6 = Eigen::Matrix<S, 6, 6>;
  using Vec6 = Eigen::Matrix<S, 6, 1>;
  // Positions in millimetres inside: with weights near 1 the blocks are then near 1 too,
  // which keeps float's normal equations well scaled.
  constexpr S mm = S(1000);
  using Mat36 = Eigen::Matrix<S, 3, 6>;
  using Mat64 = Eigen::Matrix<S, 6, 4>;
  std::array<Mat6, L> h;
  std::array<Vec6, L> rhs;
  std::array<Vec6, L> step;
  // A limb's proximal joint term, gap' = gap + Jp δ_parent − Jc δ_l: its two Jacobians and
  // weight. The coupling block H(l, parent) = −w Jc^T Jp has rank 3, so eliminating l needs
  // H_ll⁻¹ against Jc^T and the right-hand side only (`solved`: 6x3 and 6x1 side by side).
  std::array<Mat36, L> jp;
  std::array<Mat36, L> jc;
  std::array<S, L> wj{};
  std::array<Mat64, L> solved;
  std::array<bool, L> linked{};
  // The parent limb of a linked limb, from its joint: never topology.parentLimb's -1 for the
  // root, which gcc cannot see is unreachable behind `linked` (-Warray-bounds).
  std::array<std::size_t, L> up{};
  std::array<Vec3<S>, L> pivot;
  std::array<Vec3<S>, L> centroid;  // template centroid of each limb's markers, metres
  Eigen::LLT<Mat6> factor;
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    centroid[l].setZero();
    const int n = points[l].size;
    for (int i = 0; i < n; ++i) centroid[l] += points[l].reference[static_cast<std::size_t>(i)];
    if (n > 0) centroid[l] /= static_cast<S>(n);
  }
  std::array<RigidFit<S>, L> start = fits;
  int taken = 0;
  for (; taken < iterations; ++taken) {
    for (std::size_t l = 0; l < topology.limbCount; ++l) {
      if (!active[l]) continue;
      const RigidFit<S>& fit = fits[l];
      pivot[l] = (fit.rotation * centroid[l] + fit.translation) * mm;
      linked[l] = false;
      // The markers' terms summed first (Σ a, Σ a aᵀ, Σ a × r, Σ r), then put into the block
      // once: J = [−[a]x, I] per marker gives H = w [Σ|a|² I − Σ a aᵀ, [Σa]x; −[Σa]x, n I].
      const LimbPoints<S, N>& p = points[l];
      Vec3<S> sum_a = Vec3<S>::Zero(), sum_r = Vec3<S>::Zero(), sum_axr = Vec3<S>::Zero();
      Mat3<S> sum_aa = Mat3<S>::Zero();
      int n = 0;
      for (int i = 0; i < p.size; ++i) {
        const auto slot = static_cast<std::size_t>(i);
        if (!p.visible[slot]) continue;
        const Vec3<S> at = (fit.rotation * p.reference[slot] + fit.translation) * mm;
        const Vec3<S> a = at - pivot[l];
        const Vec3<S> r = at - p.observed[slot] * mm;
        sum_a += a;
        sum_r += r;
        sum_axr += a.cross(r);
        sum_aa.noalias() += a * a.transpose();
        ++n;
      }
      const S w = weights.marker[l];
      const Mat3<S> ax = skew(sum_a);
      Mat6& block = h[l];
      block.template topLeftCorner<3, 3>() =
          w * (Mat3<S>::Identity() * sum_aa.trace() - sum_aa) +
          Mat3<S>::Identity() * (damping * S(1e4));  // radians against mm: a 100 mm lever
      block.template topRightCorner<3, 3>() = w * ax;
      block.template bottomLeftCorner<3, 3>() = -w * ax;
      block.template bottomRightCorner<3, 3>() =
          Mat3<S>::Identity() * (w * static_cast<S>(n) + damping);
      // Fixed-size halves, not a comma initializer: its run-time-sized blocks let gcc 12 read
      // a Vec3<float> with a 4-float load (-Warray-bounds).
      rhs[l].template head<3>() = -w * sum_axr;
      rhs[l].template tail<3>() = -w * sum_r;
    }
    for (std::size_t j = 0; j < topology.jointCount; ++j) {
      const auto parent = static_cast<std::size_t>(topology.jointParent[j]);
      const auto child = static_cast<std::size_t>(topology.jointChild[j]);
      const S w = weights.joint[j];
      if (!(w > S(0)) || !active[parent] || !active[child] || !calibration.jointCalibrated[j])
        continue;
      const Vec3<S> from_parent =
          (fits[parent].rotation * calibration.jointInParent[j] + fits[parent].translation) * mm;
      const Vec3<S> from_child =
          (fits[child].rotation * calibration.jointInChild[j] + fits[child].translation) * mm;
      const Vec3<S> gap = from_parent - from_child;
      const Vec3<S> a = from_parent - pivot[parent];
      const Vec3<S> c = from_child - pivot[child];
      // gap' = gap + Jp δp − Jc δc with Jp = [−[a]x, I], Jc = [−[c]x, I].
      detail::addPointTerm(a, gap, w, h[parent], rhs[parent]);
      detail::addPointTerm(c, Vec3<S>(-gap), w, h[child], rhs[child]);
      jp[child] << -skew(a), Mat3<S>::Identity();
      jc[child] << -skew(c), Mat3<S>::Identity();
      wj[child] = w;
      up[child] = parent;
      linked[child] = true;
    }
    // Leaves first: each limb's block is factorised and its Schur complement folded into
    // its parent's, which a tree does without fill-in. With C = H(l, p) = −w Jc^T Jp:
    // H_pp −= Cᵀ H_ll⁻¹ C = w² Jpᵀ (Jc H_ll⁻¹ Jcᵀ) Jp and b_p −= Cᵀ H_ll⁻¹ b_l = −w Jpᵀ Jc H_ll⁻¹ b_l.
    for (std::size_t i = topology.limbCount; i-- > 0;) {
      const auto l = static_cast<std::size_t>(topology.limbOrder[i]);
      if (!active[l]) continue;
      factor.compute(h[l]);
      if (factor.info() != Eigen::Success) {
        fits = start;
        return -1;
      }
      if (!linked[l]) {
        solved[l].col(3) = factor.solve(rhs[l]);
        continue;
      }
      solved[l] << jc[l].transpose(), rhs[l];
      factor.solveInPlace(solved[l]);
      const std::size_t parent = up[l];
      const Eigen::Matrix<S, 3, 4> reduced = jc[l] * solved[l];
      const S w = wj[l];
      h[parent].noalias() -= (w * w) * jp[l].transpose() * (reduced.template leftCols<3>() * jp[l]);
      rhs[parent].noalias() += w * jp[l].transpose() * reduced.col(3);
    }
    // Root first: δ_l = H_ll⁻¹ (b_l − C δ_p) = H_ll⁻¹ b_l + w H_ll⁻¹ Jcᵀ (Jp δ_p).
    S largest = S(0);
    for (std::size_t i = 0; i < topology.limbCount; ++i) {
      const auto l = static_cast<std::size_t>(topology.limbOrder[i]);
      if (!active[l]) continue;
      step[l] = solved[l].col(3);
      if (linked[l])
        step[l].noalias() += wj[l] * solved[l].template leftCols<3>() *
                             (jp[l] * step[up[l]]);
      // How far the step moves a point 100 mm from the pivot, in mm.
      largest = std::max(largest, step[l].template tail<3>().norm() +
                                      S(100) * step[l].template head<3>().norm());
    }
    if (std::isnan(largest)) {  // leave the fits as they were
      fits = start;
      return -1;
    }
    for (std::size_t l = 0; l < topology.limbCount; ++l) {
      if (!active[l]) continue;
      RigidFit<S>& fit = fits[l];
      const Mat3<S> turn = detail::rotationExp(Vec3<S>(step[l].template head<3>()));
      const Vec3<S> o = pivot[l] / mm;
      fit.rotation = turn * fit.rotation;
      fit.translation = turn * (fit.translation - o) + o + step[l].template tail<3>() / mm;
    }
    if (largest <= tolerance * mm) {
      ++taken;
      break;
    }
  }
  // The fits' RMS over their own visible markers, as a fit reports it.
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    if (!active[l]) continue;
    const LimbPoints<S, N>& p = points[l];
    S sum = S(0);
    int n = 0;
    for (int i = 0; i < p.size; ++i) {
      const auto slot = static_cast<std::size_t>(i);
      if (!p.visible[slot]) continue;
      sum += (fits[l].rotation * p.reference[slot] + fits[l].translation - p.observed[slot])
                 .squaredNorm();
      ++n;
    }
    if (n > 0) fits[l].rms = std::sqrt(sum / static_cast<S>(n));
  }
  return taken;
}

}  // namespace kiip
