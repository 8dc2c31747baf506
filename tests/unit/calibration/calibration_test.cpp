// SPDX-License-Identifier: MIT
// Calibration: hinge joints, short gyms, outlier frames, base-pose errors, the report and
// the calibration as a value type.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "actor_run.hpp"
#include "allocation_counter.hpp"

namespace {

using kiip::CalibrationReport;
using kiip::FullBody;
using kiip::JointWarning;
using kiip::SvdRotation;
using Body = kiip::TopologyTraits<FullBody>;
using Frame = kiip::MarkerFrame<double, 62>;

struct Calibrated {
  kiip::Status status;
  kiip::Calibration<double, FullBody> calibration;
  CalibrationReport<FullBody> report;
};

Calibrated calibrateActor(const kiip::synth::Actor& actor, std::vector<Frame> gym = {}) {
  if (gym.empty()) gym = kiip::test::gymFrames<double>(actor);
  Frame base;
  actor.frame(actor.basePoseFrame(), base);
  Calibrated c;
  c.status = kiip::calibrate<SvdRotation>(base, std::span<const Frame>(gym), c.calibration,
                                          c.report);
  return c;
}

std::string warningText(const CalibrationReport<FullBody>& report, std::size_t j) {
  char text[256];
  const std::size_t n = kiip::describeWarning(report, j, text, sizeof text);
  return {text, n};
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_rich_gym_determines_every_joint) {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 12;
  options.performanceSeconds = 1;
  const kiip::synth::Actor actor(options);
  const Calibrated c = calibrateActor(actor);
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  BOOST_TEST_MESSAGE(kiip::formatReport(c.report));
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    const auto& r = c.report.joints[j];
    BOOST_TEST(r.rank == 6, Body::jointName(j) << " rank " << r.rank);
    BOOST_TEST(r.warning == JointWarning::None, warningText(c.report, j));
    BOOST_TEST(r.framesUsed == static_cast<int>(actor.gymEnd() - actor.gymBegin()));
    BOOST_TEST(r.rangeOfMotionDeg > 20.0);
    BOOST_TEST(r.rmsResidualMm < 1e-4);  // zero up to rounding
    // Both limbs' versions of the centre are the true centre (template = base pose).
    BOOST_TEST((c.calibration.jointInParent[j] - actor.restJoint(j)).norm() < 1e-9);
    BOOST_TEST((c.calibration.jointInChild[j] - actor.restJoint(j)).norm() < 1e-9);
  }
  // Bone lengths are distances between true joint centres.
  const auto knee = static_cast<std::size_t>(Body::jointIndex("knee_l"));
  const auto ankle = static_cast<std::size_t>(Body::jointIndex("ankle_l"));
  BOOST_TEST(std::abs(c.calibration.boneLength[ankle] -
                      (actor.restJoint(ankle) - actor.restJoint(knee)).norm()) < 1e-9);
  // Anatomical frames are rotations with x along the bone.
  const auto shin = static_cast<std::size_t>(Body::limbIndex("lower_leg_l"));
  const kiip::Mat3d& B = c.calibration.anatomicalFrame[shin];
  BOOST_TEST((B.transpose() * B - kiip::Mat3d::Identity()).norm() < 1e-12);
  BOOST_TEST(B.determinant() > 0.0);
  const kiip::Vec3d bone = (actor.restJoint(ankle) - actor.restJoint(knee)).normalized();
  BOOST_TEST(B.col(0).dot(bone) > 1.0 - 1e-12);
}

BOOST_AUTO_TEST_CASE(hinge_knees_are_flagged_and_land_on_the_flexion_axis) {
  kiip::synth::ActorOptions options;
  options.hingeKnees = true;
  options.noiseMm = 0.5;
  options.gymSeconds = 20;
  options.performanceSeconds = 1;
  const kiip::synth::Actor actor(options);
  const Calibrated c = calibrateActor(actor);
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  for (const char* name : {"knee_l", "knee_r"}) {
    const auto j = static_cast<std::size_t>(Body::jointIndex(name));
    BOOST_TEST(c.report.joints[j].warning == JointWarning::OneAxis, warningText(c.report, j));
    BOOST_TEST(warningText(c.report, j).find("moved about one axis only") != std::string::npos);
    // The true flexion axis: the axis of the knee's relative rotation in the gym.
    kiip::Vec3d axis = kiip::Vec3d::Zero();
    for (std::size_t k = actor.gymBegin(); k < actor.gymEnd(); ++k) {
      const Eigen::AngleAxisd relative(actor.truth<double>(k).localRotation[j]);
      if (relative.angle() > 0.2) {
        axis = relative.axis();
        break;
      }
    }
    BOOST_TEST_REQUIRE(axis.norm() > 0.5);
    for (const kiip::Vec3d& centre : {c.calibration.jointInParent[j], c.calibration.jointInChild[j]}) {
      const kiip::Vec3d offset = centre - actor.restJoint(j);
      const double from_axis = (offset - offset.dot(axis) * axis).norm();
      BOOST_TEST(from_axis * 1e3 <= 1.0, name << ": " << from_axis * 1e3 << " mm off the axis");
    }
  }
}

