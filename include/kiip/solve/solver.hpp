// SPDX-License-Identifier: MIT
// The per-frame actor solve (docs/mathematics.md, "The per-frame solve"): rigid limb transforms,
// one joint estimate per adjacent limb weighted by its expected error, then a root-outwards walk
// that keeps every bone at its calibrated length. A limb with too few markers is fitted with the
// joints its neighbours place; one whose labels disagree with its template is repaired or
// rejected first (marker_consistency.hpp). Declarations; the bodies are in solver.hxx.
#pragma once

#include <array>
#include <cmath>

#include "kiip/calibration/calibration.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/core/status.hpp"
#include "kiip/fit/fit_limbs.hpp"
#include "kiip/fit/limb_points.hpp"
#include "kiip/solve/marker_consistency.hpp"
#include "kiip/solve/occlusion.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/solve/skeleton_refine.hpp"

namespace kiip {

struct SolveOptions {
  /// A limb whose fit residual exceeds outlierFactor × its calibrated typical residual (and
  /// outlierFloorMm) is treated as flipped or as carrying a jumped marker.
  double outlierFactor = 8.0;
  double outlierFloorMm = 2.0;
  /// A joint estimate from a limb fitted with the help of neighbouring joints (too few
  /// markers of its own) is used only while its expected variance is at most this many times
  /// that of the limb's estimate with every marker visible. Lower drops more joint-frames
  /// (NotCalculated) to keep the worst errors down: at 6, on the 15 synthetic actors of
  /// docs/accuracy.md with 10 % dropout and whole-limb occlusions, every joint stays within
  /// 10 mm with at least 99.64 % of joint-frames calculated (with maxJointVarianceRatio).
  double maxRescueVarianceRatio = 6.0;
  /// A joint is calculated only while the expected variance of its combined estimate is at
  /// most this many times its variance with every marker of both limbs visible; beyond it the
  /// joint is NotCalculated. One limb's complete cluster alone stays within it (at most 7.0 on
  /// FullBody's synthetic actors: a waist from the upper torso, the lower torso occluded); a
  /// three-marker upper torso alone (about 29, 5 mm RMS at 1 mm marker noise) does not.
  double maxJointVarianceRatio = 16.0;
  /// Combine a joint's estimates from its two limbs with their full 3 x 3 information
  /// matrices (each limb's error model, estimateCovariance, turned into the world by its
  /// fit) instead of one scalar weight each. A limb's estimate is poor across its lever arm
  /// and good along it, and the two limbs' lever arms point differently, so the matrices
  /// keep what each does well (docs/accuracy.md, "Covariance-weighted joints"). The gates
  /// above still use the scalar weights.
  bool covarianceWeights = false;
  /// A joint with one limb's estimate and the other limb left with markers too few to fit,
  /// even with its other joints (a hand or a foot with one or two of its three): the estimate
  /// moved onto the spheres those markers put the joint on, at its calibrated distance from
  /// each, by the estimate's own information matrix (constrainToMarkerDistances). Used while
  /// the constrained estimate's expected variance is at most this many times the joint's
  /// with every marker seen, and its misfit within outlierFactor of the marker noise; an
  /// estimate held back by maxRescueVarianceRatio may be used so too. At 8, on the harder
  /// actor with dropout and occlusions, the least-covered joint goes from 88.0 to 96.5 % of
  /// frames calculated and the generous actor's worst joint-frame stays under 8 mm (16
  /// covered more, at 9.7 mm; docs/accuracy.md, "A limb with too few markers"). 0: off.
  double maxConstrainedVarianceRatio = 8.0;
  /// Keep each bone at its calibrated length, walking from the root (docs/mathematics.md, step 5).
  bool keepBoneLengths = true;
  /// The per-frame marker consistency check (docs/accuracy.md, "Label errors"): a limb with
  /// a visible marker farther than labelResidualFactor × its calibrated typical residual
  /// (and labelResidualFloorMm) from its fitted template position is repaired, by undoing a
  /// swap of two labels or leaving one marker out, or rejected; ActorPose::limbLabels and
  /// jointLabels say which. Off: only a fit whose RMS exceeds the outlier limit above is
  /// retried without each marker in turn, the solve before the check.
  bool checkLabels = true;
  double labelResidualFactor = 5.0;
  double labelResidualFloorMm = 10.0;
  /// Then, where a joint's estimates from its two limbs lie farther apart than
  /// jointAgreementFactor × the expected SD of their difference (from each limb's typical
  /// residual and the estimates' weights), and jointAgreementFloorMm, the limb whose joints
  /// disagree most is rejected.
  double jointAgreementFactor = 4.0;
  double jointAgreementFloorMm = 30.0;
  /// The joint-constrained refinement (issue 12; skeleton_refine.hpp, docs/accuracy.md,
  /// "Joint-constrained refinement"). Off by default, so every figure without it is
  /// unchanged. On: after the steps above, a few Gauss-Newton steps over every fitted limb's
  /// pose at once minimise the markers' residuals (each limb's weighted by its calibrated
  /// marker noise) plus each joint's gap between its two limbs' estimates, weighted by
  /// 1 / refineJointSigmaMm²; the joints the solve calculated are then placed from the
  /// refined poses (the midpoint of their two limbs' estimates) and the limbs report the
  /// refined transforms. Which joints are Calculated does not change.
  bool refineSkeleton = false;
  /// Gauss-Newton steps at most (fewer once a step moves nothing by more than 1 nm). The
  /// independent fits start close: one step measured within 0.002 mm of three, at less than
  /// half their cost.
  int refineIterations = 1;
  /// The SD of a joint's gap between its two limbs' estimates that the model allows (mm per
  /// coordinate): calibration error and soft tissue. Small makes the joint nearly rigid;
  /// 0.1 and 0.01 measured alike and best at 1 mm marker noise, 0.3 within 1 %, 3 no gain
  /// (docs/accuracy.md, "Joint-constrained refinement").
  double refineJointSigmaMm = 0.1;
  /// A limb takes part with at least this many of its own visible markers (0: every limb
  /// with a transform, a limb fitted from its joints alone included, carried by its joint
  /// terms). With dropout and occlusions 0 measured best: 2 and 3 leave more error.
  int refineMinMarkers = 0;
  /// After the refinement, walk from the root again keeping each bone at its calibrated
  /// length (as keepBoneLengths does for the unrefined joints).
  bool refineKeepBoneLengths = false;

