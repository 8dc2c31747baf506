// SPDX-License-Identifier: MIT
// The conformance suite for coordinate conventions (the UseConvention<> policy): the checks
// every convention must pass through Convert<C>, shipped or written by a user, run on the
// shipped ones in Kiip's own tests. See docs/testing_policies.md. Test code: it allocates
// (outside the allocation check) and uses <random>, never the pipeline.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Geometry>

#include "kiip/convention/convert.hpp"
#include "kiip/core/types.hpp"
#include "kiip/testing/conformance.hpp"

namespace kiip::testing {

struct ConventionConformanceOptions {
  int trials = 100;
  /// Accepted error, relative to 1 + the largest value compared; negative: 1e-8 in double,
  /// 1e-4 in float.
  double tolerance = -1.0;
  /// See AllocationCount; nullptr skips the no-allocation check.
  AllocationCount allocations = nullptr;
  std::uint32_t seed = 20240601u;
};

namespace detail {

template <class S>
struct ConventionSamples {
  std::mt19937 gen;
  std::uniform_real_distribution<double> uni{-1.0, 1.0};

  explicit ConventionSamples(std::uint32_t seed) : gen(seed) {}
  S scalar(double range = 1.0) { return S(range * uni(gen)); }
  Vec3<S> vec(double range = 1.0) { return Vec3<S>(scalar(range), scalar(range), scalar(range)); }
  Quat<S> quat() {
    Eigen::Vector4d v;
    do {
      v = Eigen::Vector4d(uni(gen), uni(gen), uni(gen), uni(gen));
    } while (v.norm() < 0.1);
    v.normalize();
    return Quat<S>(S(v[0]), S(v[1]), S(v[2]), S(v[3]));
  }
  Mat4<S> rigid() {
    Mat4<S> m = Mat4<S>::Identity();
    m.template topLeftCorner<3, 3>() = quat().toRotationMatrix();
    m.template topRightCorner<3, 1>() = vec(2.0);
    return m;
  }
};

/// The host applies its own matrix to its own point: p' = M p (column) or p' = p M (row).
template <class S>
Vec3<S> hostApply(const Mat4<S>& m_host, const Vec3<S>& p_host, bool row_vectors) {
  if (row_vectors) {
    Eigen::Matrix<S, 1, 4> row;
    row << p_host.transpose(), S(1);
    const Eigen::Matrix<S, 1, 4> out = row * m_host;
    return out.template head<3>().transpose() / out(3);
  }
  Eigen::Matrix<S, 4, 1> col;
  col << p_host, S(1);
  const Eigen::Matrix<S, 4, 1> out = m_host * col;
  return out.template head<3>() / out(3);
}

template <class S>
Vec3<S> kiipApply(const Mat4<S>& m, const Vec3<S>& p) {
  return m.template topLeftCorner<3, 3>() * p + m.template topRightCorner<3, 1>();
}

}  // namespace detail

/// Runs the checks every coordinate convention must pass, in scalar S, through
/// kiip::Convert<C>, and returns what failed:
///  - **a proper basis**: orthonormal (a squashed or scaled basis is flagged), and
///    handedness() equal to its determinant;
///  - **exact round trips**: point, direction, rotation, rigid and general transforms,
///    quaternions and lengths come back unchanged from the host and back;
///  - **the host's own arithmetic agrees**: the host applying its matrix to its point, in
///    its own order and layout, lands where Kiip's transform puts the point, converted; a
///    rotation stays a proper rotation (det +1) even for a left-handed host; composition
///    follows the layout (row vectors: A then B is A_h * B_h);
///  - **quaternions match rotation matrices**, keeping their sign;
///  - **units**: positive and finite, lengthToHost(1 m) == units_per_metre;
///  - **no allocation** in the conversions, with `options.allocations` counting.
template <class C, class S>
  requires CoordinateConvention<C>
ConformanceReport checkConvention(std::string_view name,
                                  const ConventionConformanceOptions& options = {}) {
  using X = Convert<C>;
  ConformanceReport report;
  report.policy = std::string(name) + (std::is_same_v<S, float> ? " (float)" : " (double)");
  const S tol = S(options.tolerance >= 0.0 ? options.tolerance
                  : std::is_same_v<S, float> ? 1e-4
                                             : 1e-8);
  auto close = [tol](const auto& a, const auto& b) {
    const S scale = S(1) + a.cwiseAbs().maxCoeff() + b.cwiseAbs().maxCoeff();
    return (a - b).cwiseAbs().maxCoeff() <= tol * scale;
  };
  detail::ConventionSamples<S> rnd(options.seed);

  const Mat3<S> basis = X::template basis<S>();
  report.expect(basis.allFinite() && X::template basisIsOrthonormal<S>(tol), "orthonormal basis",
                "basis() is not orthonormal: it must be a rotation or a reflection (a signed "
                "permutation, usually)");
  report.expect(std::abs(basis.determinant() - X::template handedness<S>()) <= tol * 10,
                "handedness", "handedness() is not the basis' determinant");
  report.expect(X::units_per_metre > 0.0 && std::isfinite(X::units_per_metre), "units",
                "units_per_metre must be positive and finite");
  report.expect(std::abs(X::lengthToHost(S(1)) - S(X::units_per_metre)) <=
                    tol * S(X::units_per_metre),
                "units", "lengthToHost(1 m) is not units_per_metre");

  for (int i = 0; i < options.trials; ++i) {
    const Vec3<S> p = rnd.vec(3.0);
    const Vec3<S> d = rnd.vec();
    const Mat4<S> m = rnd.rigid();
    const Mat3<S> r = m.template topLeftCorner<3, 3>();
    Mat4<S> general;  // not rigid: scale, shear and a projective row
    for (int k = 0; k < 16; ++k) general(k / 4, k % 4) = rnd.scalar();
    general(3, 3) = S(1) + rnd.scalar(0.5);
    const Quat<S> q = rnd.quat();

    report.expect(close(X::pointFromHost(X::pointToHost(p)), p), "round trip: point");
    report.expect(close(X::pointToHost(X::pointFromHost(p)), p), "round trip: point from host");
    report.expect(close(X::directionFromHost(X::directionToHost(d)), d), "round trip: direction");
    report.expect(close(X::rotationFromHost(X::rotationToHost(r)), r), "round trip: rotation");
    report.expect(close(X::transformFromHost(X::transformToHost(m)), m), "round trip: transform");
    report.expect(close(X::transformFromHost(X::transformToHost(general)), general),
                  "round trip: general 4x4");
    report.expect(close(X::quaternionFromHost(X::quaternionToHost(q)).coeffs(), q.coeffs()),
                  "round trip: quaternion");
    report.expect(std::abs(X::lengthFromHost(X::lengthToHost(S(1.75))) - S(1.75)) <= tol * 10,
                  "round trip: length");

    const Vec3<S> host =
        detail::hostApply(X::transformToHost(m), X::pointToHost(p), X::row_vectors);
    report.expect(close(host, X::pointToHost(detail::kiipApply(m, p))),
                  "host multiplies its own matrices",
                  "the host's M*p (or p*M) does not land where Kiip's transform puts the point");
    const Mat3<S> r_host = X::rotationToHost(r);
    const Vec3<S> d_host = X::directionToHost(d);
    const Vec3<S> rotated = X::row_vectors ? Vec3<S>((d_host.transpose() * r_host).transpose())
                                           : Vec3<S>(r_host * d_host);
    report.expect(close(rotated, X::directionToHost(Vec3<S>(r * d))), "host rotates directions");
    report.expect(std::abs(r_host.determinant() - S(1)) <= tol * 10, "host rotation is proper",
                  "a rotation reached the host with determinant -1");

    const Mat4<S> b = rnd.rigid();
    const Mat4<S> a_h = X::transformToHost(m), b_h = X::transformToHost(b);
    const Mat4<S> composed = X::row_vectors ? Mat4<S>(a_h * b_h) : Mat4<S>(b_h * a_h);
    report.expect(close(detail::hostApply(composed, X::pointToHost(p), X::row_vectors),
                        X::pointToHost(detail::kiipApply(b, detail::kiipApply(m, p)))),
                  "composition follows the layout");

    const Quat<S> q_host = X::quaternionToHost(q);
    report.expect(std::abs(q_host.norm() - S(1)) <= tol * 10 && q_host.w() == q.w(),
                  "quaternion: unit, sign kept");
    const Mat3<S> expected = X::row_vectors
                                 ? Mat3<S>(X::rotationToHost(q.toRotationMatrix()).transpose())
                                 : X::rotationToHost(q.toRotationMatrix());
    report.expect(close(q_host.toRotationMatrix(), expected), "quaternion matches the matrix");

  }

  if (options.allocations == nullptr) {
    report.skipped.emplace_back("no allocation: no allocation counter given");
  } else {
    const Mat4<S> m = rnd.rigid();
    const Vec3<S> p = rnd.vec();
    const Quat<S> q = rnd.quat();
    S sink = S(0);
    const long long before = options.allocations();
    for (int i = 0; i < 10; ++i) {
      sink += X::pointToHost(p).sum() + X::transformToHost(m).sum() +
              X::transformFromHost(m).sum() + X::quaternionToHost(q).w() +
              X::rotationToHost(Mat3<S>(m.template topLeftCorner<3, 3>())).sum() +
              X::lengthToHost(S(1));
    }
    const long long made = options.allocations() - before;
    report.expect(made == 0 && std::isfinite(double(sink)), "no allocation",
                  std::to_string(made) + " allocations in 60 conversions");
  }
  return report;
}

}  // namespace kiip::testing
