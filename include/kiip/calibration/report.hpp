// SPDX-License-Identifier: MIT
// The calibration report: for every joint, how well the gym motion determined its centre
// (frames, rank, condition, residual, range of motion), with a plain-language warning
// such as "knee_l: moved about one axis only". Fixed-size, so calibration never allocates.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "kiip/core/types.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

enum class JointWarning : std::uint8_t {
  None,
  TooFewFrames,  ///< fewer frames than the system needs to be trusted
  Unmoved,       ///< (almost) no relative motion: the centre is the prior
  OneAxis,       ///< a hinge motion: the centre is fixed along its axis by the prior
  Weak,          ///< determined, but poorly conditioned: the centre may be off by millimetres
  /// calibrateTrials: the centre's measured uncertainty is above the warning level
  /// (QualityOptions::uncertaintyWarnMm); the message gives it in millimetres.
  Uncertain,
  /// calibrateTrials: no trial moved this joint; it is left uncalibrated (NotCalculated in
  /// every solve), never guessed.
  NotCalibrated,
};

struct JointReport {
  int framesUsed = 0;
  int framesRejected = 0;      ///< gym frames left out because a limb flipped or a marker jumped
  int rank = 0;                ///< of the 6x6 normal matrix, after truncation (6 = fully determined)
  double condition = 0.0;      ///< largest / smallest eigenvalue of the normal matrix (kept part)
  double rmsResidualMm = 0.0;  ///< distance between the two limbs' estimates of the centre, RMS
  double rangeOfMotionDeg = 0.0;  ///< largest rotation between the limbs seen, from the base pose
  double leastAxisMotionDeg = 0.0;  ///< RMS motion about the least-moved axis
  JointWarning warning = JointWarning::None;
  // Filled by calibrateTrials (kiip/calibration/trials.hpp); calibrate() leaves them 0.
  /// One-sigma radius of the centre (delete-one-block jackknife plus the normal equations'
  /// own covariance), millimetres; for a hinge it includes the placement along the axis.
  double uncertaintyMm = 0.0;
  /// One sigma along the least-moved axis of the unconstrained (rank-6) solution: what
  /// decides the hinge case.
  double axisUncertaintyMm = 0.0;
  /// A hinge's anatomical placement along its axis, one sigma (QualityOptions::
  /// hingePlacementMm, or the distance between its two neighbours' feet on the axis when
  /// larger); the centre takes the placement and the data by these two uncertainties.
  double placementUncertaintyMm = 0.0;
  bool hinge = false;       ///< solved as a hinge, its centre placed along the axis
  bool calibrated = true;   ///< false: no trial moved it (NotCalibrated)
  std::uint64_t trials = 0; ///< bit t set: trial t was used for this joint
  /// The least-moved axis (a hinge's axis), unit, in template (base-pose world) coordinates.
  Vec3d axis = Vec3d::Zero();
};

struct LimbReport {
  int framesFitted = 0;
  int framesRejected = 0;
  double typicalResidualMm = 0.0;  ///< median RMS rigid-fit residual
};

template <class Topology>
struct CalibrationReport {
  using Traits = TopologyTraitsOf<Topology>;
  /// The topology reported on (set by calibrate(); empty for a compile-time topology).
  [[no_unique_address]] Traits topology{};
  std::array<JointReport, Traits::jointCapacity> joints{};
  std::array<LimbReport, Traits::limbCapacity> limbs{};
  int gymFrames = 0;
  int basePoseFrame = -1;  ///< index of the base pose in the frames given, when searched

  [[nodiscard]] bool hasWarnings() const noexcept {
    for (const auto& j : joints)
      if (j.warning != JointWarning::None) return true;
    return false;
  }
};

/// Writes the warning for joint `j` in plain language into `out` (never allocates);
/// returns the length written (0 when there is no warning).
template <class Topology>
std::size_t describeWarning(const CalibrationReport<Topology>& report, std::size_t j,
                            char* out, std::size_t capacity) noexcept {
  const JointReport& r = report.joints[j];
  const std::string_view name = report.topology.jointName(j);
  const int n = static_cast<int>(name.size());
  int written = 0;
  switch (r.warning) {
    case JointWarning::None: written = 0; break;
    case JointWarning::TooFewFrames:
      written = std::snprintf(out, capacity,
                              "%.*s: only %d usable gym frames; capture a longer gym motion",
                              n, name.data(), r.framesUsed);
      break;
    case JointWarning::Unmoved:
      written = std::snprintf(out, capacity,
                              "%.*s: barely moved in the gym (%.0f deg); its centre is the "
                              "prior (between the limbs); move it in every direction",
                              n, name.data(), r.rangeOfMotionDeg);
      break;
    case JointWarning::OneAxis:
      written = std::snprintf(out, capacity,
                              "%.*s: moved about one axis only; its centre is fixed along "
                              "that axis by the prior",
                              n, name.data());
      break;
    case JointWarning::Weak:
      written = std::snprintf(out, capacity,
                              "%.*s: weakly determined (least-moved axis %.1f deg RMS); move "
                              "it more",
                              n, name.data(), r.leastAxisMotionDeg);
      break;
    case JointWarning::Uncertain:
      written = std::snprintf(out, capacity,
                              "%.*s: centre uncertain by %.1f mm (1 sigma%s); move it more, "
                              "in more directions",
                              n, name.data(), r.uncertaintyMm,
                              r.hinge ? ", hinge: placed along its axis" : "");
      break;
    case JointWarning::NotCalibrated:
      written = std::snprintf(out, capacity,
                              "%.*s: no trial moved it (largest range %.0f deg); left "
                              "uncalibrated, never solved",
                              n, name.data(), r.rangeOfMotionDeg);
      break;
  }
  if (written < 0) return 0;
  return static_cast<std::size_t>(written) < capacity ? static_cast<std::size_t>(written)
                                                       : capacity - 1;
}

/// The whole report as text, one line per joint and a line per warning (set-up code).
template <class Topology>
std::string formatReport(const CalibrationReport<Topology>& report) {
  const auto& T = report.topology;
  std::string text;
  char line[256];
  std::snprintf(line, sizeof line, "calibration: %d gym frames\n", report.gymFrames);
  text += line;
  std::snprintf(line, sizeof line, "  %-20s %7s %5s %4s %10s %9s %8s %9s\n", "joint", "frames",
                "rej", "rank", "condition", "rms mm", "rom deg", "axis deg");
  text += line;
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    const JointReport& r = report.joints[j];
    const std::string_view name = T.jointName(j);
    std::snprintf(line, sizeof line, "  %-20.*s %7d %5d %4d %10.3g %9.3f %8.1f %9.1f\n",
                  static_cast<int>(name.size()), name.data(), r.framesUsed, r.framesRejected,
                  r.rank, r.condition, r.rmsResidualMm, r.rangeOfMotionDeg,
                  r.leastAxisMotionDeg);
    text += line;
  }
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    if (describeWarning(report, j, line, sizeof line) > 0) {
      text += "  warning: ";
      text += line;
      text += '\n';
    }
  }
  return text;
}

}  // namespace kiip
