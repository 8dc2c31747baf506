// SPDX-License-Identifier: MIT
// Swing-twist decomposition of a rotation about a bone axis: how much a bone turned about
// its own length. The retargeter uses it to share a bone's twist with its roll joints.
#pragma once

#include <cmath>

#include "kiip/core/types.hpp"

namespace kiip::retarget {

/// The twist angle (radians, in (-pi, pi]) of `q` about the unit `axis`: q = swing * twist,
/// twist a rotation about `axis`, swing one about an axis perpendicular to it. 0 when q
/// turns the axis through 180 degrees (its twist is then undefined).
template <class S>
[[nodiscard]] S twistAngle(const Quat<S>& q, const Vec3<S>& axis) noexcept {
  const S along = q.vec().dot(axis);
  if (std::abs(along) < S(1e-12) && std::abs(q.w()) < S(1e-12)) return S(0);
  S angle = S(2) * std::atan2(along, q.w());
  constexpr S pi = S(3.14159265358979323846);
  if (angle > pi) angle -= S(2) * pi;
  if (angle <= -pi) angle += S(2) * pi;
  return angle;
}

/// The rotation by `angle` radians about the unit `axis`.
template <class S>
[[nodiscard]] Quat<S> twistRotation(const Vec3<S>& axis, S angle) noexcept {
  const S half = S(0.5) * angle;
  const Vec3<S> v = std::sin(half) * axis;
  return Quat<S>(std::cos(half), v.x(), v.y(), v.z());
}

}  // namespace kiip::retarget
