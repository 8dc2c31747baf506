// SPDX-License-Identifier: MIT
// The documented default causal filter (`kiip solve --filter causal`, `kiip live --filter
// causal`): a constant-acceleration Kalman filter on every joint position, chosen over
// One-Euro and a constant-velocity Kalman filter by docs/accuracy.md#causal-filter.
#pragma once

#include <string_view>

#include "kiip/filter/constant_acceleration.hpp"
#include "kiip/filter/joint_filter.hpp"

namespace kiip::filter {

template <class S, class Topology>
using CausalFilter = JointFilter<S, Topology, ConstantAcceleration<S>>;

/// How the tools name it in their reports.
inline constexpr std::string_view causalFilterDescription =
    "constant-acceleration Kalman on joint positions (measurement 0.6 mm, jerk 300 m^2/s^5)";

}  // namespace kiip::filter
