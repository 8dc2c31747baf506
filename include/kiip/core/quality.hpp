// SPDX-License-Identifier: MIT
// Quality flags of the original design: per marker (good / bad / unknown) and per solved
// limb or joint (calculated / not calculated / impossible, plus predicted through an
// occlusion when SolveOptions::predictOccludedSeconds is on), and what the per-frame marker
// consistency check found on a limb's labels (solve/marker_consistency.hpp).
#pragma once

#include <cstdint>
#include <string_view>

namespace kiip {

/// How far a marker sample can be trusted. Only Good markers with finite coordinates
/// take part in a solve.
enum class MarkerQuality : std::uint8_t { Good, Bad, Unknown };

/// Result of solving a limb or a joint in one frame.
/// - Calculated: solved from this frame's data.
/// - NotCalculated: not enough data this frame (occluded); the value is not meaningful.
/// - Impossible: the data were present but inconsistent (degenerate, rejected as a flip).
/// - Predicted: not measured this frame; held from the limb's last measured pose relative to
///   its parent limb (SolveOptions::predictOccludedSeconds, off by default). A guess, never
///   to be taken for a measurement: everything that asks `== Calculated` treats it as
///   unknown. Last in the list so the integer values of the others (host outputs) stay put.
enum class Quality : std::uint8_t { Calculated, NotCalculated, Impossible, Predicted };

/// What the per-frame marker consistency check did with a limb's labels this frame; a joint
/// carries the more severe of its two limbs'. Beside Quality, not part of it: a limb whose
/// marker was left out is still Calculated, from its other markers.
/// - Consistent: every visible marker agrees with the limb's rigid template.
/// - MarkerLeftOut: one marker disagreed (a jump, or another limb's marker under its label)
///   and the limb was solved without it.
/// - SwapUndone: two of the limb's labels were exchanged; the solve exchanged them back.
/// - Rejected: the markers disagree and no single repair explains it; the limb is
///   Impossible and its joints come from their other limbs.
enum class LabelCheck : std::uint8_t { Consistent, MarkerLeftOut, SwapUndone, Rejected };

/// The more severe of two checks (Rejected > SwapUndone > MarkerLeftOut > Consistent).
constexpr LabelCheck worse(LabelCheck a, LabelCheck b) noexcept { return a < b ? b : a; }

constexpr std::string_view toString(MarkerQuality q) noexcept {
  switch (q) {
    case MarkerQuality::Good: return "good";
    case MarkerQuality::Bad: return "bad";
    case MarkerQuality::Unknown: return "unknown";
  }
  return "?";
}

constexpr std::string_view toString(Quality q) noexcept {
  switch (q) {
    case Quality::Calculated: return "calculated";
    case Quality::NotCalculated: return "not calculated";
    case Quality::Impossible: return "impossible";
    case Quality::Predicted: return "predicted";
  }
  return "?";
}

constexpr std::string_view toString(LabelCheck c) noexcept {
  switch (c) {
    case LabelCheck::Consistent: return "consistent";
    case LabelCheck::MarkerLeftOut: return "marker left out";
    case LabelCheck::SwapUndone: return "swap undone";
    case LabelCheck::Rejected: return "rejected";
  }
  return "?";
}

}  // namespace kiip
