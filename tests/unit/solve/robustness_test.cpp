// SPDX-License-Identifier: MIT
// The per-frame solve on bad input: NaN and missing markers, a wrong marker count, flipped
// limbs, jumped markers, two-marker limbs, a foot short of markers, and no allocation on the
// frame path.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>
#include <kiip/synth/arm_jig.hpp>

#include <cmath>
#include <limits>
#include <type_traits>

#include "actor_run.hpp"
#include "allocation_counter.hpp"

namespace {

using kiip::FullBody;
using kiip::Quality;
using kiip::SvdRotation;
using Body = kiip::TopologyTraits<FullBody>;

template <class S>
struct Fixture {
  kiip::synth::Actor actor{{.gymSeconds = 6, .performanceSeconds = 3}};
  kiip::Calibration<S, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
  Fixture() {
    const auto gym = kiip::test::gymFrames<S>(actor);
    kiip::MarkerFrame<S, 62> base;
    actor.frame(actor.basePoseFrame(), base);
    const auto status = kiip::calibrate<SvdRotation>(
        base, std::span<const kiip::MarkerFrame<S, 62>>(gym), calibration, report);
    BOOST_TEST_REQUIRE(status.isOk(), status.reason());
  }
  [[nodiscard]] kiip::MarkerFrame<S, 62> frame(std::size_t k) const {
    kiip::MarkerFrame<S, 62> f;
    actor.frame(actor.performanceBegin() + k, f);
    return f;
  }
  [[nodiscard]] kiip::Vec3d truth(std::size_t k, std::size_t joint) const {
    return actor.template truth<double>(actor.performanceBegin() + k).joints[joint];
  }
};

using Scalars = std::tuple<float, double>;

}  // namespace

