// SPDX-License-Identifier: MIT
// Gait phases of one foot from the actor's solved foot limb, causal and robust to marker
// noise: the heel and the ball of the foot (two points of the foot limb's fit) are each
// "down" when low (above their base-pose height) and slow (a least-squares line over the last
// frames, not a frame difference), with thresholds set from the measured marker noise and
// hysteresis. Heel down alone: the heel pivot after heel strike; both: the foot is flat;
// ball alone: the toe pivot before toe off. Frame path, noexcept, no allocation.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "kiip/core/types.hpp"
#include "kiip/retarget/causal_fit.hpp"

namespace kiip::retarget {

enum class FootPhase : std::uint8_t { Swing, HeelPivot, Flat, ToePivot };

constexpr std::string_view toString(FootPhase p) noexcept {
  switch (p) {
    case FootPhase::Swing: return "swing";
    case FootPhase::HeelPivot: return "heel pivot";
    case FootPhase::Flat: return "flat";
    case FootPhase::ToePivot: return "toe pivot";
  }
  return "?";
}
/// On the floor in some way: a pivot or flat.
constexpr bool inStance(FootPhase p) noexcept { return p != FootPhase::Swing; }

/// Thresholds. The noise is the per-coordinate noise of a foot point (metres); the retargeter
/// sets it from the calibration's fit residual of the foot limb unless given here.
struct FootPhaseOptions {
  std::size_t window = 7;        ///< frames of the causal line fit that gives a point's speed (2-16)
  std::size_t heightFrames = 3;  ///< frames averaged for a point's height (1-16)
  double noise = 0.0;            ///< metres; 0: from the calibration (or 1 mm without one)
  double speedSigmas = 3.5;      ///< slow: horizontal speed below this many sigmas of its noise,
  double minEnterSpeed = 0.04;   ///< m/s, and never a lower threshold than this
  /// low: height below this many sigmas of the marker noise (a sole point, 10-20 cm from
  /// the foot markers, carries 2-3 times it), averaged over heightFrames,
  double heightSigmas = 6.0;
  double minEnterHeight = 0.002; ///< metres, and never a lower threshold than this
  double exitFactor = 2.0;       ///< a point stays down until past this many times the thresholds
  double maxGapSeconds = 0.25;   ///< a longer gap between frames restarts the fits

  [[nodiscard]] bool valid() const noexcept {
    auto pos = [](double v) { return v >= 0.0 && std::isfinite(v); };
    return window >= 2 && window <= CausalLineFit::capacity && heightFrames >= 1 &&
           heightFrames <= CausalLineFit::capacity && pos(noise) && pos(speedSigmas) &&
           pos(minEnterSpeed) && pos(heightSigmas) && pos(minEnterHeight) &&
           exitFactor >= 1.0 && std::isfinite(exitFactor) && maxGapSeconds > 0.0;
  }
};

/// One foot's phase detector. Feed it, every frame the foot limb was solved, the heel and
/// ball points (world) and their heights above their base-pose heights.
class FootPhaseDetector {
 public:
  FootPhaseDetector() noexcept { configure(FootPhaseOptions{}, 0.001); }
  FootPhaseDetector(const FootPhaseOptions& options, double noise) noexcept {
    configure(options, noise);
  }

  void reset() noexcept {
    for (auto& p : points_) {
      p.fit.reset();
      p.down = false;
      p.heights = 0;
    }
    phase_ = FootPhase::Swing;
    has_time_ = false;
  }

  /// Index 0: the heel, 1: the ball of the foot.
  void update(const Vec3d& heel, double heel_height, const Vec3d& ball, double ball_height,
              double time) noexcept {
    if (has_time_ && (!(time > last_time_) || time - last_time_ > options_.maxGapSeconds))
      for (auto& p : points_) {
        p.fit.reset();
        p.heights = 0;
      }
    has_time_ = true;
    last_time_ = time;
    const std::array<Vec3d, 2> at{heel, ball};
    const std::array<double, 2> height{heel_height, ball_height};
    for (std::size_t i = 0; i < 2; ++i) {
      Point& p = points_[i];
      p.fit.push(at[i], time);
      p.height[p.heights % options_.heightFrames] = height[i];
      ++p.heights;
      const std::size_t n = std::min(p.heights, options_.heightFrames);
      double h = 0.0;
      for (std::size_t k = 0; k < n; ++k) h += p.height[k];
      h /= static_cast<double>(n);
      p.smoothHeight = h;
      if (p.fit.count() < 3) {  // too few frames to know the speed: hold
        continue;
      }
      const Vec3d v = p.fit.velocity();
      p.speed = std::hypot(v.x(), v.z());
      const double f = p.down ? options_.exitFactor : 1.0;
      p.down = h < f * enter_height_ && p.speed < f * enter_speed_;
    }
    const bool heel_down = points_[0].down, ball_down = points_[1].down;
    phase_ = heel_down && ball_down ? FootPhase::Flat
             : heel_down            ? FootPhase::HeelPivot
             : ball_down            ? FootPhase::ToePivot
                                    : FootPhase::Swing;
  }

  [[nodiscard]] FootPhase phase() const noexcept { return phase_; }
  [[nodiscard]] bool inContact() const noexcept { return inStance(phase_); }
  /// The fitted horizontal speed (m/s) and the averaged height (m) of the heel (0) or ball (1).
  [[nodiscard]] double speed(std::size_t point) const noexcept { return points_[point].speed; }
  [[nodiscard]] double height(std::size_t point) const noexcept {
    return points_[point].smoothHeight;
  }
  /// The entry thresholds in use (the exit ones are exitFactor times these).
  [[nodiscard]] double enterSpeed() const noexcept { return enter_speed_; }
  [[nodiscard]] double enterHeight() const noexcept { return enter_height_; }

 private:
  void configure(const FootPhaseOptions& options, double noise) noexcept {
    options_ = options;
    const double sigma = options.noise > 0.0 ? options.noise : noise;
    // Speeds: the slope's noise at 120 Hz for this window (a nominal rate: the threshold
    // is a noise level, not a tuned constant), per horizontal axis.
    enter_speed_ = std::max(options.minEnterSpeed,
                            options.speedSigmas * lineSlopeNoise(sigma, options.window, 1.0 / 120.0));
    enter_height_ = std::max(options.minEnterHeight,
                             options.heightSigmas * sigma /
                                 std::sqrt(static_cast<double>(options.heightFrames)));
    for (auto& p : points_) p.fit = CausalLineFit(options.window);
    reset();
  }

  struct Point {
    CausalLineFit fit;
    std::array<double, CausalLineFit::capacity> height{};
    std::size_t heights = 0;
    double smoothHeight = 0.0;
    double speed = 0.0;
    bool down = false;
  };
  FootPhaseOptions options_;
  std::array<Point, 2> points_{};
  FootPhase phase_ = FootPhase::Swing;
  double enter_speed_ = 0.1, enter_height_ = 0.003;
  double last_time_ = 0.0;
  bool has_time_ = false;
};

}  // namespace kiip::retarget
