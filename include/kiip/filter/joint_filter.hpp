// SPDX-License-Identifier: MIT
// A causal filter of each joint's world position on its own: one JointEstimator per joint
// over each solved ActorPose, in place, honouring the quality flags and re-seeding after gaps
// (reseed.hpp). Frame path: noexcept, no allocation, capacities from the topology.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "kiip/core/status.hpp"
#include "kiip/filter/estimator.hpp"
#include "kiip/filter/reseed.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::filter {

template <class S, class Topology, JointEstimator<S> Estimator>
class JointFilter {
 public:
  using Options = typename Estimator::Options;
  using Pose = ActorPose<S, Topology>;
  static constexpr std::size_t jointCapacity = TopologyTraitsOf<Topology>::jointCapacity;

  /// Invalid options make a filter that passes every pose through unchanged, with status()
  /// saying why (a constructor cannot fail without exceptions).
  explicit JointFilter(const Options& options = {}, const ReseedOptions& reseed = {}) noexcept
      : options_(options), reseed_(reseed), status_(options.check()) {
    if (status_) status_ = reseed.check();
  }

  [[nodiscard]] Status status() const noexcept { return status_; }
  [[nodiscard]] const Options& options() const noexcept { return options_; }
  [[nodiscard]] const ReseedOptions& reseedOptions() const noexcept { return reseed_; }

  /// Forget every joint: the next pose is passed through and seeds the filter.
  void reset() noexcept {
    seeded_.fill(false);
    clock_.reset();
  }

  /// Filters `pose` in place. A measured joint (isMeasured) gets the estimate from this and
  /// earlier frames only; every other joint is left as solved (NaN, not Calculated) and its
  /// estimator re-seeds at its next measurement.
  void apply(Pose& pose) noexcept {
    if (!status_) return;
    const double dt = clock_.step(pose.time, reseed_);
    if (dt == 0.0) seeded_.fill(false);
    const double jump = reseed_.jumpMm * 1e-3;
    for (std::size_t j = 0; j < jointCapacity; ++j) {
      JointState<S>& joint = pose.joints[j];
      if (!isMeasured(joint)) {
        seeded_[j] = false;
        continue;
      }
      if (seeded_[j]) {
        const Vec3<S> predicted = estimators_[j].predict(static_cast<S>(dt), options_);
        if (static_cast<double>((joint.position - predicted).norm()) <= jump) {
          joint.position = estimators_[j].correct(joint.position, options_);
          continue;
        }
        ++reseeds_;
      }
      estimators_[j].seed(joint.position, options_);
      seeded_[j] = true;
    }
  }

  /// Whether joint j holds a state (it was measured in the last pose and not re-seeded).
  [[nodiscard]] bool seeded(std::size_t j) const noexcept { return seeded_[j]; }
  /// Joints re-seeded because their measurement jumped (ReseedOptions::jumpMm).
  [[nodiscard]] long jumpReseeds() const noexcept { return reseeds_; }
  [[nodiscard]] const Estimator& estimator(std::size_t j) const noexcept { return estimators_[j]; }

 private:
  Options options_;
  ReseedOptions reseed_;
  Status status_;
  std::array<Estimator, jointCapacity> estimators_{};
  std::array<bool, jointCapacity> seeded_{};
  FrameClock clock_;
  long reseeds_ = 0;
};

}  // namespace kiip::filter
