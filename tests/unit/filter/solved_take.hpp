// SPDX-License-Identifier: MIT
// A synthetic actor calibrated and solved frame by frame, kept with its ground truth, so
// that the filter tests can run any filter over the same raw solve and measure it.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>

namespace kiip::test {

template <class S = double>
struct SolvedTake {
  synth::ActorOptions options;
  std::size_t first = 0;  ///< actor frame of poses[0]
  std::vector<ActorPose<S, FullBody>> poses;
  std::vector<std::array<Vec3d, 16>> truth;
  Status status;
};

/// Calibrates on the actor's gym and solves frames [first, actor end): the performance
/// (the walk) by default, or from the base pose on when `whole`.
template <class S = double>
SolvedTake<S> solveActor(const synth::ActorOptions& options, bool whole = false) {
  const synth::Actor actor(options);
  SolvedTake<S> take;
  take.options = options;
  MarkerFrame<S, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = synth::gymFrames<S>(actor);
  Calibration<S, FullBody> calibration;
  CalibrationReport<FullBody> report;
  take.status = calibrate<SvdRotation>(base, std::span<const MarkerFrame<S, 62>>(gym),
                                       calibration, report);
  if (!take.status) return take;
  const ActorSolver<S, FullBody, SvdRotation> solver(calibration);
  take.first = whole ? actor.basePoseFrame() : actor.performanceBegin();
  MarkerFrame<S, 62> frame;
  ActorPose<S, FullBody> pose;
  for (std::size_t k = take.first; k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    (void)solver.solve(frame, pose);
    take.poses.push_back(pose);
    take.truth.push_back(actor.truth<double>(k).joints);
  }
  return take;
}

struct TakeError {
  double meanMm = 0.0;
  double maxMm = 0.0;
  long calculated = 0;  ///< joint-frames measured
};

/// Runs `filter` over the take from its first frame and measures every calculated
/// joint-frame from `skip` on against the truth (skip: frames the filter spends seeding).
template <class S, class Filter>
TakeError measure(const SolvedTake<S>& take, Filter& filter, std::size_t skip = 0) {
  TakeError e;
  double sum = 0.0;
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    ActorPose<S, FullBody> pose = take.poses[k];
    filter.apply(pose);
    if (k < skip) continue;
    for (std::size_t j = 0; j < 16; ++j) {
      if (pose.joints[j].quality != Quality::Calculated) continue;
      const double error = (pose.joints[j].position.template cast<double>() - take.truth[k][j]).norm() * 1e3;
      sum += error;
      e.maxMm = std::max(e.maxMm, error);
      ++e.calculated;
    }
  }
  e.meanMm = e.calculated > 0 ? sum / static_cast<double>(e.calculated) : 0.0;
  return e;
}

}  // namespace kiip::test
