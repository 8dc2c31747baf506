// SPDX-License-Identifier: MIT
// One-Euro filter of one point (Casiez, Roussel and Vogel, CHI 2012): a first-order low-pass
// whose cutoff rises with the filtered speed, so a still joint is smoothed hard and a fast
// one follows with little lag. A JointEstimator (estimator.hpp).
#pragma once

#include <cmath>
#include <numbers>
#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"

namespace kiip::filter {

struct OneEuroOptions {
  double minCutoffHz = 4.0;         ///< the cutoff of a still joint
  /// Cutoff increase per metre per second of joint speed (Hz s/m). World joint positions
  /// travel with the whole body (a walk: 1 m/s), so it must be large.
  double beta = 1000.0;
  double derivativeCutoffHz = 4.0;  ///< low-pass of the speed that drives the cutoff

  /// InvalidInput naming the first option out of range (cutoffs positive, beta not
  /// negative, all finite), or Ok.
  [[nodiscard]] Status check() const noexcept {
    if (!(minCutoffHz > 0.0) || !std::isfinite(minCutoffHz))
      return {StatusCode::InvalidInput, "OneEuroOptions: minCutoffHz must be positive and finite"};
    if (!(beta >= 0.0) || !std::isfinite(beta))
      return {StatusCode::InvalidInput, "OneEuroOptions: beta must be >= 0 and finite"};
    if (!(derivativeCutoffHz > 0.0) || !std::isfinite(derivativeCutoffHz))
      return {StatusCode::InvalidInput,
              "OneEuroOptions: derivativeCutoffHz must be positive and finite"};
    return Status::ok();
  }
};

template <class S>
class OneEuro {
 public:
  using Options = OneEuroOptions;
  static constexpr std::string_view name = "one-euro";

  void seed(const Vec3<S>& z, const Options&) noexcept {
    position_ = z;
    velocity_.setZero();
    dt_ = S(0);
  }

  /// One-Euro has no motion model of its own; the prediction extrapolates its filtered
  /// speed only so that JointFilter's jump test compares like with like.
  [[nodiscard]] Vec3<S> predict(S dt, const Options&) noexcept {
    dt_ = dt;
    return position_ + velocity_ * dt;
  }

  [[nodiscard]] Vec3<S> correct(const Vec3<S>& z, const Options& o) noexcept {
    if (!(dt_ > S(0))) return position_;
    const Vec3<S> raw_velocity = (z - position_) / dt_;
    velocity_ += smoothing(o.derivativeCutoffHz) * (raw_velocity - velocity_);
    const double cutoff = o.minCutoffHz + o.beta * static_cast<double>(velocity_.norm());
    position_ += smoothing(cutoff) * (z - position_);
    return position_;
  }

 private:
  /// The exponential smoothing factor of a first-order low-pass at `cutoff_hz` for a step
  /// of dt_: 1 / (1 + tau / dt), tau = 1 / (2 pi f_c).
  [[nodiscard]] S smoothing(double cutoff_hz) const noexcept {
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
    return static_cast<S>(1.0 / (1.0 + tau / static_cast<double>(dt_)));
  }

  Vec3<S> position_ = Vec3<S>::Zero();
  Vec3<S> velocity_ = Vec3<S>::Zero();
  S dt_ = S(0);
};

}  // namespace kiip::filter
