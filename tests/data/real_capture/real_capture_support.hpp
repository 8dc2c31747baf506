// SPDX-License-Identifier: MIT
// Helpers of the real-capture tests: a C3D read into the frames of a small compile-time
// topology (the way a C++ user writes one), reference points from the same file, and
// calibration from several trials.
#pragma once

#include <kiip/calibration/trials.hpp>
#include <kiip/io/c3d.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/rotation/svd.hpp>
#include <kiip/solve/solver.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace kiip::test {

inline std::string dataPath(const std::string& relative) {
  return std::string(KIIP_DATA_DIR) + "/" + relative;
}

/// A C3D file mapped onto `Topology` with `labels` (limb by limb, topology order).
template <class Topology>
struct Take {
  using Traits = TopologyTraits<Topology>;
  using Frame = MarkerFrame<double, Traits::markerCount>;
  io::C3dFile file;
  io::FileCoordinates coords;
  std::vector<Frame> frames;

  Take(const std::string& relative, const std::array<std::vector<std::string>, Traits::limbCount>& labels)
      : file(io::readC3d(dataPath(relative))) {
    io::MarkerSet<Topology> set;
    set.labels = labels;
    set.source = relative;
    const std::vector<int> columns = io::mapMarkers(set, file.trajectories.labels);
    coords = io::fileCoordinates(file.trajectories, io::c3dAxisMapping(file.info));
    frames = io::markerFrames<double, Traits::markerCount>(file.trajectories, columns, coords);
  }

  /// Frames [begin, end) as a span.
  [[nodiscard]] std::span<const Frame> range(std::size_t begin, std::size_t end) const {
    return std::span<const Frame>(frames).subspan(begin, end - begin);
  }
  [[nodiscard]] std::size_t firstBasePose() const {
    for (std::size_t f = 0; f < frames.size(); ++f)
      if (isBasePose(frames[f])) return f;
    return frames.size();
  }
  /// The file column of `label`, or -1.
  [[nodiscard]] int column(const std::string& label) const {
    for (std::size_t c = 0; c < file.trajectories.labels.size(); ++c)
      if (file.trajectories.labels[c] == label) return static_cast<int>(c);
    return -1;
  }
  /// Point `label` of frame `f` in Kiip's frame (metres), NaN when missing.
  [[nodiscard]] Vec3d point(const std::string& label, std::size_t f) const {
    const int c = column(label);
    if (c < 0 || !file.trajectories.valid(f, static_cast<std::size_t>(c)))
      return Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
    return coords.toKiip(file.trajectories.point(f, static_cast<std::size_t>(c)));
  }
};

template <class Topology>
struct Calibrated {
  Status status;
  Calibration<double, Topology> calibration;
  CalibrationReport<Topology> report;
};

template <class Topology, class Frame>
Calibrated<Topology> calibrateFrom(const Frame& base,
                                   const std::vector<CalibrationTrial<double, Frame::capacity>>& trials,
                                   const QualityOptions& quality = {}) {
  Calibrated<Topology> c;
  c.status = calibrateTrials<SvdRotation>(
      base, std::span<const CalibrationTrial<double, Frame::capacity>>(trials), c.calibration,
      c.report, CalibrationOptions{}, quality);
  return c;
}

/// Solves every frame; joint `j`'s position per frame (NaN where not Calculated).
template <class Topology>
std::vector<std::vector<Vec3d>> solveJoints(const Calibration<double, Topology>& calibration,
                                            const Take<Topology>& take,
                                            const SolveOptions& options = {}) {
  using T = TopologyTraits<Topology>;
  const ActorSolver<double, Topology, SvdRotation> solver(calibration, options);
  ActorPose<double, Topology> pose;
  std::vector<std::vector<Vec3d>> out(T::jointCount);
  for (const auto& frame : take.frames) {
    (void)solver.solve(frame, pose);
    for (std::size_t j = 0; j < T::jointCount; ++j)
      out[j].push_back(pose.joints[j].quality == Quality::Calculated
                           ? pose.joints[j].position
                           : Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  return out;
}

/// Mean distance (mm) between two per-frame tracks over the frames where both are finite;
/// `count` gets that number of frames.
inline double meanDistanceMm(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b,
                             std::size_t* count = nullptr) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < a.size() && f < b.size(); ++f)
    if (a[f].allFinite() && b[f].allFinite()) {
      sum += (a[f] - b[f]).norm();
      ++n;
    }
  if (count != nullptr) *count = n;
  return n > 0 ? sum / static_cast<double>(n) * 1e3 : std::numeric_limits<double>::quiet_NaN();
}

/// A pelvis frame (rows: lateral to the right, forward, up-ish) from the four iliac
/// markers, for left/right symmetry.
inline Mat3d pelvisFrame(const Vec3d& lasi, const Vec3d& rasi, const Vec3d& lpsi, const Vec3d& rpsi,
                         Vec3d& origin) {
  origin = 0.5 * (lasi + rasi);
  const Vec3d right = (rasi - lasi).normalized();
  Vec3d forward = origin - 0.5 * (lpsi + rpsi);
  forward = (forward - forward.dot(right) * right).normalized();
  Mat3d rows;
  rows.row(0) = right.transpose();
  rows.row(1) = forward.transpose();
  rows.row(2) = right.cross(forward).transpose();
  return rows;
}

}  // namespace kiip::test
