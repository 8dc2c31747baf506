// SPDX-License-Identifier: MIT
// When a causal filter (joint_filter.hpp, root_relative.hpp) forgets what it knew and starts
// again from the measurement: a joint not calculated, a gap between frames, time not
// advancing, a measurement far from its prediction.
#pragma once

#include "kiip/core/limb_state.hpp"
#include "kiip/core/status.hpp"

namespace kiip::filter {

struct ReseedOptions {
  /// A step between frames longer than this (frames lost, a paused stream), or time not
  /// advancing (a new take, a looped file): every joint re-seeds.
  double maxGapSeconds = 0.1;
  /// A joint measured this far from where its estimator predicted it re-seeds: the state is
  /// stale (a relabelled or teleported actor), dragging it over would smear the jump.
  double jumpMm = 100.0;

  [[nodiscard]] Status check() const noexcept {
    if (!(maxGapSeconds > 0.0))
      return {StatusCode::InvalidInput, "ReseedOptions: maxGapSeconds must be positive"};
    if (!(jumpMm > 0.0))
      return {StatusCode::InvalidInput, "ReseedOptions: jumpMm must be positive"};
    return Status::ok();
  }
};

/// A joint is filtered only when the solve calculated it from this frame and it is finite;
/// anything else (a Predicted joint included: a guess must not steer the filter) is left as
/// the solve wrote it and its estimator re-seeds next time.
template <class S>
[[nodiscard]] bool isMeasured(const JointState<S>& joint) noexcept {
  return joint.quality == Quality::Calculated && joint.position.allFinite();
}

/// The step from the previous frame, or 0 when every joint must re-seed (the first frame
/// after construction or reset(), time not advancing, a gap over maxGapSeconds).
class FrameClock {
 public:
  [[nodiscard]] double step(double time, const ReseedOptions& options) noexcept {
    const double dt = started_ ? time - last_ : 0.0;
    started_ = true;
    last_ = time;
    return dt > 0.0 && dt <= options.maxGapSeconds ? dt : 0.0;
  }
  void reset() noexcept { started_ = false; }

 private:
  double last_ = 0.0;
  bool started_ = false;
};

}  // namespace kiip::filter
