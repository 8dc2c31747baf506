// SPDX-License-Identifier: MIT
// Long whole-limb occlusions put on the synthetic actor's performance, solved with and
// without occlusion prediction (SolveOptions::predictOccludedSeconds) side by side, and the
// predicted joints and limbs measured against the ground truth. Shared by the test cases
// and the table of docs/accuracy.md ("Occlusion").
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/shown_markers.hpp>

#include "allocation_counter.hpp"

namespace kiip::test {

using Shown = synth::ShownTopology;

/// Every marker of `limbs` hidden from `begin` (seconds into the performance) for `seconds`.
struct Occlusion {
  std::vector<std::string> limbs;
  double begin = 0.0;
  double seconds = 1.5;
};

/// Errors of some samples: their count, sum and largest.
struct Tally {
  long n = 0;
  double sum = 0.0, max = 0.0;
  void add(double v) {
    ++n;
    sum += v;
    max = std::max(max, v);
  }
  void add(const Tally& o) {
    n += o.n;
    sum += o.sum;
    max = std::max(max, o.max);
  }
  [[nodiscard]] double mean() const { return n > 0 ? sum / static_cast<double>(n) : 0.0; }
};

/// Over one occlusion's frames, the joints that touch one of its hidden limbs.
struct OcclusionFigures {
  long jointFrames = 0;
  long calculatedPlain = 0;   ///< Calculated without prediction
  long calculated = 0;        ///< Calculated with it (the same joint-frames, or it is a bug)
  long predicted = 0;         ///< Predicted with it
  long predictedPastLimit = 0;  ///< Predicted later than predictOccludedSeconds after the last good frame
  long limitedJointFrames = 0;  ///< past the limit and not Calculated without prediction
  Tally predictedMm;            ///< predicted joints against the truth
  std::array<Tally, 3> predictedMmBySecond;  ///< by time since the occlusion began: [0, 0.5], (0.5, 1], (1, ...)
  Tally predictedMmFirstTenth;  ///< within 0.1 s of the last good frame
  Tally measuredMm;             ///< Calculated joints of the same window, for comparison
  long limbFrames = 0;          ///< hidden-limb frames
  long limbsPredicted = 0;      ///< of which Predicted
  Tally limbDeg;                ///< predicted limbs' rotation error, degrees
  void add(const OcclusionFigures& o) {
    jointFrames += o.jointFrames;
    calculatedPlain += o.calculatedPlain;
    calculated += o.calculated;
    predicted += o.predicted;
    predictedPastLimit += o.predictedPastLimit;
    limitedJointFrames += o.limitedJointFrames;
    predictedMm.add(o.predictedMm);
    for (std::size_t b = 0; b < 3; ++b) predictedMmBySecond[b].add(o.predictedMmBySecond[b]);
    predictedMmFirstTenth.add(o.predictedMmFirstTenth);
    measuredMm.add(o.measuredMm);
    limbFrames += o.limbFrames;
    limbsPredicted += o.limbsPredicted;
    limbDeg.add(o.limbDeg);
  }
};

struct OcclusionRun {
  std::string failure;  ///< empty when it ran
  std::vector<OcclusionFigures> occlusions;
  /// Every joint-frame Calculated without prediction is Calculated with it, at the same
  /// position bit for bit, and nothing else is Calculated.
  bool measuredUnchanged = true;
  /// A Predicted joint's limbs: at least one of them Predicted.
  bool predictedFromPredictedLimb = true;
  long long allocations = 0;  ///< in the predicting solve calls
  long jointFrames = 0, calculated = 0, predicted = 0;  ///< the whole performance
  Tally calculatedMm;       ///< every Calculated joint-frame of the performance
  Tally calculatedLimbDeg;  ///< every Calculated limb-frame's rotation error, degrees
};

inline double angleDeg(const Mat3<double>& a, const Mat3<double>& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) * 0.5, -1.0, 1.0);
  return std::acos(c) * 180.0 / 3.14159265358979323846;
}

