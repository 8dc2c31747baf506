// SPDX-License-Identifier: MIT
// SvdRotation: the least-squares rigid fit of a limb's visible markers (Kabsch,
// docs/mathematics.md, "Limb rotation"), the default rotation method of the per-frame solve.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "kiip/core/scalar_traits.hpp"
#include "kiip/core/types.hpp"
#include "kiip/rotation/concept.hpp"
#include "kiip/rotation/detail/kabsch_svd.hpp"
#include "kiip/rotation/detail/point_set.hpp"
#include "kiip/rotation/detail/qcp.hpp"

namespace kiip {

/// The least-squares rigid transform over exactly the visible points: with a_i, b_i the
/// visible reference and observed points less their centroids over that same subset,
/// R minimises sum |R a_i - b_i|^2 over rotations (det +1, never a reflection), and
/// d = mean(observed) - R mean(reference).
///
/// It is the Kabsch/SVD optimum, computed without an SVD on the fast path: Horn's
/// quaternion eigenproblem, its largest eigenvalue by Halley and Newton steps on the
/// characteristic polynomial from the upper bound (G_ref + G_obs) / 2 and its eigenvector
/// from the best-conditioned adjugate column (Theobald's QCP), in scalar arithmetic. When
/// that eigenvalue is not well separated the eigenvector is refined once (Rayleigh
/// quotient) and checked a posteriori against the optimality conditions; if the check
/// fails (a nearly repeated eigenvalue: near-degenerate clusters, some mirror images) it
/// falls back to a fixed-size Eigen::JacobiSVD. Either way the result is the SVD method's
/// optimum, to about 1e-13 in double and a few 1e-6 in float on limb-like clusters.
/// float computes in float throughout.
///
/// Fails, with identity rotation, zero translation and zero rms, when fewer than 3 points
/// are visible (FitQuality::TooFewPoints) or when the visible reference or observed points
/// are coincident, collinear, or not finite (FitQuality::Degenerate). For the scatter
/// C = sum a_i a_i^T (and likewise for the observed points), collinear means
/// I2(C) <= ScalarTraits<S>::collinear * tr(C)^2, where the second invariant I2 is the sum
/// of C's principal 2x2 minors: I2 / tr^2 is within a factor of 3 of s2 / s1, the ratio of
/// the two largest spreads (squared widths), and the rotation's rounding error grows like
/// eps * s1 / s2. (For a triangle s2 / s1 is about (area / longest side^2)^2, so this is
/// stricter than TriangleRotation's test, whose error grows only like eps * L / h.)
/// Coincident means an RMS spread below ScalarTraits<S>::degenerate times the centroid's
/// distance from the origin.
///
/// On success fit.rms is the RMS distance |R t_i + d - z_i| over the visible points (in
/// double from G_ref + G_obs - 2 tr(R M), good to nanometres; in float from the residuals)
/// and fit.used their number. noexcept, never allocates; about 0.1 us for 4 points
/// (docs/performance.md).
///
/// **Example**
/// \code
/// kiip::LimbPoints<double, 4> points;   // reference (template) and observed, per marker
/// points.size = 4;
/// ...                                   // fill reference[i], observed[i], visible[i]
/// kiip::RigidFit<double> fit;
/// if (kiip::SvdRotation::fit(points, fit)) use(fit.rotation, fit.translation);
/// \endcode
struct SvdRotation {
  /// \tparam S float or double. \tparam N the limb's marker capacity.
  /// \param points reference points (template coordinates) and observed points (world,
  ///        metres); only visible ones among the first `size` take part.
  /// \param out receives observed ≈ out.rotation * reference + out.translation.
  /// \return out.ok().
  template <class S, int N>
  static bool fit(const LimbPoints<S, N>& points, RigidFit<S>& out) noexcept {
    Moments<S, N> moments;
    Mat3<S> m;
    if (!prepare(points, moments, m, out)) return false;
    if (!detail::qcpRotation(m, S(0.5) * moments.g, out.rotation)) detail::kabschSvd(m, out.rotation);
    finish(moments, m, out);
    return true;
  }

  /// A limb's reference points with every one visible, centred once (set-up) so that the
  /// fits of frames in which they are all visible skip that work.
  template <class S, int N>
  struct Reference {
    Eigen::Matrix<S, 3, N> centred = Eigen::Matrix<S, 3, N>::Zero();
    Vec3<S> mean = Vec3<S>::Zero();
    S trace = S(0);     ///< G_ref = sum |a_i|^2
    int size = -1;      ///< the LimbPoints size it was made for; -1: none
    bool usable = false;  ///< finite, at least 3 points, well spread
  };

