// SPDX-License-Identifier: MIT
// Eigen aliases used everywhere in Kiip. Internal frame: right-handed, y-up, column
// vectors, metres (docs/conventions.md); conventions convert only at the API boundary.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kiip {

template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec4 = Eigen::Matrix<S, 4, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat4 = Eigen::Matrix<S, 4, 4>;
template <class S> using Quat = Eigen::Quaternion<S>;

using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;
using Mat3f = Mat3<float>;
using Mat3d = Mat3<double>;

}  // namespace kiip
