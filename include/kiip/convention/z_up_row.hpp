// SPDX-License-Identifier: MIT
// The z-up, row-vector convention ("C4 style", docs/conventions.md): right-handed, z up, hosts
// that compute p' = p * M, in metres. Matrices crossing the boundary are rotated and
// transposed.
#pragma once

#include "kiip/core/types.hpp"

namespace kiip {

/// Right-handed, z-up, row vectors (p' = p * M, translation in the bottom row), metres.
/// Kiip's up (y) becomes the host's z and Kiip's front (+z) becomes the host's −y:
/// (x, y, z)_host = (x, −z, y)_kiip, a proper rotation (det +1) of 90° about x.
struct ZUpRow {
  template <class S>
  static Mat3<S> basis() noexcept {
    Mat3<S> b;
    b << S(1), S(0), S(0),  //
        S(0), S(0), S(-1),  //
        S(0), S(1), S(0);
    return b;
  }
  static constexpr bool row_vectors = true;
  static constexpr double units_per_metre = 1.0;
};

}  // namespace kiip
