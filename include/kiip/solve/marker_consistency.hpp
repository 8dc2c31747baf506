// SPDX-License-Identifier: MIT
// The per-frame marker consistency check, between a limb's rigid fit and the joint estimates
// that use it: a limb whose markers disagree with its template (two labels swapped, another
// limb's marker under one label, a jumped marker) is repaired or rejected in that frame.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

#include "kiip/core/quality.hpp"
#include "kiip/rotation/concept.hpp"

namespace kiip {

/// One limb's consistency limits: a visible marker farther than `marker` from its fitted
/// template position, or a fit RMS above `rms`, makes the limb inconsistent (metres).
template <class S>
struct LabelLimits {
  S marker = S(0);
  S rms = S(0);
};

/// What checkLimbLabels found, and which slots of the limb's points it changed.
struct LabelRepair {
  LabelCheck check = LabelCheck::Consistent;
  int first = -1;   ///< MarkerLeftOut: the slot left out; SwapUndone: the first slot exchanged
  int second = -1;  ///< SwapUndone: the other slot, or -1 for a swap across limbs
  int otherLimb = -1;  ///< a swap across limbs: the other limb (its slot is in its own repair)
};

namespace detail {

/// The largest distance of a visible point from where `fit` puts its reference, and the sum
/// of the squared distances.
template <class S>
struct Residuals {
  S largest = S(0);
  S sumSquares = S(0);
};

template <class S, int N>
Residuals<S> residualsOf(const LimbPoints<S, N>& points, const RigidFit<S>& fit) noexcept {
  Residuals<S> out;
  S largest2 = S(0);
  for (int i = 0; i < points.size; ++i) {
    const auto slot = static_cast<std::size_t>(i);
    if (!points.visible[slot]) continue;
    const S d2 =
        (fit.rotation * points.reference[slot] + fit.translation - points.observed[slot])
            .squaredNorm();
    out.sumSquares += d2;
    largest2 = std::max(largest2, d2);
  }
  out.largest = std::sqrt(largest2);
  return out;
}

/// A candidate repair, fitted: whether it is consistent, and its residual per degree of
/// freedom (3 per point less the 6 of the rigid motion), which ranks a repair that keeps
/// every marker fairly against one that leaves a marker out.
template <class Rotation, class S, int N>
bool fitCandidate(const LimbPoints<S, N>& points, const LabelLimits<S>& limits,
                  RigidFit<S>& fit, S& score) noexcept {
  if (points.visibleCount() < 3 || !Rotation::fit(points, fit) || !(fit.rms <= limits.rms))
    return false;
  const Residuals<S> r = residualsOf(points, fit);
  if (!(r.largest <= limits.marker)) return false;
  const int dof = 3 * points.visibleCount() - 6;
  score = r.sumSquares / static_cast<S>(std::max(dof, 1));
  return true;
}

/// Whether the observed distance of visible slots `a` and `b` differs from their template
/// distance by more than `limits.marker`: what is left to check of fewer than three markers.
template <class S, int N>
bool distanceOff(const LimbPoints<S, N>& points, std::size_t a, std::size_t b,
                 const LabelLimits<S>& limits) noexcept {
  const S observed = (points.observed[a] - points.observed[b]).norm();
  const S reference = (points.reference[a] - points.reference[b]).norm();
  return !(std::abs(observed - reference) <= limits.marker);
}

/// The slots of the visible points; false unless exactly K are visible.
template <std::size_t K, class S, int N>
bool visibleSlots(const LimbPoints<S, N>& points, std::array<std::size_t, K>& slot) noexcept {
  std::size_t n = 0;
  // Bounded by N too: a copy's size is not known to the compiler to be within it.
  for (int i = 0; i < points.size && i < N; ++i) {
    if (!points.visible[static_cast<std::size_t>(i)]) continue;
    if (n == K) return false;
    slot[n++] = static_cast<std::size_t>(i);
  }
  return n == K;
}

/// Two visible markers whose distance agrees with the template (a limb too short of markers
/// to fit, which can be checked no further).
template <class S, int N>
bool pairConsistent(const LimbPoints<S, N>& points, const LabelLimits<S>& limits) noexcept {
  std::array<std::size_t, 2> slot{};
  return visibleSlots(points, slot) && !distanceOff(points, slot[0], slot[1], limits);
}

}  // namespace detail

/// Tries the repairs of limb `points` whose markers disagree: as observed, undoing each
/// exchange of two visible labels and, with four or more visible markers, leaving each one
/// out. A candidate must be consistent with `limits` and pass `accept(points, fit)` (the
/// joint cross-check uses it; pass one that returns true otherwise). The best one (as
/// observed, then a swap undone, then a marker left out, each by the smallest residual per
/// degree of freedom) is applied to `points` and its fit stored in `fit`; with none,
/// Rejected, and `points` and `fit` are untouched. Undoing a swap keeps every marker, so it
/// wins over leaving one out: where three of a limb's markers are symmetric (two on opposite
/// sides of the bone, one between them), swapping the pair and leaving the fourth out is
/// consistent too, with the limb turned half a revolution.
/// Cost: at most 1 + n(n-1)/2 + n fits (11 for a four-marker limb). noexcept, no allocation.
template <class Rotation, class S, int N, class Accept>
LabelRepair repairLimbLabels(LimbPoints<S, N>& points, RigidFit<S>& fit,
                             const LabelLimits<S>& limits, Accept&& accept) noexcept {
  LabelRepair best{LabelCheck::Rejected, -1, -1, -1};
  RigidFit<S> best_fit;
  S best_score = S(0);
  RigidFit<S> candidate;
  S score = S(0);
  auto rank = [](LabelCheck c) {
    return c == LabelCheck::Consistent ? 0 : c == LabelCheck::SwapUndone ? 1 : 2;
  };
  auto consider = [&](LabelCheck check, int first, int second) {
    if (best.check != LabelCheck::Rejected && rank(check) > rank(best.check)) return;
    if (!detail::fitCandidate<Rotation>(points, limits, candidate, score)) return;
    if (best.check == check && !(score < best_score)) return;
    if (!accept(static_cast<const LimbPoints<S, N>&>(points), static_cast<const RigidFit<S>&>(candidate)))
      return;
    best = {check, first, second, -1};
    best_fit = candidate;
    best_score = score;
  };
  consider(LabelCheck::Consistent, -1, -1);
  for (int i = 0; i < points.size; ++i) {
    const auto a = static_cast<std::size_t>(i);
    if (!points.visible[a]) continue;
    for (int j = i + 1; j < points.size; ++j) {
      const auto b = static_cast<std::size_t>(j);
      if (!points.visible[b]) continue;
      std::swap(points.observed[a], points.observed[b]);
      consider(LabelCheck::SwapUndone, i, j);
      std::swap(points.observed[a], points.observed[b]);
    }
  }
  if (points.visibleCount() >= 4) {
    for (int i = 0; i < points.size; ++i) {
      const auto a = static_cast<std::size_t>(i);
      if (!points.visible[a]) continue;
      points.visible[a] = false;
      consider(LabelCheck::MarkerLeftOut, i, -1);
      points.visible[a] = true;
    }
  }
  if (best.check == LabelCheck::SwapUndone)
    std::swap(points.observed[static_cast<std::size_t>(best.first)],
              points.observed[static_cast<std::size_t>(best.second)]);
  else if (best.check == LabelCheck::MarkerLeftOut)
    points.visible[static_cast<std::size_t>(best.first)] = false;
  if (best.check != LabelCheck::Rejected) fit = best_fit;
  return best;
}

/// A limb of exactly three visible markers that no repair makes consistent: the marker with
/// a distance to the other two that disagrees with the template while their own distance
/// agrees (a jump, or another limb's marker under its label), found by the distances alone
/// since two markers cannot be fitted. Applied only when exactly one marker is such:
/// it is hidden in `points`, `fit` is left TooFewPoints, and the two left still place the
/// limb's joints on spheres (docs/mathematics.md, "A limb with too few markers to fit").
/// A distance is off when it differs from the template's by more than `limits.marker`.
template <class S, int N>
LabelRepair leaveOutByDistances(LimbPoints<S, N>& points, RigidFit<S>& fit,
                                const LabelLimits<S>& limits) noexcept {
  std::array<std::size_t, 3> slot{};
  if (!detail::visibleSlots(points, slot)) return {LabelCheck::Rejected, -1, -1, -1};
  auto off = [&](std::size_t a, std::size_t b) { return detail::distanceOff(points, a, b, limits); };
  int found = -1, candidates = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t a = slot[(k + 1) % 3], b = slot[(k + 2) % 3];
    if (off(a, b) || !(off(slot[k], a) || off(slot[k], b))) continue;
    found = static_cast<int>(slot[k]);
    ++candidates;
  }
  if (candidates != 1) return {LabelCheck::Rejected, -1, -1, -1};
  points.visible[static_cast<std::size_t>(found)] = false;
  fit = RigidFit<S>{};
  return {LabelCheck::MarkerLeftOut, found, -1, -1};
}

