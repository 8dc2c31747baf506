// SPDX-License-Identifier: MIT
// The fast path of SvdRotation: Horn's quaternion form of the least-squares rotation,
// solved as in Theobald's QCP (the largest root of the key matrix's characteristic
// polynomial by iteration, the eigenvector from the adjugate). Scalar arithmetic only.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "kiip/core/types.hpp"

namespace kiip::detail {

/// The root iteration stops once what its last step leaves (estimated from the step: its
/// cube for Halley's, its product with the change of slope for Newton's) is below this
/// fraction of the root, well under eps * gap, so the eigenvector does not notice. A last
/// step upwards by more than the noise tolerance marks the root as noisy (the slow path).
template <class S> inline constexpr S qcp_root_tolerance = S(1e-17);
template <> inline constexpr float qcp_root_tolerance<float> = 1e-8f;
template <class S> inline constexpr S qcp_noise_tolerance = S(1e-9);
template <> inline constexpr float qcp_noise_tolerance<float> = 5e-5f;

/// The adjugate is c q^T q for unit q, where c = prod_{j>1}(l_j - l_1) = |column|^2 /
/// |diagonal entry|. When c is at least this fraction of lambda^3, the largest eigenvalue is
/// well separated and the first eigenvector is already as accurate as the SVD's (measured:
/// within 7e-14 in double, 3e-6 in float); below it, one Rayleigh-quotient refinement and
/// an a-posteriori check follow.
template <class S> inline constexpr S qcp_fast_conditioning = S(0.3);
template <> inline constexpr float qcp_fast_conditioning<float> = 1.0f;

/// At or above this (c / lambda^3 again) the refined eigenvector is used without the
/// a-posteriori check: the eigenvalue is separated by far more than its rounding error,
/// so the iteration cannot have landed on the wrong one.
template <class S> inline constexpr S qcp_trusted_conditioning = S(0.3);

/// Above this estimated angle error (radians) a refined quaternion result is refused and
/// the caller falls back to the SVD. Well-conditioned fits sit at eps / gap, far below.
template <class S> inline constexpr S qcp_max_error = S(1e-10);
template <> inline constexpr float qcp_max_error<float> = 1e-4f;

/// A symmetric 4x4 matrix by its upper triangle, kept in scalars (not an indexed array)
/// so that the whole solve stays in registers.
template <class S>
struct Sym4 {
  S a00, a01, a02, a03, a11, a12, a13, a22, a23, a33;

  [[nodiscard]] Sym4 shifted(S lambda) const noexcept {
    return {a00 - lambda, a01, a02, a03, a11 - lambda, a12, a13, a22 - lambda, a23, a33 - lambda};
  }
};

/// Horn's key matrix of M = sum a_i b_i^T (a reference, b observed, both centred): its
/// largest eigenvector is the unit quaternion (w, x, y, z) of the rotation taking a to b.
template <class S>
[[nodiscard]] inline Sym4<S> hornKeyMatrix(const Mat3<S>& m) noexcept {
  const S sxx = m(0, 0), sxy = m(0, 1), sxz = m(0, 2);
  const S syx = m(1, 0), syy = m(1, 1), syz = m(1, 2);
  const S szx = m(2, 0), szy = m(2, 1), szz = m(2, 2);
  return {sxx + syy + szz, syz - szy,       szx - sxz,        sxy - syx,       sxx - syy - szz,
          sxy + syx,       szx + sxz,       -sxx + syy - szz, syz + szy,       -sxx - syy + szz};
}

/// The 2x2 minors of rows 0-1 (t) and rows 2-3 (b) by column pair, from which the
/// determinant and every cofactor follow by Laplace expansion. For a symmetric matrix
/// t23 equals b01.
template <class S>
struct Minors {
  S t01, t02, t03, t12, t13, t23, b02, b03, b12, b13, b23;

