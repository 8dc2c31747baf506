// SPDX-License-Identifier: MIT
// A causal filter of the body's root point (the root limb's joint centroid) and of every joint
// relative to it, so the whole body's travel, turns and bob stay out of the joints' motion
// models. JointFilter's contract: flags honoured, re-seeding, no look-ahead, no allocation.
#pragma once

#include <array>
#include <cstddef>

#include "kiip/core/status.hpp"
#include "kiip/filter/estimator.hpp"
#include "kiip/filter/reseed.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::filter {

/// The estimator options of the root point and of the joints relative to it.
template <class EstimatorOptions>
struct RootRelativeOptions {
  EstimatorOptions root{};
  EstimatorOptions relative{};

  [[nodiscard]] Status check() const noexcept {
    if (const Status s = root.check(); !s) return s;
    return relative.check();
  }
};

template <class S, class Topology, JointEstimator<S> Estimator,
          class Options = RootRelativeOptions<typename Estimator::Options>>
class RootRelativeFilter {
 public:
  using Pose = ActorPose<S, Topology>;
  using Traits = TopologyTraitsOf<Topology>;
  using OptionsType = Options;
  static constexpr std::size_t jointCapacity = Traits::jointCapacity;

  /// `topology`: the root limb's joints make the root point (a RuntimeTopology must be
  /// given; with no root joint the root point is the origin and the filter is JointFilter's).
  /// Invalid options make a filter that passes every pose through, status() saying why.
  explicit RootRelativeFilter(const Options& options = {}, const ReseedOptions& reseed = {},
                              const Traits& topology = Traits{}) noexcept
      : options_(options), reseed_(reseed), status_(options.check()) {
    if (status_) status_ = reseed.check();
    for (std::size_t j = 0; j < topology.jointCount && j < jointCapacity; ++j)
      if (topology.jointParent[j] == topology.root) root_joints_[root_count_++] = j;
  }

  [[nodiscard]] Status status() const noexcept { return status_; }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

  void reset() noexcept {
    root_seeded_ = false;
    seeded_.fill(false);
    clock_.reset();
  }

  /// Filters `pose` in place: a measured joint gets root estimate + relative estimate,
  /// from this and earlier frames only; every other joint is left as solved. A frame
  /// whose root point cannot be measured (a root joint not calculated) passes through
  /// unfiltered and every joint re-seeds at the next frame that has it.
  void apply(Pose& pose) noexcept {
    if (!status_) return;
    const double dt = clock_.step(pose.time, reseed_);
    if (dt == 0.0) {
      root_seeded_ = false;
      seeded_.fill(false);
    }
    const auto h = static_cast<S>(dt);
    Vec3<S> root = Vec3<S>::Zero();
    for (std::size_t i = 0; i < root_count_; ++i) {
      const JointState<S>& joint = pose.joints[root_joints_[i]];
      if (!isMeasured(joint)) {
        root_seeded_ = false;
        seeded_.fill(false);
        return;
      }
      root += joint.position;
    }
    if (root_count_ > 0) root /= static_cast<S>(root_count_);
    const S jump = static_cast<S>(reseed_.jumpMm * 1e-3);
    Vec3<S> root_estimate = root;
    bool root_fresh = false;
    if (root_seeded_ && (root_.predict(h, options_.root) - root).norm() <= jump) {
      root_estimate = root_.correct(root, options_.root);
    } else {
      root_fresh = true;
      if (root_seeded_) ++reseeds_;
      root_.seed(root, options_.root);
      root_seeded_ = true;
      seeded_.fill(false);  // every relative position changed its origin
    }
    for (std::size_t j = 0; j < jointCapacity; ++j) {
      JointState<S>& joint = pose.joints[j];
      if (!isMeasured(joint)) {
        seeded_[j] = false;
        continue;
      }
      const Vec3<S> relative = joint.position - root;
      if (seeded_[j]) {
        if ((relative_[j].predict(h, options_.relative) - relative).norm() <= jump) {
          joint.position = root_estimate + relative_[j].correct(relative, options_.relative);
          continue;
        }
        ++reseeds_;
      }
      relative_[j].seed(relative, options_.relative);
      seeded_[j] = true;
      // A fresh joint on a filtered root: the filtered root plus its measured offset. With
      // the root fresh too it is the measurement itself, untouched.
      if (!root_fresh) joint.position = root_estimate + relative;
    }
  }

  [[nodiscard]] bool seeded(std::size_t j) const noexcept { return seeded_[j]; }
  /// Re-seeds because a measurement jumped (ReseedOptions::jumpMm): the root counts once.
  [[nodiscard]] long jumpReseeds() const noexcept { return reseeds_; }
  [[nodiscard]] std::size_t rootJointCount() const noexcept { return root_count_; }

 private:
  Options options_;
  ReseedOptions reseed_;
  Status status_;
  std::array<std::size_t, jointCapacity> root_joints_{};
  std::size_t root_count_ = 0;
  Estimator root_{};
  bool root_seeded_ = false;
  std::array<Estimator, jointCapacity> relative_{};
  std::array<bool, jointCapacity> seeded_{};
  FrameClock clock_;
  long reseeds_ = 0;
};

}  // namespace kiip::filter
