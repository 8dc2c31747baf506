// SPDX-License-Identifier: MIT
// FullBody loaded at run time (RuntimeTopology) calibrates and solves the synthetic actor
// exactly as the compile-time FullBody does, and its frame path never allocates.
#include <boost/test/unit_test.hpp>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/topology/runtime.hpp>

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "print.hpp"

namespace {

using kiip::FullBody;
using kiip::SvdRotation;
using Tight = kiip::RuntimeTopology<17, 62, 4>;   // FullBody's own sizes
using Roomy = kiip::RuntimeTopology<32, 256, 8>;  // the kiip tool's

template <class R>
kiip::MarkerFrame<double, R::markerCapacity> widen(const kiip::MarkerFrame<double, 62>& f) {
  kiip::MarkerFrame<double, R::markerCapacity> out;
  for (std::size_t m = 0; m < 62; ++m) out.markers[m] = f.markers[m];
  out.count = 62;
  out.time = f.time;
  return out;
}

/// Calibrates and solves one actor with FullBody and with R loaded at run time (both with
/// `solve_options`); returns the largest joint difference (mm) and checks flags, report and
/// allocation.
template <class R, class Rotation>
double largestDifferenceMm(std::uint64_t seed, double noise_mm, double dropout,
                           const kiip::SolveOptions& solve_options = {}) {
  kiip::synth::ActorOptions options;
  options.seed = seed;
  options.gymSeconds = 10;
  options.performanceSeconds = 4;
  options.noiseMm = noise_mm;
  options.dropout = dropout;
  options.occlusions = 2;
  const kiip::synth::Actor actor(options);
  kiip::MarkerFrame<double, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = kiip::synth::gymFrames<double>(actor);

  kiip::Calibration<double, FullBody> fixed;
  kiip::CalibrationReport<FullBody> fixed_report;
  BOOST_TEST_REQUIRE(kiip::calibrate<SvdRotation>(
      base, std::span<const kiip::MarkerFrame<double, 62>>(gym), fixed, fixed_report).isOk());

  const R topology = R::template of<FullBody>();
  std::vector<kiip::MarkerFrame<double, R::markerCapacity>> wide_gym;
  for (const auto& f : gym) wide_gym.push_back(widen<R>(f));
  kiip::Calibration<double, R> runtime(topology);
  kiip::CalibrationReport<R> runtime_report;
  const kiip::Status status = kiip::calibrate<SvdRotation>(
      widen<R>(base), std::span<const kiip::MarkerFrame<double, R::markerCapacity>>(wide_gym),
      runtime, runtime_report);
  BOOST_TEST_REQUIRE(status.isOk(), status.reason());
  for (std::size_t j = 0; j < 16; ++j) {
    BOOST_TEST(runtime_report.joints[j].rank == fixed_report.joints[j].rank);
    BOOST_TEST(runtime_report.joints[j].framesUsed == fixed_report.joints[j].framesUsed);
  }
  BOOST_TEST(kiip::formatReport(runtime_report) == kiip::formatReport(fixed_report));

  const kiip::ActorSolver<double, FullBody, Rotation> fixed_solver(fixed, solve_options);
  const kiip::ActorSolver<double, R, Rotation> runtime_solver(runtime, solve_options);
  kiip::ActorPose<double, FullBody> fixed_pose;
  kiip::ActorPose<double, R> runtime_pose;
  kiip::MarkerFrame<double, 62> frame;
  double largest = 0.0;
  long frames = 0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    const auto wide = widen<R>(frame);
    (void)fixed_solver.solve(frame, fixed_pose);
    const kiip::test::AllocationCounter allocations;
    const kiip::Status solved = runtime_solver.solve(wide, runtime_pose);
    BOOST_TEST_REQUIRE(allocations.count() == 0);
    BOOST_TEST_REQUIRE(solved.isOk());
    for (std::size_t j = 0; j < 16; ++j) {
      BOOST_TEST_REQUIRE(runtime_pose.joints[j].quality == fixed_pose.joints[j].quality);
      if (fixed_pose.joints[j].quality != kiip::Quality::Calculated) continue;
      largest = std::max(largest, (runtime_pose.joints[j].position -
                                   fixed_pose.joints[j].position).norm() * 1e3);
    }
    for (std::size_t l = 0; l < 17; ++l)
      BOOST_TEST_REQUIRE(runtime_pose.limbs[l].quality == fixed_pose.limbs[l].quality);
    // The slots past the topology's counts stay untouched.
    for (std::size_t j = 16; j < R::jointCapacity; ++j)
      BOOST_TEST_REQUIRE(runtime_pose.joints[j].quality == kiip::Quality::NotCalculated);
    ++frames;
  }
  BOOST_TEST(frames > 100);
  return largest;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(runtime_topology_solve)

// Not bit for bit: the compiler vectorises and contracts loops of constant and run-time
// bounds differently (measured: at most 1e-12 mm with SvdRotation, 0 with TriangleRotation).
BOOST_AUTO_TEST_CASE(full_body_at_run_time_with_its_own_sizes_agrees_to_rounding) {
  for (const std::uint64_t seed : {3U, 17U}) {
    const double svd = largestDifferenceMm<Tight, SvdRotation>(seed, 0.5, 0.05);
    BOOST_TEST(svd < 1e-9);
    const double triangle = largestDifferenceMm<Tight, kiip::TriangleRotation>(seed, 1.0, 0.0);
    BOOST_TEST(triangle < 1e-9);
  }
  // Covariance-weighted joints, with dropout and occlusions (partial clusters, rescue fits).
  const kiip::SolveOptions weighted{.covarianceWeights = true};
  BOOST_TEST((largestDifferenceMm<Tight, SvdRotation>(3, 0.5, 0.05, weighted) < 1e-9));
  BOOST_TEST((largestDifferenceMm<Tight, kiip::TriangleRotation>(3, 1.0, 0.05, weighted) < 1e-9));
}

BOOST_AUTO_TEST_CASE(full_body_at_run_time_with_room_to_spare_agrees_to_rounding) {
  // Larger per-limb capacity pads each fit with zeros: the same sums, other rounding.
  const double roomy = largestDifferenceMm<Roomy, SvdRotation>(5, 1.0, 0.05);
  BOOST_TEST(roomy < 1e-6);
}

BOOST_AUTO_TEST_CASE(a_frame_of_the_wrong_marker_count_is_refused) {
  const Roomy topology = Roomy::of<kiip::ArmJig>();
  const kiip::Calibration<double, Roomy> calibration(topology);
  const kiip::ActorSolver<double, Roomy, SvdRotation> solver(calibration);
  kiip::ActorPose<double, Roomy> pose;
  kiip::MarkerFrame<double, Roomy::markerCapacity> frame;
  frame.count = 13;
  const kiip::Status s = solver.solve(frame, pose);
  BOOST_TEST(s.code() == kiip::StatusCode::InvalidInput);
  BOOST_TEST(pose.limbs[0].quality == kiip::Quality::Impossible);

  kiip::Calibration<double, Roomy> out(topology);
  kiip::CalibrationReport<Roomy> report;
  const kiip::Status c = kiip::calibrate<SvdRotation>(
      frame, std::span<const kiip::MarkerFrame<double, Roomy::markerCapacity>>(), out, report);
  BOOST_TEST(std::string(c.reason()) == "base pose: 13 markers, but the topology has 12");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(runtime_topology_hinge)

// FullBody with its knees marked `hinge`, on the actor whose knees move about every axis:
// the flag alone makes their calibration keep the least-moved direction at the prior (rank
// 5 instead of 6); every other joint is calibrated as without it.
BOOST_AUTO_TEST_CASE(a_hinge_joint_is_calibrated_without_its_axis) {
  kiip::synth::ActorOptions options;
  options.seed = 7;
  options.gymSeconds = 10;
  options.performanceSeconds = 1;
  options.noiseMm = 0.5;
  const kiip::synth::Actor actor(options);
  std::vector<kiip::JointSpec> joints(FullBody::joints.begin(), FullBody::joints.end());
  for (auto& j : joints) j.hinge = j.name == "knee_l" || j.name == "knee_r";
  const Roomy hinged = Roomy::from(FullBody::limbs, joints);
  const Roomy ball = Roomy::of<FullBody>();
  kiip::MarkerFrame<double, 62> frame;
  actor.frame(actor.basePoseFrame(), frame);
  const auto base = widen<Roomy>(frame);
  std::vector<kiip::MarkerFrame<double, Roomy::markerCapacity>> gym;
  for (const auto& f : kiip::synth::gymFrames<double>(actor)) gym.push_back(widen<Roomy>(f));
  auto calibrated = [&](const Roomy& topology) {
    kiip::Calibration<double, Roomy> c(topology);
    kiip::CalibrationReport<Roomy> report;
    BOOST_TEST_REQUIRE(kiip::calibrate<SvdRotation>(
        base, std::span<const kiip::MarkerFrame<double, Roomy::markerCapacity>>(gym), c, report)
                           .isOk());
    return report;
  };
  const auto with_hinges = calibrated(hinged);
  const auto without = calibrated(ball);
  for (std::size_t j = 0; j < 16; ++j) {
    const bool knee = hinged.jointHinge[j];
    if (knee) {
      BOOST_TEST(without.joints[j].rank == 6, hinged.jointName(j));
      BOOST_TEST(with_hinges.joints[j].rank == 5, hinged.jointName(j));
    } else {
      BOOST_TEST(with_hinges.joints[j].rank == without.joints[j].rank, hinged.jointName(j));
    }
  }
  BOOST_TEST(hinged.jointHinge[static_cast<std::size_t>(hinged.jointIndex("knee_l"))]);
}

BOOST_AUTO_TEST_SUITE_END()
