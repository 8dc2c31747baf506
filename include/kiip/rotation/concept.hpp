// SPDX-License-Identifier: MIT
// The rotation-policy interface (docs/mathematics.md, "Limb rotation"): given a limb's template
// points and the same points observed this frame, find R, d with observed ≈ R * reference + d.
#pragma once

#include <array>
#include <concepts>
#include <cstdint>

#include "kiip/core/types.hpp"

namespace kiip {

/// The input of a rigid fit: up to N point pairs, of which `size` slots are used and the
/// ones with visible[i] take part. `reference` is in the limb's template coordinates (the
/// base pose), `observed` in world coordinates this frame. Fixed-size: never allocates.
template <class S, int N>
struct LimbPoints {
  static constexpr int capacity = N;
  std::array<Vec3<S>, N> reference{};
  std::array<Vec3<S>, N> observed{};
  std::array<bool, N> visible{};
  int size = 0;

  [[nodiscard]] int visibleCount() const noexcept {
    int n = 0;
    for (int i = 0; i < size; ++i) n += visible[static_cast<std::size_t>(i)] ? 1 : 0;
    return n;
  }
};

enum class FitQuality : std::uint8_t {
  Ok,
  TooFewPoints,  ///< fewer than 3 visible points
  Degenerate,    ///< the visible points are (nearly) collinear or coincident
};

/// The output of a rigid fit: observed ≈ rotation * reference + translation.
/// On failure, rotation is the identity, translation zero and rms zero: never NaN.
template <class S>
struct RigidFit {
  Mat3<S> rotation = Mat3<S>::Identity();
  Vec3<S> translation = Vec3<S>::Zero();
  S rms = S(0);  ///< RMS distance between fitted and observed points (metres)
  int used = 0;  ///< points that took part
  FitQuality quality = FitQuality::TooFewPoints;

  [[nodiscard]] bool ok() const noexcept { return quality == FitQuality::Ok; }
};

/// A rotation method is a stateless type with
///   template <class S, int N>
///   static bool fit(const LimbPoints<S, N>&, RigidFit<S>&) noexcept;
/// returning fit.ok(). It must use exactly the visible points and fail cleanly (quality
/// flag, identity rotation) on fewer than 3 visible or collinear points.
template <class P, class S, int N = 4>
concept RotationMethod = requires(const LimbPoints<S, N>& points, RigidFit<S>& fit) {
  { P::fit(points, fit) } noexcept -> std::same_as<bool>;
};

namespace detail {
template <class P, class S, int N>
constexpr bool checkRotationMethod() {
  static_assert(RotationMethod<P, S, N>,
                "kiip: a rotation method needs `template <class S, int N> static bool "
                "fit(const kiip::LimbPoints<S, N>&, kiip::RigidFit<S>&) noexcept`");
  return true;
}
}  // namespace detail

}  // namespace kiip