  explicit Minors(const Sym4<S>& a) noexcept
      : t01(a.a00 * a.a11 - a.a01 * a.a01),
        t02(a.a00 * a.a12 - a.a02 * a.a01),
        t03(a.a00 * a.a13 - a.a03 * a.a01),
        t12(a.a01 * a.a12 - a.a02 * a.a11),
        t13(a.a01 * a.a13 - a.a03 * a.a11),
        t23(a.a02 * a.a13 - a.a03 * a.a12),
        b02(a.a02 * a.a23 - a.a22 * a.a03),
        b03(a.a02 * a.a33 - a.a23 * a.a03),
        b12(a.a12 * a.a23 - a.a22 * a.a13),
        b13(a.a12 * a.a33 - a.a23 * a.a13),
        b23(a.a22 * a.a33 - a.a23 * a.a23) {}

  [[nodiscard]] S determinant() const noexcept {
    return t01 * b23 - t02 * b13 + t03 * b12 + t12 * b03 - t13 * b02 + t23 * t23;
  }
};

/// The null vector of a = K - lambda I (K's eigenvector for lambda) as a column of
/// adj(a) = prod_{j>1}(l_j - lambda) q q^T. Column j is q scaled by q_j, so the one with
/// the largest diagonal entry is taken, at least a quarter of the product; a fixed column
/// would vanish for 180-degree turns (q_0 = 0). Pass column < 0 to choose it; it is
/// returned for a second call. The selection is arithmetic, so it costs no branch
/// misprediction when successive fits pick different columns. Returns |adj_jj|; with it
/// the column's squared length gives the scale c of the adjugate, |q|^2 / |adj_jj|.
template <class S>
inline S nullVector(const Sym4<S>& a, int& column, S (&q)[4]) noexcept {
  const Minors<S> m(a);
  const S b01 = m.t23;
  const S c00 = a.a11 * m.b23 - a.a12 * m.b13 + a.a13 * m.b12;
  const S c01 = a.a12 * m.b03 - a.a01 * m.b23 - a.a13 * m.b02;
  const S c02 = a.a01 * m.b13 - a.a11 * m.b03 + a.a13 * b01;
  const S c03 = a.a11 * m.b02 - a.a01 * m.b12 - a.a12 * b01;
  const S c11 = a.a00 * m.b23 - a.a02 * m.b03 + a.a03 * m.b02;
  const S c12 = a.a01 * m.b03 - a.a00 * m.b13 - a.a03 * b01;
  const S c13 = a.a00 * m.b12 - a.a01 * m.b02 + a.a02 * b01;
  const S c22 = a.a03 * m.t13 - a.a13 * m.t03 + a.a33 * m.t01;
  const S c23 = a.a13 * m.t02 - a.a03 * m.t12 - a.a23 * m.t01;
  const S c33 = a.a02 * m.t12 - a.a12 * m.t02 + a.a22 * m.t01;
  const S d0 = std::abs(c00), d1 = std::abs(c11), d2 = std::abs(c22), d3 = std::abs(c33);
  if (column < 0) {
    const bool low = (d0 > d1 ? d0 : d1) >= (d2 > d3 ? d2 : d3);
    column = low ? (d0 >= d1 ? 0 : 1) : (d2 >= d3 ? 2 : 3);
  }
  const S w0 = column == 0 ? S(1) : S(0), w1 = column == 1 ? S(1) : S(0);
  const S w2 = column == 2 ? S(1) : S(0), w3 = column == 3 ? S(1) : S(0);
  q[0] = w0 * c00 + w1 * c01 + w2 * c02 + w3 * c03;
  q[1] = w0 * c01 + w1 * c11 + w2 * c12 + w3 * c13;
  q[2] = w0 * c02 + w1 * c12 + w2 * c22 + w3 * c23;
  q[3] = w0 * c03 + w1 * c13 + w2 * c23 + w3 * c33;
  return w0 * d0 + w1 * d1 + w2 * d2 + w3 * d3;
}

/// Quaternion (w, x, y, z) of any non-zero length to rotation matrix: dividing by the
/// squared length once replaces a normalisation (and its square root).
template <class S>
inline void quaternionToMatrix(const S (&q)[4], Mat3<S>& r) noexcept {
  const S w = q[0], x = q[1], y = q[2], z = q[3];
  const S s = S(2) / (w * w + x * x + y * y + z * z);
  const S xs = x * s, ys = y * s, zs = z * s;
  const S wx = w * xs, wy = w * ys, wz = w * zs;
  const S xx = x * xs, xy = x * ys, xz = x * zs;
  const S yy = y * ys, yz = y * zs, zz = z * zs;
  r(0, 0) = S(1) - (yy + zz);
  r(0, 1) = xy - wz;
  r(0, 2) = xz + wy;
  r(1, 0) = xy + wz;
  r(1, 1) = S(1) - (xx + zz);
  r(1, 2) = yz - wx;
  r(2, 0) = xz - wy;
  r(2, 1) = yz + wx;
  r(2, 2) = S(1) - (xx + yy);
}

/// An a-posteriori estimate of the angle (radians) between r and the rotation maximising
/// tr(R M), or infinity when r is not near a maximum at all. With A = r M, a turn
/// exp([w]x) r changes the objective by g.w - w^T H w / 2, where g is the antisymmetric
/// part of A as a vector and H = tr(A) I - sym(A), positive definite at the maximum; the
/// turn to the optimum is w = H^-1 g. An eigenvector of the wrong eigenvalue leaves H
/// indefinite; a nearly repeated eigenvalue makes H nearly singular and w large.
template <class S>
[[nodiscard]] inline S rotationErrorEstimate(const Mat3<S>& r, const Mat3<S>& m) noexcept {
  const Mat3<S> a = r * m;
  const Vec3<S> g(a(1, 2) - a(2, 1), a(2, 0) - a(0, 2), a(0, 1) - a(1, 0));
  const S t = a.trace();
  const S h00 = t - a(0, 0), h11 = t - a(1, 1), h22 = t - a(2, 2);
  const S h01 = S(-0.5) * (a(0, 1) + a(1, 0));
  const S h02 = S(-0.5) * (a(0, 2) + a(2, 0));
  const S h12 = S(-0.5) * (a(1, 2) + a(2, 1));
  // adj(H), then Sylvester's criterion on the leading minors h00, c22, det.
  const S c00 = h11 * h22 - h12 * h12, c01 = h02 * h12 - h01 * h22;
  const S c02 = h01 * h12 - h02 * h11, c11 = h00 * h22 - h02 * h02;
  const S c12 = h01 * h02 - h00 * h12, c22 = h00 * h11 - h01 * h01;
  const S det = h00 * c00 + h01 * c01 + h02 * c02;
  if (!(h00 > S(0) && c22 > S(0) && det > S(0))) return std::numeric_limits<S>::infinity();
  const Vec3<S> w(c00 * g(0) + c01 * g(1) + c02 * g(2), c01 * g(0) + c11 * g(1) + c12 * g(2),
                  c02 * g(0) + c12 * g(1) + c22 * g(2));
  return w.norm() / det;
}

/// Horn's key matrix K of M and its characteristic polynomial
/// det(K - l I) = l^4 + c2 l^2 + c1 l + c0: K is traceless, ||K||_F^2 = 4 ||M||_F^2 and the
/// linear coefficient is -8 det M.
template <class S>
struct QcpPolynomial {
  Sym4<S> k;
  S c2, c1, c0;

