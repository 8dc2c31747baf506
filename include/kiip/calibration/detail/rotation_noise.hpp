// SPDX-License-Identifier: MIT
// Calibration: how noisy each limb's fitted rotations are, measured over the gym from the fit
// residuals and the visible markers' geometry, as the shrink the joint systems correct for
// (docs/mathematics.md, "Rotation noise").
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "kiip/core/types.hpp"
#include "kiip/fit/detail/all_limb_fits.hpp"
#include "kiip/rotation/svd.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::detail {

/// One limb's rotation noise over the gym frames whose fits the joint systems use.
struct RotationNoise {
  double squares = 0.0;   ///< Σ squared fit residuals (m²)
  double freedoms = 0.0;  ///< Σ (3 × visible − 6): their degrees of freedom
  /// Σ J⁻¹, J = Σ_k (|m_k|² I − m_k m_kᵀ) over the visible template points m_k relative to
  /// their centroid (the cluster's inertia): a least-squares fit's rotation covariance is
  /// σ² J⁻¹ to first order, σ² the noise variance per coordinate.
  Mat3d sumInverseInertia = Mat3d::Zero();
  int fits = 0;
  /// Σ δδᵀ, δ the rotation from the least-squares fit to the policy's own fit (template
  /// frame), for a rotation method that is not the least-squares optimum: an efficient
  /// estimator's error is uncorrelated with its difference to any other unbiased one, so the
  /// policy's covariance is the least-squares one plus the difference's.
  Mat3d sumExcess = Mat3d::Zero();
  int excessFits = 0;

  /// J⁻¹ of the template points `points[0..count)`; false when they are (nearly) collinear,
  /// which leaves the rotation about their line undetermined.
  template <class Points>
  static bool inverseInertia(const Points& points, int count, Mat3d& out) noexcept {
    if (count < 3) return false;
    Vec3d mean = Vec3d::Zero();
    for (int k = 0; k < count; ++k) mean += points[static_cast<std::size_t>(k)];
    mean /= count;
    Mat3d inertia = Mat3d::Zero();
    for (int k = 0; k < count; ++k) {
      const Vec3d m = points[static_cast<std::size_t>(k)] - mean;
      inertia += m.squaredNorm() * Mat3d::Identity() - m * m.transpose();
    }
    const double scale = inertia.trace();
    if (!(inertia.determinant() > 1e-9 * scale * scale * scale)) return false;
    out = inertia.inverse();
    return true;
  }

  /// One fit of `count` visible markers with RMS residual `rms` (metres) and the inverse
  /// inertia of their template points.
  void add(double rms, int count, const Mat3d& inverse_inertia) noexcept {
    squares += rms * rms * count;
    freedoms += 3.0 * count - 6.0;
    sumInverseInertia += inverse_inertia;
    ++fits;
  }

  /// The same from the visible template points themselves.
  template <class Points>
  void add(double rms, const Points& visible, int count) noexcept {
    Mat3d inverse;
    if (inverseInertia(visible, count, inverse)) add(rms, count, inverse);
  }

  /// The policy's rotation against the least-squares one in the same frame.
  void addExcess(const Mat3d& least_squares, const Mat3d& policy) noexcept {
    const Mat3d d = least_squares.transpose() * policy;
    const Vec3d delta(0.5 * (d(2, 1) - d(1, 2)), 0.5 * (d(0, 2) - d(2, 0)),
                      0.5 * (d(1, 0) - d(0, 1)));
    sumExcess += delta * delta.transpose();
    ++excessFits;
  }

  /// The noise variance per coordinate (m²): the residuals over their degrees of freedom.
  [[nodiscard]] double variance() const noexcept { return freedoms > 0.0 ? squares / freedoms : 0.0; }

