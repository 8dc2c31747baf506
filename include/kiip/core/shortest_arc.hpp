// SPDX-License-Identifier: MIT
// The smallest rotation taking one direction onto another, used by the synthetic actor,
// the BVH writer and the retargeter. Same formula as Eigen's Quaternion::FromTwoVectors,
// whose antiparallel case runs a 2x3 JacobiSVD: instantiating that cost seconds of compile
// time in every translation unit that included one of those headers.
#pragma once

#include <algorithm>
#include <cmath>

#include "kiip/core/types.hpp"

namespace kiip {

/// Unit quaternion q with q * from parallel to to (both non-zero). For opposite directions
/// any axis perpendicular to from is a shortest arc; the one from the cross product is kept
/// while it is not exactly zero, so nearly opposite inputs still map exactly.
template <class S>
[[nodiscard]] Quat<S> shortestArc(const Vec3<S>& from, const Vec3<S>& to) {
  const Vec3<S> v0 = from.normalized();
  const Vec3<S> v1 = to.normalized();
  const S c = v1.dot(v0);
  const Vec3<S> cross = v0.cross(v1);
  Quat<S> q;
  if (c < S(-1) + Eigen::NumTraits<S>::dummy_precision()) {
    const S length = cross.norm();
    const Vec3<S> axis = length > S(0) ? Vec3<S>(cross / length) : v0.unitOrthogonal();
    const S w2 = (S(1) + std::max(c, S(-1))) * S(0.5);
    q.w() = std::sqrt(w2);
    q.vec() = axis * std::sqrt(S(1) - w2);
    return q;
  }
  const S s = std::sqrt((S(1) + c) * S(2));
  const S inverse = S(1) / s;  // Eigen's rounding, so results stay bit-identical
  q.vec() = cross * inverse;
  q.w() = s * S(0.5);
  return q;
}

}  // namespace kiip
