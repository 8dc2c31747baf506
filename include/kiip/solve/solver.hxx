// SPDX-License-Identifier: MIT
// Bodies of ActorSolver (solver.hpp). The frame path is solve(): fixed-size arrays only.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "kiip/solve/estimate_weight.hpp"
#include "kiip/solve/solver.hpp"
#include "kiip/solve/occlusion.hxx"

namespace kiip {

template <class S, class Topology, class Rotation>
ActorSolver<S, Topology, Rotation>::ActorSolver(const Calibration<S, Topology>& calibration,
                                                const SolveOptions& options) noexcept
    : calibration_(calibration), options_(options) {
  detail::checkRotationMethod<Rotation, S, limbPointCapacity<Topology>>();
  const Traits& topology = calibration_.topology;
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    outlierThreshold_[l] =
        std::max(static_cast<S>(options_.outlierFactor) * calibration_.typicalResidual[l],
                 static_cast<S>(options_.outlierFloorMm * 1e-3));
    labelLimits_[l].rms = outlierThreshold_[l];
    labelLimits_[l].marker =
        std::max(static_cast<S>(options_.labelResidualFactor) * calibration_.typicalResidual[l],
                 static_cast<S>(options_.labelResidualFloorMm * 1e-3));
    const int n = topology.limbMarkers[l];
    markerVariance_[l] = calibration_.typicalResidual[l] * calibration_.typicalResidual[l] *
                         static_cast<S>(n) / static_cast<S>(std::max(3 * n - 6, 1));
    // In units of (1 mm)^2 (skeleton_refine.hpp). The floor, 0.01 mm, only keeps a
    // noise-free calibration's weights finite; its markers then dominate every joint term.
    refineWeights_.marker[l] = static_cast<S>(
        1e-6 / std::max(static_cast<double>(markerVariance_[l]), 1e-10));
  }
  auto all_visible = [&](std::size_t limb) {
    Points points;
    points.size = topology.limbMarkers[limb];
    for (int i = 0; i < points.size; ++i) {
      const auto slot = static_cast<std::size_t>(i);
      points.reference[slot] =
          calibration_.markerTemplate[static_cast<std::size_t>(topology.markerOffset[limb] + i)];
      points.visible[slot] = true;
    }
    return points;
  };
  if constexpr (hasRotationReference<Rotation, S, limbPointCapacity<Topology>>) {
    for (std::size_t l = 0; l < topology.limbCount; ++l)
      references_[l] = Rotation::reference(all_visible(l));
  }
  for (std::size_t j = 0; j < topology.jointCount; ++j)
    refineWeights_.joint[j] =
        static_cast<S>(1.0 / (options_.refineJointSigmaMm * options_.refineJointSigmaMm));
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    const auto parent = static_cast<std::size_t>(topology.jointParent[j]);
    const auto child = static_cast<std::size_t>(topology.jointChild[j]);
    // The rotation method's own error with every marker visible. A method that fits only
    // some of them (TriangleRotation: the three spanning the largest triangle) can estimate a
    // joint better from another subset, so each joint estimate may leave one marker out of
    // its fit; a least-squares method never gains by that. The frame path's model of a
    // partial cluster (estimateWeight) is scaled by how far that model is off for this
    // method (1 for least squares, less for TriangleRotation).
    auto calibrate_weight = [&](std::size_t limb, const Vec3<S>& c, S& full, Mat3<S>& information,
                                S& factor, int& left_out) {
      Points all = all_visible(limb);
      auto fitted_variance = [&](Mat3<double>& covariance) {
        return fittedEstimateCovariance<Rotation>(all, c, covariance)
                   ? covariance.trace()
                   : std::numeric_limits<double>::infinity();
      };
      Mat3<double> fitted_covariance;
      const double fitted = fitted_variance(fitted_covariance);
      double best = fitted;
      Mat3<double> best_covariance = fitted_covariance;
      left_out = -1;
      if (all.size >= 4) {
        for (int m = 0; m < all.size; ++m) {
          all.visible[static_cast<std::size_t>(m)] = false;
          Mat3<double> candidate_covariance;
          const double candidate = fitted_variance(candidate_covariance);
          all.visible[static_cast<std::size_t>(m)] = true;
          // A clear gain only: rounding must not make a least-squares method drop a marker.
          if (candidate < 0.98 * best) {
            best = candidate;
            best_covariance = candidate_covariance;
            left_out = m;
          }
        }
      }
      const S modelled_weight = estimateWeight(all, c);
      const bool usable = std::isfinite(best) && best > 0.0 && std::isfinite(fitted) &&
                          modelled_weight > S(0);
      full = usable ? static_cast<S>(1.0 / best) : modelled_weight;
      factor = usable ? static_cast<S>(1.0 / (fitted * static_cast<double>(modelled_weight)))
                      : S(1);
      // Without a usable fitted model, estimateCovariance's (the fallback of `full` too).
      std::array<S, static_cast<std::size_t>(Points::capacity)> unit;
      unit.fill(S(1));
      Mat3<S> modelled;
      information = usable ? Mat3<S>(best_covariance.inverse().template cast<S>())
                    : estimateCovariance(all, unit, c, modelled) ? Mat3<S>(modelled.inverse())
                                                                 : Mat3<S>::Zero();
    };
    calibrate_weight(parent, calibration_.jointInParent[j], parentWeight_[j], parentInformation_[j],
                     parentFactor_[j], parentLeftOut_[j]);
    calibrate_weight(child, calibration_.jointInChild[j], childWeight_[j], childInformation_[j],
                     childFactor_[j], childLeftOut_[j]);
  }
}

