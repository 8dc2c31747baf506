// SPDX-License-Identifier: MIT
// The documented default causal filter (`--filter causal`, Kiip<>::setCausalFilter):
// root-relative constant-acceleration Kalman filters, the winner of the candidates measured
// in docs/accuracy.md#causal-filter, with the options that won.
#pragma once

#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/filter/constant_acceleration.hpp"
#include "kiip/filter/root_relative.hpp"

namespace kiip::filter {

/// The defaults are the best of docs/accuracy.md's sweep on the 120 Hz walk at 1 mm marker
/// noise (flat around them: x2 either way costs under 0.01 mm). The root point, a mean of
/// three joints, is measured better than one joint; the joints relative to it move more
/// smoothly than the body does.
struct CausalFilterOptions {
  ConstantAccelerationOptions root{.measurementMm = 0.35, .jerkNoise = 300.0};
  ConstantAccelerationOptions relative{.measurementMm = 0.6, .jerkNoise = 100.0};

  [[nodiscard]] Status check() const noexcept {
    if (const Status s = root.check(); !s) return s;
    return relative.check();
  }
};

template <class S, class Topology>
using CausalFilter =
    RootRelativeFilter<S, Topology, ConstantAcceleration<S>, CausalFilterOptions>;

/// How the tools name it in their reports.
inline constexpr std::string_view causalFilterDescription =
    "constant-acceleration Kalman on the root point and on each joint relative to it "
    "(0.35 / 0.6 mm, jerk 300 / 100 m^2/s^5)";

}  // namespace kiip::filter
