// SPDX-License-Identifier: MIT
// ActorPose: the per-frame output of the actor solve, one LimbState per limb and one
// JointState per joint, sized from the topology at compile time (a RuntimeTopology's
// capacities: the entries past its counts stay NotCalculated).
#pragma once

#include <array>

#include "kiip/core/limb_state.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

template <class S, class Topology>
struct ActorPose {
  using Traits = TopologyTraitsOf<Topology>;
  std::array<LimbState<S>, Traits::limbCapacity> limbs{};
  std::array<JointState<S>, Traits::jointCapacity> joints{};
  double time = 0.0;  ///< of the frame it was solved from, seconds

  [[nodiscard]] int calculatedJoints() const noexcept {
    int n = 0;
    for (const auto& j : joints) n += j.quality == Quality::Calculated ? 1 : 0;
    return n;
  }
};

}  // namespace kiip
