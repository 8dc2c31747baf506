// SPDX-License-Identifier: MIT
// Calibration from a base pose and the gym motion: outlier thresholds, generalised
// Procrustes templates, functional joint centres, anatomy (docs/mathematics.md, "Calibration").
// O(frames) time, constant extra memory, no allocation: it can run into pre-sized embedded storage.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>

#include "kiip/calibration/anatomy.hpp"
#include "kiip/calibration/base_pose.hpp"
#include "kiip/calibration/calibration.hpp"
#include "kiip/calibration/detail/residual_histogram.hpp"
#include "kiip/calibration/detail/rotation_noise.hpp"
#include "kiip/calibration/joint_centres.hpp"
#include "kiip/calibration/report.hpp"
#include "kiip/core/status.hpp"
#include "kiip/fit/detail/all_limb_fits.hpp"
#include "kiip/fit/limb_points.hpp"

namespace kiip {

struct CalibrationOptions {
  /// Eigen-directions of a joint's system with less relative motion than this (RMS) are
  /// cut: the centre stays at the prior along them instead of following noise.
  double minAxisMotionDeg = 2.0;
  /// Below this the joint is reported as weakly determined.
  double weakAxisMotionDeg = 5.0;
  /// A joint whose limbs never rotated further apart than this is reported as unmoved.
  double unmovedDeg = 5.0;
  /// A gym frame's limb fit is an outlier (flip, jumped marker) when its RMS residual is
  /// above outlierFactor × the limb's median and above outlierFloorMm.
  double outlierFactor = 6.0;
  double outlierFloorMm = 1.0;
  /// Generalised Procrustes passes over the gym motion (docs/mathematics.md, "Templates"). More
  /// passes barely change the solve (measured: 1 mm noise, mean error equal to 1e-4 mm with 0 to
  /// 3), since the joint centres are fitted to whatever templates are used; one keeps calibration
  /// fast.
  int templatePasses = 1;
  /// Fewer usable frames than this and a joint is reported as under-sampled.
  int minFrames = 30;
  /// Frames sampled (evenly) to estimate the median residuals before the passes.
  std::size_t medianSamples = 500;
  /// Gym frames (evenly spaced) whose marker positions are averaged into the templates; 0:
  /// all. A template is a mean, so its noise falls as 1 / sqrt(frames): 2,000 frames leave
  /// 2 % of the marker noise. The joint systems always use every gym frame.
  std::size_t templateSamples = 2000;
  /// Correct each joint's system for the noise of its limbs' fitted rotations, measured from
  /// their fit residuals (docs/mathematics.md, "Rotation noise"). Off, a joint that moved little
  /// seen through a small cluster is pulled towards the clusters by many millimetres.
  bool correctRotationNoise = true;

