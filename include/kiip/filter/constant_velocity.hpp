// SPDX-License-Identifier: MIT
// Constant-velocity Kalman filter of one point (position and velocity per axis, white
// acceleration noise): follows steady motion without lag, lags only under acceleration.
// A JointEstimator (estimator.hpp).
#pragma once

#include <cmath>
#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"

namespace kiip::filter {

struct ConstantVelocityOptions {
  /// Per-axis sigma of a solved joint, mm: what the filter trusts one frame's solve to. At
  /// 1 mm marker noise the FullBody solve's joints are about 0.6 mm per axis.
  double measurementMm = 0.6;
  /// Spectral density of the white acceleration that moves the joint, m^2/s^3: larger
  /// follows fast motion more closely and smooths less.
  double accelerationNoise = 0.5;
  /// Sigma of the unknown velocity when a joint is (re-)seeded, m/s.
  double seedSpeed = 2.0;

  /// InvalidInput naming the first option out of range (all positive and finite), or Ok.
  [[nodiscard]] Status check() const noexcept {
    if (!(measurementMm > 0.0) || !std::isfinite(measurementMm))
      return {StatusCode::InvalidInput,
              "ConstantVelocityOptions: measurementMm must be positive and finite"};
    if (!(accelerationNoise > 0.0) || !std::isfinite(accelerationNoise))
      return {StatusCode::InvalidInput,
              "ConstantVelocityOptions: accelerationNoise must be positive and finite"};
    if (!(seedSpeed > 0.0) || !std::isfinite(seedSpeed))
      return {StatusCode::InvalidInput,
              "ConstantVelocityOptions: seedSpeed must be positive and finite"};
    return Status::ok();
  }
};

template <class S>
class ConstantVelocity {
 public:
  using Options = ConstantVelocityOptions;
  static constexpr std::string_view name = "constant-velocity Kalman";

  void seed(const Vec3<S>& z, const Options& o) noexcept {
    position_ = z;
    velocity_.setZero();
    const double r = o.measurementMm * 1e-3;
    pp_ = r * r;
    pv_ = 0.0;
    vv_ = o.seedSpeed * o.seedSpeed;
  }

  [[nodiscard]] Vec3<S> predict(S dt, const Options& o) noexcept {
    const double h = static_cast<double>(dt);
    position_ += velocity_ * dt;
    // P <- F P F^T + Q, Q the white-acceleration process noise integrated over the step.
    // Every axis has the same model and noise, so one 2x2 covariance serves all three.
    const double q = o.accelerationNoise;
    pp_ += 2.0 * h * pv_ + h * h * vv_ + q * h * h * h / 3.0;
    pv_ += h * vv_ + q * h * h / 2.0;
    vv_ += q * h;
    return position_;
  }

  [[nodiscard]] Vec3<S> correct(const Vec3<S>& z, const Options& o) noexcept {
    const double r = o.measurementMm * 1e-3;
    const double innovation_variance = pp_ + r * r;
    const double kp = pp_ / innovation_variance;
    const double kv = pv_ / innovation_variance;
    const Vec3<S> innovation = z - position_;
    position_ += static_cast<S>(kp) * innovation;
    velocity_ += static_cast<S>(kv) * innovation;
    vv_ -= kv * pv_;
    pv_ *= 1.0 - kp;
    pp_ *= 1.0 - kp;
    return position_;
  }

  /// The filter's own variance of its position, per axis, m^2 (for tests and reports).
  [[nodiscard]] double positionVariance() const noexcept { return pp_; }

 private:
  Vec3<S> position_ = Vec3<S>::Zero();
  Vec3<S> velocity_ = Vec3<S>::Zero();
  double pp_ = 0.0, pv_ = 0.0, vv_ = 0.0;  // the covariance, in double whatever S
};

}  // namespace kiip::filter
