// SPDX-License-Identifier: MIT
// The conformance suite for rotation methods (the UseRotation<> policy): the checks every
// method must pass, shipped or written by a user, run on SvdRotation and TriangleRotation
// in Kiip's own tests. See docs/testing_policies.md. Test code: it allocates (outside the
// allocation check) and uses <random>, never the pipeline.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "kiip/core/types.hpp"
#include "kiip/rotation/concept.hpp"
#include "kiip/testing/conformance.hpp"

namespace kiip::testing {

/// Knobs of checkRotationMethod. The defaults suit an exact method (one that recovers a
/// noise-free rigid transform up to rounding).
struct RotationConformanceOptions {
  /// Trials per marker count of the random-transform check.
  int trials = 100;
  /// Largest rotation error (Frobenius norm) and translation error (metres, relative to
  /// 1 + |d|) accepted without noise; negative: the scalar's default (1e-9 in double,
  /// 5e-5 in float).
  double exactTolerance = -1.0;
  /// See AllocationCount; nullptr skips the no-allocation check.
  AllocationCount allocations = nullptr;
  std::uint32_t seed = 20240607u;
};

namespace detail {

inline Eigen::Matrix3d conformanceRotation(std::mt19937& rng) {
  std::normal_distribution<double> gauss;
  Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  return q.normalized().toRotationMatrix();
}

/// Markers like a limb's: within about 12 x 6 x 4 cm, well spread (the two largest spreads
/// within a factor of 10) and, up to four markers, every three of them too, so any mask
/// with three visible markers is a fair fit.
inline std::vector<Eigen::Vector3d> conformanceCluster(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto spread = [](const std::vector<Eigen::Vector3d>& p) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& v : p) mean += v / static_cast<double>(p.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& v : p) scatter += (v - mean) * (v - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    return eigen.eigenvalues()(1) > 0.1 * eigen.eigenvalues()(2);
  };
  for (;;) {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < n; ++i) p.emplace_back(0.12 * u(rng), 0.06 * u(rng), 0.04 * u(rng));
    bool ok = spread(p);
    for (int a = 0; a < n && ok && n <= 4; ++a)
      for (int b = a + 1; b < n && ok; ++b)
        for (int c = b + 1; c < n && ok; ++c) ok = spread({p[a], p[b], p[c]});
    if (ok) return p;
  }
}

template <class S, int N>
LimbPoints<S, N> conformancePoints(const std::vector<Eigen::Vector3d>& reference,
                                   const Eigen::Matrix3d& r, const Eigen::Vector3d& d) {
  LimbPoints<S, N> points;
  points.size = static_cast<int>(reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i) {
    points.reference[i] = reference[i].cast<S>();
    points.observed[i] = (r * reference[i] + d).cast<S>();
    points.visible[i] = true;
  }
  return points;
}

template <class S>
bool isCleanFailure(const RigidFit<S>& fit) {
  return fit.rotation == Mat3<S>::Identity() && fit.translation == Vec3<S>::Zero() &&
         fit.rms == S(0) && fit.used == 0 && !fit.ok();
}

inline std::string conformanceNumber(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

/// One fit that must recover (r, d) exactly from `visible` markers.
template <class Method, class S, int N>
void expectExact(ConformanceReport& report, std::string_view check, const LimbPoints<S, N>& points,
                 const Eigen::Matrix3d& r, const Eigen::Vector3d& d, int visible,
                 double tolerance) {
  RigidFit<S> fit;
  fit.rotation = Mat3<S>::Constant(S(3));  // stale output must be overwritten
  const bool ok = Method::fit(points, fit);
  report.expect(ok && fit.ok(), check, "fit() failed on a well-spread, noise-free limb");
  if (!ok) return;
  const Eigen::Matrix3d got = fit.rotation.template cast<double>();
  const double orthogonality = (got * got.transpose() - Eigen::Matrix3d::Identity()).norm();
  report.expect(orthogonality < 10 * tolerance && std::abs(got.determinant() - 1.0) < 10 * tolerance,
                check, "the rotation is not a rotation matrix (a reflection or not orthonormal)");
  const double rotation_error = (got - r).norm();
  report.expect(rotation_error < tolerance, check,
                "rotation error " + conformanceNumber(rotation_error));
  const double translation_error = (fit.translation.template cast<double>() - d).norm();
  report.expect(translation_error < tolerance * (1.0 + d.norm()), check,
                "translation error " + conformanceNumber(translation_error) + " m");
  report.expect(std::isfinite(double(fit.rms)) && double(fit.rms) < tolerance * (1.0 + d.norm()) * 10,
                check, "rms " + conformanceNumber(double(fit.rms)) + " without noise");
  report.expect(fit.used >= 3 && fit.used <= visible, check,
                "used " + std::to_string(fit.used) + " points of " + std::to_string(visible) +
                    " visible");
}

}  // namespace detail