  /// The Reference of `points` with every one of its `size` points taken as visible.
  /// noexcept, never allocates.
  template <class S, int N>
  [[nodiscard]] static Reference<S, N> reference(LimbPoints<S, N> points) noexcept {
    for (int i = 0; i < N; ++i) points.visible[static_cast<std::size_t>(i)] = i < points.size;
    const detail::CentredPairs<S, N> c = detail::centreVisible(points);
    Reference<S, N> r;
    r.size = points.size;
    r.centred = c.reference;
    r.mean = c.mean_ref;
    const Scatter<S> c_ref(c.reference);
    r.trace = c_ref.trace();
    r.usable = c.count >= 3 && c.mean_ref.allFinite() && c_ref.wellSpread(c.mean_ref, c.count);
    return r;
  }

  /// fit() for `Count` limbs at once: out[i] is what fit(points[i], out[i]) gives. Faster
  /// than one fit after another, because the iterative part of each fit (a chain of
  /// dependent operations) runs side by side with the others', and, given each limb's
  /// Reference (of the same reference points), a limb with every point visible skips
  /// centring its reference points. noexcept, never allocates.
  template <class S, int N, std::size_t Count>
  static void fitMany(const std::array<LimbPoints<S, N>, Count>& points,
                      const std::array<Reference<S, N>, Count>& references,
                      std::array<RigidFit<S>, Count>& out) noexcept {
    fitLanes(points, &references, out);
  }

  template <class S, int N, std::size_t Count>
  static void fitMany(const std::array<LimbPoints<S, N>, Count>& points,
                      std::array<RigidFit<S>, Count>& out) noexcept {
    fitLanes<S, N, Count>(points, nullptr, out);
  }

 private:
  template <class S, int N, std::size_t Count>
  static void fitLanes(const std::array<LimbPoints<S, N>, Count>& points,
                       const std::array<Reference<S, N>, Count>* references,
                       std::array<RigidFit<S>, Count>& out) noexcept {
    std::array<Moments<S, N>, Count> moments;
    std::array<Mat3<S>, Count> m;
    std::array<S, Count> e0;
    std::array<bool, Count> want, ok;
    for (std::size_t i = 0; i < Count; ++i) {
      const bool prepared = references != nullptr && (*references)[i].size == points[i].size &&
                            points[i].visibleCount() == points[i].size;
      want[i] = prepared ? prepareAllVisible(points[i], (*references)[i], moments[i], m[i], out[i])
                         : prepare(points[i], moments[i], m[i], out[i]);
      e0[i] = S(0.5) * moments[i].g;
    }
    std::array<Mat3<S>, Count> rotation;
    detail::qcpRotations(m, e0, want, rotation, ok);
    for (std::size_t i = 0; i < Count; ++i) {
      if (!want[i]) continue;
      if (ok[i]) {
        out[i].rotation = rotation[i];
      } else {
        detail::kabschSvd(m[i], out[i].rotation);
      }
      finish(moments[i], m[i], out[i]);
    }
  }

  /// What a fit needs of its points besides M = sum a_i b_i^T: the centred pairs and
  /// G_ref + G_obs.
  template <class S, int N>
  struct Moments {
    detail::CentredPairs<S, N> c;
    S g;
  };

  /// Centres the visible pairs and forms their moments; false (and `out` failed) when the
  /// fit is impossible.
  template <class S, int N>
  static bool prepare(const LimbPoints<S, N>& points, Moments<S, N>& moments, Mat3<S>& m,
                      RigidFit<S>& out) noexcept {
    detail::CentredPairs<S, N>& c = moments.c;
    c = detail::centreVisible(points);
    const int n = c.count;
    if (n < 3) return detail::failFit(out, FitQuality::TooFewPoints);
    if (!c.finite) return detail::failFit(out, FitQuality::Degenerate);

    m.noalias() = c.reference * c.observed.transpose();  // sum a_i b_i^T
    const Scatter<S> c_ref(c.reference);
    const Scatter<S> c_obs(c.observed);
    if (!c_ref.wellSpread(c.mean_ref, n) || !c_obs.wellSpread(c.mean_obs, n))
      return detail::failFit(out, FitQuality::Degenerate);
    moments.g = c_ref.trace() + c_obs.trace();
    return true;
  }

