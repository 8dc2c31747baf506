// SPDX-License-Identifier: MIT
// Constant-acceleration Kalman filter of one point (position, velocity, acceleration per
// axis, white jerk noise): follows accelerating limbs without the lag of a constant-velocity
// model. A JointEstimator (estimator.hpp); the estimator of the default causal filter.
#pragma once

#include <cmath>
#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"

namespace kiip::filter {

struct ConstantAccelerationOptions {
  /// Per-axis sigma of a solved joint, mm: what the filter trusts one frame's solve to. At
  /// 1 mm marker noise the FullBody solve's joints are about 0.6 mm per axis.
  double measurementMm = 0.6;
  /// Spectral density of the white jerk that changes the joint's acceleration, m^2/s^5:
  /// larger follows sudden motion more closely and smooths less.
  double jerkNoise = 300.0;
  /// Sigmas of the unknown velocity (m/s) and acceleration (m/s^2) at a (re-)seed.
  double seedSpeed = 2.0;
  double seedAcceleration = 20.0;

  /// InvalidInput naming the first option out of range (all positive and finite), or Ok.
  [[nodiscard]] Status check() const noexcept {
    const auto bad = [](double v) { return !(v > 0.0) || !std::isfinite(v); };
    if (bad(measurementMm))
      return {StatusCode::InvalidInput,
              "ConstantAccelerationOptions: measurementMm must be positive and finite"};
    if (bad(jerkNoise))
      return {StatusCode::InvalidInput,
              "ConstantAccelerationOptions: jerkNoise must be positive and finite"};
    if (bad(seedSpeed) || bad(seedAcceleration))
      return {StatusCode::InvalidInput,
              "ConstantAccelerationOptions: seedSpeed and seedAcceleration must be positive and finite"};
    return Status::ok();
  }
};

template <class S>
class ConstantAcceleration {
 public:
  using Options = ConstantAccelerationOptions;
  static constexpr std::string_view name = "constant-acceleration Kalman";

  void seed(const Vec3<S>& z, const Options& o) noexcept {
    position_ = z.template cast<double>();
    velocity_.setZero();
    acceleration_.setZero();
    const double r = o.measurementMm * 1e-3;
    covariance_.setZero();
    covariance_(0, 0) = r * r;
    covariance_(1, 1) = o.seedSpeed * o.seedSpeed;
    covariance_(2, 2) = o.seedAcceleration * o.seedAcceleration;
  }

  [[nodiscard]] Vec3<S> predict(S dt, const Options& o) noexcept {
    const double h = static_cast<double>(dt);
    position_ += h * velocity_ + 0.5 * h * h * acceleration_;
    velocity_ += h * acceleration_;
    Eigen::Matrix3d transition;
    transition << 1.0, h, 0.5 * h * h,  //
        0.0, 1.0, h,                    //
        0.0, 0.0, 1.0;
    // White jerk integrated over the step (the discretised Wiener-process-acceleration
    // model). Every axis has the same model and noise, so one 3x3 covariance serves all three.
    const double h2 = h * h, h3 = h2 * h;
    Eigen::Matrix3d process;
    process << h2 * h3 / 20.0, h2 * h2 / 8.0, h3 / 6.0,  //
        h2 * h2 / 8.0, h3 / 3.0, h2 / 2.0,                //
        h3 / 6.0, h2 / 2.0, h;
    covariance_ = transition * covariance_ * transition.transpose() + o.jerkNoise * process;
    return position_.cast<S>();
  }

  [[nodiscard]] Vec3<S> correct(const Vec3<S>& z, const Options& o) noexcept {
    const double r = o.measurementMm * 1e-3;
    const Eigen::Vector3d gain = covariance_.col(0) / (covariance_(0, 0) + r * r);
    const Vec3d innovation = z.template cast<double>() - position_;
    position_ += gain(0) * innovation;
    velocity_ += gain(1) * innovation;
    acceleration_ += gain(2) * innovation;
    // (I - K H) P, H = [1 0 0]: subtract K times P's first row.
    covariance_ -= gain * covariance_.row(0);
    return position_.cast<S>();
  }

  /// The filter's own variance of its position, per axis, m^2 (for tests and reports).
  [[nodiscard]] double positionVariance() const noexcept { return covariance_(0, 0); }

 private:
  // In double whatever S: the covariance spans 1e-7 (position) to 1e2 (acceleration).
  Vec3d position_ = Vec3d::Zero();
  Vec3d velocity_ = Vec3d::Zero();
  Vec3d acceleration_ = Vec3d::Zero();
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
};

}  // namespace kiip::filter