  /// Occlusion prediction (issue 12; docs/accuracy.md, "Occlusion"), through
  /// solve(frame, pose, history) only. Off at 0, the default, so every other figure is
  /// unchanged. Above 0: a limb left NotCalculated (no usable fit, not even from its joints)
  /// is held at its last measured rotation relative to its parent limb (the joint hierarchy,
  /// from the root outwards, so a chain of hidden limbs follows its first visible ancestor),
  /// hinged at its proximal joint and swung onto its distal joint where that is measured (two
  /// held limbs between measured joints are bent at their shared joint to span them); a
  /// NotCalculated joint of a held limb is placed from it. Such limbs and joints are
  /// Quality::Predicted, never Calculated. A limb is held for at most this many seconds
  /// after the last frame it and its parent were both Calculated; then it and its joints are
  /// NotCalculated again.
  double predictOccludedSeconds = 0.0;

  /// InvalidInput naming the first option out of range (factors and ratios positive, the
  /// floor not negative, none NaN; a ratio may be +inf, "no gate"), or Ok.
  [[nodiscard]] Status check() const noexcept {
    if (!(outlierFactor > 0.0) || !std::isfinite(outlierFactor))
      return {StatusCode::InvalidInput, "SolveOptions: outlierFactor must be positive and finite"};
    if (!(outlierFloorMm >= 0.0) || !std::isfinite(outlierFloorMm))
      return {StatusCode::InvalidInput, "SolveOptions: outlierFloorMm must be >= 0 and finite"};
    if (!(maxRescueVarianceRatio > 0.0))
      return {StatusCode::InvalidInput, "SolveOptions: maxRescueVarianceRatio must be positive"};
    if (!(maxJointVarianceRatio > 0.0))
      return {StatusCode::InvalidInput, "SolveOptions: maxJointVarianceRatio must be positive"};
    if (!(maxConstrainedVarianceRatio >= 0.0))
      return {StatusCode::InvalidInput,
              "SolveOptions: maxConstrainedVarianceRatio must be >= 0 (0: off)"};
    if (!(labelResidualFactor > 0.0) || !std::isfinite(labelResidualFactor))
      return {StatusCode::InvalidInput,
              "SolveOptions: labelResidualFactor must be positive and finite"};
    if (!(labelResidualFloorMm >= 0.0) || !std::isfinite(labelResidualFloorMm))
      return {StatusCode::InvalidInput, "SolveOptions: labelResidualFloorMm must be >= 0 and finite"};
    if (!(jointAgreementFactor > 0.0) || !std::isfinite(jointAgreementFactor))
      return {StatusCode::InvalidInput,
              "SolveOptions: jointAgreementFactor must be positive and finite"};
    if (!(jointAgreementFloorMm >= 0.0) || !std::isfinite(jointAgreementFloorMm))
      return {StatusCode::InvalidInput,
              "SolveOptions: jointAgreementFloorMm must be >= 0 and finite"};
    if (refineSkeleton && refineIterations < 1)
      return {StatusCode::InvalidInput, "SolveOptions: refineIterations must be at least 1"};
    if (!(refineJointSigmaMm > 0.0) || !std::isfinite(refineJointSigmaMm))
      return {StatusCode::InvalidInput,
              "SolveOptions: refineJointSigmaMm must be positive and finite"};
    if (refineMinMarkers < 0)
      return {StatusCode::InvalidInput, "SolveOptions: refineMinMarkers must be >= 0"};
    if (!(predictOccludedSeconds >= 0.0) || !std::isfinite(predictOccludedSeconds))
      return {StatusCode::InvalidInput,
              "SolveOptions: predictOccludedSeconds must be >= 0 and finite"};
    return Status::ok();
  }
};

/// Solves frames against a calibration. Construct once (set-up); solve() is the frame path.
/// \tparam Rotation a RotationMethod (SvdRotation, TriangleRotation or your own).
/// Class invariant: the calibration and the weights derived from it never change after
/// construction, so a bad frame cannot corrupt later ones.
template <class S, class Topology, class Rotation>
class ActorSolver {
 public:
  using Traits = TopologyTraitsOf<Topology>;
  using Frame = MarkerFrame<S, Traits::markerCapacity>;
  using Pose = ActorPose<S, Topology>;
  using History = OcclusionHistory<S, Topology>;
  /// Array sizes: the topology's counts, or a RuntimeTopology's capacities (the loops run
  /// to topology().limbCount and jointCount).
  static constexpr std::size_t limbCount = Traits::limbCapacity;
  static constexpr std::size_t jointCount = Traits::jointCapacity;