  /// prepare() for points that are all visible, with their reference centred already: the
  /// same arithmetic on the observed points, the reference's part done once.
  template <class S, int N>
  static bool prepareAllVisible(const LimbPoints<S, N>& points, const Reference<S, N>& reference,
                                Moments<S, N>& moments, Mat3<S>& m,
                                RigidFit<S>& out) noexcept {
    detail::CentredPairs<S, N>& c = moments.c;
    const int n = points.size;
    if (n < 3) return detail::failFit(out, FitQuality::TooFewPoints);
    c.count = n;
    c.reference = reference.centred;
    c.mean_ref = reference.mean;
    for (int i = 0; i < N; ++i)
      c.observed.col(i) = i < n ? points.observed[static_cast<std::size_t>(i)] : Vec3<S>::Zero();
    c.mean_obs = c.observed.rowwise().sum() * (S(1) / static_cast<S>(n));
    c.finite = c.mean_obs.allFinite();
    if (!reference.usable || !c.finite) return detail::failFit(out, FitQuality::Degenerate);
    for (int i = 0; i < N; ++i)
      c.observed.col(i) = i < n ? Vec3<S>(c.observed.col(i) - c.mean_obs) : Vec3<S>::Zero();
    m.noalias() = c.reference * c.observed.transpose();
    const Scatter<S> c_obs(c.observed);
    if (!c_obs.wellSpread(c.mean_obs, n)) return detail::failFit(out, FitQuality::Degenerate);
    moments.g = reference.trace + c_obs.trace();
    return true;
  }

  /// Translation, rms and the rest of `out` once out.rotation is set.
  template <class S, int N>
  static void finish(const Moments<S, N>& moments, const Mat3<S>& m, RigidFit<S>& out) noexcept {
    const detail::CentredPairs<S, N>& c = moments.c;
    const Mat3<S>& r = out.rotation;
    out.translation = c.mean_obs - r * c.mean_ref;

    // sum |R a - b|^2 = G_ref + G_obs - 2 tr(R M). In double that difference keeps the rms
    // to a few nanometres; float would lose half its digits, so it sums the residuals.
    S sum = S(0);
    if constexpr (sizeof(S) >= sizeof(double)) {
      sum = std::max(S(0), moments.g - S(2) * (r.array() * m.transpose().array()).sum());
    } else {
      sum = (r * c.reference - c.observed).squaredNorm();
    }
    out.rms = std::sqrt(sum / static_cast<S>(c.count));
    out.used = c.count;
    out.quality = FitQuality::Ok;
  }

  /// The upper triangle of a scatter matrix sum p p^T.
  template <class S>
  struct Scatter {
    S xx, yy, zz, xy, xz, yz;

    /// The scatter of the columns of p (centred points). double sums the six distinct
    /// entries; float takes the whole product, which vectorises four floats wide.
    template <int N>
    explicit Scatter(const Eigen::Matrix<S, 3, N>& p) noexcept {
      if constexpr (sizeof(S) >= sizeof(double)) {
        xx = p.row(0).squaredNorm();
        yy = p.row(1).squaredNorm();
        zz = p.row(2).squaredNorm();
        xy = p.row(0).dot(p.row(1));
        xz = p.row(0).dot(p.row(2));
        yz = p.row(1).dot(p.row(2));
      } else {
        const Mat3<S> c = p * p.transpose();
        xx = c(0, 0), yy = c(1, 1), zz = c(2, 2), xy = c(0, 1), xz = c(0, 2), yz = c(1, 2);
      }
    }
    [[nodiscard]] S trace() const noexcept { return xx + yy + zz; }

    /// Neither coincident nor collinear; written so that NaN fails. The second invariant
    /// I2 (sum of the principal 2x2 minors) over trace^2 is within a factor of 3 of the
    /// ratio of the two largest spreads, s2 / s1, which is what the rotation's accuracy
    /// hangs on: its error grows like eps * s1 / s2.
    [[nodiscard]] bool wellSpread(const Vec3<S>& mean, int n) const noexcept {
      const S t = trace();
      const S floor = ScalarTraits<S>::degenerate * ScalarTraits<S>::degenerate *
                      mean.squaredNorm() * static_cast<S>(n);
      if (!(t > floor)) return false;
      const S i2 = xx * yy - xy * xy + xx * zz - xz * xz + yy * zz - yz * yz;
      return i2 > ScalarTraits<S>::collinear * t * t;
    }
  };
};

static_assert(detail::checkRotationMethod<SvdRotation, double, 4>());
static_assert(detail::checkRotationMethod<SvdRotation, float, 4>());
static_assert(detail::checkRotationMethod<SvdRotation, double, 3>());
static_assert(detail::checkRotationMethod<SvdRotation, float, 3>());

}  // namespace kiip
