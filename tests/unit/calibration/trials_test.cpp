// SPDX-License-Identifier: MIT
// Calibration from several trials on the synthetic actor: each joint from the trials that
// move it, joints no trial moves left uncalibrated (and never solved), the uncertainty
// against the true error, hinge knees found from the data, and the JSON report.
#include <boost/test/unit_test.hpp>

#include <kiip/calibration/trials.hpp>
#include <kiip/io/calibration_file.hpp>
#include <kiip/io/calibration_report_json.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "actor_run.hpp"
#include "shown_take.hpp"

namespace {

using kiip::FullBody;
using kiip::JointWarning;
using Body = kiip::TopologyTraits<FullBody>;
using Frame = kiip::MarkerFrame<double, 62>;
using Trial = kiip::CalibrationTrial<double, 62>;

struct Result {
  kiip::Status status;
  kiip::Calibration<double, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
};

Result calibrateTrials(const Frame& base, const std::vector<Trial>& trials) {
  Result r;
  r.status = kiip::calibrateTrials<kiip::SvdRotation>(base, std::span<const Trial>(trials),
                                                      r.calibration, r.report);
  return r;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(calibration_trials)

BOOST_AUTO_TEST_CASE(a_gym_as_one_trial_gives_every_joint_and_an_uncertainty_that_covers_its_error) {
  for (const double noise : {0.5, 2.0}) {
    kiip::synth::ActorOptions options;
    options.gymSeconds = 12;
    options.performanceSeconds = 1;
    options.noiseMm = noise;
    const kiip::synth::Actor actor(options);
    const std::vector<Frame> gym = kiip::test::gymFrames<double>(actor);
    Frame base;
    actor.frame(actor.basePoseFrame(), base);
    const Result c = calibrateTrials(base, {{std::span<const Frame>(gym), "gym"}});
    BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
    BOOST_TEST_MESSAGE(kiip::formatTrialsReport(c.report, std::vector<Trial>{{gym, "gym"}}));
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      const auto& r = c.report.joints[j];
      const double error =
          (0.5 * (c.calibration.jointInParent[j] + c.calibration.jointInChild[j]) -
           actor.restJoint(j))
              .norm() *
          1e3;
      BOOST_TEST(r.calibrated);
      BOOST_TEST(r.trials == 1U);
      BOOST_TEST(!r.hinge, Body::jointName(j));
      BOOST_TEST(r.uncertaintyMm > 0.0);
      // One sigma radius: the true error stays within 3 of it.
      BOOST_TEST(error <= 3.0 * r.uncertaintyMm,
                 Body::jointName(j) << ": error " << error << " mm, uncertainty " << r.uncertaintyMm);
    }
  }
}

BOOST_AUTO_TEST_CASE(hinge_knees_are_found_from_their_uncertainty_along_the_axis) {
  kiip::synth::ActorOptions options;
  options.hingeKnees = true;
  options.noiseMm = 0.5;
  options.gymSeconds = 20;
  options.performanceSeconds = 1;
  const kiip::synth::Actor actor(options);
  const std::vector<Frame> gym = kiip::test::gymFrames<double>(actor);
  Frame base;
  actor.frame(actor.basePoseFrame(), base);
  const Result c = calibrateTrials(base, {{std::span<const Frame>(gym), "gym"}});
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  for (const char* name : {"knee_l", "knee_r"}) {
    const auto j = static_cast<std::size_t>(Body::jointIndex(name));
    const auto& r = c.report.joints[j];
    BOOST_TEST(r.hinge, name);
    BOOST_TEST(r.rank == 5);
    // Placed along the axis between hip and ankle: near the true centre, and its reported
    // uncertainty covers the error.
    const double error = (c.calibration.jointInParent[j] - actor.restJoint(j)).norm() * 1e3;
    BOOST_TEST_MESSAGE(name << ": hinge centre " << error << " mm from the truth, uncertainty "
                            << r.uncertaintyMm << " mm");
    BOOST_TEST(error < r.uncertaintyMm);
  }
}

// The harder actor's gym as one trial (the route of `kiip calibrate GYM`): its uncertainty
// model, made for soft-tissue artefact, overstates white noise, so elbows and knees whose
// two- or three-axis motion fixes their centre can pass as hinges, with a dominant axis far
// from perpendicular to the bone. The foot of a neighbouring joint on such an axis is far
// from the joint: 125 and 94 mm here with a 20 mm placement sigma. With the sigma at least
// the distance between the two neighbours' feet (307-313 mm on these elbows) the data
// outweigh the placement: worst joint 21.4 mm (knee_l, seed 1) and 6.3 mm measured.
BOOST_AUTO_TEST_CASE(a_false_hinge_on_the_harder_actor_stays_near_its_joint) {
  using Shown = kiip::synth::ShownTopology;
  using ShownFrame = kiip::test::ShownFrame;
  for (const std::uint64_t seed : {1U, 2U}) {
    kiip::synth::ActorOptions o = kiip::test::harderWithoutArtefact(seed, 20.0, 1.0);
    o.height = 1.55;
    const kiip::synth::Actor actor(o);
    ShownFrame base;
    std::vector<ShownFrame> gym;
    kiip::test::shownBaseAndGym(actor, base, gym);
    const std::vector<kiip::CalibrationTrial<double, Shown::markerCapacity>> trials{
        {std::span<const ShownFrame>(gym), "gym"}};
    kiip::Calibration<double, Shown> calibration(kiip::synth::shownTopology(actor));
    kiip::CalibrationReport<Shown> report;
    const kiip::Status status = kiip::calibrateTrials<kiip::SvdRotation>(
        base, std::span<const kiip::CalibrationTrial<double, Shown::markerCapacity>>(trials),
        calibration, report);
    BOOST_TEST_REQUIRE(status.isOk(), status.reason());
    int hinges = 0;
    double worst = 0.0, worst_hinge = 0.0;
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      const double error = (calibration.jointInParent[j] - actor.restJoint(j)).norm() * 1e3;
      worst = std::max(worst, error);
      if (!report.joints[j].hinge) continue;
      ++hinges;
      worst_hinge = std::max(worst_hinge, error);
      BOOST_TEST_MESSAGE("seed " << seed << ": " << Body::jointName(j) << " a hinge, " << error
                                 << " mm from the truth, placement sigma "
                                 << report.joints[j].placementUncertaintyMm << " mm");
      BOOST_TEST(report.joints[j].placementUncertaintyMm >= 20.0);
    }
    BOOST_TEST_MESSAGE("seed " << seed << ": " << hinges << " hinges, worst hinge " << worst_hinge
                               << " mm, worst joint " << worst << " mm");
    BOOST_TEST(hinges >= 1);  // the case this test is about
    BOOST_TEST(worst < 30.0);
  }
}

