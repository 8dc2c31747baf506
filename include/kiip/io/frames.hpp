// SPDX-License-Identifier: MIT
// From marker files to solver frames and back: a MarkerTrajectories (C3D or TRC, in the
// file's units and axes) becomes MarkerFrames in Kiip's frame (y-up, right-handed, metres)
// through a marker-set column mapping, and Kiip positions go back into the file's own axes
// and units for output (joint CSVs, synthetic files).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/core/types.hpp"
#include "kiip/io/detail/c3d_info.hpp"
#include "kiip/io/trajectories.hpp"

namespace kiip::io {

/// Which file axis points up. Kiip's own frame is y-up.
enum class UpAxis : std::uint8_t { Y, Z };

constexpr std::string_view toString(UpAxis up) noexcept { return up == UpAxis::Y ? "y" : "z"; }

/// "y"/"Y" or "z"/"Z" (also "+y", "+Z"), else nullopt: the command line's --up value.
constexpr std::optional<UpAxis> parseUpAxis(std::string_view s) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s == "y" || s == "Y") return UpAxis::Y;
  if (s == "z" || s == "Z") return UpAxis::Z;
  return std::nullopt;
}

/// How a file's axes map onto Kiip's right-handed y-up frame.
/// - y-up: the identity.
/// - z-up: a rotation of -90 degrees about x, file (x, y, z) -> Kiip (x, z, -y): the file's
///   up (+z) becomes Kiip's up (+y), the file's x stays x, and handedness is kept.
/// Class invariant: fileToKiip() is a proper rotation (a signed permutation, det +1), so
/// toKiip and toFile are exact inverses on every finite value.
struct AxisMapping {
  UpAxis up = UpAxis::Y;

  /// A file vector in Kiip's axes (same units). noexcept, no allocation.
  template <class D>
  [[nodiscard]] Vec3<typename D::Scalar> toKiip(const Eigen::MatrixBase<D>& file) const noexcept {
    using V = Vec3<typename D::Scalar>;
    return up == UpAxis::Y ? V(file) : V(file.x(), file.z(), -file.y());
  }
  /// A Kiip vector in the file's axes (same units). noexcept, no allocation.
  template <class D>
  [[nodiscard]] Vec3<typename D::Scalar> toFile(const Eigen::MatrixBase<D>& kiip) const noexcept {
    using V = Vec3<typename D::Scalar>;
    return up == UpAxis::Y ? V(kiip) : V(kiip.x(), -kiip.z(), kiip.y());
  }
  /// The rotation kiip_R_file (toKiip(v) == fileToKiip() * v).
  [[nodiscard]] Mat3d fileToKiip() const noexcept {
    Mat3d r;
    if (up == UpAxis::Y)
      r.setIdentity();
    else
      r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    return r;
  }
  friend bool operator==(const AxisMapping&, const AxisMapping&) = default;
};

/// The axes of a C3D file from POINT:Y_SCREEN, the axis that points up the screen:
/// "+Z" (or "Z") is z-up, "+Y" is y-up. Without Y_SCREEN, z-up: the common convention of
/// C3D writers (Vicon, Qualisys, Motion Analysis). Any other Y_SCREEN ("-Y", "+X", ...)
/// cannot be mapped by a y/z choice: z-up is assumed and, when `note` is given, it receives
/// a sentence saying so (empty otherwise). X_SCREEN does not change the up axis.
inline AxisMapping c3dAxisMapping(const C3dInfo& info, std::string* note = nullptr) {
  if (note != nullptr) note->clear();
  std::string_view y = info.yScreen;
  while (!y.empty() && (y.back() == ' ' || y.back() == '\0')) y.remove_suffix(1);
  while (!y.empty() && y.front() == ' ') y.remove_prefix(1);
  if (y.empty()) return {UpAxis::Z};
  if (auto up = parseUpAxis(y)) return {*up};
  if (note != nullptr)
    *note = "POINT:Y_SCREEN is '" + std::string(y) +
            "', which Kiip cannot map (only +Y or +Z); z-up assumed";
  return {UpAxis::Z};
}

/// The axes of a TRC file: TRC carries none; OpenSim's convention is y-up.
constexpr AxisMapping trcAxisMapping() noexcept { return {UpAxis::Y}; }

/// A file's coordinate frame: its axes and its length unit.
struct FileCoordinates {
  AxisMapping axes;
  double metresPerUnit = 0.001;  ///< 0.001 for a file in millimetres

  /// A file point (file units, file axes) in Kiip's frame (metres, y-up).
  template <class D>
  [[nodiscard]] Vec3<typename D::Scalar> toKiip(const Eigen::MatrixBase<D>& file) const noexcept {
    using S = typename D::Scalar;
    return axes.toKiip(Vec3<S>(file * static_cast<S>(metresPerUnit)));
  }
  /// A Kiip point (metres, y-up) in the file's frame (file units, file axes).
  template <class D>
  [[nodiscard]] Vec3<typename D::Scalar> toFile(const Eigen::MatrixBase<D>& kiip) const noexcept {
    using S = typename D::Scalar;
    return axes.toFile(Vec3<S>(kiip / static_cast<S>(metresPerUnit)));
  }
};

