// SPDX-License-Identifier: MIT
// The smallest rotation taking one direction onto another, used by the synthetic actor,
// the BVH writer and the retargeter. Same formula as Eigen's Quaternion::FromTwoVectors,
// whose antiparallel case runs a 2x3 JacobiSVD: instantiating that cost seconds of compile
// time in every translation unit that included one of those headers.
#pragma once

#include <cmath>

#include "kiip/core/types.hpp"

namespace kiip {

/// Unit quaternion q with q * from parallel to to (both non-zero). Up to about 154 degrees
/// it is Eigen's arithmetic, bit for bit. Beyond, 1 + cos from the dot product loses digits
/// (all of them near 180 degrees), so it comes from the half-way vector instead; for exactly
/// opposite directions any axis perpendicular to from is a shortest arc.
template <class S>
[[nodiscard]] Quat<S> shortestArc(const Vec3<S>& from, const Vec3<S>& to) {
  const Vec3<S> v0 = from.normalized();
  const Vec3<S> v1 = to.normalized();
  const S c = v1.dot(v0);
  const Vec3<S> cross = v0.cross(v1);
  Quat<S> q;
  if (c > S(-0.9)) {
    const S s = std::sqrt((S(1) + c) * S(2));
    const S inverse = S(1) / s;
    q.vec() = cross * inverse;
    q.w() = s * S(0.5);
    return q;
  }
  // 1 + c, accurate where the two nearly cancel. The cross product's rounding is as large as
  // the product itself there; only its part along v0 moves the image of v0, so it goes.
  q.w() = S(0.5) * (v0 + v1).squaredNorm();
  q.vec() = cross - cross.dot(v0) * v0;
  const S norm = q.norm();
  if (norm > S(0)) {
    q.coeffs() /= norm;
  } else {
    q.w() = S(0);
    q.vec() = v0.unitOrthogonal();
  }
  return q;
}

}  // namespace kiip