  QcpPolynomial() noexcept = default;
  explicit QcpPolynomial(const Mat3<S>& m) noexcept
      : k(hornKeyMatrix(m)),
        c2(S(-2) * m.squaredNorm()),
        c1(S(-8) * m.determinant()),
        c0(Minors<S>(k).determinant()) {}
};

/// Where a lane of the root iteration stands.
enum class QcpRoot : unsigned char { Running, Clean, Noisy, Failed };

/// One step of the root iteration at `lambda` (step 0: Halley's, later: Newton's with the
/// reciprocal slope of the step before, so that no division waits on the critical path).
/// From above, at e0: e0 - lambda is n rms^2 / 2, so e0 is nearly the root for a good fit.
/// One Halley step (cubic; the quartic has only real roots, which keeps 2 P'^2 - P P''
/// above P'^2 > 0) takes a typical fit from 1e-4 to 1e-12; then Newton steps: with P'
/// changing by a fraction c between steps, what a step of size s leaves is about s c. Above
/// the largest root the iterates fall monotonically onto it; a step upwards beyond the
/// tolerance means rounding noise has been reached. Returns the lane's state after it.
template <class S>
inline QcpRoot qcpRootStep(const QcpPolynomial<S>& p, int step, S& lambda, S& inv_dp) noexcept {
  const S l2 = lambda * lambda;
  const S value = (l2 + p.c2) * l2 + (p.c1 * lambda + p.c0);
  const S dp = (S(4) * l2 + S(2) * p.c2) * lambda + p.c1;
  S delta, left;  // left: what the step leaves, times lambda^2
  if (step == 0) {
    const S ddp = S(12) * l2 + S(2) * p.c2;
    delta = S(2) * value * dp / (S(2) * dp * dp - value * ddp);
    left = delta * delta * delta;
  } else {
    delta = value * inv_dp;
    left = delta * (S(1) - dp * inv_dp) * l2;
  }
  inv_dp = S(1) / dp;
  const S tolerance = qcp_root_tolerance<S> * lambda * l2;
  lambda -= delta;
  if (std::abs(left) > tolerance) return QcpRoot::Running;
  if (!std::isfinite(lambda) || !(lambda > S(0))) return QcpRoot::Failed;
  return delta >= -qcp_noise_tolerance<S> * lambda ? QcpRoot::Clean : QcpRoot::Noisy;
}

inline constexpr int qcp_max_steps = 50;

/// The rotation from the converged root: the eigenvector from the adjugate, refined once
/// and checked where the eigenvalue is not well separated. false: use the SVD.
template <class S>
[[nodiscard]] inline bool qcpEigenvector(const QcpPolynomial<S>& p, const Mat3<S>& m, S lambda,
                                         bool clean, Mat3<S>& r) noexcept {
  const Sym4<S>& k = p.k;
  S q[4];
  int column = -1;
  const S diagonal = nullVector(k.shifted(lambda), column, q);
  const S norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(norm2 > S(0)) || !std::isfinite(norm2)) return false;
  if (clean && norm2 >= qcp_fast_conditioning<S> * diagonal * lambda * lambda * lambda) {
    quaternionToMatrix(q, r);
    return true;
  }