template <class S, class Topology, class Rotation>
bool ActorSolver<S, Topology, Rotation>::acceptFit(std::size_t limb, Points& points,
                                                   RigidFit<S>& fit) const noexcept {
  if (!fit.ok()) return false;
  if (fit.rms <= outlierThreshold_[limb]) return true;
  // A jumped or swapped marker: try leaving each one out, keep the best consistent fit.
  if (points.visibleCount() < 4) return false;
  RigidFit<S> best;
  best.rms = std::numeric_limits<S>::max();
  int best_dropped = -1;
  for (int i = 0; i < points.size; ++i) {
    auto& visible = points.visible[static_cast<std::size_t>(i)];
    if (!visible) continue;
    visible = false;
    RigidFit<S> candidate;
    if (Rotation::fit(points, candidate) && candidate.rms < best.rms) {
      best = candidate;
      best_dropped = i;
    }
    visible = true;
  }
  if (best_dropped < 0 || best.rms > outlierThreshold_[limb]) return false;
  points.visible[static_cast<std::size_t>(best_dropped)] = false;
  fit = best;
  return true;
}

template <class S, class Topology, class Rotation>
S ActorSolver<S, Topology, Rotation>::weightFor(std::size_t joint, std::size_t limb,
                                                const Points& points,
                                                Mat3<S>* information) const noexcept {
  const Traits& topology = calibration_.topology;
  const bool parent = topology.jointParent[joint] == static_cast<int>(limb);
  if (points.size == topology.limbMarkers[limb] && points.visibleCount() == points.size) {
    if (information != nullptr)
      *information = parent ? parentInformation_[joint] : childInformation_[joint];
    return parent ? parentWeight_[joint] : childWeight_[joint];
  }
  // A partial cluster: estimateCovariance's model, scaled to the rotation method.
  std::array<S, static_cast<std::size_t>(Points::capacity)> unit;
  unit.fill(S(1));
  Mat3<S> covariance;
  const S factor = parent ? parentFactor_[joint] : childFactor_[joint];
  if (!estimateCovariance(points, unit,
                          parent ? calibration_.jointInParent[joint] : calibration_.jointInChild[joint],
                          covariance)) {
    if (information != nullptr) information->setZero();
    return S(0);
  }
  if (information != nullptr) *information = covariance.inverse() * factor;
  return (S(1) / covariance.trace()) * factor;
}

