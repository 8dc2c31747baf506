// SPDX-License-Identifier: MIT
// Calibration: everything the per-frame solve needs, found once from the base pose and the
// gym motion (docs/mathematics.md, "Calibration"). A plain value type: copyable, comparable, saved
// to file.
#pragma once

#include <array>

#include "kiip/core/types.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

/// All positions are in template coordinates: the world frame of the base pose, metres.
/// Class invariant: for every joint j, `jointInParent[j]` is the joint centre in its parent
/// limb's template coordinates and `jointInChild[j]` in its child limb's; for a rigid actor
/// with exact data the two coincide.
/// With a RuntimeTopology the arrays are sized by its capacities and used up to its counts;
/// the calibration carries its topology (`topology`), which calibrate(), the solver and the
/// calibration file read. For a compile-time topology that member is empty.
template <class S, class Topology>
struct Calibration {
  using Traits = TopologyTraitsOf<Topology>;
  static constexpr std::size_t limbCapacity = Traits::limbCapacity;
  static constexpr std::size_t jointCapacity = Traits::jointCapacity;
  static constexpr std::size_t markerCapacity = Traits::markerCapacity;

  /// Zero everywhere (identity frames): a default calibration holds no garbage.
  Calibration() noexcept {
    for (auto& t : markerTemplate) t.setZero();
    for (auto& c : jointInParent) c.setZero();
    for (auto& c : jointInChild) c.setZero();
    for (auto& b : anatomicalFrame) b.setIdentity();
  }
  /// The same, for this topology (a RuntimeTopology; a compile-time one has only one).
  explicit Calibration(const Traits& topology_) noexcept : Calibration() { topology = topology_; }

  /// The limbs and joints the arrays below are indexed by.
  [[no_unique_address]] Traits topology{};

  /// t_p: each marker's template position, refined over the gym motion.
  std::array<Vec3<S>, markerCapacity> markerTemplate{};
  std::array<Vec3<S>, jointCapacity> jointInParent{};
  std::array<Vec3<S>, jointCapacity> jointInChild{};
  /// Distance from the parent limb's proximal joint to this joint, in the parent limb's
  /// template (0 when the parent is the root, whose joints are placed by its transform).
  std::array<S, jointCapacity> boneLength{};
  /// B_l: anatomical frame of each limb in template coordinates (columns x, y, z; x along
  /// the bone from its proximal to its distal joint).
  std::array<Mat3<S>, limbCapacity> anatomicalFrame{};
  /// Proximal to first distal joint centre; for a leaf limb, its markers' extent along x.
  std::array<S, limbCapacity> limbLength{};
  /// Typical (median) RMS residual of each limb's rigid fit over the gym motion, metres.
  /// The per-frame solve flags a limb whose residual is far above it.
  std::array<S, limbCapacity> typicalResidual{};
  /// False for a joint no calibration trial moved (calibrateTrials): its centre is only the
  /// prior, so the solver reports it NotCalculated in every frame instead of guessing.
  std::array<bool, jointCapacity> jointCalibrated = [] {
    std::array<bool, jointCapacity> all{};
    all.fill(true);
    return all;
  }();

  /// The same calibration in another scalar type.
  template <class NewS>
  [[nodiscard]] Calibration<NewS, Topology> cast() const {
    Calibration<NewS, Topology> out(topology);
    for (std::size_t m = 0; m < markerCapacity; ++m)
      out.markerTemplate[m] = markerTemplate[m].template cast<NewS>();
    for (std::size_t j = 0; j < jointCapacity; ++j) {
      out.jointInParent[j] = jointInParent[j].template cast<NewS>();
      out.jointInChild[j] = jointInChild[j].template cast<NewS>();
      out.boneLength[j] = static_cast<NewS>(boneLength[j]);
      out.jointCalibrated[j] = jointCalibrated[j];
    }
    for (std::size_t l = 0; l < limbCapacity; ++l) {
      out.anatomicalFrame[l] = anatomicalFrame[l].template cast<NewS>();
      out.limbLength[l] = static_cast<NewS>(limbLength[l]);
      out.typicalResidual[l] = static_cast<NewS>(typicalResidual[l]);
    }
    return out;
  }

  friend bool operator==(const Calibration&, const Calibration&) = default;
};

}  // namespace kiip
