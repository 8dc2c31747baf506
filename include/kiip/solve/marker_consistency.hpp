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
  int second = -1;  ///< SwapUndone: the other slot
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
  if (!Rotation::fit(points, fit) || !(fit.rms <= limits.rms)) return false;
  const Residuals<S> r = residualsOf(points, fit);
  if (!(r.largest <= limits.marker)) return false;
  const int dof = 3 * points.visibleCount() - 6;
  score = r.sumSquares / static_cast<S>(std::max(dof, 1));
  return true;
}

}  // namespace detail

/// Checks limb `points` against `fit`, its fit with every visible marker. Consistent: both
/// untouched. Otherwise it tries undoing each exchange of two visible labels and, with four
/// or more visible markers, leaving each one out; the consistent candidate (a swap undone
/// before a marker left out, then the smallest residual per degree of freedom) is applied to `points` (the two observations exchanged
/// back, or the marker made not visible) and its fit stored in `fit`. With none, Rejected:
/// `points` and `fit` are untouched and the caller must not use the fit.
/// A fit that failed for lack of points is Consistent (nothing to check); a degenerate one
/// is repaired like an inconsistent one (a ghost can make a cluster collinear).
/// Cost: one pass over the residuals when consistent; otherwise at most n(n-1)/2 + n extra
/// fits (10 for a four-marker limb). noexcept, no allocation.
template <class Rotation, class S, int N>
LabelRepair checkLimbLabels(LimbPoints<S, N>& points, RigidFit<S>& fit,
                            const LabelLimits<S>& limits) noexcept {
  if (fit.quality == FitQuality::TooFewPoints) return {};
  if (fit.ok() && fit.rms <= limits.rms &&
      detail::residualsOf(points, fit).largest <= limits.marker)
    return {};

  LabelRepair best{LabelCheck::Rejected, -1, -1};
  RigidFit<S> best_fit;
  S best_score = S(0);
  RigidFit<S> candidate;
  S score = S(0);
  // Undoing a swap keeps every marker, so it wins over leaving one out whenever it is
  // consistent: where three of a limb's markers are symmetric (two on opposite sides of the
  // bone, one between them), swapping the pair and leaving the fourth out is consistent too,
  // with the limb turned half a revolution.
  auto consider = [&](LabelCheck check, int first, int second) {
    if (!detail::fitCandidate<Rotation>(points, limits, candidate, score)) return;
    if (best.check == LabelCheck::SwapUndone && check == LabelCheck::MarkerLeftOut) return;
    if (best.check == check && !(score < best_score)) return;
    best = {check, first, second};
    best_fit = candidate;
    best_score = score;
  };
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

/// The second half of the check, for what a limb's own markers cannot show (three markers
/// whose swapped or moved triangle is congruent to the template: a jump that turns one marker
/// about the line through the other two): where a joint's two estimates, one per limb,
/// disagree, the limb to blame is the one whose joints disagree most, as a share of its
/// joints checked, then in number, then the one with fewer visible markers. `checked` and
/// `disagreeing` count per limb; `blamed` is set for each limb blamed (never cleared).
template <class Traits, std::size_t L, std::size_t J>
void blameDisagreeingLimbs(const Traits& topology, const std::array<bool, J>& disagrees,
                           const std::array<int, L>& checked, const std::array<int, L>& disagreeing,
                           const std::array<int, L>& visible, std::array<bool, L>& blamed) noexcept {
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    if (!disagrees[j]) continue;
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto c = static_cast<std::size_t>(topology.jointChild[j]);
    // Shares compared without division: disagreeing[p] / checked[p] vs disagreeing[c] / checked[c].
    const int share = disagreeing[p] * checked[c] - disagreeing[c] * checked[p];
    const int count = disagreeing[p] - disagreeing[c];
    const int fewer = visible[c] - visible[p];
    const int order = share != 0 ? share : count != 0 ? count : fewer;
    if (order >= 0) blamed[p] = true;
    if (order <= 0) blamed[c] = true;
  }
}

}  // namespace kiip
