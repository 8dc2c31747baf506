// SPDX-License-Identifier: MIT
// Label errors for the synthetic actor, as a real tracker makes them: two labels of one limb
// swapped, a marker of another limb under a label (a ghost, or a two-way swap across limbs),
// a single-frame jump, each in a known frame with its ground truth. Applied after Actor::frame.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/synth/actor.hpp"
#include "kiip/synth/rng.hpp"

namespace kiip::synth {

enum class LabelErrorKind : std::uint8_t {
  SwapInLimb,      ///< two labels of one limb exchange their positions
  SwapAcrossLimbs, ///< a label exchanges its position with a marker of another limb
  Ghost,           ///< a label carries another limb's marker, which keeps its own label too
  Jump,            ///< one marker is displaced for this frame only
};

inline constexpr std::size_t labelErrorKinds = 4;

constexpr std::string_view toString(LabelErrorKind k) noexcept {
  switch (k) {
    case LabelErrorKind::SwapInLimb: return "swap in a limb";
    case LabelErrorKind::SwapAcrossLimbs: return "swap across limbs";
    case LabelErrorKind::Ghost: return "ghost";
    case LabelErrorKind::Jump: return "jump";
  }
  return "?";
}

/// The ground truth of one injected error.
struct LabelError {
  std::size_t frame = 0;  ///< actor frame index
  LabelErrorKind kind = LabelErrorKind::Jump;
  std::size_t marker = 0;  ///< the label spoiled
  /// Swaps: the other label of the pair (spoiled as well); a ghost: the marker whose
  /// position `marker` carries (its own label is untouched); a jump: `marker`.
  std::size_t other = 0;
  Vec3d jump = Vec3d::Zero();  ///< a jump's displacement, metres
  double displacementMm = 0.0; ///< how far `marker`'s label moved from its true position

  /// The labels whose positions are wrong: one, or two for a swap.
  [[nodiscard]] int spoiledCount() const noexcept {
    return kind == LabelErrorKind::SwapInLimb || kind == LabelErrorKind::SwapAcrossLimbs ? 2 : 1;
  }
  [[nodiscard]] std::size_t spoiled(int i) const noexcept { return i == 0 ? marker : other; }
};

struct LabelErrorOptions {
  std::uint64_t seed = 1;
  /// One error every `spacing` frames of the actor's performance, the frames between clean
  /// (kinds in turn: swap in a limb, swap across limbs, ghost, jump).
  std::size_t spacing = 6;
  double jumpMm = 50.0;
  /// Swaps and ghosts move each spoiled label at least this far and at most maxPartnerMm: a
  /// tracker confusing two markers this close spoils nothing a solve can see, and the
  /// partner across limbs is the nearest such marker in that frame (as trackers confuse).
  double minDisplacementMm = 20.0;
  double maxPartnerMm = 250.0;
};

/// The errors of one actor's performance, fixed at construction (set-up: evaluates the
/// frames it spoils, allocates); apply() is allocation-free and touches only those frames.
class LabelErrors {
 public:
  LabelErrors(const Actor& actor, const LabelErrorOptions& options = {});

  [[nodiscard]] std::span<const LabelError> errors() const noexcept { return errors_; }
  /// The error in actor frame k, or nullptr.
  [[nodiscard]] const LabelError* at(std::size_t k) const noexcept;
  /// Spoils `frame`, which must be actor frame k as Actor::frame gave it. noexcept.
  template <class S>
  void apply(std::size_t k, MarkerFrame<S, 62>& frame) const noexcept;

