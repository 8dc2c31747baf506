// SPDX-License-Identifier: MIT
// Online foot-contact detection on the actor: a foot is in contact when its ankle is low and
// slow, with hysteresis and a minimum duration. Uses only the frames seen so far (no look-
// ahead), so it runs live. Frame path, noexcept, no allocation.
#pragma once

#include <cmath>

#include "kiip/core/types.hpp"

namespace kiip::retarget {

/// Thresholds, in the actor's metres and seconds. Heights are of the ankle centre above its
/// base-pose height (a flat foot on the floor is at 0).
struct FootContactOptions {
  double enterHeight = 0.03;  ///< contact may start below this
  double exitHeight = 0.05;   ///< and ends above this
  double enterSpeed = 0.25;   ///< m/s, smoothed ankle speed
  double exitSpeed = 0.5;
  double minContactSeconds = 0.05;  ///< low and slow this long before contact starts
  double speedSmoothingSeconds = 0.025; ///< time constant of the speed filter (noise)
};

/// One foot's detector. Feed it the actor's ankle each frame; `inContact()` answers.
class FootContactDetector {
 public:
  FootContactDetector() noexcept = default;
  explicit FootContactDetector(const FootContactOptions& options) noexcept : options_(options) {}

  void reset() noexcept {
    has_previous_ = false;
    contact_ = false;
    candidate_seconds_ = 0.0;
    speed_ = 0.0;
  }

  /// `height`: the ankle above its base-pose height (metres); `ankle`: its world position;
  /// `time`: seconds. A frame whose ankle was not calculated should not be fed (the state
  /// holds); the first frame after a gap only restarts the speed estimate.
  void update(double height, const Vec3d& ankle, double time) noexcept {
    if (!has_previous_ || !(time > previous_time_) || time - previous_time_ > 0.25) {
      has_previous_ = true;
      previous_ = ankle;
      previous_time_ = time;
      speed_ = contact_ ? 0.0 : options_.exitSpeed;  // unknown: not slow unless already planted
      candidate_seconds_ = 0.0;
      return;
    }
    const double dt = time - previous_time_;
    const double raw = (ankle - previous_).norm() / dt;
    const double alpha = dt / (options_.speedSmoothingSeconds + dt);
    speed_ += alpha * (raw - speed_);
    previous_ = ankle;
    previous_time_ = time;

    if (contact_) {
      if (height > options_.exitHeight || speed_ > options_.exitSpeed) {
        contact_ = false;
        candidate_seconds_ = 0.0;
      }
      return;
    }
    if (height < options_.enterHeight && speed_ < options_.enterSpeed) {
      candidate_seconds_ += dt;
      if (candidate_seconds_ + 1e-9 >= options_.minContactSeconds) contact_ = true;
    } else {
      candidate_seconds_ = 0.0;
    }
  }

  [[nodiscard]] bool inContact() const noexcept { return contact_; }
  /// The smoothed ankle speed, m/s (for traces and plots).
  [[nodiscard]] double speed() const noexcept { return speed_; }

 private:
  FootContactOptions options_;
  bool has_previous_ = false;
  bool contact_ = false;
  double candidate_seconds_ = 0.0;
  double speed_ = 0.0;
  double previous_time_ = 0.0;
  Vec3d previous_ = Vec3d::Zero();
};

}  // namespace kiip::retarget