/// Checks limb `points` against `fit`, its fit with every visible marker: Consistent, both
/// untouched, when every visible marker lies within `limits`; otherwise repairLimbLabels,
/// and for three markers that no repair fits, leaveOutByDistances.
/// A fit that failed for lack of points is Consistent (nothing to check); a degenerate one
/// is repaired like an inconsistent one (a ghost can make a cluster collinear).
/// Cost: one pass over the residuals when consistent. noexcept, no allocation.
template <class Rotation, class S, int N>
LabelRepair checkLimbLabels(LimbPoints<S, N>& points, RigidFit<S>& fit,
                            const LabelLimits<S>& limits) noexcept {
  if (fit.quality == FitQuality::TooFewPoints) return {};
  if (fit.ok() && fit.rms <= limits.rms &&
      detail::residualsOf(points, fit).largest <= limits.marker)
    return {};
  const LabelRepair repair = repairLimbLabels<Rotation>(
      points, fit, limits, [](const LimbPoints<S, N>&, const RigidFit<S>&) { return true; });
  return repair.check == LabelCheck::Rejected ? leaveOutByDistances(points, fit, limits) : repair;
}

/// A swap across two limbs undone: limb `a`'s marker `slot_a`, which its check left out,
/// exchanged with limb `b`'s marker `slot_b` (left out of `b` too, `b` rejected, or `b` too
/// short of markers to be checked), as observed in `observed_a` and `observed_b`, the limbs'
/// points as gathered. Applied to `a` and `b` (points and fits) only when both limbs are then
/// consistent with every marker; a `b` of two visible markers, by their distance (its fit is
/// then TooFewPoints).
template <class Rotation, class S, int N>
bool undoSwapAcrossLimbs(const LimbPoints<S, N>& observed_a, int slot_a,
                         const LimbPoints<S, N>& observed_b, int slot_b,
                         const LabelLimits<S>& limits_a, const LabelLimits<S>& limits_b,
                         LimbPoints<S, N>& a, RigidFit<S>& fit_a, LimbPoints<S, N>& b,
                         RigidFit<S>& fit_b) noexcept {
  const auto sa = static_cast<std::size_t>(slot_a), sb = static_cast<std::size_t>(slot_b);
  if (!observed_a.visible[sa] || !observed_b.visible[sb]) return false;
  LimbPoints<S, N> trial_a = observed_a, trial_b = observed_b;
  std::swap(trial_a.observed[sa], trial_b.observed[sb]);
  RigidFit<S> candidate_a, candidate_b;
  S score = S(0);
  if (!detail::fitCandidate<Rotation>(trial_a, limits_a, candidate_a, score)) return false;
  if (observed_b.visibleCount() >= 3 ? !detail::fitCandidate<Rotation>(trial_b, limits_b, candidate_b, score)
                                  : !detail::pairConsistent(trial_b, limits_b))
    return false;
  a = trial_a;
  b = trial_b;
  fit_a = candidate_a;
  fit_b = candidate_b;
  return true;
}

/// Which limb of a joint whose two estimates disagree to blame when neither limb's markers
/// can be repaired to agree (three markers whose moved triangle is congruent to the template:
/// a jump that turns one marker about the line through the other two): the one whose joints
/// disagree most, as a share of its joints checked, then in number, then the one with fewer
/// visible markers. Per limb: joints `checked`, of them `disagreeing`, markers `visible`.
/// \return > 0 the parent, < 0 the child, 0 both.
inline int blameOrder(int checked_parent, int disagreeing_parent, int visible_parent,
                      int checked_child, int disagreeing_child, int visible_child) noexcept {
  // Shares compared without division.
  const int share = disagreeing_parent * checked_child - disagreeing_child * checked_parent;
  if (share != 0) return share;
  if (disagreeing_parent != disagreeing_child) return disagreeing_parent - disagreeing_child;
  return visible_child - visible_parent;
}

}  // namespace kiip