/// Runs the checks every rotation method must pass, in scalar S, and returns what failed:
///  - **exact without noise**: random rigid transforms of 3 to 6 limb-like markers, turns
///    near 180 degrees, identity and pure translation are recovered to the tolerance, as a
///    proper rotation, with rms about 0 and 3 <= used <= visible;
///  - **every occlusion mask** of a 4-marker limb (hidden slots hold NaN and wild values, a
///    slot past `size` is marked visible): three or more visible fit exactly, fewer fail
///    with TooFewPoints and a clean output (identity, zero translation, rms 0, used 0);
///  - **degenerate input flagged**: collinear, coincident and non-finite visible points
///    return false with FitQuality::Degenerate and a clean output;
///  - **no allocation**: a batch of fits (good, degenerate, too few) with
///    `options.allocations` counting.
/// \tparam Method a RotationMethod<S, 8>. Call it from any test framework:
///   `auto report = kiip::testing::checkRotationMethod<MyMethod, double>("MyMethod");
///    assert(report.ok());  // report.summary() says what failed`
template <class Method, class S>
  requires RotationMethod<Method, S, 8> && RotationMethod<Method, S, 4> &&
           RotationMethod<Method, S, 5> && RotationMethod<Method, S, 3>
ConformanceReport checkRotationMethod(std::string_view name,
                                      const RotationConformanceOptions& options = {}) {
  using detail::conformanceCluster;
  using detail::conformancePoints;
  using detail::conformanceRotation;
  using Eigen::Matrix3d;
  using Eigen::Vector3d;
  ConformanceReport report;
  report.policy = std::string(name) + (std::is_same_v<S, float> ? " (float)" : " (double)");
  const double tolerance = options.exactTolerance >= 0.0 ? options.exactTolerance
                           : std::is_same_v<S, float>    ? 5e-5
                                                         : 1e-9;
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);

  // Exact without noise.
  for (const int n : {3, 4, 5, 6})
    for (int trial = 0; trial < options.trials; ++trial) {
      const Matrix3d r = conformanceRotation(rng);
      const Vector3d d(u(rng), u(rng) + 1.0, u(rng));
      detail::expectExact<Method>(report, "exact rigid transform",
                                  conformancePoints<S, 8>(conformanceCluster(rng, n), r, d), r, d,
                                  n, tolerance);
    }
  for (int a = 0; a < 8; ++a)
    for (const double short_of_half_turn : {0.0, 1e-6, 1e-3}) {
      const Vector3d axis =
          a < 3 ? Vector3d(Vector3d::Unit(a)) : Vector3d(conformanceRotation(rng).col(0));
      const Matrix3d r =
          Eigen::AngleAxisd(std::numbers::pi - short_of_half_turn, axis).toRotationMatrix();
      const Vector3d d(0.3, 1.1, -0.4);
      detail::expectExact<Method>(report, "turn near 180 degrees",
                                  conformancePoints<S, 4>(conformanceCluster(rng, 4), r, d), r, d,
                                  4, tolerance);
    }
  {
    const auto cluster = conformanceCluster(rng, 4);
    detail::expectExact<Method>(report, "identity",
                                conformancePoints<S, 4>(cluster, Matrix3d::Identity(),
                                                        Vector3d::Zero()),
                                Matrix3d::Identity(), Vector3d::Zero(), 4, tolerance);
    const Vector3d d(1.5, 0.9, -2.0);
    detail::expectExact<Method>(report, "pure translation",
                                conformancePoints<S, 4>(cluster, Matrix3d::Identity(), d),
                                Matrix3d::Identity(), d, 4, tolerance);
  }

  // Every occlusion mask of a four-marker limb.
  const S nan = std::numeric_limits<S>::quiet_NaN();
  for (int trial = 0; trial < 5; ++trial) {
    const Matrix3d r = conformanceRotation(rng);
    const Vector3d d(0.2 * trial, 1.0, -0.5);
    const auto full = conformancePoints<S, 5>(conformanceCluster(rng, 4), r, d);
    for (unsigned mask = 0; mask < 16; ++mask) {
      auto points = full;
      int visible = 0;
      for (std::size_t i = 0; i < 4; ++i) {
        points.visible[i] = ((mask >> i) & 1U) != 0;
        visible += points.visible[i] ? 1 : 0;
        if (!points.visible[i]) {
          points.reference[i] = i % 2 == 0 ? Vec3<S>::Constant(nan) : Vec3<S>::Constant(S(1e6));
          points.observed[i] = Vec3<S>(nan, S(-3), S(7));
        }
      }
      points.reference[4] = Vec3<S>::Constant(S(50));  // beyond size = 4
      points.observed[4] = Vec3<S>::Constant(nan);
      points.visible[4] = true;
      const std::string check = "occlusion mask " + std::to_string(mask);
      if (visible >= 3) {
        detail::expectExact<Method>(report, check, points, r, d, visible, tolerance);
      } else {
        RigidFit<S> fit;
        fit.rotation = Mat3<S>::Constant(S(3));
        const bool ok = Method::fit(points, fit);
        report.expect(!ok && fit.quality == FitQuality::TooFewPoints, check,
                      "fewer than 3 visible points must fail with TooFewPoints");
        report.expect(detail::isCleanFailure(fit), check,
                      "a failed fit must leave identity, zero translation, rms 0, used 0");
      }
    }
  }

  // Degenerate input.
  {
    const Matrix3d r = conformanceRotation(rng);
    const Vector3d d(0.4, 1.3, 0.2);
    const Vector3d a(0.1, 0.2, 0.3), dir = Vector3d(1, 2, -1).normalized();
    const Vector3d off = dir.unitOrthogonal();
    const std::pair<const char*, std::vector<Vector3d>> cases[] = {
        {"collinear", {a, a + 0.05 * dir, a + 0.12 * dir, a + 0.2 * dir}},
        {"collinear triple", {a, a + 0.05 * dir, a - 0.1 * dir}},
        {"coincident", {a, a, a, a}},
        {"two coincident", {a, a, a + 0.1 * off}},
        {"all at the origin", {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()}},
    };
    for (const auto& [what, reference] : cases) {
      const auto points = conformancePoints<S, 4>(reference, r, d);
      RigidFit<S> fit;
      const bool ok = Method::fit(points, fit);
      const std::string check = std::string("degenerate: ") + what;
      report.expect(!ok && fit.quality == FitQuality::Degenerate, check,
                    "must fail with FitQuality::Degenerate");
      report.expect(detail::isCleanFailure(fit), check, "must leave a clean failure");
    }
    auto seen_collinear = conformancePoints<S, 4>(conformanceCluster(rng, 4), r, d);
    for (std::size_t i = 0; i < 4; ++i)
      seen_collinear.observed[i] = (d + (0.05 * static_cast<double>(i)) * dir).cast<S>();
    RigidFit<S> fit;
    const bool ok = Method::fit(seen_collinear, fit);
    report.expect(!ok && fit.quality == FitQuality::Degenerate && detail::isCleanFailure(fit),
                  "degenerate: a good template observed collinear",
                  "the observed side must be checked too");
    const auto good = conformancePoints<S, 4>(conformanceCluster(rng, 4), r, d);
    for (const S value : {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity()})
      for (std::size_t i = 0; i < 4; ++i)
        for (const bool in_reference : {true, false}) {
          auto points = good;
          (in_reference ? points.reference[i] : points.observed[i])(static_cast<Eigen::Index>(i % 3)) =
              value;
          RigidFit<S> out;
          const bool fitted = Method::fit(points, out);
          report.expect(!fitted && out.quality == FitQuality::Degenerate &&
                            detail::isCleanFailure(out),
                        "degenerate: a non-finite visible point",
                        "must fail with Degenerate and a clean output, never NaN");
        }
  }

  // No allocation.
  if (options.allocations == nullptr) {
    report.skipped.emplace_back("no allocation: no allocation counter given");
  } else {
    std::vector<LimbPoints<S, 4>> inputs;
    for (int i = 0; i < 20; ++i)
      inputs.push_back(conformancePoints<S, 4>(conformanceCluster(rng, 4), conformanceRotation(rng),
                                               Vector3d(0, 1, 0)));
    inputs.push_back(conformancePoints<S, 4>(
        {Vector3d::Zero(), Vector3d::UnitX(), 2 * Vector3d::UnitX()}, Matrix3d::Identity(),
        Vector3d::Zero()));
    inputs.push_back(inputs[0]);
    inputs.back().visible[0] = inputs.back().visible[1] = false;
    RigidFit<S> fit;
    int fitted = 0;
    const long long before = options.allocations();
    for (const auto& points : inputs) fitted += Method::fit(points, fit) ? 1 : 0;
    const long long made = options.allocations() - before;
    report.expect(made == 0, "no allocation",
                  std::to_string(made) + " allocations in " + std::to_string(inputs.size()) +
                      " fits");
    report.expect(fitted == 20, "no allocation", "the batch's good fits must succeed");
  }
  return report;
}

}  // namespace kiip::testing