  /// InvalidInput naming the first option out of range (angles, floors and counts not
  /// negative, outlierFactor and medianSamples positive, none NaN or infinite), or Ok.
  /// calibrate() checks it first.
  [[nodiscard]] Status check() const noexcept {
    auto angle = [](double v) { return v >= 0.0 && std::isfinite(v); };
    if (!angle(minAxisMotionDeg) || !angle(weakAxisMotionDeg) || !angle(unmovedDeg))
      return {StatusCode::InvalidInput,
              "CalibrationOptions: minAxisMotionDeg, weakAxisMotionDeg and unmovedDeg must be "
              ">= 0 and finite"};
    if (!(outlierFactor > 0.0) || !std::isfinite(outlierFactor))
      return {StatusCode::InvalidInput,
              "CalibrationOptions: outlierFactor must be positive and finite"};
    if (!angle(outlierFloorMm))
      return {StatusCode::InvalidInput, "CalibrationOptions: outlierFloorMm must be >= 0 and finite"};
    if (templatePasses < 0 || minFrames < 0)
      return {StatusCode::InvalidInput, "CalibrationOptions: templatePasses and minFrames must be >= 0"};
    if (medianSamples == 0)
      return {StatusCode::InvalidInput, "CalibrationOptions: medianSamples must be positive"};
    return Status::ok();
  }
};

/// Calibrates `out` from `base_pose` and the gym frames, filling `report`.
/// \tparam Rotation the rotation method used for the rigid fits (SvdRotation recommended:
///   calibration wants the least-squares optimum).
/// \param base_pose every marker visible (isBasePose); its positions become the first
///   templates and define the zero of every limb rotation.
/// \param gym frames of the gym motion, in any order; occluded markers are fine.
/// \param out its topology (a RuntimeTopology's; see Calibration(topology)) is the one
///   calibrated; frames must carry that topology's marker count.
/// \return Ok, or InvalidInput / CalibrationFailed with a reason naming the limb or marker.
///   On failure `out` is left unchanged. noexcept, no allocation; computed in double
///   whatever S is.
template <class Rotation, class Topology, class S, std::size_t M>
Status calibrate(const MarkerFrame<S, M>& base_pose, std::span<const MarkerFrame<S, M>> gym,
                 Calibration<S, Topology>& out, CalibrationReport<Topology>& report,
                 const CalibrationOptions& options = {}) noexcept {
  using Traits = TopologyTraitsOf<Topology>;
  static_assert(M == Traits::markerCapacity,
                "kiip: the marker frames' capacity must equal the topology's marker count "
                "(a RuntimeTopology's marker capacity)");
  detail::checkRotationMethod<Rotation, double, limbPointCapacity<Topology>>();
  // Array sizes are capacities; loops run to the topology's counts (the same for a
  // compile-time topology).
  constexpr std::size_t LC = Traits::limbCapacity;
  constexpr std::size_t JC = Traits::jointCapacity;
  const Traits& T = out.topology;
  const std::size_t L = T.limbCount;
  const std::size_t J = T.jointCount;
  const std::size_t markers = T.markerCount;
  char reason[Status::kCapacity];
  if (const Status bad = options.check(); !bad) return bad;

  if (L == 0) return {StatusCode::InvalidInput, "calibrate: the calibration has no topology"};
  if (base_pose.count != markers) {
    std::snprintf(reason, sizeof reason,
                  "base pose: %zu markers, but the topology has %zu", base_pose.count, markers);
    return {StatusCode::InvalidInput, reason};
  }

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
  if (gym.empty()) return {StatusCode::CalibrationFailed, "no gym frames"};

  // Outlier thresholds from a sample of frames, fitted with the base-pose templates.
  std::array<detail::ResidualHistogram, LC> first_residuals{};
  const std::size_t stride =
      gym.size() > options.medianSamples ? gym.size() / options.medianSamples : 1;
  for (std::size_t k = 0; k < gym.size(); k += stride) {
    fitter.fit(gym[k], work.markerTemplate, fits);
    for (std::size_t l = 0; l < L; ++l)
      if (fits[l].ok()) first_residuals[l].add(fits[l].rms);
  }
  std::array<double, LC> threshold{};
  for (std::size_t l = 0; l < L; ++l)
    threshold[l] = std::max(options.outlierFactor * first_residuals[l].median(),
                            options.outlierFloorMm * 1e-3);

  // Generalised Procrustes: a marker's template is its mean position in the limb's frame.
  for (int pass = 0; pass < options.templatePasses; ++pass) {
    std::array<Vec3d, M> sum;  // M: the marker capacity
    std::array<int, M> seen{};
    for (auto& s : sum) s.setZero();
    const std::size_t template_stride =
        options.templateSamples > 0 && gym.size() > options.templateSamples
            ? gym.size() / options.templateSamples
            : 1;
    for (std::size_t k = 0; k < gym.size(); k += template_stride) {
      const auto& frame = gym[k];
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
    }
    std::array<Vec3d, M> refined = work.markerTemplate;
    for (std::size_t m = 0; m < markers; ++m)
      if (seen[m] > 0) refined[m] = sum[m] / seen[m];
    // Keep the gauge: the refined templates are placed where they best fit the base pose,
    // so that every limb's rotation is still measured from the base pose.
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

  // Joint systems over the gym motion, with the refined templates, each solved relative to
  // its prior: the midpoint of the two limbs' template centroids.
  std::array<Vec3d, LC> centroid;
  for (std::size_t l = 0; l < L; ++l) {
    centroid[l].setZero();
    for (int i = 0; i < T.limbMarkers[l]; ++i)
      centroid[l] += work.markerTemplate[static_cast<std::size_t>(T.markerOffset[l] + i)];
    centroid[l] /= T.limbMarkers[l];
  }
  std::array<JointSystem, JC> systems{};
  std::array<Vec3d, JC> prior;
  for (std::size_t j = 0; j < J; ++j) {
    prior[j] = 0.5 * (centroid[static_cast<std::size_t>(T.jointParent[j])] +
                      centroid[static_cast<std::size_t>(T.jointChild[j])]);
    systems[j].origin = prior[j];
  }
  std::array<detail::ResidualHistogram, LC> residuals{};
  detail::LimbRotationNoise<Rotation, Topology> rotation_noise(T);
  rotation_noise.setTemplates(work.markerTemplate);
  report = CalibrationReport<Topology>{};
  report.topology = T;
  report.gymFrames = static_cast<int>(gym.size());
  std::array<bool, LC> usable{};
  for (const auto& frame : gym) {
    fitter.fit(frame, work.markerTemplate, fits);
    for (std::size_t l = 0; l < L; ++l) {
      usable[l] = fits[l].ok() && fits[l].rms <= threshold[l];
      if (!fits[l].ok()) continue;
      residuals[l].add(fits[l].rms);
      ++(usable[l] ? report.limbs[l].framesFitted : report.limbs[l].framesRejected);
    }
    if (options.correctRotationNoise) rotation_noise.add(frame, work.markerTemplate, fits, usable);
    for (std::size_t j = 0; j < J; ++j) {
      const auto a = static_cast<std::size_t>(T.jointParent[j]);
      const auto b = static_cast<std::size_t>(T.jointChild[j]);
      if (!fits[a].ok() || !fits[b].ok()) continue;
      if (!usable[a] || !usable[b]) {
        ++report.joints[j].framesRejected;
        continue;
      }
      systems[j].add(fits[a].rotation, fits[a].translation, fits[b].rotation,
                     fits[b].translation);
    }
  }

  constexpr double degree = std::numbers::pi / 180.0;
  for (std::size_t l = 0; l < L; ++l) {
    work.typicalResidual[l] = residuals[l].median();
    report.limbs[l].typicalResidualMm = residuals[l].median() * 1e3;
  }
  if (options.correctRotationNoise) {
    for (std::size_t j = 0; j < J; ++j) {
      const auto a = static_cast<std::size_t>(T.jointParent[j]);
      const auto b = static_cast<std::size_t>(T.jointChild[j]);
      systems[j].setRotationNoise(rotation_noise.shrink(a), centroid[a], rotation_noise.shrink(b),
                                  centroid[b]);
    }
  }
  for (std::size_t j = 0; j < J; ++j) {
    const JointSolution solution =
        solveJointSystem(systems[j], prior[j], options.minAxisMotionDeg * degree,
                         T.jointHinge[j]);
    work.jointInParent[j] = solution.inParent;
    work.jointInChild[j] = solution.inChild;
    JointReport& r = report.joints[j];
    r.framesUsed = systems[j].frames;
    r.rank = solution.rank;
    r.condition = solution.condition;
    r.rmsResidualMm = solution.rmsResidual * 1e3;
    r.rangeOfMotionDeg = systems[j].maxRelativeAngle() / degree;
    r.leastAxisMotionDeg = solution.leastAxisMotion / degree;
    if (r.framesUsed < options.minFrames)
      r.warning = JointWarning::TooFewFrames;
    else if (r.rank <= 4 || r.rangeOfMotionDeg < options.unmovedDeg)
      r.warning = JointWarning::Unmoved;
    else if (r.rank == 5)
      r.warning = JointWarning::OneAxis;
    else if (r.leastAxisMotionDeg < options.weakAxisMotionDeg)
      r.warning = JointWarning::Weak;
  }
  detail::computeAnatomy(work);
  out = work.template cast<S>();
  return Status::ok();
}

}  // namespace kiip
