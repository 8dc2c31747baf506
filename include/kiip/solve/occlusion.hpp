// SPDX-License-Identifier: MIT
// What the per-frame solve remembers between frames to predict occluded limbs
// (SolveOptions::predictOccludedSeconds): each limb's last measured rotation in its parent
// limb's frame. Owned by the caller, so ActorSolver::solve stays const and stateless.
#pragma once

#include <array>
#include <limits>

#include "kiip/core/types.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

/// One take's memory of the last good motion, for ActorSolver::solve(frame, pose, history).
/// Fixed size: updating and reading it never allocates. Start a new one (or reset()) for a
/// new take or a new calibration; a frame time earlier than the last one resets it too.
template <class S, class Topology>
struct OcclusionHistory {
  using Traits = TopologyTraitsOf<Topology>;
  /// R_parent^T R_limb at the last frame both limbs were Calculated (the root's is unused).
  std::array<Mat3<S>, Traits::limbCapacity> relative{};
  /// The time of that frame, seconds; meaningful where `known`.
  std::array<double, Traits::limbCapacity> time{};
  std::array<bool, Traits::limbCapacity> known{};
  /// The last frame time solved with this history (-inf: none yet).
  double lastTime = -std::numeric_limits<double>::infinity();

  void reset() noexcept {
    known.fill(false);
    lastTime = -std::numeric_limits<double>::infinity();
  }
};

}  // namespace kiip
