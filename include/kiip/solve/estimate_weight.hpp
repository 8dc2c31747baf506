// SPDX-License-Identifier: MIT
// How much to trust one limb's estimate of a joint centre: the inverse of its expected
// squared error under independent isotropic point noise, from the points fitted, their
// variances, and how far the joint lies from their cluster (the lever arm that turns
// rotation error into position).
#pragma once

#include <array>
#include <cstddef>
#include <limits>

#include "kiip/core/skew.hpp"
#include "kiip/rotation/concept.hpp"

namespace kiip {

/// Expected squared error of `joint` (template coordinates) estimated by an unweighted
/// least-squares rigid fit of the visible `points`, where point i carries isotropic noise of
/// variance `variance[i]` (any unit; the result is in the same unit). Small-angle model: the
/// fit moves the joint by Σ_i ((1/n) I − [D]× J⁻¹ [a_i]×) e_i, with a_i the point's offset
/// from the visible centroid, J = Σ (|a_i|² I − a_i a_iᵀ) and D the joint's offset; the
/// variance is Σ_i variance[i] ‖(1/n) I − [D]× J⁻¹ [a_i]×‖²_F. With equal variances this
/// is 3/n + tr([D]× J⁻¹ [D]×ᵀ). Never allocates; +inf when the visible points are
/// degenerate (fewer than 3, or collinear).
template <class S, int N, std::size_t M>
  requires(M >= static_cast<std::size_t>(N))
S estimateVariance(const LimbPoints<S, N>& points, const std::array<S, M>& variance,
                   const Vec3<S>& joint) noexcept {
  constexpr S infinite = std::numeric_limits<S>::infinity();
  Vec3<S> centroid = Vec3<S>::Zero();
  int n = 0;
  for (int i = 0; i < points.size; ++i) {
    if (!points.visible[static_cast<std::size_t>(i)]) continue;
    centroid += points.reference[static_cast<std::size_t>(i)];
    ++n;
  }
  if (n < 3) return infinite;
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
  if (!invertible) return infinite;
  const Mat3<S> lever = skew<S>(joint - centroid) * inverse;
  const S inv_n = S(1) / static_cast<S>(n);
  S total = S(0);
  for (int i = 0; i < points.size; ++i) {
    const auto slot = static_cast<std::size_t>(i);
    if (!points.visible[slot]) continue;
    const Mat3<S> a = Mat3<S>::Identity() * inv_n -
                      lever * skew<S>(points.reference[slot] - centroid);
    total += variance[slot] * a.squaredNorm();
  }
  return total;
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

/// The same expected squared error (units of σ²) for the fit `Rotation` actually performs,
/// by linear propagation: each visible point's observation is moved by a small step along
/// each axis and the joint refitted. A method that uses only some of the points, or not in
/// the least-squares way (TriangleRotation), has a larger error than estimateVariance's
/// model says, and the joint estimates' weights must know. Set-up, not the frame path:
/// 3n + 1 fits, computed in double. +inf when the points cannot be fitted.
template <class Rotation, class S, int N>
double fittedEstimateVariance(const LimbPoints<S, N>& points, const Vec3<S>& joint) noexcept {
  constexpr double infinite = std::numeric_limits<double>::infinity();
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
  if (!Rotation::fit(p, fit)) return infinite;
  const Vec3<double> at_rest = fit.rotation * c + fit.translation;
  // A step well above rounding and far below the cluster's size, where the fit is linear.
  constexpr double step = 1e-6;
  double total = 0.0;
  for (int i = 0; i < p.size; ++i) {
    const auto slot = static_cast<std::size_t>(i);
    if (!p.visible[slot]) continue;
    for (int axis = 0; axis < 3; ++axis) {
      p.observed[slot][axis] += step;
      const bool ok = Rotation::fit(p, fit);
      p.observed[slot][axis] -= step;
      if (!ok) return infinite;
      total += ((fit.rotation * c + fit.translation - at_rest) / step).squaredNorm();
    }
  }
  return total;
}

}  // namespace kiip