template <class S, class Topology, class Rotation>
void ActorSolver<S, Topology, Rotation>::checkLabels(const Frame& frame,
                                                     std::array<Points, limbCount>& points,
                                                     std::array<RigidFit<S>, limbCount>& fits,
                                                     std::array<bool, limbCount>& usable,
                                                     Pose& pose) const noexcept {
  const Traits& topology = calibration_.topology;
  auto gather = [&](std::size_t l, Points& out) {
    gatherLimbPoints<Topology, S>(topology, l, frame, calibration_.markerTemplate, out);
  };
  // 1. Each limb against its own template.
  int left_out = 0;
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    pose.limbLabels[l] = checkLimbLabels<Rotation>(points[l], fits[l], labelLimits_[l]);
    left_out += pose.limbLabels[l].check == LabelCheck::MarkerLeftOut ? 1 : 0;
  }
  // 2. A swap across two limbs: a marker left out of one, and one left out of (or the
  // rejection of) another, or one of a limb too short of markers to be checked, exchanged
  // back when both limbs are then whole and consistent.
  auto unchecked = [&](std::size_t l) {
    return fits[l].quality == FitQuality::TooFewPoints && points[l].visibleCount() == 2;
  };
  if (left_out >= 1) {
    Points observed_a, observed_b;
    for (std::size_t a = 0; a < topology.limbCount; ++a) {
      if (pose.limbLabels[a].check != LabelCheck::MarkerLeftOut) continue;
      gather(a, observed_a);
      for (std::size_t b = 0; b < topology.limbCount; ++b) {
        const LabelCheck other = pose.limbLabels[b].check;
        if (b == a || (other != LabelCheck::MarkerLeftOut && other != LabelCheck::Rejected &&
                       !(other == LabelCheck::Consistent && unchecked(b))))
          continue;
        gather(b, observed_b);
        bool undone = false;
        for (int slot = 0; slot < observed_b.size && !undone; ++slot) {
          if (other == LabelCheck::MarkerLeftOut && slot != pose.limbLabels[b].first) continue;
          undone = undoSwapAcrossLimbs<Rotation>(observed_a, pose.limbLabels[a].first, observed_b,
                                                 slot, labelLimits_[a], labelLimits_[b], points[a],
                                                 fits[a], points[b], fits[b]);
          if (undone) {
            pose.limbLabels[a] = {LabelCheck::SwapUndone, pose.limbLabels[a].first, -1,
                                  static_cast<int>(b)};
            pose.limbLabels[b] = {LabelCheck::SwapUndone, slot, -1, static_cast<int>(a)};
          }
        }
        if (undone) break;
      }
    }
  }
  // A rejected limb's markers are not trusted for anything this frame, the joint-aided
  // rescue fits of the solve included: its joints come from their other limbs.
  auto reject = [&](std::size_t l) {
    usable[l] = false;
    pose.limbLabels[l] = {LabelCheck::Rejected, -1, -1, -1};
    for (int i = 0; i < points[l].size; ++i) points[l].visible[static_cast<std::size_t>(i)] = false;
  };
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    usable[l] = fits[l].ok();
    if (pose.limbLabels[l].check == LabelCheck::Rejected) reject(l);
  }

  // 3. Each joint's two estimates against each other: what a limb's own markers cannot show
  // (a three-marker limb whose swapped or moved triangle is congruent to its template).
  const S factor2 = static_cast<S>(options_.jointAgreementFactor * options_.jointAgreementFactor);
  const S floor2 =
      static_cast<S>(options_.jointAgreementFloorMm * options_.jointAgreementFloorMm * 1e-6);
  auto disagree = [&](std::size_t j, const RigidFit<S>& parent_fit, const Points& parent_points,
                      const RigidFit<S>& child_fit, const Points& child_points) {
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto c = static_cast<std::size_t>(topology.jointChild[j]);
    const Vec3<S> difference = parent_fit.rotation * calibration_.jointInParent[j] +
                               parent_fit.translation - child_fit.rotation * calibration_.jointInChild[j] -
                               child_fit.translation;
    const S variance = markerVariance_[p] / weightFor(j, p, parent_points) +
                       markerVariance_[c] / weightFor(j, c, child_points);
    return difference.squaredNorm() > std::max(factor2 * variance, floor2);
  };
  std::array<bool, jointCount> disagrees{};
  std::array<int, limbCount> checked{}, disagreeing{}, visible{};
  bool any = false;
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto c = static_cast<std::size_t>(topology.jointChild[j]);
    if (!calibration_.jointCalibrated[j] || !usable[p] || !usable[c]) continue;
    ++checked[p];
    ++checked[c];
    if (disagree(j, fits[p], points[p], fits[c], points[c])) {
      disagrees[j] = true;
      ++disagreeing[p];
      ++disagreeing[c];
      any = true;
    }
  }
  if (!any) return;
  // The limbs of the disagreeing joints are repaired again from their markers as observed,
  // each candidate now also agreeing with every joint the limb shares with a usable limb (a
  // pelvis of four mirror-symmetric markers with one pair swapped is consistent with either
  // pair swapped back; only one agrees with the hips). The limb whose repair agrees is the
  // one that was wrong; where neither's does, blameOrder picks the one rejected.
  std::array<bool, limbCount> involved{};
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    if (!disagrees[j]) continue;
    involved[static_cast<std::size_t>(topology.jointParent[j])] = true;
    involved[static_cast<std::size_t>(topology.jointChild[j])] = true;
  }
  std::array<Points, limbCount> second_points;
  std::array<RigidFit<S>, limbCount> second_fits;
  std::array<LabelRepair, limbCount> second{};
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    visible[l] = points[l].visibleCount();
    if (!involved[l]) continue;
    gather(l, second_points[l]);
    auto agrees = [&](const Points& trial_points, const RigidFit<S>& trial_fit) {
      // A marker is left out only when it disagrees with where the others put it: a limb
      // must not drop a good marker to agree with a neighbour that is itself wrong.
      for (int i = 0; i < trial_points.size; ++i) {
        const auto slot = static_cast<std::size_t>(i);
        const auto m = static_cast<std::size_t>(topology.markerOffset[l] + i);
        if (trial_points.visible[slot] || !frame.markers[m].visible()) continue;
        const S predicted = (trial_fit.rotation * trial_points.reference[slot] +
                             trial_fit.translation - trial_points.observed[slot])
                                .norm();
        if (!(predicted > labelLimits_[l].marker)) return false;
      }
      for (std::size_t j = 0; j < topology.jointCount; ++j) {
        const auto p = static_cast<std::size_t>(topology.jointParent[j]);
        const auto c = static_cast<std::size_t>(topology.jointChild[j]);
        if (!calibration_.jointCalibrated[j] || (p != l && c != l)) continue;
        if (!usable[p == l ? c : p]) continue;
        const bool off = p == l ? disagree(j, trial_fit, trial_points, fits[c], points[c])
                                : disagree(j, fits[p], points[p], trial_fit, trial_points);
        if (off) return false;
      }
      return true;
    };
    second[l] = repairLimbLabels<Rotation>(second_points[l], second_fits[l], labelLimits_[l], agrees);
  }
  std::array<bool, limbCount> repair{}, rejected{};
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    if (!disagrees[j]) continue;
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto c = static_cast<std::size_t>(topology.jointChild[j]);
    const bool parent_agrees = second[p].check != LabelCheck::Rejected;
    const bool child_agrees = second[c].check != LabelCheck::Rejected;
    if (parent_agrees != child_agrees) {
      repair[parent_agrees ? p : c] = true;
      continue;
    }
    const int order = blameOrder(checked[p], disagreeing[p], visible[p], checked[c],
                                 disagreeing[c], visible[c]);
    auto& blamed = parent_agrees ? repair : rejected;
    if (order >= 0) blamed[p] = true;
    if (order <= 0) blamed[c] = true;
  }
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    if (repair[l]) {
      points[l] = second_points[l];
      fits[l] = second_fits[l];
      // Consistent as observed: its own check passed it too (or a wrong repair of it did
      // not); a repair says what it changed.
      if (second[l].check != LabelCheck::Consistent) pose.limbLabels[l] = second[l];
    } else if (rejected[l]) {
      reject(l);
    }
  }
}

