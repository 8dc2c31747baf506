// SPDX-License-Identifier: MIT
// Calibration from several trials (a static pose, a hip trial, a knee trial, ...): templates
// over every trial, each joint's centre from the trials in which it moves, with a measured
// uncertainty, the hinge case decided from it, and joints no trial moves left uncalibrated.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/calibration/anatomy.hpp"
#include "kiip/calibration/base_pose.hpp"
#include "kiip/calibration/calibrate.hpp"
#include "kiip/calibration/calibration.hpp"
#include "kiip/calibration/detail/residual_histogram.hpp"
#include "kiip/calibration/detail/rotation_noise.hpp"
#include "kiip/calibration/joint_uncertainty.hpp"
#include "kiip/calibration/report.hpp"
#include "kiip/core/status.hpp"
#include "kiip/fit/detail/all_limb_fits.hpp"
#include "kiip/fit/limb_points.hpp"

namespace kiip {

/// One calibration trial: consecutive frames of one recording (or a range of it).
template <class S, std::size_t M>
struct CalibrationTrial {
  std::span<const MarkerFrame<S, M>> frames;
  std::string_view name;  ///< for the report ("Test_func_lknee.c3d")
};

/// How a hinge centre is placed along its axis (see detail::hingeTarget).
/// ProximalJoint: the foot of the parent limb's proximal joint centre on the axis (the
/// femur's mechanical axis, hip centre to knee centre, is about perpendicular to the knee's
/// flexion axis); NeighbourJoints: the point of the axis nearest the line through the
/// proximal and the distal joint centres (the limb's mechanical axis); ClusterExtents: the
/// middle of both limbs' markers projected on the axis. Measured on the three real knees of
/// docs/accuracy.md (biobuddy left, right; Qualisys right), mean distance from the epicondyle
/// midpoints, the centre at the placement alone: ProximalJoint 20.7, 10.5, 28.1 mm;
/// NeighbourJoints 22.8, 24.3, 28.1 mm; ClusterExtents 59.8, 64.8, 73.6 mm (lateral clusters
/// sit lateral of the knee). The centre then combines the placement with the data along the
/// axis (QualityOptions::hingePlacementMm): 14.5, 10.5, 28.5 mm with ProximalJoint.
enum class HingePlacement : std::uint8_t { ProximalJoint, NeighbourJoints, ClusterExtents };

/// What calibrateTrials adds to CalibrationOptions (docs/pipeline.md, "Calibration quality").
struct QualityOptions {
  /// A trial moves a joint, and takes part in its centre, when the joint's RMS rotation about
  /// its most-moved axis within that trial is at least this. Above a static trial's jitter
  /// (well under 1 deg); a barely moved joint still gets a centre, with its uncertainty.
  double trialMotionDeg = 2.0;
  /// ... and at least this fraction of the joint's motion in the trial that moves it most, so
  /// that a hip is calibrated from the hip trial, not also from the sway of the ankle trial
  /// (whose different soft-tissue motion only adds residual).
  double trialMotionFraction = 0.5;
  /// A joint whose centre is less certain than this (one sigma) is warned about.
  double uncertaintyWarnMm = 5.0;
  /// The hinge case: the unconstrained centre's uncertainty along the least-moved axis is
  /// above this and above hingeAnisotropy × its uncertainty across the axis. Then the data do
  /// not fix the centre along the axis, and it is placed there from the anatomy.
  double hingeAxisUncertaintyMm = 10.0;
  double hingeAnisotropy = 3.0;
  /// How far (one sigma) an anatomically placed hinge centre is from the true one along its
  /// axis. Measured 20, 5 and 28 mm (RMS 20) along the axis from the epicondyle midpoints on
  /// three real knees with ProximalJoint (docs/accuracy.md); a 3 deg misalignment of a 400 mm
  /// femur alone is 21 mm: so 20. Along the axis a hinge centre is the placement and the
  /// data's unconstrained estimate (axisUncertaintyMm = sd) weighted by their variances, the
  /// data's weight sp² / (sp² + sd²), sp this or the distance between the two neighbouring
  /// joints' feet on the axis when larger (JointReport::placementUncertaintyMm).
  double hingePlacementMm = 20.0;
  HingePlacement hingePlacement = HingePlacement::ProximalJoint;
  /// Independent samples of the fit residual per trial (see centreSpread): a soft-tissue
  /// artefact repeats with the pose, so a trial's thousand frames do not average it out.
  double independentSamplesPerTrial = 4.0;
};

namespace detail {

/// The joints a hinge is placed from: the parent limb's proximal joint (`from`, in that limb's
/// template coordinates) and the child limb's one distal joint (`to`), each when its centre is
/// known without a hinge placement.
struct HingeNeighbours {
  bool hasFrom = false, hasTo = false;
  Vec3d from = Vec3d::Zero(), to = Vec3d::Zero();

