// SPDX-License-Identifier: MIT
// How much to trust one limb's estimate of a joint centre: its error covariance (and the
// inverse of its trace, the scalar weight) under independent isotropic point noise, from the
// points fitted, their variances, and how far the joint lies from their cluster (the lever arm
// that turns rotation error into position); and two limbs' estimates combined by it.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "kiip/core/skew.hpp"
#include "kiip/rotation/concept.hpp"

namespace kiip {

/// The error covariance (3 x 3, template coordinates) of `joint` estimated by an unweighted
/// least-squares rigid fit of the visible `points`, where point i carries isotropic noise of
/// variance `variance[i]` (any unit; the result is in its square's unit). Small-angle model:
/// the fit moves the joint by Σ_i A_i e_i, A_i = (1/n) I − [D]× J⁻¹ [a_i]×, with a_i the
/// point's offset from the visible centroid, J = Σ (|a_i|² I − a_i a_iᵀ) and D the joint's
/// offset; the covariance is Σ_i variance[i] A_i A_iᵀ. Long along the directions the
/// cluster's rotation error swings the joint, short along the lever arm. Never allocates;
/// false when the visible points are degenerate (fewer than 3, or collinear).
template <class S, int N, std::size_t M>
  requires(M >= static_cast<std::size_t>(N))
bool estimateCovariance(const LimbPoints<S, N>& points, const std::array<S, M>& variance,
                        const Vec3<S>& joint, Mat3<S>& covariance) noexcept {
  Vec3<S> centroid = Vec3<S>::Zero();
  int n = 0;
  for (int i = 0; i < points.size; ++i) {
    if (!points.visible[static_cast<std::size_t>(i)]) continue;
    centroid += points.reference[static_cast<std::size_t>(i)];
    ++n;
  }
  if (n < 3) return false;
  centroid /= static_cast<S>(n);
  Mat3<S> scatter = Mat3<S>::Zero();
  for (int i = 0; i < points.size; ++i) {
    if (!points.visible[static_cast<std::size_t>(i)]) continue;
    const Vec3<S> a = points.reference[static_cast<std::size_t>(i)] - centroid;
    scatter += a * a.transpose();
  }
  const Mat3<S> inertia = Mat3<S>::Identity() * scatter.trace() - scatter;
  bool invertible = false;
  Mat3<S> inverse;
  S determinant;
  inertia.computeInverseAndDetWithCheck(inverse, determinant, invertible,
                                        S(1e-12) * inertia.trace() * inertia.trace() *
                                            inertia.trace());
  if (!invertible) return false;
  const Mat3<S> lever = skew<S>(joint - centroid) * inverse;
  const S inv_n = S(1) / static_cast<S>(n);
  covariance.setZero();
  for (int i = 0; i < points.size; ++i) {
    const auto slot = static_cast<std::size_t>(i);
    if (!points.visible[slot]) continue;
    const Mat3<S> a = Mat3<S>::Identity() * inv_n -
                      lever * skew<S>(points.reference[slot] - centroid);
    covariance.noalias() += variance[slot] * (a * a.transpose());
  }
  return true;
}

/// Expected squared error of the same estimate: the trace of estimateCovariance. With equal
/// variances it is 3/n + tr([D]× J⁻¹ [D]×ᵀ). +inf when the visible points are degenerate.
template <class S, int N, std::size_t M>
  requires(M >= static_cast<std::size_t>(N))
S estimateVariance(const LimbPoints<S, N>& points, const std::array<S, M>& variance,
                   const Vec3<S>& joint) noexcept {
  Mat3<S> covariance;
  return estimateCovariance(points, variance, joint, covariance)
             ? covariance.trace()
             : std::numeric_limits<S>::infinity();
}

/// Two estimates of one joint combined by their information matrices, each given in its own
/// limb's template axes with that limb's world rotation: x = x_0 + R_0 y with
/// (W_0 + W_1') y = W_1' R_0ᵀ (x_1 − x_0), W_1' = Q W_1 Qᵀ, Q = R_0ᵀ R_1. Written out, on the
/// frame path for every joint: symmetric 3 x 3 algebra and one division. False (and
/// `combined` untouched) when the summed information is singular or not finite.
template <class S>
bool combineByInformation(const Mat3<S>& information_0, const Mat3<S>& rotation_0,
                          const Vec3<S>& estimate_0, const Mat3<S>& information_1,
                          const Mat3<S>& rotation_1, const Vec3<S>& estimate_1,
                          Vec3<S>& combined) noexcept {
  const Mat3<S> q = rotation_0.transpose() * rotation_1;
  const Mat3<S> qw = q * information_1;
  // W_1' is symmetric: its six distinct entries.
  const S s00 = qw.row(0).dot(q.row(0)), s01 = qw.row(0).dot(q.row(1)),
          s02 = qw.row(0).dot(q.row(2)), s11 = qw.row(1).dot(q.row(1)),
          s12 = qw.row(1).dot(q.row(2)), s22 = qw.row(2).dot(q.row(2));
  const Vec3<S> gap = rotation_0.transpose() * (estimate_1 - estimate_0);
  const Vec3<S> rhs(s00 * gap.x() + s01 * gap.y() + s02 * gap.z(),
                    s01 * gap.x() + s11 * gap.y() + s12 * gap.z(),
                    s02 * gap.x() + s12 * gap.y() + s22 * gap.z());
  const Mat3<S>& w = information_0;
  const S a00 = w(0, 0) + s00, a01 = S(0.5) * (w(0, 1) + w(1, 0)) + s01,
          a02 = S(0.5) * (w(0, 2) + w(2, 0)) + s02, a11 = w(1, 1) + s11,
          a12 = S(0.5) * (w(1, 2) + w(2, 1)) + s12, a22 = w(2, 2) + s22;
  // Cofactors of the symmetric sum.
  const S c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
  const S c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
  const S determinant = a00 * c00 + a01 * c01 + a02 * c02;
  if (!(determinant > S(0)) || !(determinant < std::numeric_limits<S>::infinity())) return false;
  const S inv = S(1) / determinant;
  const Vec3<S> y((c00 * rhs.x() + c01 * rhs.y() + c02 * rhs.z()) * inv,
                  (c01 * rhs.x() + c11 * rhs.y() + c12 * rhs.z()) * inv,
                  (c02 * rhs.x() + c12 * rhs.y() + c22 * rhs.z()) * inv);
  combined = estimate_0 + rotation_0 * y;
  return true;
}

/// A joint estimate `estimate` (information `information`, world axes, units of 1/σ²) moved
/// onto the spheres that a limb with too few markers to fit still puts it on: the joint lies
/// |c − r_i| from each visible marker i (template position r_i, observed o_i; c the joint in
/// the limb's template), each distance as uncertain as one marker (σ²). Gauss-Newton from
/// the estimate on (a − x)ᵀ W (a − x) + Σ_i (|a − o_i| − |c − r_i|)²: a leaf limb with two
/// markers fixes the joint on a circle and the other limb's estimate picks the point of it.
/// `covariance` is the inverse of the summed information (units of σ²); `misfit` the
/// minimised sum, in the positions' unit squared (divide by σ² for a chi-square). Never
/// allocates; false without a visible marker, or when the information stays singular.
template <class S, int N>
bool constrainToMarkerDistances(const LimbPoints<S, N>& points, const Vec3<S>& joint,
                                const Mat3<S>& information, const Vec3<S>& estimate,
                                Vec3<S>& constrained, Mat3<S>& covariance, S& misfit) noexcept {
  Vec3<S> a = estimate;
  bool any = false;
  // Quadratic convergence near the joint; the rounding floor of S ends it early.
  for (int iteration = 0; iteration < 10; ++iteration) {
    Mat3<S> hessian = S(0.5) * (information + information.transpose());
    Vec3<S> gradient = hessian * (a - estimate);
    misfit = (a - estimate).dot(gradient);
    for (int i = 0; i < points.size; ++i) {
      const auto slot = static_cast<std::size_t>(i);
      if (!points.visible[slot]) continue;
      const Vec3<S> offset = a - points.observed[slot];
      const S distance = offset.norm();
      if (!(distance > S(0))) return false;
      const Vec3<S> direction = offset / distance;
      const S gap = distance - (joint - points.reference[slot]).norm();
      hessian.noalias() += direction * direction.transpose();
      gradient += gap * direction;
      misfit += gap * gap;
      any = true;
    }
    if (!any) return false;
    bool invertible = false;
    S determinant;
    hessian.computeInverseAndDetWithCheck(covariance, determinant, invertible, S(0));
    if (!invertible || !std::isfinite(determinant)) return false;
    const Vec3<S> step = covariance * gradient;
    a -= step;
    if (step.norm() <= S(16) * std::numeric_limits<S>::epsilon() * (S(1) + a.norm())) break;
  }
  constrained = a;
  return std::isfinite(a.sum());
}

/// 1 / estimateVariance with every point's variance 1 (units of 1/σ²): the weight of a
/// joint estimate from a limb's own markers. 0 when the visible cluster is degenerate.
template <class S, int N>
S estimateWeight(const LimbPoints<S, N>& points, const Vec3<S>& joint) noexcept {
  std::array<S, static_cast<std::size_t>(N)> unit;
  unit.fill(S(1));
  const S variance = estimateVariance(points, unit, joint);
  return variance < std::numeric_limits<S>::infinity() ? S(1) / variance : S(0);
}

/// The same error covariance (units of σ², template coordinates) for the fit `Rotation`
/// actually performs, by linear propagation: each visible point's observation is moved by a
/// small step along each axis and the joint refitted. A method that uses only some of the
/// points, or not in the least-squares way (TriangleRotation), has a larger error than
/// estimateCovariance's model says, and the joint estimates' weights must know. Set-up, not
/// the frame path: 3n + 1 fits, computed in double. False when the points cannot be fitted.
template <class Rotation, class S, int N>
bool fittedEstimateCovariance(const LimbPoints<S, N>& points, const Vec3<S>& joint,
                              Mat3<double>& covariance) noexcept {
  LimbPoints<double, N> p;
  p.size = points.size;
  for (int i = 0; i < points.size; ++i) {
    const auto slot = static_cast<std::size_t>(i);
    p.reference[slot] = points.reference[slot].template cast<double>();
    p.observed[slot] = p.reference[slot];
    p.visible[slot] = points.visible[slot];
  }
  const Vec3<double> c = joint.template cast<double>();
  RigidFit<double> fit;
  if (!Rotation::fit(p, fit)) return false;
  const Vec3<double> at_rest = fit.rotation * c + fit.translation;
  // A step well above rounding and far below the cluster's size, where the fit is linear.
  constexpr double step = 1e-6;
  covariance.setZero();
  for (int i = 0; i < p.size; ++i) {
    const auto slot = static_cast<std::size_t>(i);
    if (!p.visible[slot]) continue;
    for (int axis = 0; axis < 3; ++axis) {
      p.observed[slot][axis] += step;
      const bool ok = Rotation::fit(p, fit);
      p.observed[slot][axis] -= step;
      if (!ok) return false;
      const Vec3<double> moved = (fit.rotation * c + fit.translation - at_rest) / step;
      covariance.noalias() += moved * moved.transpose();
    }
  }
  return true;
}

/// Its trace: the expected squared error. +inf when the points cannot be fitted.
template <class Rotation, class S, int N>
double fittedEstimateVariance(const LimbPoints<S, N>& points, const Vec3<S>& joint) noexcept {
  Mat3<double> covariance;
  return fittedEstimateCovariance<Rotation>(points, joint, covariance)
             ? covariance.trace()
             : std::numeric_limits<double>::infinity();
}

}  // namespace kiip