/// The coordinates of `trajectories` with the given axes; its units must be known
/// ("mm", "cm", "m"), else kiip::fail naming them.
inline FileCoordinates fileCoordinates(const MarkerTrajectories& trajectories, AxisMapping axes) {
  const double metres = trajectories.metresPerUnit();
  if (!(metres > 0.0))
    fail("the file's units '" + trajectories.units +
         "' are not known to Kiip (expected mm, cm or m)");
  return {axes, metres};
}

/// \brief Frame `index` of `trajectories` as a Kiip MarkerFrame.
/// \param columns   for each marker slot of the frame (topology order), the file column
///                  (mapMarkers' result); a negative column gives a missing marker.
/// \param coords    the file's frame (fileCoordinates)
/// Marker slot k takes column columns[k], converted to metres and Kiip's axes, Good when all
/// three coordinates are finite, otherwise Bad with NaN coordinates. out.count =
/// columns.size() (M, or a RuntimeTopology's markerCount: the slots past it are left as they
/// are), out.time = index / rate (seconds since the file's first frame).
/// \pre index < frameCount(), columns.size() <= M, every column < markerCount(), rate > 0.
/// noexcept, no allocation.
template <class S, std::size_t M>
void markerFrame(const MarkerTrajectories& trajectories, std::size_t index,
                 std::span<const int> columns, const FileCoordinates& coords,
                 MarkerFrame<S, M>& out) noexcept {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const std::size_t n = columns.size() < M ? columns.size() : M;
  for (std::size_t k = 0; k < n; ++k) {
    Marker<S>& marker = out.markers[k];
    const int column = columns[k];
    if (column < 0 || !trajectories.valid(index, static_cast<std::size_t>(column))) {
      marker.position = Vec3<S>::Constant(nan);
      marker.quality = MarkerQuality::Bad;
      continue;
    }
    const Vec3d p = coords.toKiip(trajectories.point(index, static_cast<std::size_t>(column)));
    marker.position = p.cast<S>();
    marker.quality = MarkerQuality::Good;
  }
  out.count = n;
  out.time = static_cast<double>(index) / trajectories.rate;
}

/// Every frame of `trajectories` as Kiip MarkerFrames; see markerFrame. Errors (kiip::fail):
/// a rate that is not positive, a column list of the wrong size or out of range.
/// Set-up code: allocates frameCount() frames.
template <class S, std::size_t M>
std::vector<MarkerFrame<S, M>> markerFrames(const MarkerTrajectories& trajectories,
                                            std::span<const int> columns,
                                            const FileCoordinates& coords) {
  if (!(trajectories.rate > 0.0) || !std::isfinite(trajectories.rate))
    fail("markerFrames: the file's frame rate must be positive");
  if (columns.size() != M)
    fail("markerFrames: " + std::to_string(columns.size()) + " columns for " +
         std::to_string(M) + " marker slots");
  for (int c : columns)
    if (c >= static_cast<int>(trajectories.markerCount()))
      fail("markerFrames: column " + std::to_string(c) + " of a file with " +
           std::to_string(trajectories.markerCount()) + " markers");
  std::vector<MarkerFrame<S, M>> frames(trajectories.frameCount());
  for (std::size_t f = 0; f < frames.size(); ++f)
    markerFrame(trajectories, f, columns, coords, frames[f]);
  return frames;
}

/// The inverse for writing: Kiip frames (metres, y-up) as MarkerTrajectories in `coords`'
/// axes and units, one column per frame slot named `labels[k]`. A marker that is not
/// visible (Bad, Unknown or non-finite) is missing (NaN). Errors (kiip::fail): a label
/// count that differs from M, a rate that is not positive, units that `coords` does not
/// name (metresPerUnit must be 0.001, 0.01 or 1).
/// Set-up / export code: allocates.
template <class S, std::size_t M>
MarkerTrajectories trajectoriesFromFrames(std::span<const MarkerFrame<S, M>> frames,
                                          const std::vector<std::string>& labels,
                                          const FileCoordinates& coords, double rate) {
  if (labels.size() != M)
    fail("trajectoriesFromFrames: " + std::to_string(labels.size()) + " labels for " +
         std::to_string(M) + " marker slots");
  if (!(rate > 0.0) || !std::isfinite(rate))
    fail("trajectoriesFromFrames: the rate must be positive");
  MarkerTrajectories t;
  if (coords.metresPerUnit == 0.001)
    t.units = "mm";
  else if (coords.metresPerUnit == 0.01)
    t.units = "cm";
  else if (coords.metresPerUnit == 1.0)
    t.units = "m";
  else
    fail("trajectoriesFromFrames: the units must be mm, cm or m");
  t.rate = rate;
  t.firstFrame = 1;
  t.labels = labels;
  t.resize(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (std::size_t k = 0; k < M; ++k) {
      const Marker<S>& marker = frames[f].markers[k];
      if (k >= frames[f].count || !marker.visible()) continue;
      t.setPoint(f, k, coords.toFile(Vec3d(marker.position.template cast<double>())));
    }
  return t;
}

}  // namespace kiip::io
