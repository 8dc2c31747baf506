// SPDX-License-Identifier: MIT
// The joint systems' rotation-noise correction (calibration/detail/rotation_noise.hpp,
// docs/mathematics.md "Rotation noise"): the shrink measured from fit residuals matches the
// shrink of noisy fits seen in a Monte Carlo, for the least-squares and the triangle
// method; and with it a small gym seen through small clusters (the harder actor) calibrates
// about as well as from noise-free markers, where without it the centres are pulled many
// millimetres towards the clusters.
#include <boost/test/unit_test.hpp>

#include "shown_take.hpp"

#include <kiip/calibration/base_pose.hpp>
#include <kiip/calibration/calibrate.hpp>
#include <kiip/calibration/detail/rotation_noise.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/shown_markers.hpp>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

namespace {

using kiip::Mat3d;
using kiip::Vec3d;

/// E[R_trueᵀ R̂] = I − S, measured over many noisy fits of one cluster, beside the shrink
/// RotationNoise derives from the same fits' residuals.
template <class Rotation>
void compareWithMonteCarlo(const std::array<Vec3d, 4>& cluster, int count, double noise_m) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> gauss(0.0, noise_m);
  std::uniform_real_distribution<double> angle(-3.14, 3.14);
  kiip::LimbPoints<double, 4> points;
  points.size = count;
  kiip::detail::RotationNoise measured;
  Mat3d mean_error = Mat3d::Zero();
  constexpr int kFits = 20000;
  for (int f = 0; f < kFits; ++f) {
    const Mat3d R = (Eigen::AngleAxisd(angle(random), Vec3d::UnitZ()) *
                     Eigen::AngleAxisd(angle(random) / 2, Vec3d::UnitY()) *
                     Eigen::AngleAxisd(angle(random), Vec3d::UnitX()))
                        .toRotationMatrix();
    const Vec3d t(0.3, -0.2, 1.1);
    for (int i = 0; i < count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      points.reference[k] = cluster[k];
      points.observed[k] = R * cluster[k] + t + Vec3d(gauss(random), gauss(random), gauss(random));
      points.visible[k] = true;
    }
    kiip::RigidFit<double> fit, least_squares;
    BOOST_TEST_REQUIRE(Rotation::fit(points, fit));
    BOOST_TEST_REQUIRE(kiip::SvdRotation::fit(points, least_squares));
    measured.add(least_squares.rms, cluster, count);
    if constexpr (!std::is_same_v<Rotation, kiip::SvdRotation>)
      measured.addExcess(least_squares.rotation, fit.rotation);
    mean_error += R.transpose() * fit.rotation;
  }
  mean_error /= kFits;
  const Mat3d seen = Mat3d::Identity() - 0.5 * (mean_error + mean_error.transpose());
  const Mat3d predicted = measured.shrink();
  BOOST_TEST_MESSAGE("noise " << noise_m * 1e3 << " mm, " << count << " markers: shrink seen "
                              << seen.diagonal().transpose() << ", predicted "
                              << predicted.diagonal().transpose() << "; variance "
                              << measured.variance() / (noise_m * noise_m) << " x sigma^2");
  // The residuals measure the marker noise (within 3 %); the predicted shrink is the seen
  // one within 10 % of its largest entry (second-order terms and Monte Carlo spread).
  BOOST_TEST(std::abs(measured.variance() / (noise_m * noise_m) - 1.0) < 0.03);
  BOOST_TEST((predicted - seen).cwiseAbs().maxCoeff() < 0.10 * seen.diagonal().maxCoeff());
  BOOST_TEST(seen.diagonal().minCoeff() > 0.0);
}