BOOST_AUTO_TEST_CASE(a_joint_no_trial_moves_is_uncalibrated_never_solved_and_saved_so) {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 12;
  options.performanceSeconds = 2;
  const kiip::synth::Actor actor(options);
  // A "static" trial: the base pose repeated. It moves nothing.
  Frame base;
  actor.frame(actor.basePoseFrame(), base);
  const std::vector<Frame> still(200, base);
  const Result c = calibrateTrials(base, {{std::span<const Frame>(still), "static"}});
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    BOOST_TEST(!c.calibration.jointCalibrated[j]);
    BOOST_TEST((c.report.joints[j].warning == JointWarning::NotCalibrated));
  }
  char text[256];
  const std::size_t n = kiip::describeWarning(c.report, 0, text, sizeof text);
  BOOST_TEST(std::string(text, n) ==
             "waist: no trial moved it (largest range 0 deg); left uncalibrated, never solved");
  // The solver never reports them; the file keeps the flag.
  const kiip::ActorSolver<double, FullBody, kiip::SvdRotation> solver(c.calibration);
  kiip::ActorPose<double, FullBody> pose;
  Frame frame;
  actor.frame(actor.performanceBegin(), frame);
  BOOST_TEST_REQUIRE(solver.solve(frame, pose).isOk());
  for (const auto& joint : pose.joints) BOOST_TEST((joint.quality == kiip::Quality::NotCalculated));
  const std::string saved = kiip::io::encodeCalibration(c.calibration, "FullBody");
  BOOST_TEST(saved.find(" uncalibrated\n") != std::string::npos);
  const auto back = kiip::io::decodeCalibration<double, FullBody>(saved, "FullBody");
  BOOST_TEST((back == c.calibration));
}

BOOST_AUTO_TEST_CASE(each_joint_takes_the_trials_that_move_it_and_the_json_says_so) {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 12;
  options.performanceSeconds = 1;
  const kiip::synth::Actor actor(options);
  const std::vector<Frame> gym = kiip::test::gymFrames<double>(actor);
  Frame base;
  actor.frame(actor.basePoseFrame(), base);
  const std::vector<Frame> still(100, base);
  const std::vector<Trial> trials{{std::span<const Frame>(still), "static"},
                                  {std::span<const Frame>(gym), "gym"}};
  const Result c = calibrateTrials(base, trials);
  BOOST_TEST_REQUIRE(c.status.isOk(), c.status.reason());
  for (std::size_t j = 0; j < Body::jointCount; ++j) BOOST_TEST(c.report.joints[j].trials == 2U);
  const std::vector<std::string> names{"static", "gym"};
  const kiip::io::FileCoordinates mm{{kiip::io::UpAxis::Z}, 0.001};
  const std::string json = kiip::io::encodeCalibrationReportJson(
      c.calibration, c.report, mm, std::span<const std::string>(names));
  for (const char* key : {"\"name\": \"knee_l\"", "\"parent\": \"upper_leg_l\"", "\"child\": \"lower_leg_l\"",
                          "\"centre_in_parent\": [", "\"centre_in_child\": [", "\"rank\": 6",
                          "\"condition\": ", "\"uncertainty_mm\": ", "\"rom_deg\": ", "\"frames_used\": ",
                          "\"frames_rejected\": ", "\"trials\": [\"gym\"]", "\"warnings\": [",
                          "\"units\": \"mm\"", "\"typical_residual_mm\": "})
    BOOST_TEST(json.find(key) != std::string::npos, key);
  // No trial, no frames: clear errors.
  BOOST_TEST(calibrateTrials(base, {}).status.reason() == "no calibration trials");
  BOOST_TEST(calibrateTrials(base, {{std::span<const Frame>(), "empty"}}).status.reason() ==
             "the calibration trials have no frames");
  Frame holed = base;
  holed.markers[5].quality = kiip::MarkerQuality::Bad;
  BOOST_TEST(calibrateTrials(holed, trials).status.reason() ==
             "base pose: marker 5 (limb upper_torso, #2) is not visible; every marker must be");
}

BOOST_AUTO_TEST_SUITE_END()