  explicit ActorSolver(const Calibration<S, Topology>& calibration,
                       const SolveOptions& options = {}) noexcept;

  /// Solves one frame into `pose`. Every limb and joint of `pose` is rewritten: a value not
  /// computed from this frame is flagged NotCalculated or Impossible, never left stale.
  /// Markers that are not Good or not finite count as not visible.
  /// \return Ok, or InvalidInput when the frame does not carry the marker set's count.
  ///   noexcept, no allocation, no system call.
  /// Never predicts: SolveOptions::predictOccludedSeconds needs the overload below.
  Status solve(const Frame& frame, Pose& pose) const noexcept;
  /// The same, remembering the last good motion in `history` (the caller's, one per take)
  /// and, with SolveOptions::predictOccludedSeconds above 0, predicting the limbs and joints
  /// that are occluded (Quality::Predicted). With the option at 0 it is solve(frame, pose).
  /// A pass over the solved pose, so the plain solve's code is untouched by it.
  Status solve(const Frame& frame, Pose& pose, History& history) const noexcept;

  [[nodiscard]] const Calibration<S, Topology>& calibration() const noexcept {
    return calibration_;
  }
  [[nodiscard]] const Traits& topology() const noexcept { return calibration_.topology; }

 private:
  using Points = LimbPointsOf<S, Topology>;
  /// A limb's markers plus every joint it touches: the points of a rescue fit.
  using RescuePoints = LimbPoints<S, Traits::limbMarkerCapacity + Traits::adjacentJointCapacity>;