/// Mean joint error over the performance of the harder actor (1 mm noise, 12 s gym),
/// calibrated on its noisy take (with or without the correction) or on its noise-free twin.
template <class Rotation>
double harderMeanMm(std::uint64_t seed, bool noise_free_calibration, bool correct) {
  using Shown = kiip::synth::ShownTopology;
  using Frame = kiip::MarkerFrame<double, Shown::markerCapacity>;
  kiip::synth::ActorOptions o;
  o.seed = seed;
  o.noiseMm = 1.0;
  o.gymSeconds = 12.0;
  o.performanceSeconds = 4.0;
  o.realism = kiip::synth::Realism::harder();
  const kiip::synth::Actor actor(o);
  kiip::synth::ActorOptions clean = o;
  clean.noiseMm = 0.0;
  const kiip::synth::Actor twin(clean);
  const kiip::synth::Actor& calibrated = noise_free_calibration ? twin : actor;
  kiip::MarkerFrame<double, 62> full;
  kiip::CalibrationOptions options;
  options.correctRotationNoise = correct;
  const kiip::Calibration<double, Shown> calibration =
      kiip::test::calibrateShown<Rotation>(calibrated, options);
  const kiip::ActorSolver<double, Shown, Rotation> solver(calibration);
  kiip::ActorPose<double, Shown> pose;
  Frame frame;
  double sum = 0.0;
  long n = 0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, full);
    kiip::synth::shownFrame(actor, full, frame);
    (void)solver.solve(frame, pose);
    const auto truth = actor.truth<double>(k);
    for (std::size_t j = 0; j < 16; ++j) {
      if (pose.joints[j].quality != kiip::Quality::Calculated) continue;
      sum += (pose.joints[j].position - truth.joints[j]).norm() * 1e3;
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : 1e9;
}

/// `ratio`: how much above the noise-free calibration's mean the corrected one may be. The
/// correction removes the bias, not the variance a noisier rotation method adds: measured
/// 1.11 / 1.04 (SVD, seeds 1 / 2) and 1.43 / 1.05 (triangle).
template <class Rotation>
void harderActorCalibratesAsFromNoiseFreeMarkers(double ratio) {
  for (const std::uint64_t seed : {1U, 2U}) {
    const double corrected = harderMeanMm<Rotation>(seed, false, true);
    const double uncorrected = harderMeanMm<Rotation>(seed, false, false);
    const double noise_free = harderMeanMm<Rotation>(seed, true, true);
    BOOST_TEST_MESSAGE("harder actor, seed " << seed << ": mean " << corrected
                       << " mm corrected, " << uncorrected << " uncorrected, " << noise_free
                       << " calibrated noise-free");
    BOOST_TEST(corrected <= ratio * noise_free);
    BOOST_TEST(uncorrected >= 1.5 * corrected);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rotation_noise)

BOOST_AUTO_TEST_CASE(the_measured_shrink_is_the_shrink_of_noisy_fits) {
  // A 4-marker cluster some 40 mm across, and its first three markers alone.
  const std::array<Vec3d, 4> cluster{Vec3d(0.02, 0.0, 0.0), Vec3d(-0.012, 0.015, 0.0),
                                     Vec3d(-0.01, -0.017, 0.004), Vec3d(0.003, 0.002, 0.018)};
  for (const double noise : {0.5e-3, 1e-3}) {
    compareWithMonteCarlo<kiip::SvdRotation>(cluster, 4, noise);
    compareWithMonteCarlo<kiip::SvdRotation>(cluster, 3, noise);
    compareWithMonteCarlo<kiip::TriangleRotation>(cluster, 4, noise);
  }
}

BOOST_AUTO_TEST_CASE(the_harder_actor_calibrates_as_from_noise_free_markers_svd) {
  harderActorCalibratesAsFromNoiseFreeMarkers<kiip::SvdRotation>(1.25);
}

BOOST_AUTO_TEST_CASE(the_harder_actor_calibrates_as_from_noise_free_markers_triangle) {
  harderActorCalibratesAsFromNoiseFreeMarkers<kiip::TriangleRotation>(1.6);
}

BOOST_AUTO_TEST_SUITE_END()
