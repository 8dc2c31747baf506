// SPDX-License-Identifier: MIT
// SvdRotation::fitMany, the many-limbs-at-once form the per-frame solve uses: every lane as
// the textbook SVD Kabsch would fit it and as fit() does, whatever mix of lanes (occluded,
// degenerate, non-finite, half turns, mirror images) shares the batch, with and without
// each limb's prepared Reference.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <allocation_counter.hpp>
#include <tolerance.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace {

using kiip::FitQuality;
using kiip::LimbPoints;
using kiip::RigidFit;
using kiip::SvdRotation;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr std::size_t lanes = 40;

template <class S> constexpr double eps = std::numeric_limits<S>::epsilon();

// The textbook Kabsch on the visible points, in double: centroids, H, JacobiSVD, sign fix.
template <class S, int N>
Matrix3d textbookRotation(const LimbPoints<S, N>& points) {
  Vector3d mean_ref = Vector3d::Zero(), mean_obs = Vector3d::Zero();
  int n = 0;
  for (int i = 0; i < points.size; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!points.visible[k]) continue;
    mean_ref += points.reference[k].template cast<double>();
    mean_obs += points.observed[k].template cast<double>();
    ++n;
  }
  mean_ref /= n;
  mean_obs /= n;
  Matrix3d h = Matrix3d::Zero();
  for (int i = 0; i < points.size; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!points.visible[k]) continue;
    h += (points.reference[k].template cast<double>() - mean_ref) *
         (points.observed[k].template cast<double>() - mean_obs).transpose();
  }
  const Eigen::JacobiSVD<Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d fix = Matrix3d::Identity();
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * fix * svd.matrixU().transpose();
}

// A batch of limb-like 4-marker fits: most with all markers, some with one or two hidden,
// a collinear one, a NaN one, half turns and a mirror image.
template <class S>
std::array<LimbPoints<S, 4>, lanes> makeBatch(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> gauss;
  std::array<LimbPoints<S, 4>, lanes> batch;
  for (std::size_t lane = 0; lane < lanes; ++lane) {
    auto& p = batch[lane];
    p.size = lane % 7 == 3 ? 3 : 4;
    Matrix3d r = Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng))
                     .normalized()
                     .toRotationMatrix();
    if (lane % 9 == 5)  // a half turn about a random axis
      r = Eigen::AngleAxisd(std::numbers::pi - 1e-7, Vector3d(u(rng), u(rng), u(rng)).normalized())
              .toRotationMatrix();
    const Vector3d d(2 * u(rng), 1 + u(rng), 2 * u(rng));
    for (std::size_t i = 0; i < 4; ++i) {
      const double x = static_cast<double>(i);
      const Vector3d t(0.05 * x + 0.02 * u(rng), 0.03 * static_cast<double>(i % 2) + 0.02 * u(rng),
                       0.02 * static_cast<double>(i / 2) + 0.01 * u(rng));
      Vector3d z = r * t + d + 5e-4 * Vector3d(gauss(rng), gauss(rng), gauss(rng));
      if (lane == 11) z = d - (t - Vector3d(0.05, 0.02, 0.01));  // a mirror image
      p.reference[i] = t.cast<S>();
      p.observed[i] = z.cast<S>();
      p.visible[i] = true;
    }
    if (lane % 5 == 2) p.visible[lane % 4] = false;
    if (lane == 17) p.visible[0] = p.visible[1] = false;  // too few
    if (lane == 23)                                         // collinear reference
      for (std::size_t i = 0; i < 4; ++i) p.reference[i] = Vector3d(0.03 * static_cast<double>(i), 0, 0).cast<S>();
    if (lane == 29) p.observed[2].x() = std::numeric_limits<S>::quiet_NaN();
  }
  return batch;
}

