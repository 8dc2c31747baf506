// SPDX-License-Identifier: MIT
// [v]×, the cross-product matrix. The small-rotation Jacobians of the solve's refinement and
// estimate weights and of the precision bound are all built from it.
#pragma once

#include "kiip/core/types.hpp"

namespace kiip {

/// [v]×, so that skew(v) * w == v.cross(w). With an Eigen expression, name the scalar:
/// skew<S>(a - b).
template <class S>
[[nodiscard]] Mat3<S> skew(const Vec3<S>& v) noexcept {
  Mat3<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

}  // namespace kiip