BOOST_AUTO_TEST_CASE(a_two_second_gym_still_calibrates_and_names_the_weak_joints) {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 2;
  options.performanceSeconds = 1;
  options.noiseMm = 1.0;
  const kiip::synth::Actor actor(options);
  const Calibrated c = calibrateActor(actor);
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  BOOST_TEST_MESSAGE(kiip::formatReport(c.report));
  BOOST_TEST(c.report.hasWarnings());
  int named = 0;
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    const std::string text = warningText(c.report, j);
    if (text.empty()) continue;
    BOOST_TEST(text.rfind(std::string(Body::jointName(j)) + ":", 0) == 0, text);
    ++named;
  }
  BOOST_TEST(named > 0);
}

BOOST_AUTO_TEST_CASE(gym_frames_with_a_flipped_limb_or_jumped_marker_are_left_out) {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 10;
  options.performanceSeconds = 1;
  const kiip::synth::Actor actor(options);
  auto gym = kiip::test::gymFrames<double>(actor);
  const auto thigh = static_cast<std::size_t>(Body::limbIndex("upper_leg_l"));
  const auto first = static_cast<std::size_t>(Body::markerOffset[thigh]);
  int poisoned = 0;
  for (std::size_t k = 50; k < gym.size(); k += 97) {
    std::swap(gym[k].markers[first].position, gym[k].markers[first + 1].position);  // label swap
    gym[k + 1].markers[first + 2].position += kiip::Vec3d(0.05, -0.03, 0.02);       // a jump
    poisoned += 2;
  }
  const Calibrated c = calibrateActor(actor, gym);
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  const auto hip = static_cast<std::size_t>(Body::jointIndex("hip_l"));
  const auto knee = static_cast<std::size_t>(Body::jointIndex("knee_l"));
  BOOST_TEST(c.report.joints[hip].framesRejected == poisoned);
  BOOST_TEST(c.report.joints[knee].framesRejected == poisoned);
  BOOST_TEST(c.report.limbs[thigh].framesRejected == poisoned);
  BOOST_TEST((c.calibration.jointInParent[hip] - actor.restJoint(hip)).norm() < 1e-9);
  BOOST_TEST((c.calibration.jointInChild[knee] - actor.restJoint(knee)).norm() < 1e-9);
}

BOOST_AUTO_TEST_CASE(a_bad_base_pose_is_a_clear_error_and_leaves_the_output_alone) {
  const kiip::synth::Actor actor({.gymSeconds = 2, .performanceSeconds = 1});
  const auto gym = kiip::test::gymFrames<double>(actor);
  Frame base;
  actor.frame(actor.basePoseFrame(), base);
  kiip::Calibration<double, FullBody> calibration;
  calibration.limbLength.fill(42.0);
  const auto before = calibration;
  CalibrationReport<FullBody> report;

  Frame hidden = base;
  hidden.markers[Body::markerOffset[5] + 1].quality = kiip::MarkerQuality::Bad;
  auto status = kiip::calibrate<SvdRotation>(hidden, std::span<const Frame>(gym), calibration, report);
  BOOST_TEST(status.code() == kiip::StatusCode::InvalidInput);
  BOOST_TEST(std::string(status.reason()).find("lower_arm_l, #2") != std::string::npos,
             status.reason());

  Frame nan = base;
  nan.markers[3].position.x() = std::numeric_limits<double>::quiet_NaN();
  status = kiip::calibrate<SvdRotation>(nan, std::span<const Frame>(gym), calibration, report);
  BOOST_TEST(status.code() == kiip::StatusCode::InvalidInput);

  Frame collinear = base;
  const auto hand = static_cast<std::size_t>(Body::markerOffset[Body::limbIndex("hand_r")]);
  collinear.markers[hand + 2].position =
      2.0 * collinear.markers[hand + 1].position - collinear.markers[hand].position;
  status = kiip::calibrate<SvdRotation>(collinear, std::span<const Frame>(gym), calibration, report);
  BOOST_TEST(status.code() == kiip::StatusCode::InvalidInput);
  BOOST_TEST(std::string(status.reason()).find("hand_r") != std::string::npos, status.reason());

  status = kiip::calibrate<SvdRotation>(base, std::span<const Frame>(), calibration, report);
  BOOST_TEST(status.code() == kiip::StatusCode::CalibrationFailed);
  BOOST_TEST((calibration == before));
}

BOOST_AUTO_TEST_CASE(the_calibration_is_a_plain_value) {
  const kiip::synth::Actor actor({.gymSeconds = 3, .performanceSeconds = 1});
  const Calibrated c = calibrateActor(actor);
  BOOST_TEST_REQUIRE(c.status.isOk());
  auto copy = c.calibration;
  BOOST_TEST((copy == c.calibration));
  copy.jointInChild[3].x() += 1e-9;
  BOOST_TEST(!(copy == c.calibration));
  const auto as_float = c.calibration.cast<float>();
  BOOST_TEST(std::abs(as_float.boneLength[4] - static_cast<float>(c.calibration.boneLength[4])) == 0.0f);
}

BOOST_AUTO_TEST_CASE(calibration_never_allocates) {
  const kiip::synth::Actor actor({.gymSeconds = 3, .performanceSeconds = 1});
  const auto gym = kiip::test::gymFrames<float>(actor);
  kiip::MarkerFrame<float, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  kiip::Calibration<float, FullBody> calibration;
  CalibrationReport<FullBody> report;
  const kiip::test::AllocationCounter allocations;
  const auto status = kiip::calibrate<SvdRotation>(
      base, std::span<const kiip::MarkerFrame<float, 62>>(gym), calibration, report);
  BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(status.isOk());
}