template <class S, class Topology, class Rotation>
void ActorSolver<S, Topology, Rotation>::refine(const std::array<Points, limbCount>& points,
                                                std::array<RigidFit<S>, limbCount>& fits,
                                                const std::array<bool, limbCount>& usable,
                                                Pose& pose) const noexcept {
  const Traits& topology = calibration_.topology;
  std::array<bool, limbCount> active{};
  for (std::size_t l = 0; l < topology.limbCount; ++l)
    active[l] = usable[l] && points[l].visibleCount() >= options_.refineMinMarkers;
  if (kiip::refineSkeleton<S, Topology>(topology, calibration_, points, refineWeights_, active, fits,
                                  options_.refineIterations) < 0)
    return;  // a singular system: the unrefined solve stands
  // Only the joints the solve calculated are moved: the refinement changes where a joint
  // is, not whether it is known well enough to report.
  for (std::size_t order = 0; order < topology.jointCount; ++order) {
    const auto j = static_cast<std::size_t>(topology.jointOrder[order]);
    JointState<S>& joint = pose.joints[j];
    if (joint.quality != Quality::Calculated) continue;
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto c = static_cast<std::size_t>(topology.jointChild[j]);
    const Vec3<S> from_parent = fits[p].rotation * calibration_.jointInParent[j] + fits[p].translation;
    const Vec3<S> from_child = fits[c].rotation * calibration_.jointInChild[j] + fits[c].translation;
    Vec3<S> position;
    if (active[p] && active[c])
      position = S(0.5) * (from_parent + from_child);
    else if (active[p])
      position = from_parent;
    else if (active[c])
      position = from_child;
    else
      continue;
    joint.position = options_.refineKeepBoneLengths ? atBoneLength(j, position, pose) : position;
  }
}