BOOST_AUTO_TEST_CASE(nan_and_bad_markers_count_as_not_visible) {
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  auto frame = f.frame(10);
  const auto arm = static_cast<std::size_t>(Body::limbIndex("upper_arm_l"));
  const auto first = static_cast<std::size_t>(Body::markerOffset[arm]);
  frame.markers[first].position.y() = std::numeric_limits<double>::quiet_NaN();
  frame.markers[first + 1].position.x() = std::numeric_limits<double>::infinity();
  frame.markers[first + 2].quality = kiip::MarkerQuality::Unknown;
  kiip::ActorPose<double, FullBody> pose;
  BOOST_TEST(solver.solve(frame, pose).isOk());
  // One marker left on the upper arm: both its joints come from the neighbouring limbs, and
  // with them the arm's one marker still gives its rotation.
  BOOST_TEST(pose.limbs[arm].quality == Quality::Calculated);
  BOOST_TEST(pose.limbs[arm].visibleMarkers == 1);
  const auto truth = f.actor.template truth<double>(f.actor.performanceBegin() + 10);
  BOOST_TEST((pose.limbs[arm].deltaRotation - truth.limbRotation[arm]).norm() < 1e-6);
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    BOOST_TEST(pose.joints[j].quality == Quality::Calculated);
    BOOST_TEST((pose.joints[j].position - f.truth(10, j)).norm() < 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(two_markers_and_the_proximal_joint_make_a_fit) {
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  auto frame = f.frame(20);
  const auto forearm = static_cast<std::size_t>(Body::limbIndex("lower_arm_r"));
  const auto first = static_cast<std::size_t>(Body::markerOffset[forearm]);
  frame.markers[first].quality = kiip::MarkerQuality::Bad;
  frame.markers[first + 3].quality = kiip::MarkerQuality::Bad;
  kiip::ActorPose<double, FullBody> pose;
  BOOST_TEST(solver.solve(frame, pose).isOk());
  BOOST_TEST(pose.limbs[forearm].quality == Quality::Calculated);
  BOOST_TEST(pose.limbs[forearm].visibleMarkers == 2);
  const auto truth = f.actor.template truth<double>(f.actor.performanceBegin() + 20);
  BOOST_TEST((pose.limbs[forearm].deltaRotation - truth.limbRotation[forearm]).norm() < 1e-6);
}

BOOST_AUTO_TEST_CASE(an_occluded_limb_chain_is_not_calculated_not_stale) {
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  kiip::ActorPose<double, FullBody> pose;
  BOOST_TEST(solver.solve(f.frame(0), pose).isOk());
  auto frame = f.frame(1);
  for (const char* limb : {"lower_arm_l", "hand_l"}) {
    const auto l = static_cast<std::size_t>(Body::limbIndex(limb));
    for (int i = 0; i < Body::limbMarkers[l]; ++i)
      frame.markers[static_cast<std::size_t>(Body::markerOffset[l] + i)].quality =
          kiip::MarkerQuality::Bad;
  }
  BOOST_TEST(solver.solve(frame, pose).isOk());
  const auto wrist = static_cast<std::size_t>(Body::jointIndex("wrist_l"));
  const auto elbow = static_cast<std::size_t>(Body::jointIndex("elbow_l"));
  BOOST_TEST(pose.joints[wrist].quality == Quality::NotCalculated);
  BOOST_TEST(std::isnan(pose.joints[wrist].position.x()));  // not the previous frame's value
  BOOST_TEST(pose.joints[elbow].quality == Quality::Calculated);  // from the upper arm alone
  BOOST_TEST((pose.joints[elbow].position - f.truth(1, elbow)).norm() < 1e-6);
}

BOOST_AUTO_TEST_CASE(a_joint_from_a_poor_estimate_alone_is_not_calculated) {
  // The lower torso (pelvis) occluded and one of the upper torso's four markers hidden: the
  // waist would rest on a three-marker cluster far from it alone (about 29 times its
  // variance with every marker seen, 5 mm RMS at 1 mm marker noise), so it is left out; with
  // the whole upper torso it is kept.
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  kiip::SolveOptions permissive;
  permissive.maxJointVarianceRatio = 1e6;
  const kiip::ActorSolver<double, FullBody, SvdRotation> ungated(f.calibration, permissive);
  auto frame = f.frame(20);
  const auto pelvis = static_cast<std::size_t>(Body::limbIndex("lower_torso"));
  const auto chest = static_cast<std::size_t>(Body::limbIndex("upper_torso"));
  for (int i = 0; i < Body::limbMarkers[pelvis]; ++i)
    frame.markers[static_cast<std::size_t>(Body::markerOffset[pelvis] + i)].quality =
        kiip::MarkerQuality::Bad;
  const auto waist = static_cast<std::size_t>(Body::jointIndex("waist"));
  kiip::ActorPose<double, FullBody> pose;
  BOOST_TEST(solver.solve(frame, pose).isOk());
  BOOST_TEST(pose.joints[waist].quality == Quality::Calculated);
  BOOST_TEST((pose.joints[waist].position - f.truth(20, waist)).norm() < 1e-6);

  frame.markers[static_cast<std::size_t>(Body::markerOffset[chest] + 3)].quality =
      kiip::MarkerQuality::Bad;
  BOOST_TEST(solver.solve(frame, pose).isOk());
  BOOST_TEST(pose.joints[waist].quality == Quality::NotCalculated);
  BOOST_TEST(std::isnan(pose.joints[waist].position.x()));
  BOOST_TEST(ungated.solve(frame, pose).isOk());
  BOOST_TEST(pose.joints[waist].quality == Quality::Calculated);
}

BOOST_AUTO_TEST_CASE(a_foot_short_of_markers_still_places_its_ankle) {
  // Two of the shin's four markers hidden and one of the foot's three: the shin's fit from its
  // two markers and the knee is too uncertain alone (maxRescueVarianceRatio), the foot cannot
  // be fitted, but its two markers put the ankle on a circle, and the shin's estimate picks
  // its point (SolveOptions::maxConstrainedVarianceRatio) where that is certain enough.
  // Noise-free: exact.
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  const kiip::ActorSolver<double, FullBody, SvdRotation> unconstrained(
      f.calibration, {.maxConstrainedVarianceRatio = 0.0});
  const auto shin = static_cast<std::size_t>(Body::limbIndex("lower_leg_l"));
  const auto foot = static_cast<std::size_t>(Body::limbIndex("foot_l"));
  const auto ankle = static_cast<std::size_t>(Body::jointIndex("ankle_l"));
  kiip::ActorPose<double, FullBody> pose;
  int constrained = 0, unconstrained_calculated = 0;
  for (std::size_t k = 0; k < 60; ++k) {
    auto frame = f.frame(k);
    const auto hide = [&](std::size_t limb, int i) {
      frame.markers[static_cast<std::size_t>(Body::markerOffset[limb] + i)].quality =
          kiip::MarkerQuality::Bad;
    };
    hide(shin, static_cast<int>(k % 4));
    hide(shin, static_cast<int>((k + 1) % 4));
    hide(foot, static_cast<int>(k % 3));
    BOOST_TEST(unconstrained.solve(frame, pose).isOk());
    const bool without = pose.joints[ankle].quality == Quality::Calculated;
    unconstrained_calculated += without ? 1 : 0;
    BOOST_TEST(solver.solve(frame, pose).isOk());
    BOOST_TEST(pose.limbs[foot].visibleMarkers == 2);
    // The spheres only add information: what the shin's estimate placed alone stays placed.
    BOOST_TEST((!without || pose.joints[ankle].quality == Quality::Calculated), "frame " << k);
    if (pose.joints[ankle].quality != Quality::Calculated) continue;
    ++constrained;
    BOOST_TEST((pose.joints[ankle].position - f.truth(k, ankle)).norm() < 1e-6, "frame " << k);
    // The foot then has a transform from its two markers and the ankle.
    BOOST_TEST(pose.limbs[foot].quality == Quality::Calculated);
  }
  BOOST_TEST_MESSAGE("ankle calculated in " << constrained << " of 60 frames ("
                                            << unconstrained_calculated << " without the spheres)");
  // Measured 55 and 45: the rest stay too uncertain along the circle (the gate's ratio, 8).
  BOOST_TEST(constrained >= 50);
  BOOST_TEST(unconstrained_calculated < constrained);
}

BOOST_AUTO_TEST_CASE(a_hidden_limb_between_solved_neighbours_is_fitted_from_its_joints) {
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  auto frame = f.frame(40);
  const auto chest = static_cast<std::size_t>(Body::limbIndex("upper_torso"));
  for (int i = 0; i < Body::limbMarkers[chest]; ++i)
    frame.markers[static_cast<std::size_t>(Body::markerOffset[chest] + i)].quality =
        kiip::MarkerQuality::Bad;
  kiip::ActorPose<double, FullBody> pose;
  BOOST_TEST(solver.solve(frame, pose).isOk());
  // Waist, neck and both sternoclavicular joints come from the pelvis, head and clavicles.
  BOOST_TEST(pose.calculatedJoints() == 16);
  BOOST_TEST(pose.limbs[chest].quality == Quality::Calculated);
  BOOST_TEST(pose.limbs[chest].visibleMarkers == 0);
  const auto truth = f.actor.template truth<double>(f.actor.performanceBegin() + 40);
  BOOST_TEST((pose.limbs[chest].deltaRotation - truth.limbRotation[chest]).norm() < 1e-6);
  for (std::size_t j = 0; j < Body::jointCount; ++j)
    BOOST_TEST((pose.joints[j].position - f.truth(40, j)).norm() < 1e-6);
}

BOOST_AUTO_TEST_CASE(a_wrong_marker_count_is_rejected_and_the_next_frame_is_fine) {
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  kiip::ActorPose<double, FullBody> pose;
  auto frame = f.frame(5);
  frame.count = 40;
  const auto status = solver.solve(frame, pose);
  BOOST_TEST(status.code() == kiip::StatusCode::InvalidInput);
  BOOST_TEST(pose.calculatedJoints() == 0);
  BOOST_TEST(solver.solve(f.frame(6), pose).isOk());
  BOOST_TEST(pose.calculatedJoints() == 16);
  for (std::size_t j = 0; j < Body::jointCount; ++j)
    BOOST_TEST((pose.joints[j].position - f.truth(6, j)).norm() < 1e-6);
}

BOOST_AUTO_TEST_CASE(a_jumped_marker_is_left_out_and_a_flipped_limb_is_flagged) {
  Fixture<double> f;
  const kiip::ActorSolver<double, FullBody, SvdRotation> solver(f.calibration);
  kiip::ActorPose<double, FullBody> pose;
  const auto thigh = static_cast<std::size_t>(Body::limbIndex("upper_leg_r"));
  const auto first = static_cast<std::size_t>(Body::markerOffset[thigh]);

  auto jumped = f.frame(30);
  jumped.markers[first + 1].position += kiip::Vec3d(0.08, 0.0, -0.05);
  BOOST_TEST(solver.solve(jumped, pose).isOk());
  BOOST_TEST(pose.limbs[thigh].quality == Quality::Calculated);
  BOOST_TEST(pose.limbs[thigh].visibleMarkers == 3);
  const auto knee = static_cast<std::size_t>(Body::jointIndex("knee_r"));
  BOOST_TEST((pose.joints[knee].position - f.truth(30, knee)).norm() < 1e-6);

  BOOST_TEST((pose.limbLabels[thigh].check == kiip::LabelCheck::MarkerLeftOut));
  BOOST_TEST(pose.limbLabels[thigh].first == 1);
  BOOST_TEST((pose.jointLabels[knee] == kiip::LabelCheck::MarkerLeftOut));

  // A three-marker foot with two labels swapped: the marker check exchanges them back.
  const auto foot = static_cast<std::size_t>(Body::limbIndex("foot_l"));
  const auto toe = static_cast<std::size_t>(Body::markerOffset[foot]);
  auto flipped = f.frame(31);
  std::swap(flipped.markers[toe].position, flipped.markers[toe + 2].position);
  BOOST_TEST(solver.solve(flipped, pose).isOk());
  BOOST_TEST(pose.limbs[foot].quality == Quality::Calculated);
  BOOST_TEST((pose.limbLabels[foot].check == kiip::LabelCheck::SwapUndone));
  const auto ankle = static_cast<std::size_t>(Body::jointIndex("ankle_l"));
  BOOST_TEST((pose.joints[ankle].position - f.truth(31, ankle)).norm() < 1e-6);
  // Without the check it cannot be repaired: it is flagged, the ankle from the shin alone.
  const kiip::ActorSolver<double, FullBody, SvdRotation> unchecked(f.calibration,
                                                                   {.checkLabels = false});
  BOOST_TEST(unchecked.solve(flipped, pose).isOk());
  BOOST_TEST(pose.limbs[foot].quality == Quality::Impossible);
  BOOST_TEST(pose.joints[ankle].quality == Quality::Calculated);  // from the shin
  BOOST_TEST((pose.joints[ankle].position - f.truth(31, ankle)).norm() < 1e-6);

  // And the next frame is solved as if nothing had happened.
  const kiip::ActorSolver<double, FullBody, SvdRotation> fresh(f.calibration);
  kiip::ActorPose<double, FullBody> expected;
  BOOST_TEST(fresh.solve(f.frame(32), expected).isOk());
  BOOST_TEST(solver.solve(f.frame(32), pose).isOk());
  for (std::size_t j = 0; j < Body::jointCount; ++j)
    BOOST_TEST((pose.joints[j].position == expected.joints[j].position));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(the_frame_path_never_allocates_full_body, S, Scalars) {
  Fixture<S> f;
  const kiip::ActorSolver<S, FullBody, SvdRotation> svd(f.calibration);
  const kiip::ActorSolver<S, FullBody, kiip::TriangleRotation> triangle(f.calibration);
  // Covariance-weighted joints: the full-cluster, partial-cluster and rescue-fit information
  // matrices all on the frame path (a bad marker, a moved one, a hidden forearm and hand).
  const kiip::SolveOptions weighting{.covarianceWeights = true};
  const kiip::ActorSolver<S, FullBody, SvdRotation> svd_weighted(f.calibration, weighting);
  const kiip::ActorSolver<S, FullBody, kiip::TriangleRotation> triangle_weighted(f.calibration,
                                                                                weighting);
  std::vector<kiip::MarkerFrame<S, 62>> frames;
  for (std::size_t k = 0; k < 50; ++k) frames.push_back(f.frame(k));
  frames[3].markers[7].quality = kiip::MarkerQuality::Bad;
  frames[4].markers[9].position.x() += S(0.1);
  // A foot short of markers (maxConstrainedVarianceRatio): one of three hidden, then two,
  // then two of the shin's four as well.
  const auto foot_first = static_cast<std::size_t>(Body::markerOffset[static_cast<std::size_t>(Body::limbIndex("foot_r"))]);
  const auto shin_first = static_cast<std::size_t>(Body::markerOffset[static_cast<std::size_t>(Body::limbIndex("lower_leg_r"))]);
  frames[40].markers[foot_first].quality = kiip::MarkerQuality::Bad;
  for (std::size_t k : {41, 42}) {
    frames[k].markers[foot_first].quality = kiip::MarkerQuality::Bad;
    frames[k].markers[foot_first + 2].quality = kiip::MarkerQuality::Bad;
  }
  frames[42].markers[shin_first].quality = kiip::MarkerQuality::Bad;
  frames[42].markers[shin_first + 1].quality = kiip::MarkerQuality::Bad;
  // Occlusion prediction on, through the history overload: the left forearm and hand hidden
  // in frames 10-29, so that limbs are held and joints placed from them.
  const kiip::SolveOptions predicting{.predictOccludedSeconds = 1.0};
  const kiip::ActorSolver<S, FullBody, SvdRotation> svd_predicting(f.calibration, predicting);
  const kiip::ActorSolver<S, FullBody, kiip::TriangleRotation> triangle_predicting(f.calibration,
                                                                                  predicting);
  for (std::size_t k = 10; k < 30; ++k)
    for (const char* limb : {"lower_arm_l", "hand_l"})
      for (int i = 0; i < Body::limbMarkers[static_cast<std::size_t>(Body::limbIndex(limb))]; ++i)
        frames[k].markers[static_cast<std::size_t>(
            Body::markerOffset[static_cast<std::size_t>(Body::limbIndex(limb))] + i)].quality =
            kiip::MarkerQuality::Unknown;
  kiip::OcclusionHistory<S, FullBody> svd_history, triangle_history;
  kiip::ActorPose<S, FullBody> pose;
  int predicted = 0;
  const kiip::test::AllocationCounter allocations;
  for (const auto& frame : frames) {
    (void)svd.solve(frame, pose);
    (void)triangle.solve(frame, pose);
    (void)svd_predicting.solve(frame, pose, svd_history);
    predicted += pose.joints[static_cast<std::size_t>(Body::jointIndex("wrist_l"))].quality == Quality::Predicted;
    (void)triangle_predicting.solve(frame, pose, triangle_history);
    (void)svd_weighted.solve(frame, pose);
    (void)triangle_weighted.solve(frame, pose);
  }
  BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(predicted == 20);
  // Noise-free, both limbs' estimates coincide, and so does their weighted combination.
  (void)svd_weighted.solve(frames[0], pose);
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    BOOST_TEST_REQUIRE(pose.joints[j].quality == Quality::Calculated);
    BOOST_TEST((pose.joints[j].position.template cast<double>() - f.truth(0, j)).norm() <
               (std::is_same_v<S, float> ? 1e-4 : 1e-9));
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(the_frame_path_never_allocates_arm_jig, S, Scalars) {
  const kiip::synth::ArmJigExperiment experiment(1, 0.0);
  const auto test = experiment.test(0);
  std::vector<kiip::MarkerFrame<S, 12>> gym(test.gymEnd() - test.basePoseFrame());
  for (std::size_t k = 0; k < gym.size(); ++k) test.frame(test.basePoseFrame() + k, gym[k]);
  kiip::MarkerFrame<S, 12> base;
  test.frame(test.basePoseFrame(), base);
  kiip::Calibration<S, kiip::ArmJig> calibration;
  kiip::CalibrationReport<kiip::ArmJig> report;
  BOOST_TEST_REQUIRE(kiip::calibrate<SvdRotation>(base, std::span<const kiip::MarkerFrame<S, 12>>(gym),
                                                  calibration, report)
                         .isOk());
  const kiip::ActorSolver<S, kiip::ArmJig, SvdRotation> solver(calibration);
  kiip::ActorPose<S, kiip::ArmJig> pose;
  kiip::MarkerFrame<S, 12> frame;
  const kiip::test::AllocationCounter allocations;
  for (std::size_t k = test.gymEnd(); k < test.frameCount(); ++k) {
    test.frame(k, frame);
    (void)solver.solve(frame, pose);
  }
  BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(pose.calculatedJoints() == 3);
}
