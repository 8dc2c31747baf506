// SPDX-License-Identifier: MIT
// What the pipeline and the tools need of a filter between the solve and the host: a
// PoseFilter filters a solved pose in place and can be reset. NoFilter, the raw solve, is
// the default everywhere; CausalFilter (causal.hpp) the documented causal one.
#pragma once

#include <concepts>

#include "kiip/core/status.hpp"
#include "kiip/solve/pose.hpp"

namespace kiip::filter {

template <class F, class S, class Topology>
concept PoseFilter = requires(F f, const F& cf, ActorPose<S, Topology>& pose) {
  { f.apply(pose) } noexcept;
  { f.reset() } noexcept;
  { cf.status() } noexcept -> std::same_as<Status>;
};

/// The raw solve: every pose passes unchanged.
struct NoFilter {
  template <class S, class Topology>
  void apply(ActorPose<S, Topology>&) noexcept {}
  void reset() noexcept {}
  [[nodiscard]] Status status() const noexcept { return Status::ok(); }
};

}  // namespace kiip::filter