  /// How far apart along `axis` the two neighbours' feet are (0 unless both are known): both
  /// bones are perpendicular to a flexion axis, so a large distance says the axis is no
  /// flexion axis and a placement from them is not to be trusted.
  [[nodiscard]] double feetApart(const Vec3d& axis) const noexcept {
    return hasFrom && hasTo ? std::abs(axis.dot(from - to)) : 0.0;
  }
};

template <class Topology>
HingeNeighbours hingeNeighbours(std::size_t j, const Calibration<double, Topology>& c,
                                const std::array<bool, TopologyTraitsOf<Topology>::jointCapacity>& placed) noexcept {
  const auto& T = c.topology;
  const int proximal = T.proximalJoint[static_cast<std::size_t>(T.jointParent[j])];
  const auto child = static_cast<std::size_t>(T.jointChild[j]);
  const int distal = T.distalJointCount[child] == 1 ? T.firstDistalJoint[child] : -1;
  HingeNeighbours n;
  n.hasFrom = proximal >= 0 && placed[static_cast<std::size_t>(proximal)];
  n.hasTo = distal >= 0 && placed[static_cast<std::size_t>(distal)];
  if (n.hasFrom) n.from = c.jointInChild[static_cast<std::size_t>(proximal)];
  if (n.hasTo) n.to = c.jointInParent[static_cast<std::size_t>(distal)];
  return n;
}

/// Where a hinge centre goes along its axis (origin-relative). ProximalJoint: the foot of the
/// parent limb's proximal joint centre on the axis (a bone's long axis is about
/// perpendicular to its hinge: the femur's to the knee's flexion axis), of the child limb's
/// distal joint when the proximal one is not known; NeighbourJoints: the point of the axis
/// nearest the line through both when both are known, else as ProximalJoint;
/// ClusterExtents, or no neighbour known: the middle of both limbs' markers projected on the
/// axis.
template <class Topology>
Vec3d hingeTarget(std::size_t j, const CentreEstimate& e, const Vec3d& origin,
                  const Calibration<double, Topology>& c, const HingeNeighbours& n,
                  HingePlacement rule) noexcept {
  const auto& T = c.topology;
  const Vec3d centre = e.centre() + origin;
  const Vec3d axis = e.axis();
  if (rule == HingePlacement::ClusterExtents || !(n.hasFrom || n.hasTo)) {
    double low = 1e300, high = -1e300;
    for (const int limb : {T.jointParent[j], T.jointChild[j]}) {
      const auto l = static_cast<std::size_t>(limb);
      for (int i = 0; i < T.limbMarkers[l]; ++i) {
        const double t =
            axis.dot(c.markerTemplate[static_cast<std::size_t>(T.markerOffset[l] + i)] - centre);
        low = std::min(low, t);
        high = std::max(high, t);
      }
    }
    return centre + 0.5 * (low + high) * axis - origin;
  }
  if (n.hasFrom && n.hasTo && rule == HingePlacement::NeighbourJoints)
    return nearestOnAxis(centre, axis, n.from, n.to) - origin;
  return centre + axis * axis.dot((n.hasFrom ? n.from : n.to) - centre) - origin;
}

}  // namespace detail

/// Calibrates `out` from `base_pose` and several trials, filling `report` (its joints'
/// uncertaintyMm, axisUncertaintyMm, hinge, calibrated and trials fields too).
///
/// - Templates: the base pose, refined (generalised Procrustes) over the frames of every
///   trial; pass the static trial as one of them to have it count.
/// - Each joint: the normal equations of every trial in which it moves
///   (QualityOptions::trialMotionDeg) are added; a joint no trial moves keeps its prior, is
///   marked `jointCalibrated = false` (the solver never reports it) and warned NotCalibrated.
/// - Uncertainty: a delete-one-block jackknife (each trial cut in kUncertaintyBlocks blocks of
///   consecutive frames) plus the normal equations' covariance.
/// - Hinge: when the unconstrained centre's uncertainty along the least-moved axis is large
///   (QualityOptions), the centre is solved on the axis and placed along it from the anatomy
///   (HingePlacement), combined with the unconstrained estimate there by their variances.
/// - Frames in which a limb's fit is far above its typical residual (a swapped, jumped or
///   ghost marker) are left out; JointReport/LimbReport::framesRejected count them.
/// \return Ok, or InvalidInput / CalibrationFailed naming the limb or marker (then `out`
///   is unchanged). Set-up code: allocates (trials × joints × blocks systems).
template <class Rotation, class Topology, class S, std::size_t M>
Status calibrateTrials(const MarkerFrame<S, M>& base_pose,
                       std::span<const CalibrationTrial<S, M>> trials,
                       Calibration<S, Topology>& out, CalibrationReport<Topology>& report,
                       const CalibrationOptions& options = {},
                       const QualityOptions& quality = {}) {
  using Traits = TopologyTraitsOf<Topology>;
  static_assert(M == Traits::markerCapacity,
                "kiip: the marker frames' capacity must equal the topology's marker count "
                "(a RuntimeTopology's marker capacity)");
  // Array sizes are capacities; loops run to the topology's counts (the same for a
  // compile-time topology), as in calibrate().
  constexpr std::size_t LC = Traits::limbCapacity;
  constexpr std::size_t JC = Traits::jointCapacity;
  const Traits& T = out.topology;
  const std::size_t L = T.limbCount;
  const std::size_t J = T.jointCount;
  const std::size_t markers = T.markerCount;
  constexpr double degree = std::numbers::pi / 180.0;
  char reason[Status::kCapacity];

  if (trials.empty()) return {StatusCode::CalibrationFailed, "no calibration trials"};
  if (trials.size() > 64) return {StatusCode::InvalidInput, "more than 64 calibration trials"};
  std::size_t total_frames = 0;
  for (const auto& trial : trials) total_frames += trial.frames.size();
  if (total_frames == 0) return {StatusCode::CalibrationFailed, "the calibration trials have no frames"};

  // Base pose, templates and outlier thresholds: calibrate() over every frame does exactly
  // that (its joint centres are replaced below). One contiguous copy would double the
  // memory; instead run it on the longest trial for the checks and refine over all here.
  if (!isBasePose(base_pose, markers)) {
    std::size_t missing = 0;
    while (missing < markers && base_pose.markers[missing].visible()) ++missing;
    const auto limb = static_cast<std::size_t>(T.markerLimb[missing < markers ? missing : 0]);
    const std::string_view name = T.limbName(limb);
    std::snprintf(reason, sizeof reason,
                  "base pose: marker %zu (limb %.*s, #%d) is not visible; every marker must be",
                  missing, static_cast<int>(name.size()), name.data(),
                  static_cast<int>(missing) - T.markerOffset[limb] + 1);
    return {StatusCode::InvalidInput, reason};
  }
  Calibration<double, Topology> work(T);
  for (std::size_t m = 0; m < markers; ++m)
    work.markerTemplate[m] = base_pose.markers[m].position.template cast<double>();
  std::array<RigidFit<double>, LC> fits;
  LimbPointsOf<double, Topology> points;
  detail::AllLimbFits<Rotation, double, Topology> fitter(T);
  fitter.setTemplates(work.markerTemplate);
  fitter.fit(base_pose, work.markerTemplate, fits);
  for (std::size_t l = 0; l < L; ++l) {
    if (fits[l].ok()) continue;
    const std::string_view name = T.limbName(l);
    std::snprintf(reason, sizeof reason,
                  "base pose: the markers of limb %.*s are collinear or coincident",
                  static_cast<int>(name.size()), name.data());
    return {StatusCode::InvalidInput, reason};
  }

  // Every frame of every trial, in order, with its trial index.
  // Every stride-th frame of each trial, counted from the trial's first frame: the frames
  // sampled (for the outlier thresholds and the templates) do not depend on the order in
  // which the trials are given.
  auto each_frame = [&](std::size_t stride, auto&& f) {
    for (std::size_t t = 0; t < trials.size(); ++t)
      for (std::size_t i = 0; i < trials[t].frames.size(); i += stride) f(t, i, trials[t].frames[i]);
  };

  std::array<detail::ResidualHistogram, LC> first_residuals{};
  each_frame(std::max<std::size_t>(1, total_frames / std::max<std::size_t>(1, options.medianSamples)),
             [&](std::size_t, std::size_t, const MarkerFrame<S, M>& frame) {
               fitter.fit(frame, work.markerTemplate, fits);
               for (std::size_t l = 0; l < L; ++l)
                 if (fits[l].ok()) first_residuals[l].add(fits[l].rms);
             });
  std::array<double, LC> threshold{};
  for (std::size_t l = 0; l < L; ++l)
    threshold[l] = std::max(options.outlierFactor * first_residuals[l].median(),
                            options.outlierFloorMm * 1e-3);

  for (int pass = 0; pass < options.templatePasses; ++pass) {
    std::array<Vec3d, M> sum;
    std::array<int, M> seen{};
    for (auto& s : sum) s.setZero();
    const std::size_t stride = options.templateSamples > 0 && total_frames > options.templateSamples
                                   ? total_frames / options.templateSamples
                                   : 1;
    each_frame(stride, [&](std::size_t, std::size_t, const MarkerFrame<S, M>& frame) {
      fitter.fit(frame, work.markerTemplate, fits);
      for (std::size_t l = 0; l < L; ++l) {
        if (!fits[l].ok() || fits[l].rms > threshold[l]) continue;
        for (int i = 0; i < T.limbMarkers[l]; ++i) {
          const auto m = static_cast<std::size_t>(T.markerOffset[l] + i);
          if (!frame.markers[m].visible()) continue;
          sum[m] += fits[l].rotation.transpose() *
                    (frame.markers[m].position.template cast<double>() - fits[l].translation);
          ++seen[m];
        }
      }
    });
    std::array<Vec3d, M> refined = work.markerTemplate;
    for (std::size_t m = 0; m < markers; ++m)
      if (seen[m] > 0) refined[m] = sum[m] / seen[m];
    for (std::size_t l = 0; l < L; ++l) {
      gatherLimbPoints<Topology, double>(T, l, base_pose, refined, points);
      RigidFit<double> to_base;
      if (!Rotation::fit(points, to_base)) continue;
      for (int i = 0; i < T.limbMarkers[l]; ++i) {
        const auto m = static_cast<std::size_t>(T.markerOffset[l] + i);
        work.markerTemplate[m] = to_base.rotation * refined[m] + to_base.translation;
      }
    }
    fitter.setTemplates(work.markerTemplate);
  }

  // Joint systems per trial and block, relative to each joint's prior.
  std::array<Vec3d, LC> centroid;
  for (std::size_t l = 0; l < L; ++l) {
    centroid[l].setZero();
    for (int i = 0; i < T.limbMarkers[l]; ++i)
      centroid[l] += work.markerTemplate[static_cast<std::size_t>(T.markerOffset[l] + i)];
    centroid[l] /= T.limbMarkers[l];
  }
  std::array<Vec3d, JC> prior;
  std::vector<BlockedJointSystem> systems(trials.size() * J);
  for (std::size_t j = 0; j < J; ++j) {
    prior[j] = 0.5 * (centroid[static_cast<std::size_t>(T.jointParent[j])] +
                      centroid[static_cast<std::size_t>(T.jointChild[j])]);
    for (std::size_t t = 0; t < trials.size(); ++t) systems[t * J + j].setOrigin(prior[j]);
  }
  std::array<detail::ResidualHistogram, LC> residuals{};
  report = CalibrationReport<Topology>{};
  report.topology = T;
  report.gymFrames = static_cast<int>(total_frames);
  std::vector<std::array<int, JC>> rejected(trials.size());
  for (auto& r : rejected) r.fill(0);
  std::array<bool, LC> usable{};
  detail::LimbRotationNoise<Rotation, Topology> rotation_noise(T);
  rotation_noise.setTemplates(work.markerTemplate);
  each_frame(1, [&](std::size_t t, std::size_t i, const MarkerFrame<S, M>& frame) {
    fitter.fit(frame, work.markerTemplate, fits);
    for (std::size_t l = 0; l < L; ++l) {
      usable[l] = fits[l].ok() && fits[l].rms <= threshold[l];
      if (!fits[l].ok()) continue;
      residuals[l].add(fits[l].rms);
      ++(usable[l] ? report.limbs[l].framesFitted : report.limbs[l].framesRejected);
    }
    if (options.correctRotationNoise) rotation_noise.add(frame, work.markerTemplate, fits, usable);
    const std::size_t block = uncertaintyBlockOf(i, trials[t].frames.size());
    for (std::size_t j = 0; j < J; ++j) {
      const auto a = static_cast<std::size_t>(T.jointParent[j]);
      const auto b = static_cast<std::size_t>(T.jointChild[j]);
      if (!fits[a].ok() || !fits[b].ok()) continue;
      if (!usable[a] || !usable[b]) {
        ++rejected[t][j];
        continue;
      }
      systems[t * J + j].blocks[block].add(fits[a].rotation, fits[a].translation,
                                           fits[b].rotation, fits[b].translation);
    }
  });
  for (std::size_t l = 0; l < L; ++l) {
    work.typicalResidual[l] = residuals[l].median();
    report.limbs[l].typicalResidualMm = residuals[l].median() * 1e3;
  }

  // Each joint from the trials that move it, corrected for its limbs' rotation noise.
  std::array<BlockedJointSystem, JC> combined;
  for (std::size_t j = 0; j < J; ++j) {
    const auto a = static_cast<std::size_t>(T.jointParent[j]);
    const auto b = static_cast<std::size_t>(T.jointChild[j]);
    auto correct = [&](BlockedJointSystem& s) {
      if (options.correctRotationNoise)
        s.setRotationNoise(rotation_noise.shrink(a), centroid[a], rotation_noise.shrink(b),
                           centroid[b]);
    };
    for (std::size_t t = 0; t < trials.size(); ++t) correct(systems[t * J + j]);
    combined[j].setOrigin(prior[j]);
    correct(combined[j]);
    JointReport& r = report.joints[j];
    double best_rom = 0.0, best_motion = 0.0;
    std::vector<double> motion(trials.size(), 0.0);
    for (std::size_t t = 0; t < trials.size(); ++t) {
      const JointSystem whole = systems[t * J + j].total();
      if (whole.frames == 0) continue;
      best_rom = std::max(best_rom, whole.maxRelativeAngle() / degree);
      motion[t] = solveCentre(whole, prior[j], false).mostAxisMotion;
      best_motion = std::max(best_motion, motion[t]);
    }
    for (std::size_t t = 0; t < trials.size(); ++t) {
      if (motion[t] < quality.trialMotionDeg * degree ||
          motion[t] < quality.trialMotionFraction * best_motion)
        continue;
      combined[j].add(systems[t * J + j]);
      r.trials |= std::uint64_t{1} << t;
      r.framesRejected += rejected[t][j];
    }
    r.rangeOfMotionDeg = best_rom;
    r.calibrated = r.trials != 0;
  }

  // Unconstrained solve and its spread; the hinge case from the spread along the axis.
  std::array<CentreEstimate, JC> estimate;
  std::array<bool, JC> placed{};  // centre known without a hinge placement
  for (std::size_t j = 0; j < J; ++j) {
    JointReport& r = report.joints[j];
    work.jointCalibrated[j] = r.calibrated;
    if (!r.calibrated) {
      work.jointInParent[j] = prior[j];
      work.jointInChild[j] = prior[j];
      r.warning = JointWarning::NotCalibrated;
      continue;
    }
    const JointSystem whole = combined[j].total();
    estimate[j] = solveCentre(whole, prior[j], false);
    const double independent = quality.independentSamplesPerTrial * std::popcount(r.trials);
    const CentreSpread spread = centreSpread(combined[j], estimate[j], independent, [&](const JointSystem& s) {
      return solveCentre(s, prior[j], false);
    });
    const Vec3d axis = estimate[j].axis();
    const double along = estimate[j].rank < 6 ? 1e9 : spread.alongMm(axis);
    const double across =
        std::sqrt(std::max(spread.radiusMm() * spread.radiusMm() - along * along, 0.0) / 2.0);
    r.axisUncertaintyMm = std::min(along, 1e9);
    r.hinge = along > quality.hingeAxisUncertaintyMm && along > quality.hingeAnisotropy * across;
    r.uncertaintyMm = spread.radiusMm();
    r.framesUsed = whole.frames;
    placed[j] = !r.hinge;
  }
  // Non-hinge centres first, so that the hinges between them can be placed.
  for (std::size_t j = 0; j < J; ++j)
    if (placed[j]) {
      work.jointInParent[j] = estimate[j].x.template head<3>() + prior[j];
      work.jointInChild[j] = estimate[j].x.template tail<3>() + prior[j];
    }
  for (std::size_t j = 0; j < J; ++j) {
    JointReport& r = report.joints[j];
    if (!r.calibrated || !r.hinge) continue;
    const BlockedJointSystem& blocked = combined[j];
    // Along the axis, the data's own (unconstrained) estimate and the anatomical placement
    // are combined by their variances: the data's weight is sp² / (sp² + sd²), sd its
    // uncertainty along the axis, sp the placement's: QualityOptions::hingePlacementMm, or
    // more when the two neighbours' feet on the axis are further apart than that.
    // (estimate[j] is still the unconstrained solve: the same eigen-directions, so the same
    // axis, as the hinge solve of the same system.)
    const detail::HingeNeighbours neighbours = detail::hingeNeighbours(j, work, placed);
    const double sp =
        std::max(quality.hingePlacementMm, neighbours.feetApart(estimate[j].axis()) * 1e3);
    r.placementUncertaintyMm = sp;
    const double sp2 = sp * sp;
    const double data_weight = sp2 / (sp2 + r.axisUncertaintyMm * r.axisUncertaintyMm);
    auto solve_hinge = [&](const JointSystem& s) {
      const Vec3d free_centre = solveCentre(s, prior[j], false).centre();
      CentreEstimate e = solveCentre(s, prior[j], true);
      const Vec3d anatomical =
          detail::hingeTarget(j, e, prior[j], work, neighbours, quality.hingePlacement);
      placeAlongAxis(e, anatomical + data_weight * (free_centre - anatomical));
      return e;
    };
    estimate[j] = solve_hinge(blocked.total());
    const CentreSpread spread = centreSpread(
        blocked, estimate[j], quality.independentSamplesPerTrial * std::popcount(r.trials),
        solve_hinge);
    // Across the axis, the hinge solve's own spread; along it, the combination's variance
    // 1 / (1/sd² + 1/sp²) (sd from the unconstrained spread, which also sees the residual
    // along the axis that the rank-5 solve's spread leaves out).
    const double across = spread.radiusMm() * spread.radiusMm() -
                          std::pow(spread.alongMm(estimate[j].axis()), 2);
    r.uncertaintyMm = std::sqrt(std::max(across, 0.0) + (1.0 - data_weight) * sp2);
    work.jointInParent[j] = estimate[j].x.template head<3>() + prior[j];
    work.jointInChild[j] = estimate[j].x.template tail<3>() + prior[j];
  }
  for (std::size_t j = 0; j < J; ++j) {
    JointReport& r = report.joints[j];
    if (!r.calibrated) continue;
    r.rank = estimate[j].rank;
    r.condition = estimate[j].condition;
    r.rmsResidualMm = estimate[j].rmsResidual * 1e3;
    r.leastAxisMotionDeg = estimate[j].leastAxisMotion / degree;
    r.axis = estimate[j].axis();
    if (r.framesUsed < options.minFrames)
      r.warning = JointWarning::TooFewFrames;
    else if (r.uncertaintyMm > quality.uncertaintyWarnMm)
      r.warning = JointWarning::Uncertain;
  }
  detail::computeAnatomy(work);
  out = work.template cast<S>();
  return Status::ok();
}

/// calibrateTrials' report as text: per joint frames, rejected, rank, hinge, uncertainty,
/// range of motion and the trials used, then a line per warning (set-up code).
template <class Topology, class Trials>
std::string formatTrialsReport(const CalibrationReport<Topology>& report, const Trials& trials) {
  const auto& T = report.topology;
  std::string text;
  char line[512];
  std::snprintf(line, sizeof line, "calibration: %zu trial(s), %d frames\n", trials.size(),
                report.gymFrames);
  text += line;
  std::snprintf(line, sizeof line, "  %-20s %7s %5s %4s %5s %9s %8s %8s  %s\n", "joint", "frames",
                "rej", "rank", "hinge", "unc mm", "rms mm", "rom deg", "trials");
  text += line;
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    const JointReport& r = report.joints[j];
    const std::string_view name = T.jointName(j);
    std::string used;
    for (std::size_t t = 0; t < trials.size(); ++t)
      if (r.trials >> t & 1U) {
        if (!used.empty()) used += ", ";
        used += trials[t].name;
      }
    if (used.empty()) used = "(none)";
    std::snprintf(line, sizeof line, "  %-20.*s %7d %5d %4d %5s %9.1f %8.2f %8.1f  %.200s\n",
                  static_cast<int>(name.size()), name.data(), r.framesUsed, r.framesRejected,
                  r.rank, r.hinge ? "yes" : "no", r.uncertaintyMm, r.rmsResidualMm,
                  r.rangeOfMotionDeg, used.c_str());
    text += line;
  }
  for (std::size_t j = 0; j < T.jointCount; ++j)
    if (describeWarning(report, j, line, sizeof line) > 0) {
      text += "  warning: ";
      text += line;
      text += '\n';
    }
  return text;
}

}  // namespace kiip