 private:
  std::vector<LabelError> errors_;
};

inline LabelErrors::LabelErrors(const Actor& actor, const LabelErrorOptions& options) {
  if (options.spacing == 0) fail("label errors: spacing must be positive");
  if (!(options.jumpMm > 0.0 && options.minDisplacementMm >= 0.0 &&
        options.maxPartnerMm > options.minDisplacementMm))
    fail("label errors: jumpMm must be positive and maxPartnerMm above minDisplacementMm");
  const CounterRng rng(options.seed);
  using Traits = FullBodyTraits;
  const double min_m = options.minDisplacementMm * 1e-3, max_m = options.maxPartnerMm * 1e-3;
  MarkerFrame<double, 62> frame;
  std::size_t n = 0;
  for (std::size_t k = actor.performanceBegin() + options.spacing / 2; k < actor.frameCount();
       k += options.spacing, ++n) {
    actor.frame(k, frame);
    const auto kind = static_cast<LabelErrorKind>(n % labelErrorKinds);
    // A visible marker at random, then a partner that satisfies the kind; a few draws.
    for (std::uint64_t attempt = 0; attempt < 64; ++attempt) {
      const auto m = static_cast<std::size_t>(rng.bits(Stream::LabelErrors, n, 1000 + attempt) % 62);
      if (!frame.markers[m].visible()) continue;
      const Vec3d& p = frame.markers[m].position;
      const int limb = Traits::markerLimb[m];
      LabelError e{.frame = k, .kind = kind, .marker = m, .other = m};
      if (kind == LabelErrorKind::Jump) {
        // Uniform on the sphere: a point of the cube's inscribed ball, by rejection.
        Vec3d direction = Vec3d::UnitX();
        for (std::uint64_t draw = 0; draw < 64; ++draw) {
          const Vec3d v(rng.uniform(-1.0, 1.0, Stream::LabelErrors, n, 2000 + draw, 0),
                        rng.uniform(-1.0, 1.0, Stream::LabelErrors, n, 2000 + draw, 1),
                        rng.uniform(-1.0, 1.0, Stream::LabelErrors, n, 2000 + draw, 2));
          if (v.squaredNorm() <= 1.0 && v.squaredNorm() > 1e-4) {
            direction = v;
            break;
          }
        }
        e.jump = direction.normalized() * (options.jumpMm * 1e-3);
        e.displacementMm = options.jumpMm;
        errors_.push_back(e);
        break;
      }
      // In a limb: a random partner of the same limb; across limbs: the nearest of another.
      double best = std::numeric_limits<double>::infinity();
      std::size_t partner = m;
      const auto first = static_cast<std::size_t>(Traits::markerOffset[static_cast<std::size_t>(limb)]);
      const auto count = static_cast<std::size_t>(Traits::limbMarkers[static_cast<std::size_t>(limb)]);
      if (kind == LabelErrorKind::SwapInLimb) {
        const std::size_t o = first + rng.bits(Stream::LabelErrors, n, 3000 + attempt) % count;
        const double d = (frame.markers[o].position - p).norm();
        if (o != m && frame.markers[o].visible() && d >= min_m && d <= max_m) {
          partner = o;
          best = d;
        }
      } else {
        for (std::size_t o = 0; o < 62; ++o) {
          if (Traits::markerLimb[o] == limb || !frame.markers[o].visible()) continue;
          const double d = (frame.markers[o].position - p).norm();
          if (d >= min_m && d <= max_m && d < best) {
            best = d;
            partner = o;
          }
        }
      }
      if (partner == m) continue;
      e.other = partner;
      e.displacementMm = best * 1e3;
      errors_.push_back(e);
      break;
    }
  }
}

inline const LabelError* LabelErrors::at(std::size_t k) const noexcept {
  const auto it = std::lower_bound(errors_.begin(), errors_.end(), k,
                                   [](const LabelError& e, std::size_t f) { return e.frame < f; });
  return it != errors_.end() && it->frame == k ? &*it : nullptr;
}

template <class S>
void LabelErrors::apply(std::size_t k, MarkerFrame<S, 62>& frame) const noexcept {
  const LabelError* e = at(k);
  if (e == nullptr) return;
  auto& a = frame.markers[e->marker].position;
  auto& b = frame.markers[e->other].position;
  switch (e->kind) {
    case LabelErrorKind::SwapInLimb:
    case LabelErrorKind::SwapAcrossLimbs: std::swap(a, b); break;
    case LabelErrorKind::Ghost: a = b; break;
    case LabelErrorKind::Jump: a += e->jump.cast<S>(); break;
  }
}

}  // namespace kiip::synth