  /// Whether limb `limb`'s fit can be used; a fit far above the limb's typical residual is
  /// retried without each marker in turn (a jumped or swapped marker).
  bool acceptFit(std::size_t limb, Points& points, RigidFit<S>& fit) const noexcept;
  /// The marker consistency check (marker_consistency.hpp) on the fitted limbs: repairs
  /// `points` and `fits`, sets `usable` and the pose's label flags.
  void checkLabels(const Frame& frame, std::array<Points, limbCount>& points,
                   std::array<RigidFit<S>, limbCount>& fits, std::array<bool, limbCount>& usable,
                   Pose& pose) const noexcept;
  /// The weight of limb `limb`'s estimate of joint `joint` from the markers in `points`;
  /// with `information`, also the same error model's information matrix (the inverse of its
  /// covariance, in the weight's units, the limb's template coordinates).
  S weightFor(std::size_t joint, std::size_t limb, const Points& points,
              Mat3<S>* information = nullptr) const noexcept;

  /// `position` of joint `joint` moved along the line from its limb's proximal joint to
  /// the calibrated bone length, when that joint is calculated (keepBoneLengths).
  Vec3<S> atBoneLength(std::size_t joint, const Vec3<S>& position, const Pose& pose) const noexcept;

  /// The joint-constrained refinement (SolveOptions::refineSkeleton) of the fitted limbs,
  /// then the calculated joints placed from the refined poses.
  void refine(const std::array<Points, limbCount>& points, std::array<RigidFit<S>, limbCount>& fits,
              const std::array<bool, limbCount>& usable, Pose& pose) const noexcept;

  /// SolveOptions::predictOccludedSeconds, on a solved pose: its NotCalculated limbs held
  /// from `history` (Predicted), their NotCalculated joints placed from them; then
  /// `history` updated from the limbs Calculated this frame.
  void predict(Pose& pose, History& history) const noexcept;

  /// The rotation method's per-limb set-up of the template (SvdRotation::Reference), when
  /// it has one.
  using References = RotationReferences<Rotation, S, limbPointCapacity<Topology>, limbCount>;

  Calibration<S, Topology> calibration_;
  References references_{};
  SolveOptions options_;
  std::array<S, limbCount> outlierThreshold_{};
  std::array<LabelLimits<S>, limbCount> labelLimits_{};
  /// Each limb's marker noise variance per coordinate, from its typical residual: a rigid
  /// fit of n markers leaves 3n - 6 of their 3n noise dimensions in the residual.
  std::array<S, limbCount> markerVariance_{};
  std::array<S, jointCount> parentWeight_{};  ///< estimate weights with every marker visible
  std::array<S, jointCount> childWeight_{};
  /// Their information matrices (SolveOptions::covarianceWeights), template coordinates.
  std::array<Mat3<S>, jointCount> parentInformation_{};
  std::array<Mat3<S>, jointCount> childInformation_{};
  /// estimateWeight's least-squares model against the rotation method's own error, with
  /// every marker visible (1 for SvdRotation, less for TriangleRotation).
  std::array<S, jointCount> parentFactor_{};
  std::array<S, jointCount> childFactor_{};
  /// The marker left out of the limb's fit for this joint's estimate when every marker is
  /// visible, because the method then estimates the joint better (-1: none).
  std::array<int, jointCount> parentLeftOut_{};
  std::array<int, jointCount> childLeftOut_{};
  /// The refinement's weights: each limb's markers and each joint's gap.
  SkeletonWeights<S, limbCount, jointCount> refineWeights_{};
};

}  // namespace kiip

#include "kiip/solve/solver.hxx"
