// SPDX-License-Identifier: MIT
// The base pose: the first frame in which every marker of the marker set is visible and
// finite. Its marker positions are the first templates and define "no rotation".
#pragma once

#include <cstddef>
#include <optional>
#include <span>

#include "kiip/core/marker.hpp"

namespace kiip {

/// True when `frame` can serve as a base pose: all `markers` markers (by default the
/// frame's capacity; a RuntimeTopology's markerCount) present and visible.
template <class S, std::size_t Capacity>
[[nodiscard]] bool isBasePose(const MarkerFrame<S, Capacity>& frame,
                              std::size_t markers = Capacity) noexcept {
  return frame.count == markers && frame.allVisible();
}

/// Index of the first base-pose frame in `frames`, or nullopt.
template <class S, std::size_t Capacity>
[[nodiscard]] std::optional<std::size_t> findBasePose(
    std::span<const MarkerFrame<S, Capacity>> frames) noexcept {
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (isBasePose(frames[i])) return i;
  return std::nullopt;
}

}  // namespace kiip
