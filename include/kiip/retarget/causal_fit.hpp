// SPDX-License-Identifier: MIT
// A causal least-squares line through the last N samples of a 3-D point (N <= 16): its slope
// is a velocity that averages the noise of N frames instead of differencing two, and it
// looks only backwards, so it runs live. Frame path, noexcept, no allocation.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "kiip/core/types.hpp"

namespace kiip::retarget {

/// The slope's noise for N evenly spaced samples dt apart, each coordinate's noise sigma:
/// sigma * sqrt(12 / (N (N^2 - 1))) / dt.
[[nodiscard]] inline double lineSlopeNoise(double sigma, std::size_t n, double dt) noexcept {
  if (n < 2 || !(dt > 0.0)) return 0.0;
  const double m = static_cast<double>(n);
  return sigma * std::sqrt(12.0 / (m * (m * m - 1.0))) / dt;
}

class CausalLineFit {
 public:
  static constexpr std::size_t capacity = 16;

  CausalLineFit() noexcept = default;
  explicit CausalLineFit(std::size_t window) noexcept
      : window_(window < 2 ? 2 : (window > capacity ? capacity : window)) {}

  void reset() noexcept { count_ = 0; }
  [[nodiscard]] std::size_t window() const noexcept { return window_; }
  [[nodiscard]] std::size_t count() const noexcept { return count_; }

  void push(const Vec3d& p, double time) noexcept {
    next_ = (next_ + 1) % window_;
    points_[next_] = {p.x(), p.y(), p.z()};
    times_[next_] = time;
    if (count_ < window_) ++count_;
  }

  /// The slope (per second) of the least-squares line through the samples held; zero with
  /// fewer than two.
  [[nodiscard]] Vec3d velocity() const noexcept {
    if (count_ < 2) return Vec3d::Zero();
    double tm = 0.0;
    Vec3d pm = Vec3d::Zero();
    for (std::size_t i = 0; i < count_; ++i) {
      const std::size_t k = at(i);
      tm += times_[k];
      pm += point(k);
    }
    const double n = static_cast<double>(count_);
    tm /= n;
    pm /= n;
    double stt = 0.0;
    Vec3d stp = Vec3d::Zero();
    for (std::size_t i = 0; i < count_; ++i) {
      const std::size_t k = at(i);
      const double dt = times_[k] - tm;
      stt += dt * dt;
      stp += dt * (point(k) - pm);
    }
    return stt > 0.0 ? Vec3d(stp / stt) : Vec3d::Zero();
  }

 private:
  [[nodiscard]] Vec3d point(std::size_t k) const noexcept {
    return {points_[k][0], points_[k][1], points_[k][2]};
  }
  /// The i-th newest sample's slot (0: the newest).
  [[nodiscard]] std::size_t at(std::size_t i) const noexcept {
    return (next_ + window_ - i) % window_;
  }
  std::size_t window_ = 7;
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  std::array<std::array<double, 3>, capacity> points_{};  // plain doubles: zero-initialised
  std::array<double, capacity> times_{};
};

}  // namespace kiip::retarget