template <class S, class Topology, class Rotation>
Vec3<S> ActorSolver<S, Topology, Rotation>::atBoneLength(std::size_t joint, const Vec3<S>& position,
                                                          const Pose& pose) const noexcept {
  const Traits& topology = calibration_.topology;
  const int grand = topology.proximalJoint[static_cast<std::size_t>(topology.jointParent[joint])];
  if (grand < 0 || pose.joints[static_cast<std::size_t>(grand)].quality != Quality::Calculated)
    return position;
  const Vec3<S>& from = pose.joints[static_cast<std::size_t>(grand)].position;
  const Vec3<S> direction = position - from;
  const S length = direction.norm();
  return length > S(1e-9) ? Vec3<S>(from + direction * (calibration_.boneLength[joint] / length)) : position;
}

template <class S, class Topology, class Rotation>
Status ActorSolver<S, Topology, Rotation>::solve(const Frame& frame,
                                                 Pose& pose) const noexcept {
  constexpr S nan = std::numeric_limits<S>::quiet_NaN();
  const Traits& topology = calibration_.topology;
  pose.time = frame.time;
  for (auto& joint : pose.joints) {
    joint.position.setConstant(nan);
    joint.quality = Quality::NotCalculated;
  }
  pose.limbLabels.fill(LabelRepair{});
  pose.jointLabels.fill(LabelCheck::Consistent);
  std::array<bool, limbCount> usable{};
  std::array<Quality, limbCount> limb_quality{};
  std::array<RigidFit<S>, limbCount> fits;
  std::array<Points, limbCount> points;
  limb_quality.fill(Quality::NotCalculated);

  if (frame.count != topology.markerCount) {
    for (auto& limb : pose.limbs) {
      limb.deltaRotation.setConstant(nan);
      limb.worldOrientation.setConstant(nan);
      limb.translation.setConstant(nan);
      limb.quality = Quality::Impossible;
      limb.visibleMarkers = 0;
      limb.residual = S(0);
    }
    return {StatusCode::InvalidInput, "frame does not carry the marker set's marker count"};
  }

  for (std::size_t l = 0; l < topology.limbCount; ++l)
    gatherLimbPoints<Topology, S>(topology, l, frame, calibration_.markerTemplate, points[l]);
  // A method that fits many limbs at once (SvdRotation) overlaps their iterations.
  fitLimbs<Rotation>(points, references_, fits);
  if (options_.checkLabels) {
    checkLabels(frame, points, fits, usable, pose);
  } else {
    for (std::size_t l = 0; l < topology.limbCount; ++l)
      usable[l] = acceptFit(l, points[l], fits[l]);
  }
  for (std::size_t l = 0; l < topology.limbCount; ++l)
    limb_quality[l] = usable[l]                                          ? Quality::Calculated
                      : pose.limbLabels[l].check == LabelCheck::Rejected ? Quality::Impossible
                      : fits[l].quality == FitQuality::TooFewPoints      ? Quality::NotCalculated
                                                                         : Quality::Impossible;
  for (std::size_t j = 0; j < topology.jointCount; ++j)
    pose.jointLabels[j] =
        worse(pose.limbLabels[static_cast<std::size_t>(topology.jointParent[j])].check,
              pose.limbLabels[static_cast<std::size_t>(topology.jointChild[j])].check);

  auto joint_in_limb = [&](std::size_t joint, std::size_t limb) -> const Vec3<S>& {
    return topology.jointParent[joint] == static_cast<int>(limb) ? calibration_.jointInParent[joint]
                                                                : calibration_.jointInChild[joint];
  };
  auto from_fit = [&](const RigidFit<S>& fit, std::size_t joint, std::size_t limb) {
    return Vec3<S>(fit.rotation * joint_in_limb(joint, limb) + fit.translation);
  };
  // A limb without three good markers: fit its visible markers together with the joints it touches
  // that are known without it (placed already, or estimated by the limb on their other side),
  // leaving out `excluded`, the joint being estimated. Joint points are less certain than markers:
  // `point_variance` returns each point's variance, in units of the marker variance, so that the
  // estimate's weight can be the fit's own error model (estimateVariance): a fit of two markers and
  // a joint has a short base and a long lever, and a single shared inflation factor let such
  // estimates through. A joint estimate also needs at least two markers of the limb's own
  // (docs/mathematics.md, "Limb rotation"); the limb's own transform, reported last, may come from
  // joints alone.
  std::array<S, jointCount> joint_variance{};
  auto rescue = [&](std::size_t limb, int excluded, int min_markers,
                    RescuePoints& rescue_points, RigidFit<S>& fit,
                    std::array<S, RescuePoints::capacity>& point_variance) {
    int n = 0;
    const Points& own = points[limb];
    for (int i = 0; i < own.size; ++i) {
      const auto slot = static_cast<std::size_t>(i);
      if (!own.visible[slot]) continue;
      rescue_points.reference[static_cast<std::size_t>(n)] = own.reference[slot];
      rescue_points.observed[static_cast<std::size_t>(n)] = own.observed[slot];
      rescue_points.visible[static_cast<std::size_t>(n)] = true;
      point_variance[static_cast<std::size_t>(n)] = S(1);
      ++n;
    }
    if (n < min_markers) return false;
    for (std::size_t a = 0; a < topology.jointCount; ++a) {
      const int parent = topology.jointParent[a];
      const int child = topology.jointChild[a];
      if (static_cast<int>(a) == excluded || (parent != static_cast<int>(limb) &&
                                              child != static_cast<int>(limb)))
        continue;
      const auto other = static_cast<std::size_t>(parent == static_cast<int>(limb) ? child : parent);
      Vec3<S> observed;
      S variance;
      if (pose.joints[a].quality == Quality::Calculated) {
        observed = pose.joints[a].position;
        variance = joint_variance[a];
      } else if (usable[other]) {
        observed = from_fit(fits[other], a, other);
        const S w = weightFor(a, other, points[other]);
        variance = w > S(0) ? S(1) / w : std::numeric_limits<S>::max();
      } else {
        continue;
      }
      rescue_points.reference[static_cast<std::size_t>(n)] = joint_in_limb(a, limb);
      rescue_points.observed[static_cast<std::size_t>(n)] = observed;
      rescue_points.visible[static_cast<std::size_t>(n)] = true;
      point_variance[static_cast<std::size_t>(n)] = variance;
      ++n;
    }
    rescue_points.size = n;
    return n >= 3 && Rotation::fit(rescue_points, fit) && fit.rms <= outlierThreshold_[limb];
  };

  RescuePoints rescue_points;
  RigidFit<S> rescue_fit;
  std::array<S, RescuePoints::capacity> rescue_variance{};
  for (std::size_t order = 0; order < topology.jointCount; ++order) {
    const auto j = static_cast<std::size_t>(topology.jointOrder[order]);
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto l = static_cast<std::size_t>(topology.jointChild[j]);
    if (!calibration_.jointCalibrated[j]) continue;  // never guessed: NotCalculated
    Vec3<S> sum = Vec3<S>::Zero();
    S total = S(0);
    // covarianceWeights: each estimate's information matrix in its limb's template axes, and
    // the rotation of the fit it came from.
    std::array<Mat3<S>, 2> information, rotation;
    std::array<Vec3<S>, 2> estimates_of;
    // Which limb gave each estimate, and whether `information` holds its matrix yet (the
    // full cluster's is computed only when something needs it).
    std::array<std::size_t, 2> estimated_by{};
    std::array<bool, 2> information_known{};
    bool held_back = false;
    // A limb with markers but too few to fit (maxConstrainedVarianceRatio); only then, or
    // with covarianceWeights, is each estimate's error model kept.
    auto short_of_markers = [&](std::size_t limb) {
      return !usable[limb] && limb_quality[limb] == Quality::NotCalculated &&
             points[limb].visibleCount() >= 1;
    };
    const bool may_constrain = options_.maxConstrainedVarianceRatio > 0.0 &&
                               (short_of_markers(p) || short_of_markers(l));
    const bool keep_models = options_.covarianceWeights || may_constrain;
    int estimates = 0;
    for (const std::size_t side : {p, l}) {
      const Vec3<S>& c = joint_in_limb(j, side);
      Vec3<S> estimate;
      S weight;
      // `local` null: not computed yet (the full cluster's, without covarianceWeights).
      auto keep_information = [&](const Mat3<S>* local, const RigidFit<S>& fit) {
        if (!keep_models) return;
        const auto e = static_cast<std::size_t>(estimates);
        if (local != nullptr) information[e] = *local;
        rotation[e] = fit.rotation;
        estimates_of[e] = estimate;
        estimated_by[e] = side;
        information_known[e] = local != nullptr;
      };
      const int left_out = side == p ? parentLeftOut_[j] : childLeftOut_[j];
      RigidFit<S> subset_fit;
      if (usable[side] && left_out >= 0 && points[side].visibleCount() == points[side].size &&
          [&] {
            Points subset = points[side];
            subset.visible[static_cast<std::size_t>(left_out)] = false;
            return Rotation::fit(subset, subset_fit);
          }()) {
        estimate = from_fit(subset_fit, j, side);
        weight = side == p ? parentWeight_[j] : childWeight_[j];
        keep_information(side == p ? &parentInformation_[j] : &childInformation_[j], subset_fit);
      } else if (usable[side]) {
        estimate = from_fit(fits[side], j, side);
        Mat3<S> local;
        weight = weightFor(j, side, points[side], options_.covarianceWeights ? &local : nullptr);
        keep_information(options_.covarianceWeights ? &local : nullptr, fits[side]);
      } else if (rescue(side, static_cast<int>(j), 2, rescue_points, rescue_fit,
                        rescue_variance)) {
        // Kept only when it is not much worse than this limb's estimate with every marker.
        Mat3<S> covariance;
        if (!estimateCovariance(rescue_points, rescue_variance, c, covariance)) continue;
        weight = S(1) / covariance.trace();
        const S full = side == p ? parentWeight_[j] : childWeight_[j];
        estimate = from_fit(rescue_fit, j, side);
        Mat3<S> information_of_rescue;
        if (keep_models) information_of_rescue = covariance.inverse();
        keep_information(&information_of_rescue, rescue_fit);
        if (!(weight * S(options_.maxRescueVarianceRatio) >= full)) {
          // Too uncertain alone; held back in case the other limb's markers can constrain it.
          held_back = held_back || estimates == 0;
          continue;
        }
      } else {
        continue;
      }
      weight = std::max(weight, S(1e-12));
      sum += weight * estimate;
      total += weight;
      ++estimates;
    }
    // The other limb with too few markers to fit, even with its other joints (a hand or a
    // foot with one or two of its three): each still puts the joint on a sphere, and the one
    // estimate (or one held back as too uncertain alone) is moved onto them by its own
    // information (docs/mathematics.md, "A limb with too few markers to fit").
    const std::size_t other = estimated_by[0] == p ? l : p;
    if (may_constrain && (estimates == 1 || (estimates == 0 && held_back)) &&
        short_of_markers(other)) {
      if (!information_known[0])
        (void)weightFor(j, estimated_by[0], points[estimated_by[0]], &information[0]);
      const Mat3<S> world = rotation[0] * information[0] * rotation[0].transpose();
      Vec3<S> constrained;
      Mat3<S> covariance;
      S misfit;
      if (constrainToMarkerDistances(points[other], joint_in_limb(j, other), world,
                                     estimates_of[0], constrained, covariance, misfit) &&
          misfit <= S(options_.outlierFactor * options_.outlierFactor) * markerVariance_[other] &&
          covariance.trace() * (parentWeight_[j] + childWeight_[j]) <=
              S(options_.maxConstrainedVarianceRatio)) {
        total = S(1) / covariance.trace();
        sum = total * constrained;
        estimates = 1;
      }
    }
    JointState<S>& joint = pose.joints[j];
    if (estimates == 0) {
      joint.quality = (limb_quality[p] == Quality::Impossible ||
                       limb_quality[l] == Quality::Impossible)
                          ? Quality::Impossible
                          : Quality::NotCalculated;
      continue;
    }
    // What is left may still be far less certain than the joint is with every marker seen
    // (a waist from three markers of the upper torso alone, the lower torso occluded).
    if (total * S(options_.maxJointVarianceRatio) < parentWeight_[j] + childWeight_[j]) continue;
    Vec3<S> position = sum / total;
    if (options_.covarianceWeights && estimates == 2) {
      Vec3<S> combined;
      if (combineByInformation(information[0], rotation[0], estimates_of[0], information[1],
                               rotation[1], estimates_of[1], combined))
        position = combined;
    }
    joint.position = options_.keepBoneLengths ? atBoneLength(j, position, pose) : position;
    joint.quality = Quality::Calculated;
    joint_variance[j] = S(1) / total;
  }

  // Limbs still without a transform: their markers and all their placed joints.
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    if (usable[l] || !rescue(l, -1, 0, rescue_points, rescue_fit, rescue_variance)) continue;
    fits[l] = rescue_fit;
    usable[l] = true;
    limb_quality[l] = Quality::Calculated;
  }

  if (options_.refineSkeleton) refine(points, fits, usable, pose);

  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    LimbState<S>& limb = pose.limbs[l];
    limb.quality = limb_quality[l];
    limb.length = calibration_.limbLength[l];
    int visible = 0;
    for (int i = 0; i < topology.limbMarkers[l]; ++i)
      visible += points[l].visible[static_cast<std::size_t>(i)] ? 1 : 0;
    limb.visibleMarkers = visible;
    if (usable[l]) {
      limb.deltaRotation = fits[l].rotation;
      limb.worldOrientation = fits[l].rotation * calibration_.anatomicalFrame[l];
      limb.translation = fits[l].translation;
      limb.residual = fits[l].rms;
    } else {
      limb.deltaRotation.setConstant(nan);
      limb.worldOrientation.setConstant(nan);
      limb.translation.setConstant(nan);
      limb.residual = S(0);
    }
  }
  return Status::ok();
}

}  // namespace kiip