  // The root of the quartic is only good to eps / gap (the polynomial is an ill-conditioned
  // form of the eigenproblem), and the adjugate turns that into an eigenvector error of
  // eps / gap^2. The Rayleigh quotient of that vector is good to eps, so one more adjugate
  // column from it brings the eigenvector to eps / gap, as good as the SVD. Then check.
  const S kq0 = k.a00 * q[0] + k.a01 * q[1] + k.a02 * q[2] + k.a03 * q[3];
  const S kq1 = k.a01 * q[0] + k.a11 * q[1] + k.a12 * q[2] + k.a13 * q[3];
  const S kq2 = k.a02 * q[0] + k.a12 * q[1] + k.a22 * q[2] + k.a23 * q[3];
  const S kq3 = k.a03 * q[0] + k.a13 * q[1] + k.a23 * q[2] + k.a33 * q[3];
  const S rayleigh = (q[0] * kq0 + q[1] * kq1 + q[2] * kq2 + q[3] * kq3) / norm2;
  nullVector(k.shifted(rayleigh), column, q);
  const S refined2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(refined2 > S(0)) || !std::isfinite(refined2)) return false;

  Mat3<S> candidate;
  quaternionToMatrix(q, candidate);
  const bool trusted =
      clean && norm2 >= qcp_trusted_conditioning<S> * diagonal * lambda * lambda * lambda;
  if (!trusted && !(rotationErrorEstimate(candidate, m) <= qcp_max_error<S>)) return false;
  r = candidate;
  return true;
}