template <class S>
std::array<SvdRotation::Reference<S, 4>, lanes> referencesOf(
    const std::array<LimbPoints<S, 4>, lanes>& batch) {
  std::array<SvdRotation::Reference<S, 4>, lanes> refs;
  for (std::size_t i = 0; i < lanes; ++i) refs[i] = SvdRotation::reference(batch[i]);
  return refs;
}

template <class S> constexpr double textbook_tol = 1e-11;
template <class S> constexpr double agree_tol = 1e2 * eps<S>;
template <> constexpr double agree_tol<float> = 1e-4;
template <> constexpr double textbook_tol<float> = 5e-4;

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(fit_many_fits_every_lane_as_fit_and_the_textbook_do, S,
                              kiip::test::Scalars) {
  std::mt19937 rng(11);
  for (int round = 0; round < 50; ++round) {
    const auto batch = makeBatch<S>(rng);
    const auto refs = referencesOf(batch);
    std::array<RigidFit<S>, lanes> plain, prepared;
    SvdRotation::fitMany(batch, plain);
    SvdRotation::fitMany(batch, refs, prepared);
    for (std::size_t i = 0; i < lanes; ++i) {
      RigidFit<S> single;
      const bool ok = SvdRotation::fit(batch[i], single);
      for (const RigidFit<S>* many : {&plain[i], &prepared[i]}) {
        BOOST_TEST(many->ok() == ok, "lane " << i);
        BOOST_TEST((many->quality == single.quality), "lane " << i);
        BOOST_TEST(many->used == single.used);
        // The same arithmetic, but a compiler may order a lane's sums differently from a
        // single fit's; float's rounding, amplified by a thin 3-marker cluster, shows it.
        BOOST_TEST((many->rotation - single.rotation).norm() <= agree_tol<S>,
                   "lane " << i << ": " << (many->rotation - single.rotation).norm());
        BOOST_TEST((many->translation - single.translation).norm() <=
                   1e3 * eps<S>);
        BOOST_TEST(std::abs(double(many->rms - single.rms)) <= 0.1 * eps<S> + 1e-12);  // 0.1 m lever
        if (!ok) {
          BOOST_TEST((many->rotation == kiip::Mat3<S>::Identity()));
          continue;
        }
        const double error =
            (many->rotation.template cast<double>() - textbookRotation(batch[i])).norm();
        BOOST_TEST(error < textbook_tol<S>, "lane " << i << " error " << error);
      }
    }
    BOOST_TEST(!plain[17].ok());
    BOOST_TEST((plain[17].quality == FitQuality::TooFewPoints));
    BOOST_TEST((plain[23].quality == FitQuality::Degenerate));
    BOOST_TEST((plain[29].quality == FitQuality::Degenerate));
    BOOST_TEST((prepared[23].quality == FitQuality::Degenerate));
    BOOST_TEST((prepared[29].quality == FitQuality::Degenerate));
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(a_reference_of_other_points_is_not_used, S, kiip::test::Scalars) {
  // A Reference made for a different size must be ignored, not trusted.
  std::mt19937 rng(5);
  auto batch = makeBatch<S>(rng);
  auto refs = referencesOf(batch);
  for (auto& r : refs) r.size = 2;
  std::array<RigidFit<S>, lanes> prepared;
  SvdRotation::fitMany(batch, refs, prepared);
  for (std::size_t i = 0; i < lanes; ++i) {
    RigidFit<S> single;
    BOOST_TEST(SvdRotation::fit(batch[i], single) == prepared[i].ok());
    BOOST_TEST((prepared[i].rotation - single.rotation).norm() <= agree_tol<S>);
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(fit_many_never_allocates, S, kiip::test::Scalars) {
  std::mt19937 rng(3);
  const auto batch = makeBatch<S>(rng);
  const auto refs = referencesOf(batch);
  std::array<RigidFit<S>, lanes> out;
  kiip::test::AllocationCounter counter;
  SvdRotation::fitMany(batch, refs, out);
  SvdRotation::fitMany(batch, out);
  BOOST_TEST(counter.count() == 0);
}
