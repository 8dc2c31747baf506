// SPDX-License-Identifier: MIT
// Runs the synthetic actor through calibration and the per-frame solve, and measures the
// solved joints against the actor's ground truth. Shared by the solver tests and the demo.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>

#include "print.hpp"

namespace kiip::test {

struct JointErrors {
  double meanMm = 0.0;
  double maxMm = 0.0;
  long frames = 0;      ///< joint-frames in the performance segment
  long calculated = 0;  ///< of which were calculated
};

template <class S>
struct ActorRun {
  Status status;
  Calibration<S, FullBody> calibration;
  CalibrationReport<FullBody> report;
  std::array<JointErrors, 16> joints{};
  double meanMm = 0.0;     ///< over every calculated joint-frame
  double maxMm = 0.0;
  double coverage = 0.0;   ///< calculated joint-frames / joint-frames

  [[nodiscard]] double worstJointMaxMm() const {
    double m = 0.0;
    for (const auto& j : joints) m = std::max(m, j.maxMm);
    return m;
  }
};

using synth::gymFrames;

template <class S, class Rotation>
ActorRun<S> runActor(const synth::ActorOptions& options,
                     const CalibrationOptions& calibration_options = {},
                     const SolveOptions& solve_options = {}) {
  const synth::Actor actor(options);
  ActorRun<S> run;
  MarkerFrame<S, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = gymFrames<S>(actor);
  run.status = calibrate<Rotation>(base, std::span<const MarkerFrame<S, 62>>(gym),
                                   run.calibration, run.report, calibration_options);
  if (!run.status) return run;
  const ActorSolver<S, FullBody, Rotation> solver(run.calibration, solve_options);
  ActorPose<S, FullBody> pose;
  MarkerFrame<S, 62> frame;
  double sum = 0.0;
  long calculated = 0;
  long total = 0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    (void)solver.solve(frame, pose);
    const auto truth = actor.truth<double>(k);
    for (std::size_t j = 0; j < 16; ++j) {
      JointErrors& e = run.joints[j];
      ++e.frames;
      ++total;
      if (pose.joints[j].quality != Quality::Calculated) continue;
      const double error = (pose.joints[j].position.template cast<double>() - truth.joints[j]).norm() * 1e3;
      ++e.calculated;
      ++calculated;
      e.meanMm += error;
      e.maxMm = std::max(e.maxMm, error);
      sum += error;
      run.maxMm = std::max(run.maxMm, error);
    }
  }
  for (auto& e : run.joints)
    if (e.calculated > 0) e.meanMm /= static_cast<double>(e.calculated);
  run.meanMm = calculated > 0 ? sum / static_cast<double>(calculated) : 0.0;
  run.coverage = total > 0 ? static_cast<double>(calculated) / static_cast<double>(total) : 0.0;
  return run;
}

}  // namespace kiip::test
