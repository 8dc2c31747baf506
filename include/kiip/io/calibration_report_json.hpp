// SPDX-License-Identifier: MIT
// The calibration report as JSON (`kiip calibrate --report OUT.json`): per joint its centre
// in each limb's frame in the capture file's units and axes, rank, condition, uncertainty,
// range of motion, frames used and rejected, the trials used and the warnings. Set-up code.
#pragma once

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>

#include "kiip/calibration/calibration.hpp"
#include "kiip/calibration/report.hpp"
#include "kiip/io/frames.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::io {

namespace detail {

inline void appendJsonString(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else {
      out += ch;
    }
  }
  out += '"';
}

inline void appendJsonNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  out += buffer;
}

inline void appendJsonVector(std::string& out, const Vec3d& v) {
  out += '[';
  for (int a = 0; a < 3; ++a) {
    if (a > 0) out += ", ";
    appendJsonNumber(out, v[a]);
  }
  out += ']';
}

}  // namespace detail

/// \brief The report of a calibration as a JSON document.
///
/// Per joint: `name`, `parent`, `child`, `centre_in_parent` and `centre_in_child` (the
/// centre in that limb's frame: origin at the centroid of the limb's markers in the base pose,
/// axes and units those of the capture file given by `coords`), `centre_base_pose` (in the
/// file's coordinates at the base pose), `rank`, `condition`, `uncertainty_mm`,
/// `axis_uncertainty_mm`, `hinge`, `calibrated`, `rom_deg`, `frames_used`, `frames_rejected`,
/// `trials` (the names of the trials used) and `warnings` (plain-language lines). Per limb:
/// `name`, `frames_fitted`, `frames_rejected`, `typical_residual_mm`.
/// \param trial_names  one name per trial, in the order given to calibrateTrials
template <class S, class Topology>
std::string encodeCalibrationReportJson(const Calibration<S, Topology>& calibration,
                                        const CalibrationReport<Topology>& report,
                                        const FileCoordinates& coords,
                                        std::span<const std::string> trial_names) {
  const auto& T = calibration.topology;
  using detail::appendJsonNumber;
  using detail::appendJsonString;
  using detail::appendJsonVector;
  auto centroid = [&](std::size_t l) {
    Vec3d sum = Vec3d::Zero();
    for (int i = 0; i < T.limbMarkers[l]; ++i)
      sum += calibration.markerTemplate[static_cast<std::size_t>(T.markerOffset[l] + i)]
                 .template cast<double>();
    return Vec3d(sum / T.limbMarkers[l]);
  };
  // Directions and lengths in the file's axes and units (no translation involved).
  auto in_file = [&](const Vec3d& v) { return coords.toFile(v); };
  std::string out = "{\n  \"units\": ";
  appendJsonString(out, coords.metresPerUnit == 1.0    ? "m"
                        : coords.metresPerUnit == 0.01 ? "cm"
                                                       : "mm");
  out += ",\n  \"frames\": " + std::to_string(report.gymFrames) + ",\n  \"trials\": [";
  for (std::size_t t = 0; t < trial_names.size(); ++t) {
    if (t > 0) out += ", ";
    appendJsonString(out, trial_names[t]);
  }
  out += "],\n  \"joints\": [";
  char warning[512];
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    const JointReport& r = report.joints[j];
    const auto parent = static_cast<std::size_t>(T.jointParent[j]);
    const auto child = static_cast<std::size_t>(T.jointChild[j]);
    const Vec3d in_parent = calibration.jointInParent[j].template cast<double>();
    const Vec3d in_child = calibration.jointInChild[j].template cast<double>();
    out += j > 0 ? ",\n    {" : "\n    {";
    out += "\"name\": ";
    appendJsonString(out, T.jointName(j));
    out += ", \"parent\": ";
    appendJsonString(out, T.limbName(parent));
    out += ", \"child\": ";
    appendJsonString(out, T.limbName(child));
    out += ",\n     \"centre_in_parent\": ";
    appendJsonVector(out, in_file(in_parent - centroid(parent)));
    out += ", \"centre_in_child\": ";
    appendJsonVector(out, in_file(in_child - centroid(child)));
    out += ", \"centre_base_pose\": ";
    appendJsonVector(out, in_file(0.5 * (in_parent + in_child)));
    out += ",\n     \"rank\": " + std::to_string(r.rank) + ", \"condition\": ";
    appendJsonNumber(out, r.condition);
    out += ", \"uncertainty_mm\": ";
    appendJsonNumber(out, r.uncertaintyMm);
    out += ", \"axis_uncertainty_mm\": ";
    appendJsonNumber(out, r.axisUncertaintyMm);
    if (r.hinge) {
      out += ", \"placement_uncertainty_mm\": ";
      appendJsonNumber(out, r.placementUncertaintyMm);
    }
    out += r.hinge ? ", \"hinge\": true" : ", \"hinge\": false";
    out += calibration.jointCalibrated[j] ? ", \"calibrated\": true" : ", \"calibrated\": false";
    out += ", \"rom_deg\": ";
    appendJsonNumber(out, r.rangeOfMotionDeg);
    out += ", \"rms_residual_mm\": ";
    appendJsonNumber(out, r.rmsResidualMm);
    out += ",\n     \"frames_used\": " + std::to_string(r.framesUsed) +
           ", \"frames_rejected\": " + std::to_string(r.framesRejected) + ", \"trials\": [";
    bool first = true;
    for (std::size_t t = 0; t < trial_names.size() && t < 64; ++t)
      if (r.trials >> t & 1U) {
        if (!first) out += ", ";
        first = false;
        appendJsonString(out, trial_names[t]);
      }
    out += "], \"warnings\": [";
    if (describeWarning(report, j, warning, sizeof warning) > 0) appendJsonString(out, warning);
    out += "]}";
  }
  out += "\n  ],\n  \"limbs\": [";
  for (std::size_t l = 0; l < T.limbCount; ++l) {
    const LimbReport& r = report.limbs[l];
    out += l > 0 ? ",\n    {" : "\n    {";
    out += "\"name\": ";
    appendJsonString(out, T.limbName(l));
    out += ", \"frames_fitted\": " + std::to_string(r.framesFitted) +
           ", \"frames_rejected\": " + std::to_string(r.framesRejected) +
           ", \"typical_residual_mm\": ";
    appendJsonNumber(out, r.typicalResidualMm);
    out += '}';
  }
  out += "\n  ]\n}\n";
  return out;
}

}  // namespace kiip::io
