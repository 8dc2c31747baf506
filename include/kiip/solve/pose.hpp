// SPDX-License-Identifier: MIT
// ActorPose: the per-frame output of the actor solve, one LimbState per limb and one
// JointState per joint, sized from the topology at compile time (a RuntimeTopology's
// capacities: the entries past its counts stay NotCalculated).
#pragma once

#include <array>

#include "kiip/core/limb_state.hpp"
#include "kiip/solve/marker_consistency.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

template <class S, class Topology>
struct ActorPose {
  using Traits = TopologyTraitsOf<Topology>;
  std::array<LimbState<S>, Traits::limbCapacity> limbs{};
  std::array<JointState<S>, Traits::jointCapacity> joints{};
  double time = 0.0;  ///< of the frame it was solved from, seconds
  /// What the marker consistency check did with each limb's labels this frame (which marker
  /// it left out, which two it exchanged back), and for each joint the more severe of its two
  /// limbs' checks (Consistent where the check is off).
  std::array<LabelRepair, Traits::limbCapacity> limbLabels{};
  std::array<LabelCheck, Traits::jointCapacity> jointLabels{};

  [[nodiscard]] int calculatedJoints() const noexcept {
    int n = 0;
    for (const auto& j : joints) n += j.quality == Quality::Calculated ? 1 : 0;
    return n;
  }
  /// Limbs whose labels the check did not find consistent this frame.
  [[nodiscard]] int flaggedLimbs() const noexcept {
    int n = 0;
    for (const LabelRepair& r : limbLabels) n += r.check != LabelCheck::Consistent ? 1 : 0;
    return n;
  }
};

}  // namespace kiip