/// Calibrates on the actor's own (noisy) base pose and gym, on the markers it shows, then
/// solves its performance with `occlusions` applied, plainly and with `options` through an
/// OcclusionHistory.
template <class Rotation>
OcclusionRun runOcclusions(const synth::ActorOptions& actor_options,
                           const std::vector<Occlusion>& occlusions, const SolveOptions& options) {
  using Frame = MarkerFrame<double, Shown::markerCapacity>;
  OcclusionRun run;
  const synth::Actor actor(actor_options);
  const Shown topology = synth::shownTopology(actor);
  MarkerFrame<double, 62> full;
  std::vector<Frame> gym(actor.gymEnd() - actor.gymBegin());
  for (std::size_t k = 0; k < gym.size(); ++k) {
    actor.frame(actor.gymBegin() + k, full);
    synth::shownFrame(actor, full, gym[k]);
  }
  Frame base;
  actor.frame(actor.basePoseFrame(), full);
  synth::shownFrame(actor, full, base);
  Calibration<double, Shown> calibration(topology);
  CalibrationReport<Shown> report;
  if (const Status s = calibrate<Rotation>(base, std::span<const Frame>(gym), calibration, report); !s) {
    run.failure = std::string(s.reason());
    return run;
  }
  SolveOptions plain_options = options;
  plain_options.predictOccludedSeconds = 0.0;
  const ActorSolver<double, Shown, Rotation> plain(calibration, plain_options);
  const ActorSolver<double, Shown, Rotation> solver(calibration, options);
  OcclusionHistory<double, Shown> history;
  ActorPose<double, Shown> plain_pose, pose;
  Frame frame;
  struct Window {
    std::size_t begin = 0, end = 0;
    std::array<bool, 17> hidden{};
    std::array<bool, 16> touched{};
  };
  std::vector<Window> windows;
  const double rate = actor_options.rate;
  for (const Occlusion& o : occlusions) {
    Window w;
    w.begin = actor.performanceBegin() + static_cast<std::size_t>(std::lround(o.begin * rate));
    w.end = std::min(actor.frameCount(),
                     w.begin + static_cast<std::size_t>(std::lround(o.seconds * rate)));
    for (const std::string& name : o.limbs) w.hidden[static_cast<std::size_t>(topology.limbIndex(name))] = true;
    for (std::size_t j = 0; j < topology.jointCount; ++j)
      w.touched[j] = w.hidden[static_cast<std::size_t>(topology.jointParent[j])] ||
                     w.hidden[static_cast<std::size_t>(topology.jointChild[j])];
    windows.push_back(w);
  }
  run.occlusions.resize(windows.size());
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, full);
    synth::shownFrame(actor, full, frame);
    int in = -1;
    for (std::size_t i = 0; i < windows.size(); ++i)
      if (k >= windows[i].begin && k < windows[i].end) in = static_cast<int>(i);
    if (in >= 0) {
      for (std::size_t l = 0; l < topology.limbCount; ++l) {
        if (!windows[static_cast<std::size_t>(in)].hidden[l]) continue;
        for (int i = 0; i < topology.limbMarkers[l]; ++i) {
          Marker<double>& m = frame.markers[static_cast<std::size_t>(topology.markerOffset[l] + i)];
          m.quality = MarkerQuality::Unknown;
          m.position.setConstant(std::nan(""));
        }
      }
    }
    (void)plain.solve(frame, plain_pose);
    {
      const AllocationCounter counter;
      (void)solver.solve(frame, pose, history);
      run.allocations += counter.count();
    }
    const auto truth = actor.truth<double>(k);
    for (std::size_t j = 0; j < topology.jointCount; ++j) {
      const JointState<double>& a = plain_pose.joints[j];
      const JointState<double>& b = pose.joints[j];
      ++run.jointFrames;
      run.calculated += b.quality == Quality::Calculated ? 1 : 0;
      run.predicted += b.quality == Quality::Predicted ? 1 : 0;
      if (b.quality == Quality::Calculated) run.calculatedMm.add((b.position - truth.joints[j]).norm() * 1e3);
      if ((a.quality == Quality::Calculated) != (b.quality == Quality::Calculated) ||
          (a.quality == Quality::Calculated && a.position != b.position))
        run.measuredUnchanged = false;
      if (b.quality == Quality::Predicted &&
          pose.limbs[static_cast<std::size_t>(topology.jointParent[j])].quality != Quality::Predicted &&
          pose.limbs[static_cast<std::size_t>(topology.jointChild[j])].quality != Quality::Predicted)
        run.predictedFromPredictedLimb = false;
    }
    for (std::size_t l = 0; l < topology.limbCount; ++l)
      if (pose.limbs[l].quality == Quality::Calculated)
        run.calculatedLimbDeg.add(angleDeg(pose.limbs[l].deltaRotation, truth.limbRotation[l]));
    if (in < 0) continue;
    const Window& w = windows[static_cast<std::size_t>(in)];
    OcclusionFigures& f = run.occlusions[static_cast<std::size_t>(in)];
    // The last good frame is the one before the occlusion.
    const double elapsed = static_cast<double>(k + 1 - w.begin) / rate;
    const bool past_limit = elapsed > options.predictOccludedSeconds + 1e-9;
    const std::size_t bin = elapsed <= 0.5 + 1e-9 ? 0 : elapsed <= 1.0 + 1e-9 ? 1 : 2;
    for (std::size_t j = 0; j < topology.jointCount; ++j) {
      if (!w.touched[j]) continue;
      const JointState<double>& b = pose.joints[j];
      ++f.jointFrames;
      f.calculatedPlain += plain_pose.joints[j].quality == Quality::Calculated ? 1 : 0;
      const double error = (b.position - truth.joints[j]).norm() * 1e3;
      if (b.quality == Quality::Calculated) {
        ++f.calculated;
        f.measuredMm.add(error);
      } else if (b.quality == Quality::Predicted) {
        ++f.predicted;
        f.predictedMm.add(error);
        f.predictedMmBySecond[bin].add(error);
        if (elapsed <= 0.1 + 1e-9) f.predictedMmFirstTenth.add(error);
        f.predictedPastLimit += past_limit ? 1 : 0;
      }
      if (past_limit && plain_pose.joints[j].quality != Quality::Calculated) ++f.limitedJointFrames;
    }
    for (std::size_t l = 0; l < topology.limbCount; ++l) {
      if (!w.hidden[l]) continue;
      ++f.limbFrames;
      if (pose.limbs[l].quality != Quality::Predicted) continue;
      ++f.limbsPredicted;
      f.limbDeg.add(angleDeg(pose.limbs[l].deltaRotation, truth.limbRotation[l]));
    }
  }
  return run;
}

}  // namespace kiip::test
