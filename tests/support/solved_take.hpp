// SPDX-License-Identifier: MIT
// A solved synthetic take for the retargeting tests: the actor calibrated on its gym
// (SvdRotation), every performance frame solved in scalar S, and the ground truth per frame.
#pragma once

#include <boost/test/unit_test.hpp>

#include <cstddef>
#include <span>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>

namespace kiip::test {

template <class S>
struct SolvedTake {
  synth::Actor actor;
  Calibration<S, FullBody> calibration;
  std::vector<ActorPose<S, FullBody>> poses;
  std::vector<synth::GroundTruth<double>> truth;

  explicit SolvedTake(const synth::ActorOptions& options) : actor(options) {
    MarkerFrame<S, 62> base, frame;
    actor.frame(actor.basePoseFrame(), base);
    const auto gym = synth::gymFrames<S>(actor);
    CalibrationReport<FullBody> report;
    const Status status = calibrate<SvdRotation>(
        base, std::span<const MarkerFrame<S, 62>>(gym), calibration, report);
    BOOST_TEST_REQUIRE(status.isOk(), status.reason());
    const ActorSolver<S, FullBody, SvdRotation> solver(calibration);
    for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
      actor.frame(k, frame);
      ActorPose<S, FullBody> pose;
      (void)solver.solve(frame, pose);
      poses.push_back(pose);
      truth.push_back(actor.truth<double>(k));
    }
  }
};

}  // namespace kiip::test