  /// S = (tr Σ I − Σ) / 2 with Σ the rotation covariance in the template frame: E[R̂] = R (I − S).
  [[nodiscard]] Mat3d shrink() const noexcept {
    if (fits == 0) return Mat3d::Zero();
    Mat3d covariance = variance() * sumInverseInertia / fits;
    if (excessFits > 0) covariance += sumExcess / excessFits;
    return 0.5 * (covariance.trace() * Mat3d::Identity() - covariance);
  }
};

/// Every limb's RotationNoise over the frames a calibration feeds its joint systems, fitted
/// with `Rotation`. For a policy other than SvdRotation each frame is also fitted by least
/// squares, for the excess. Fixed size, no allocation.
template <class Rotation, class Topology>
class LimbRotationNoise {
 public:
  using Traits = TopologyTraitsOf<Topology>;
  using Fits = std::array<RigidFit<double>, Traits::limbCapacity>;

  explicit LimbRotationNoise(const Traits& topology) noexcept
      : topology_(topology), leastSquares_(topology) {}

  template <class Templates>
  void setTemplates(const Templates& templates) noexcept {
    if constexpr (!kLeastSquares) leastSquares_.setTemplates(templates);
    // Most frames see every marker of a limb: their inverse inertia once, not per frame.
    for (std::size_t l = 0; l < topology_.limbCount; ++l) {
      std::array<Vec3d, static_cast<std::size_t>(Traits::limbMarkerCapacity)> points;
      for (int i = 0; i < topology_.limbMarkers[l]; ++i)
        points[static_cast<std::size_t>(i)] =
            templates[static_cast<std::size_t>(topology_.markerOffset[l] + i)];
      wholeValid_[l] = RotationNoise::inverseInertia(points, topology_.limbMarkers[l], whole_[l]);
    }
  }

  /// One frame: `fits` are its limbs' fits with the templates, `usable[l]` whether limb l's
  /// fit goes into the joint systems.
  template <class Frame, class Templates, class Usable>
  void add(const Frame& frame, const Templates& templates, const Fits& fits,
           const Usable& usable) noexcept {
    if constexpr (!kLeastSquares) leastSquares_.fit(frame, templates, leastSquaresFits_);
    for (std::size_t l = 0; l < topology_.limbCount; ++l) {
      if (!usable[l]) continue;
      if constexpr (!kLeastSquares) {
        if (!leastSquaresFits_[l].ok()) continue;
        noise_[l].addExcess(leastSquaresFits_[l].rotation, fits[l].rotation);
      }
      double rms = fits[l].rms;
      if constexpr (!kLeastSquares) rms = leastSquaresFits_[l].rms;
      std::array<Vec3d, static_cast<std::size_t>(Traits::limbMarkerCapacity)> visible;
      int count = 0;
      for (int i = 0; i < topology_.limbMarkers[l]; ++i) {
        const auto m = static_cast<std::size_t>(topology_.markerOffset[l] + i);
        if (frame.markers[m].visible()) visible[static_cast<std::size_t>(count++)] = templates[m];
      }
      if (count == topology_.limbMarkers[l]) {
        if (wholeValid_[l]) noise_[l].add(rms, count, whole_[l]);
      } else {
        noise_[l].add(rms, visible, count);
      }
    }
  }

  [[nodiscard]] Mat3d shrink(std::size_t l) const noexcept { return noise_[l].shrink(); }

 private:
  static constexpr bool kLeastSquares = std::is_same_v<Rotation, SvdRotation>;
  /// Where the policy is SvdRotation its own fits are the least-squares ones: no second fitter.
  struct NoFitter {
    explicit NoFitter(const Traits&) noexcept {}
  };
  struct NoFits {};
  const Traits& topology_;
  std::array<RotationNoise, Traits::limbCapacity> noise_{};
  std::array<Mat3d, Traits::limbCapacity> whole_;
  std::array<bool, Traits::limbCapacity> wholeValid_{};
  std::conditional_t<kLeastSquares, NoFitter, AllLimbFits<SvdRotation, double, Topology>> leastSquares_;
  std::conditional_t<kLeastSquares, NoFits, Fits> leastSquaresFits_;
};

}  // namespace kiip::detail