/// qcpRotation's solve, for e0 > 0.
template <class S>
[[nodiscard]] inline bool qcpSolve(const Mat3<S>& m, S e0, Mat3<S>& r) noexcept {
  const QcpPolynomial<S> p(m);
  S lambda = e0;
  S inv_dp = S(0);
  QcpRoot state = QcpRoot::Running;
  for (int step = 0; step < qcp_max_steps && state == QcpRoot::Running; ++step)
    state = qcpRootStep(p, step, lambda, inv_dp);
  if (state != QcpRoot::Clean && state != QcpRoot::Noisy) return false;
  return qcpEigenvector(p, m, lambda, state == QcpRoot::Clean, r);
}

/// The moments of a fit as qcpSolve takes them: float works on M / e0 (largest eigenvalue
/// at most 1), since the quartic's terms go as lambda^4, Halley's step and the squared
/// adjugate column as lambda^6, which underflows float for millimetre clusters; double has
/// the range, and skips that division.
template <class S>
inline void qcpScale(Mat3<S>& m, S& e0) noexcept {
  if constexpr (sizeof(S) < sizeof(double)) {
    m *= S(1) / e0;
    e0 = S(1);
  }
}

/// The rotation R maximising tr(R M), i.e. minimising sum |R a_i - b_i|^2, for
/// M = sum a_i b_i^T over centred point pairs, and e0 = (sum |a_i|^2 + sum |b_i|^2) / 2,
/// an upper bound of the largest eigenvalue of the key matrix (its value for a perfect
/// fit).
/// Returns false (r untouched) when the result cannot be trusted to qcp_max_error: a
/// (nearly) repeated largest eigenvalue, as for (nearly) collinear points or some
/// reflections, where the optimum is (nearly) not unique and the caller should use an SVD.
/// noexcept, no allocation.
template <class S>
[[nodiscard]] inline bool qcpRotation(const Mat3<S>& m, S e0, Mat3<S>& r) noexcept {
  if (!(e0 > S(0))) return false;
  Mat3<S> scaled = m;
  qcpScale(scaled, e0);
  return qcpSolve(scaled, e0, r);
}

/// qcpRotation for `Count` independent fits at once, lane i exactly as
/// qcpRotation(m[i], e0[i], r[i]) (ok[i] its result) wherever want[i]. float scales m[i]
/// in place (by 1 / e0[i]), which leaves its optimal rotation unchanged. The root iterations,
/// a chain of dependent multiplications and divisions in each fit, run side by side, so the
/// processor overlaps them instead of waiting on one at a time. noexcept, no allocation.
template <class S, std::size_t Count>
inline void qcpRotations(std::array<Mat3<S>, Count>& m, const std::array<S, Count>& e0,
                         const std::array<bool, Count>& want, std::array<Mat3<S>, Count>& r,
                         std::array<bool, Count>& ok) noexcept {
  std::array<S, Count> lambda, inv_dp{};
  std::array<QcpRoot, Count> state;
  std::array<QcpPolynomial<S>, Count> p;
  int running = 0;
  for (std::size_t i = 0; i < Count; ++i) {
    lambda[i] = e0[i];
    const bool go = want[i] && e0[i] > S(0);
    state[i] = go ? QcpRoot::Running : QcpRoot::Failed;
    running += go ? 1 : 0;
    if (!go) continue;
    qcpScale(m[i], lambda[i]);
    p[i] = QcpPolynomial<S>(m[i]);
  }
  for (int step = 0; step < qcp_max_steps && running > 0; ++step) {
    running = 0;
    for (std::size_t i = 0; i < Count; ++i) {
      if (state[i] != QcpRoot::Running) continue;
      state[i] = qcpRootStep(p[i], step, lambda[i], inv_dp[i]);
      running += state[i] == QcpRoot::Running ? 1 : 0;
    }
  }
  for (std::size_t i = 0; i < Count; ++i)
    ok[i] = (state[i] == QcpRoot::Clean || state[i] == QcpRoot::Noisy) &&
            qcpEigenvector(p[i], m[i], lambda[i], state[i] == QcpRoot::Clean, r[i]);
}

}  // namespace kiip::detail
