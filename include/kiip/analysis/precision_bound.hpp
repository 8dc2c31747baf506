// SPDX-License-Identifier: MIT
// The information limit of a per-frame solve: the Cramér–Rao lower bound on each joint
// centre's covariance, from one frame's true marker positions, the true joint centres and the
// marker noise. A marker-set designer's tool (how precise can this cluster make this knee?) and
// the yardstick docs/accuracy.md holds the solver against. Analysis only: it allocates.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "kiip/core/marker.hpp"
#include "kiip/core/skew.hpp"
#include "kiip/core/types.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::analysis {

/// Writes, for every joint, the smallest covariance (m²) any unbiased estimator of its centre
/// from this frame's visible markers alone can have: no motion prior, no other frame. The model
/// is the solver's, with everything but the pose known exactly: rigid limbs with their true
/// marker positions, ball joints at the true centres; parameters the root limb's pose (6) and
/// each other limb's rotation about its proximal joint (3); each visible marker coordinate with
/// independent Gaussian noise of `sigma` (m). `markers` are the true positions (their visible()
/// says which count), `joints[j]` joint j's true centre.
/// \return false, covariances untouched, when the frame does not fix the skeleton's pose (a limb
///   whose visible markers and joints leave a rotation free) or sigma is not positive.
template <class Topology, class S, std::size_t M, class Joints, class Covariances>
[[nodiscard]] bool jointCovarianceBound(const TopologyTraitsOf<Topology>& topology,
                                        const MarkerFrame<S, M>& markers, const Joints& joints,
                                        double sigma, Covariances& covariance) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) return false;
  const auto limbs = static_cast<Eigen::Index>(topology.limbCount);
  const Eigen::Index parameters = 3 + 3 * limbs;  // root translation, then each limb's rotation
  auto rotation = [](std::size_t l) { return 3 + 3 * static_cast<Eigen::Index>(l); };
  // A limb's anchor moves by anchor[l] · δθ: the world origin for the root (any fixed point
  // parametrises its translation), its proximal joint for the others, which moves with the
  // parent limb's anchor and rotation.
  std::array<Eigen::MatrixXd, TopologyTraitsOf<Topology>::limbCapacity> anchor;
  std::array<Vec3d, TopologyTraitsOf<Topology>::limbCapacity> anchorAt;
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(parameters, parameters);
  Eigen::MatrixXd row(3, parameters);
  for (std::size_t k = 0; k < topology.limbCount; ++k) {
    const auto l = static_cast<std::size_t>(topology.limbOrder[k]);
    if (static_cast<int>(l) == topology.root) {
      anchor[l] = Eigen::MatrixXd::Zero(3, parameters);
      anchor[l].leftCols(3).setIdentity();
      anchorAt[l].setZero();
    } else {
      const auto p = static_cast<std::size_t>(topology.parentLimb[l]);
      const auto j = static_cast<std::size_t>(topology.proximalJoint[l]);
      anchorAt[l] = Vec3d(joints[j].template cast<double>());
      anchor[l] = anchor[p];
      anchor[l].middleCols(rotation(p), 3) -= skew<double>(anchorAt[l] - anchorAt[p]);
    }
    for (int i = 0; i < topology.limbMarkers[l]; ++i) {
      const auto& marker = markers.markers[static_cast<std::size_t>(topology.markerOffset[l] + i)];
      if (!marker.visible()) continue;
      // δx = δA + δω × (x − A)
      row = anchor[l];
      row.middleCols(rotation(l), 3) -=
          skew<double>(marker.position.template cast<double>() - anchorAt[l]);
      information.noalias() += row.transpose() * row;
    }
  }
  const Eigen::LDLT<Eigen::MatrixXd> factor(information);
  if (factor.info() != Eigen::Success || !factor.isPositive()) return false;
  // Relative to the largest pivot: a rotation that no marker constrains leaves a zero pivot
  // up to rounding.
  const Eigen::VectorXd pivots = factor.vectorD();
  if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    const Eigen::MatrixXd& g = anchor[static_cast<std::size_t>(topology.jointChild[j])];
    covariance[j] = sigma * sigma * (g * factor.solve(g.transpose()));
  }
  return true;
}

/// E|e| for e ~ N(0, covariance): the mean error distance a covariance predicts, comparable with
/// the mean joint errors Kiip reports. Over a fixed 4096-point quasi-random sample of the
/// standard normal (Halton, Box–Muller): the same answer every run, within about 0.5 %.
inline double expectedDistance(const Mat3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Mat3d> eigen(covariance);
  const Vec3d scale = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  auto halton = [](int index, int base) {
    double f = 1.0, r = 0.0;
    for (int i = index; i > 0; i /= base) {
      f /= base;
      r += f * (i % base);
    }
    return r;
  };
  constexpr int samples = 4096;
  double sum = 0.0;
  for (int n = 1; n <= samples; ++n) {
    const double u1 = halton(n, 2), u2 = halton(n, 3), u3 = halton(n, 5), u4 = halton(n, 7);
    const double r1 = std::sqrt(-2.0 * std::log(u1)), r2 = std::sqrt(-2.0 * std::log(u3));
    const Vec3d z(r1 * std::cos(2.0 * std::numbers::pi * u2),
                  r1 * std::sin(2.0 * std::numbers::pi * u2),
                  r2 * std::cos(2.0 * std::numbers::pi * u4));
    sum += scale.cwiseProduct(z).norm();
  }
  return sum / samples;
}

}  // namespace kiip::analysis
