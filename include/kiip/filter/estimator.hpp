// SPDX-License-Identifier: MIT
// The per-joint estimator policy of the causal filters (joint_filter.hpp, root_relative.hpp):
// what one point's filter must offer to be run over a pose, re-seeded after gaps and jumps,
// allocation-free. Shipped: constant_acceleration.hpp, constant_velocity.hpp, one_euro.hpp.
#pragma once

#include <concepts>
#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"

namespace kiip::filter {

/// A causal estimator of one 3-D point, in metres and seconds:
/// - seed(z, options): start afresh at measurement z (the first frame, or after a gap);
/// - predict(dt, options): advance to the next frame dt seconds later, return where the
///   point is expected (JointFilter compares it with the measurement to spot a jump);
/// - correct(z, options): take this frame's measurement, return the estimate.
/// Options carry check() (Status) so that a bad option is refused at set-up, and `name`
/// names the method for reports.
template <class E, class S>
concept JointEstimator =
    std::default_initializable<E> &&
    requires(E e, const Vec3<S>& z, S dt, const typename E::Options& options) {
      { e.seed(z, options) } noexcept;
      { e.predict(dt, options) } noexcept -> std::same_as<Vec3<S>>;
      { e.correct(z, options) } noexcept -> std::same_as<Vec3<S>>;
      { options.check() } noexcept -> std::same_as<Status>;
      { E::name } -> std::convertible_to<std::string_view>;
    };

}  // namespace kiip::filter
