// SPDX-License-Identifier: MIT
// TriangleRotation: a limb's rigid transform from the orthonormal frame of three of its
// markers (docs/mathematics.md, "Limb rotation"), the cheap alternative to SvdRotation.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "kiip/core/scalar_traits.hpp"
#include "kiip/core/types.hpp"
#include "kiip/rotation/concept.hpp"
#include "kiip/rotation/detail/point_set.hpp"

namespace kiip {

/// The rigid transform that carries one triangle of visible markers exactly onto its
/// observation. Of the visible triples it uses the one with the largest reference
/// (template) area, labelled so that A-B is its longest side; from A, B, C it builds the
/// orthonormal frame x = (B-A)/|B-A|, z = x × (C-A) normalised, y = z × x, in reference
/// (F_ref) and observed (F_obs) coordinates. Then R = F_obs F_ref^T and
/// d = mean_obs - R mean_ref over the triple, so the triple's centroid maps exactly.
///
/// Exact for rigid, noise-free markers; with noise it is less accurate than SvdRotation
/// (three markers, unweighted), but cheaper. Fails, with identity rotation, zero
/// translation and zero rms, when fewer than 3 points are visible
/// (FitQuality::TooFewPoints), or when a visible point is not finite or the chosen
/// triangle is collinear in reference or observed coordinates: area at most
/// ScalarTraits<S>::collinear times its longest side squared, or longest side at most
/// ScalarTraits<S>::degenerate times the distance from the origin (FitQuality::Degenerate).
///
/// On success fit.rms is the RMS distance |R t_i + d - z_i| over all visible points (so
/// it also shows how well the markers outside the triple agree) and fit.used is 3, the
/// points that determined R and d. noexcept, no allocation.
///
/// **Example**
/// \code
/// kiip::RigidFit<float> fit;
/// if (kiip::TriangleRotation::fit(points, fit)) use(fit.rotation, fit.translation);
/// \endcode
struct TriangleRotation {
  /// \tparam S float or double. \tparam N the limb's marker capacity.
  /// \param points reference points (template coordinates) and observed points (world,
  ///        metres); only visible ones among the first `size` take part.
  /// \param out receives observed ≈ out.rotation * reference + out.translation.
  /// \return out.ok().
  template <class S, int N>
  static bool fit(const LimbPoints<S, N>& points, RigidFit<S>& out) noexcept {
    const auto pairs = detail::gatherVisible(points);
    const int n = pairs.count;
    if (n < 3) return detail::failFit(out, FitQuality::TooFewPoints);
    if (!pairs.finite) return detail::failFit(out, FitQuality::Degenerate);

    // The largest reference triangle (twice its area, squared, to skip the square root).
    const auto& ref = pairs.reference;
    int bi = 0, bj = 1, bk = 2;
    S best = S(-1);
    for (int i = 0; i < n - 2; ++i)
      for (int j = i + 1; j < n - 1; ++j)
        for (int k = j + 1; k < n; ++k) {
          const auto si = static_cast<std::size_t>(i), sj = static_cast<std::size_t>(j),
                     sk = static_cast<std::size_t>(k);
          const S area2 = (ref[sj] - ref[si]).cross(ref[sk] - ref[si]).squaredNorm();
          if (area2 > best) {
            best = area2;
            bi = i;
            bj = j;
            bk = k;
          }
        }
    const std::array<int, 3> triple = longestSideFirst(ref, bi, bj, bk);

    Mat3<S> frame_ref, frame_obs;
    if (!frame(pairs.reference, triple, frame_ref) || !frame(pairs.observed, triple, frame_obs))
      return detail::failFit(out, FitQuality::Degenerate);

    out.rotation.noalias() = frame_obs * frame_ref.transpose();
    Vec3<S> mean_ref = Vec3<S>::Zero(), mean_obs = Vec3<S>::Zero();
    for (const int v : triple) {
      mean_ref += pairs.reference[static_cast<std::size_t>(v)];
      mean_obs += pairs.observed[static_cast<std::size_t>(v)];
    }
    out.translation = (mean_obs - out.rotation * mean_ref) / S(3);
    out.rms = detail::rmsResidual(pairs, out.rotation, out.translation);
    out.used = 3;
    out.quality = FitQuality::Ok;
    return true;
  }

 private:
  /// The triple reordered as A, B, C with A-B its longest side, which makes x, the axis
  /// taken straight from the data, the best-determined one.
  template <class S, std::size_t M>
  static std::array<int, 3> longestSideFirst(const std::array<Vec3<S>, M>& p, int i, int j,
                                             int k) noexcept {
    const auto at = [&p](int v) -> const Vec3<S>& { return p[static_cast<std::size_t>(v)]; };
    const S ij = (at(j) - at(i)).squaredNorm();
    const S jk = (at(k) - at(j)).squaredNorm();
    const S ki = (at(i) - at(k)).squaredNorm();
    if (ij >= jk && ij >= ki) return {i, j, k};
    if (jk >= ki) return {j, k, i};
    return {k, i, j};
  }

  /// Columns x, y, z of the triple's frame; false when the triangle is degenerate. Written
  /// so that NaN fails.
  template <class S, std::size_t M>
  static bool frame(const std::array<Vec3<S>, M>& p, const std::array<int, 3>& t,
                    Mat3<S>& f) noexcept {
    const Vec3<S>& a = p[static_cast<std::size_t>(t[0])];
    const Vec3<S> ab = p[static_cast<std::size_t>(t[1])] - a;
    const Vec3<S> ac = p[static_cast<std::size_t>(t[2])] - a;
    const S side2 = ab.squaredNorm();
    const S floor = ScalarTraits<S>::degenerate * ScalarTraits<S>::degenerate * a.squaredNorm();
    if (!(side2 > floor)) return false;
    // |ab × ac| is twice the area, and ab the longest side (in reference coordinates; in
    // observed ones it is nearly so, or the fit is meaningless anyway).
    const Vec3<S> normal = ab.cross(ac);
    const S twice_area2 = normal.squaredNorm();
    const S limit = S(2) * ScalarTraits<S>::collinear * side2;
    if (!(twice_area2 > limit * limit)) return false;
    const Vec3<S> x = ab * (S(1) / std::sqrt(side2));
    const Vec3<S> z = normal * (S(1) / std::sqrt(twice_area2));
    f.col(0) = x;
    f.col(1) = z.cross(x);
    f.col(2) = z;
    return true;
  }
};

static_assert(detail::checkRotationMethod<TriangleRotation, double, 4>());
static_assert(detail::checkRotationMethod<TriangleRotation, float, 4>());
static_assert(detail::checkRotationMethod<TriangleRotation, double, 3>());
static_assert(detail::checkRotationMethod<TriangleRotation, float, 3>());

}  // namespace kiip
