// SPDX-License-Identifier: MIT
// The retargeter's model and state (docs/retargeting.md), pinocchio's Model/Data split:
// RetargetModel binds one actor's calibration to a shared CharacterModel and is read-only
// after construction; RetargetState is one take's frame state (held limbs, pelvis, feet).
// One CharacterModel serves any number of actors, one RetargetModel any number of takes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/calibration/calibration.hpp"
#include "kiip/config.hpp"
#include "kiip/core/quality.hpp"
#include "kiip/core/shortest_arc.hpp"
#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"
#include "kiip/retarget/actor_rig.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/character_model.hpp"
#include "kiip/retarget/character_pose.hpp"
#include "kiip/retarget/foot_contact.hpp"
#include "kiip/retarget/foot_phase.hpp"
#include "kiip/retarget/swing_twist.hpp"
#include "kiip/retarget/two_bone_ik.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/topology/presets.hpp"

namespace kiip::retarget {

struct FootPlantingOptions {
  bool enabled = true;
  /// The gait phases from the actor's foot (retarget/foot_phase.hpp): heel pivot (the
  /// character's heel is pinned), flat (the ankle), toe pivot (the ball of the foot).
  FootPhaseOptions phases;
  /// The older whole-foot detector on the actor's ankle (low and slow), kept for hosts
  /// that tuned it; used only with `ankleContact`.
  FootContactOptions contact;
  bool ankleContact = false;
  double blendInSeconds = 0.03;  ///< pinning blends in over this long (the pin starts where the foot is)
  double blendOutSeconds = 0.1;  ///< and out over this long, back to the free foot
  /// Near full stretch a knee swings far for a small change of reach (a leg at 99 % of its
  /// length moves its knee ~7 mm per mm of reach), so a pinned leg the character holds
  /// nearly straight keeps the reach it has and the hips move instead: fully from
  /// `straightLegReach` of its length, blending in from `straightLegReach - 0.03`.
  /// Above 1: never move the hips.
  double straightLegReach = 0.98;
  /// Knee damping near full extension (soft IK): a pinned leg asked for more than
  /// (1 - softReach) of its length gets a reach that approaches its length smoothly and
  /// never attains it, the foot lifting rather than sliding; so noise in a nearly straight
  /// leg's reach does not flick the knee. 0: off.
  double softReach = 0.03;
  double softBlendSeconds = 0.25;  ///< the soft reach comes in (and goes) over this long
};

struct RetargetOptions {
  /// Fraction of the upper arm's (forearm's) twist about its bone that its roll joint takes.
  double upperArmRollShare = 0.5;
  double forearmRollShare = 0.5;
  double actorFloorHeight = 0.0;      ///< metres, Kiip's y of the floor the actor stands on
  double characterFloorHeight = 0.0;  ///< character units, y of the character's floor
  /// The floor under the character's rest pose (character units, its own up axis after
  /// alignment); NaN: its lowest joint or End Site. Sets the rest clearance of the feet and
  /// so the leg length that scales the root.
  double characterRestFloor = std::numeric_limits<double>::quiet_NaN();
  FootPlantingOptions footPlanting;

  /// InvalidInput naming the first option out of range (roll shares in [0, 1], floors
  /// finite, the rest floor finite or NaN, blend times and contact thresholds >= 0 and
  /// finite, the straight-leg reach positive), or Ok.
  [[nodiscard]] Status check() const noexcept {
    auto share = [](double v) { return v >= 0.0 && v <= 1.0; };
    auto time = [](double v) { return v >= 0.0 && std::isfinite(v); };
    if (!share(upperArmRollShare) || !share(forearmRollShare))
      return {StatusCode::InvalidInput, "RetargetOptions: the roll shares must be in [0, 1]"};
    if (!std::isfinite(actorFloorHeight) || !std::isfinite(characterFloorHeight) ||
        std::isinf(characterRestFloor))
      return {StatusCode::InvalidInput,
              "RetargetOptions: the floor heights must be finite (characterRestFloor: or NaN)"};
    const FootPlantingOptions& p = footPlanting;
    if (!time(p.blendInSeconds) || !time(p.blendOutSeconds) || !(p.straightLegReach > 0.0) ||
        !(p.softReach >= 0.0 && p.softReach < 0.5) || !time(p.softBlendSeconds) ||
        !p.phases.valid())
      return {StatusCode::InvalidInput,
              "RetargetOptions: footPlanting's blend times must be >= 0 and finite, "
              "straightLegReach positive, softReach in [0, 0.5), phases' thresholds >= 0 "
              "(window 2-16, exitFactor >= 1)"};
    const FootContactOptions& c = p.contact;
    if (!std::isfinite(c.enterHeight) || !std::isfinite(c.exitHeight) || !time(c.enterSpeed) ||
        !time(c.exitSpeed) || !time(c.minContactSeconds) || !time(c.speedSmoothingSeconds))
      return {StatusCode::InvalidInput,
              "RetargetOptions: footPlanting.contact's heights must be finite, its speeds and "
              "times >= 0 and finite"};
    return Status::ok();
  }
};

namespace detail {

/// Columns: left, up, forward (= left x up), an orthonormal right-handed frame.
inline Mat3d bodyFrame(Vec3d up, Vec3d left) noexcept {
  if (!(up.norm() > 1e-12)) up = Vec3d::UnitY();
  up.normalize();
  left -= left.dot(up) * up;
  if (!(left.norm() > 1e-9)) left = up.unitOrthogonal();
  left.normalize();
  Mat3d frame;
  frame.col(0) = left;
  frame.col(1) = up;
  frame.col(2) = left.cross(up);
  return frame;
}

}  // namespace detail

/// One take's frame state for a RetargetModel (pinocchio's Data): the last solved value of
/// each limb (held while a limb is lost), the pelvis, and each foot's contact and pin. Made by
/// RetargetModel::makeState(); fixed-size, so copying or resetting it never allocates.
template <class S, class Topology = FullBody>
struct RetargetState {
  using Traits = TopologyTraits<Topology>;
  struct Foot {
    bool contact = false;
    FootPhase phase = FootPhase::Swing;
    S planting = S(0);
    S softness = S(0);                ///< how far the soft reach applies (<= planting)
    Vec3<S> pin = Vec3<S>::Zero();    ///< where the ankle is pinned (horizontally)
    Vec3<S> point = Vec3<S>::Zero();  ///< the pinned point of the foot (heel, ankle or ball)
    int pinned = 0;                   ///< which: 0 ankle, 1 heel, 2 ball
    Vec3<S> shown = Vec3<S>::Zero();  ///< the ankle's planted target last frame
    double lastTime = 0.0;
    bool hasTime = false;
  };
  std::array<Mat3<S>, Traits::limbCount> limbDelta{};
  std::array<Quat<S>, Traits::limbCount> limbQuat{};
  std::array<bool, Traits::limbCount> limbFresh{};
  Vec3<S> pelvis = Vec3<S>::Zero();
  std::array<Foot, 2> feet{};
  std::array<FootContactDetector, 2> detectors{};
  std::array<FootPhaseDetector, 2> phases{};
};

/// Retargets an actor solved on `Topology` (FullBody names) onto a Character: the set-up
/// half, bound to one actor's calibration; the take's state is a RetargetState.
///
/// **Rest alignment (once).** First a rotation G turns the character's up axis (thighs to
/// shoulders) and facing (from its left-right axis through hips and shoulders) onto the
/// actor's base pose. Then for each limb bone (clavicle, upper arm, forearm, thigh, shin)
/// the minimal rotation A_b that turns the character's rest bone direction onto the
/// actor's base-pose bone direction; hands and feet take their parent bone's A_b, torso
/// and head bones none (they keep their own rest shape, e.g. a curved spine).
///
/// **Each frame.** W_b = R_l A_b G W_b,rest for a bone driven by actor limb l (R_l its
/// rotation from the base pose); spine joints take slerp(R_lower_torso, R_upper_torso, k/m)
/// (k-th of m joints up to and including the chest), neck joints likewise from the upper
/// torso to the head, so chest and head take the actor's orientation exactly; joints without
/// a role keep their rest pose relative to their parent; local = W_parent⁻¹ W. The pelvis
/// (midpoint of the thighs) follows the actor's pelvis scaled by character leg length /
/// actor leg length above the floor.
///
/// Class invariant: everything derived from the character and the calibration is fixed at
/// construction and never changes; retarget() writes only the RetargetState it is given
/// (the hold and foot-planting state), so a bad frame cannot corrupt later ones, and one
/// model may serve several takes (each its own state) on several threads at once.
template <class S, class Topology = FullBody>
class RetargetModel {
 public:
  using Rig = ActorRig<Topology>;
  using Pose = ActorPose<S, Topology>;
  using Traits = TopologyTraits<Topology>;
  using State = RetargetState<S, Topology>;

  /// Set-up: binds the shared character model to one actor's calibration and aligns it.
  template <class CalibrationScalar>
  RetargetModel(std::shared_ptr<const CharacterModel> character,
                const Calibration<CalibrationScalar, Topology>& calibration,
                const RetargetOptions& options = {})
      : model_(std::move(character)), options_(options), rig_(calibration) {
    if (!model_) fail("retargeter: no character model");
    for (std::size_t m = 0; m < Traits::markerCount; ++m)
      marker_template_[m] = calibration.markerTemplate[m].template cast<double>();
    // The noise of one coordinate of a foot point: a rigid fit of n markers leaves an RMS
    // residual of sigma sqrt((3n - 6) / n) per marker.
    double noise = 0.0;
    for (std::size_t s = 0; s < 2; ++s) {
      const auto n = static_cast<double>(Traits::limbMarkers[Rig::foot[s]]);
      const double residual = static_cast<double>(calibration.typicalResidual[Rig::foot[s]]);
      if (n >= 3.0 && std::isfinite(residual))
        noise = std::max(noise, residual * std::sqrt(n / (3.0 * n - 6.0 + 1e-9)));
    }
    actor_noise_ = noise;
    setUp();
  }
  /// Set-up: a model of its own for `character` (kiip::fail on a broken one).
  template <class CalibrationScalar>
  RetargetModel(const Character& character,
                const Calibration<CalibrationScalar, Topology>& calibration,
                const RetargetOptions& options = {})
      : RetargetModel(makeCharacterModel(character), calibration, options) {}

  /// An output pose sized for this character (set-up: allocates).
  [[nodiscard]] CharacterPose<S> makePose() const { return CharacterPose<S>(joint_count_); }
  /// A fresh take's state (as after reset()).
  [[nodiscard]] State makeState() const noexcept {
    State state;
    reset(state);
    return state;
  }
  [[nodiscard]] const Character& character() const noexcept { return model_->character(); }
  [[nodiscard]] const std::shared_ptr<const CharacterModel>& characterModel() const noexcept {
    return model_;
  }
  [[nodiscard]] const RetargetOptions& options() const noexcept { return options_; }
  /// Character leg length / actor leg length: the root's scale (character units per metre).
  [[nodiscard]] double scale() const noexcept { return scale_; }
  /// G: the rotation that turned the character's rest pose to face as the actor does.
  [[nodiscard]] const Mat3d& restAlignment() const noexcept { return alignment_; }
  /// The character's rest pose after alignment: world rotation and position of joint j.
  [[nodiscard]] const Mat3d& alignedRestRotation(std::size_t j) const { return rest_world_rot_[j]; }
  [[nodiscard]] const Vec3d& alignedRestPosition(std::size_t j) const { return rest_world_pos_[j]; }

  /// Forgets held orientations and foot contacts (a new take).
  void reset(State& state) const noexcept {
    for (auto& d : state.limbDelta) d.setIdentity();
    for (auto& q : state.limbQuat) q.setIdentity();
    state.limbFresh.fill(false);
    state.pelvis = rig_.basePelvis().template cast<S>();
    for (auto& f : state.feet) f = typename State::Foot{};
    for (auto& d : state.detectors) d = FootContactDetector(options_.footPlanting.contact);
    for (auto& d : state.phases) d = FootPhaseDetector(options_.footPlanting.phases, actor_noise_);
  }
  /// The per-coordinate noise of the actor's foot points the phase thresholds use (metres):
  /// FootPhaseOptions::noise, or from the calibration's foot fit residual.
  [[nodiscard]] double actorFootNoise() const noexcept {
    return options_.footPlanting.phases.noise > 0.0 ? options_.footPlanting.phases.noise
                                                    : actor_noise_;
  }
  /// The floor under the character (its units, after alignment) and each foot's ankle
  /// height above it when the actor stands in its base pose.
  [[nodiscard]] double restFloor() const noexcept { return rest_floor_; }
  [[nodiscard]] double ankleClearance(std::size_t side) const noexcept {
    return static_cast<double>(legs_[side].ankleClearance);
  }

  /// The frame path: the character's pose for one solved actor frame. `out` must come from
  /// makePose(), `state` from makeState() (one per take). noexcept, no allocation.
  void retarget(const Pose& pose, State& state, CharacterPose<S>& out) const noexcept {
    out.time = pose.time;
    for (std::size_t l = 0; l < Traits::limbCount; ++l) {
      state.limbFresh[l] = pose.limbs[l].quality == Quality::Calculated &&
                       pose.limbs[l].deltaRotation.allFinite();
      if (state.limbFresh[l]) {
        state.limbDelta[l] = pose.limbs[l].deltaRotation;
        state.limbQuat[l] = Quat<S>(state.limbDelta[l]).normalized();
      }
    }
    const auto& hip_l = pose.joints[Rig::hipJoint[0]];
    const auto& hip_r = pose.joints[Rig::hipJoint[1]];
    const bool pelvis_fresh =
        hip_l.quality == Quality::Calculated && hip_r.quality == Quality::Calculated;
    if (pelvis_fresh) state.pelvis = S(0.5) * (hip_l.position + hip_r.position);

    // World rotations, root outwards.
    for (std::size_t j = 0; j < joint_count_; ++j) {
      const Drive& d = drive_[j];
      const int parent = character().joints[j].parent;
      bool fresh = true;
      switch (d.kind) {
        case Kind::Rest:
          if (parent < 0) {
            out.worldRotation[j] = root_rest_rot_;
          } else {
            const auto p = static_cast<std::size_t>(parent);
            out.worldRotation[j] = out.worldRotation[p] * rest_local_rot_[j];
            fresh = out.quality[p] == Quality::Calculated;
          }
          break;
        case Kind::Limb: {
          fresh = state.limbFresh[d.limb];
          Mat3<S> delta = state.limbDelta[d.limb];
          if (d.twistShare != S(0)) {
            fresh = fresh && state.limbFresh[d.otherLimb];
            const Quat<S> relative = state.limbQuat[d.otherLimb].conjugate() * state.limbQuat[d.limb];
            const S theta = twistAngle(relative, d.axis);
            delta = delta * twistRotation(d.axis, -d.twistShare * theta).toRotationMatrix();
          }
          out.worldRotation[j] = delta * target_[j];
          break;
        }
        case Kind::Chain: {
          fresh = state.limbFresh[d.limb] && state.limbFresh[d.otherLimb];
          const Quat<S> q = state.limbQuat[d.limb].slerp(d.fraction, state.limbQuat[d.otherLimb]);
          out.worldRotation[j] = q.toRotationMatrix() * target_[j];
          break;
        }
      }
      out.quality[j] = fresh ? Quality::Calculated : Quality::NotCalculated;
    }
    if (hips_ >= 0)
      out.quality[static_cast<std::size_t>(hips_)] =
          (pelvis_fresh && state.limbFresh[Rig::lowerTorso]) ? Quality::Calculated
                                                         : Quality::NotCalculated;
    placeJoints(state, out);
    if (options_.footPlanting.enabled) plantFeet(pose, state, out);
    for (std::size_t j = 0; j < joint_count_; ++j) {
      const int parent = character().joints[j].parent;
      if (parent < 0) {
        out.localRotation[j] = out.worldRotation[j];
        out.localTranslation[j] = out.worldPosition[j];
        continue;
      }
      const auto p = static_cast<std::size_t>(parent);
      out.localRotation[j] = out.worldRotation[p].transpose() * out.worldRotation[j];
      out.localTranslation[j] =
          out.worldRotation[p].transpose() * (out.worldPosition[j] - out.worldPosition[p]);
    }
  }

 private:
  enum class Kind : std::uint8_t { Rest, Limb, Chain };
  /// How one character joint is driven. Limb: by `limb`, minus `twistShare` of its twist
  /// about `axis` relative to `otherLimb` (the bone's parent limb). Chain: slerp from `limb`
  /// to `otherLimb` (the chain's two ends) by `fraction`.
  struct Drive {
    Kind kind = Kind::Rest;
    std::size_t limb = 0;
    std::size_t otherLimb = 0;
    S fraction = S(0);
    S twistShare = S(0);
    Vec3<S> axis = Vec3<S>::UnitX();
  };
  /// Foot planting per side: character joints, the points that must stay above the floor
  /// (in the ankle's frame, with their rest clearance), and the planting state.
  struct Leg {
    int thigh = -1, knee = -1, ankle = -1;
    std::array<Vec3<S>, 4> points{};
    std::array<S, 4> clearance{};
    int pointCount = 0;
    S actorAnkleHeight = S(0);
    Vec3<S> kneeForward = Vec3<S>::UnitZ();  ///< the facing direction, in the shin's frame
    Vec3<S> heel = Vec3<S>::Zero();  ///< the character's heel and ball, in the ankle's frame
    Vec3<S> ball = Vec3<S>::Zero();
    S ankleClearance = S(0);         ///< the ankle above the floor, base pose
    std::array<Vec3d, 2> actorPoint{};  ///< the actor's heel and ball from its ankle, base pose
    std::array<double, 2> actorHeight{};  ///< their base-pose heights
  };

  [[nodiscard]] int role(SkeletonRole r) const noexcept { return character().findRole(r); }

  void setUp() {
    joint_count_ = character().size();
    const std::vector<Eigen::Isometry3d>& rest = model_->restWorld();
    auto restPos = [&](int j) { return rest[static_cast<std::size_t>(j)].translation(); };

    // G: the character's body frame onto the actor's.
    Vec3d up_c = Vec3d::UnitY(), left_c = Vec3d::UnitX();
    {
      const int sh_l = role(SkeletonRole::ShoulderLeft), sh_r = role(SkeletonRole::ShoulderRight);
      const int th_l = role(SkeletonRole::HipLeft), th_r = role(SkeletonRole::HipRight);
      const int hips = role(SkeletonRole::Hips), head = role(SkeletonRole::Head);
      const int chest = role(SkeletonRole::Chest);
      const bool arms = sh_l >= 0 && sh_r >= 0, legs = th_l >= 0 && th_r >= 0;
      const Vec3d low = legs ? Vec3d(0.5 * (restPos(th_l) + restPos(th_r)))
                             : (hips >= 0 ? Vec3d(restPos(hips)) : Vec3d(restPos(0)));
      if (arms)
        up_c = 0.5 * (restPos(sh_l) + restPos(sh_r)) - low;
      else if (head >= 0)
        up_c = restPos(head) - low;
      else if (chest >= 0)
        up_c = restPos(chest) - low;
      Vec3d left = Vec3d::Zero();
      if (arms) left += restPos(sh_l) - restPos(sh_r);
      if (legs) left += restPos(th_l) - restPos(th_r);
      if (left.norm() > 0.0) left_c = left;
    }
    const auto& b = rig_.base;
    const Vec3d up_a = 0.5 * (b[Rig::shoulderJoint[0]] + b[Rig::shoulderJoint[1]]) -
                       rig_.basePelvis();
    const Vec3d left_a = (b[Rig::shoulderJoint[0]] - b[Rig::shoulderJoint[1]]) +
                         (b[Rig::hipJoint[0]] - b[Rig::hipJoint[1]]);
    alignment_ = detail::bodyFrame(up_a, left_a) * detail::bodyFrame(up_c, left_c).transpose();

    rest_world_rot_.resize(joint_count_);
    rest_world_pos_.resize(joint_count_);
    for (std::size_t j = 0; j < joint_count_; ++j) {
      rest_world_rot_[j] = alignment_ * rest[j].linear();
      rest_world_pos_[j] = alignment_ * rest[j].translation();
    }
    rest_local_rot_.resize(joint_count_);
    offset_.resize(joint_count_);
    for (std::size_t j = 0; j < joint_count_; ++j) {
      rest_local_rot_[j] = character().joints[j].rotation.template cast<S>();
      offset_[j] = character().joints[j].offset.template cast<S>();
    }
    root_rest_rot_ = rest_world_rot_[0].cast<S>();
    root_rest_pos_ = rest_world_pos_[0].cast<S>();

    // A_b per bone, and how each joint is driven.
    std::vector<Mat3d> align(joint_count_, Mat3d::Identity());
    drive_.assign(joint_count_, Drive{});
    auto bone = [&](SkeletonRole from, SkeletonRole to, const Vec3d& actor_direction) -> Mat3d {
      const int a = role(from), c = role(to);
      if (a < 0 || c < 0 || !character().isAncestor(a, c)) return Mat3d::Identity();
      const Vec3d mine = rest_world_pos_[static_cast<std::size_t>(c)] -
                         rest_world_pos_[static_cast<std::size_t>(a)];
      if (!(mine.norm() > 0.0) || !(actor_direction.norm() > 0.0)) return Mat3d::Identity();
      return shortestArc<double>(mine, actor_direction).toRotationMatrix();
    };
    auto drive = [&](int j, std::size_t limb, const Mat3d& a) {
      if (j < 0) return;
      const auto i = static_cast<std::size_t>(j);
      drive_[i].kind = Kind::Limb;
      drive_[i].limb = limb;
      align[i] = a;
    };
    using R = SidedRoles;
    drive(role(SkeletonRole::Hips), Rig::lowerTorso, Mat3d::Identity());
    for (std::size_t s = 0; s < 2; ++s) {
      const Mat3d clavicle = bone(R::clavicle[s], R::shoulder[s],
                                  b[Rig::shoulderJoint[s]] - b[Rig::sternoclavicularJoint[s]]);
      const Mat3d upper_arm =
          bone(R::shoulder[s], R::elbow[s], b[Rig::elbowJoint[s]] - b[Rig::shoulderJoint[s]]);
      const Mat3d forearm =
          bone(R::elbow[s], R::wrist[s], b[Rig::wristJoint[s]] - b[Rig::elbowJoint[s]]);
      const Mat3d thigh =
          bone(R::hip[s], R::knee[s], b[Rig::kneeJoint[s]] - b[Rig::hipJoint[s]]);
      const Mat3d shin =
          bone(R::knee[s], R::ankle[s], b[Rig::ankleJoint[s]] - b[Rig::kneeJoint[s]]);
      drive(role(R::clavicle[s]), Rig::clavicle[s], clavicle);
      drive(role(R::shoulder[s]), Rig::upperArm[s], upper_arm);
      drive(role(R::elbow[s]), Rig::lowerArm[s], forearm);
      drive(role(R::wrist[s]), Rig::hand[s], forearm);
      drive(role(R::hip[s]), Rig::upperLeg[s], thigh);
      drive(role(R::knee[s]), Rig::lowerLeg[s], shin);
      drive(role(R::ankle[s]), Rig::foot[s], shin);
      shareTwist(R::shoulder[s], R::upperArmRoll[s], R::elbow[s], Rig::upperArm[s],
                 Rig::clavicle[s], b[Rig::elbowJoint[s]] - b[Rig::shoulderJoint[s]],
                 options_.upperArmRollShare, upper_arm, align);
      shareTwist(R::elbow[s], R::forearmRoll[s], R::wrist[s], Rig::lowerArm[s],
                 Rig::upperArm[s], b[Rig::wristJoint[s]] - b[Rig::elbowJoint[s]],
                 options_.forearmRollShare, forearm, align);
    }
    chain(SkeletonRole::Spine, SkeletonRole::Chest, Rig::lowerTorso, Rig::upperTorso);
    chain(SkeletonRole::Neck, SkeletonRole::Head, Rig::upperTorso, Rig::head);

    target_.resize(joint_count_);
    for (std::size_t j = 0; j < joint_count_; ++j)
      target_[j] = (align[j] * rest_world_rot_[j]).cast<S>();

    // The root: the pelvis point follows the actor's, scaled by leg length above the floor.
    hips_ = role(SkeletonRole::Hips);
    double rest_floor = rest_world_pos_[0].y();
    for (std::size_t j = 0; j < joint_count_; ++j) {
      rest_floor = std::min(rest_floor, rest_world_pos_[j].y());
      if (character().joints[j].hasEnd)
        rest_floor = std::min(
            rest_floor, (rest_world_pos_[j] + rest_world_rot_[j] * character().joints[j].endOffset).y());
    }
    const bool given_floor = std::isfinite(options_.characterRestFloor);
    if (given_floor) rest_floor = options_.characterRestFloor;
    // The floor from the feet as they stand when the actor does (its base pose, every limb
    // delta the identity, so each foot turned by its shin's alignment): the lowest point of
    // each foot is on the floor, and the ankle's height above it is the leg's last part. A
    // character whose rest feet point down or up (toes, heels) neither floats nor sinks.
    std::array<double, 2> ankle_clearance{-1.0, -1.0};
    std::array<std::array<Vec3d, 4>, 2> foot_local{};
    std::array<int, 2> foot_points{0, 0};
    for (std::size_t s = 0; s < 2; ++s) {
      const int t = role(R::hip[s]), k = role(R::knee[s]), a = role(R::ankle[s]);
      if (t < 0 || k < 0 || a < 0) continue;
      const auto ai = static_cast<std::size_t>(a);
      auto add = [&](const Vec3d& world) {
        if (foot_points[s] >= 4) return;
        foot_local[s][static_cast<std::size_t>(foot_points[s]++)] =
            rest_world_rot_[ai].transpose() * (world - rest_world_pos_[ai]);
      };
      add(rest_world_pos_[ai]);
      const int toe = role(R::toe[s]);
      if (toe >= 0 && character().isAncestor(a, toe)) {
        const auto ti = static_cast<std::size_t>(toe);
        add(rest_world_pos_[ti]);
        if (character().joints[ti].hasEnd)
          add(rest_world_pos_[ti] + rest_world_rot_[ti] * character().joints[ti].endOffset);
      } else if (character().joints[ai].hasEnd) {
        add(rest_world_pos_[ai] + rest_world_rot_[ai] * character().joints[ai].endOffset);
      }
      const Mat3d standing = align[ai] * rest_world_rot_[ai];
      double lowest = 0.0;
      for (int i = 0; i < foot_points[s]; ++i)
        lowest = std::min(lowest, (standing * foot_local[s][static_cast<std::size_t>(i)]).y());
      if (!given_floor && -lowest > 0.0) ankle_clearance[s] = -lowest;
    }
    const int th_l = role(SkeletonRole::HipLeft), th_r = role(SkeletonRole::HipRight);
    const Vec3d pelvis_c = th_l >= 0 && th_r >= 0
                               ? Vec3d(0.5 * (rest_world_pos_[static_cast<std::size_t>(th_l)] +
                                              rest_world_pos_[static_cast<std::size_t>(th_r)]))
                               : (hips_ >= 0 ? rest_world_pos_[static_cast<std::size_t>(hips_)]
                                             : rest_world_pos_[0]);
    double leg_c = 0.0;
    int legs = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      const int t = role(R::hip[s]), k = role(R::knee[s]), a = role(R::ankle[s]);
      if (t < 0 || k < 0 || a < 0) continue;
      const Vec3d& pt = rest_world_pos_[static_cast<std::size_t>(t)];
      const Vec3d& pk = rest_world_pos_[static_cast<std::size_t>(k)];
      const Vec3d& pa = rest_world_pos_[static_cast<std::size_t>(a)];
      leg_c += (pk - pt).norm() + (pa - pk).norm() +
               (ankle_clearance[s] >= 0.0 ? ankle_clearance[s] : pa.y() - rest_floor);
      ++legs;
    }
    const double leg_a = rig_.legLength(options_.actorFloorHeight);
    if (legs > 0 && leg_a > 0.0) {
      scale_ = (leg_c / legs) / leg_a;
    } else {
      const double height_a = rig_.basePelvis().y() - options_.actorFloorHeight;
      scale_ = height_a > 0.0 && pelvis_c.y() > rest_floor ? (pelvis_c.y() - rest_floor) / height_a
                                                          : 1.0;
    }
    rest_floor_ = rest_floor;
    if (!(scale_ > 0.0) || !std::isfinite(scale_))
      fail("retargeter: cannot scale the root (the character's legs have no length)");
    hips_offset_ = hips_ >= 0
                       ? Vec3<S>((rest_world_pos_[static_cast<std::size_t>(hips_)] - pelvis_c).cast<S>())
                       : Vec3<S>::Zero();

    // Foot planting: the ankle and the points of the foot that must stay above the floor.
    for (std::size_t s = 0; s < 2; ++s) {
      Leg& leg = legs_[s];
      leg.thigh = role(R::hip[s]);
      leg.knee = role(R::knee[s]);
      leg.ankle = role(R::ankle[s]);
      leg.pointCount = 0;
      leg.actorAnkleHeight = static_cast<S>(b[Rig::ankleJoint[s]].y());
      if (leg.thigh < 0 || leg.knee < 0 || leg.ankle < 0 ||
          !character().isAncestor(leg.thigh, leg.knee) || !character().isAncestor(leg.knee, leg.ankle)) {
        leg.ankle = -1;
        continue;
      }
      const auto a = static_cast<std::size_t>(leg.ankle);
      // After alignment the character faces +z, as the actor does.
      const auto knee = static_cast<std::size_t>(leg.knee);
      leg.kneeForward =
          ((align[knee] * rest_world_rot_[knee]).transpose() * Vec3d::UnitZ()).cast<S>();
      const Mat3d standing = align[a] * rest_world_rot_[a];
      const bool from_feet = ankle_clearance[s] >= 0.0;
      const double ankle_up = from_feet ? ankle_clearance[s] : rest_world_pos_[a].y() - rest_floor;
      leg.ankleClearance = static_cast<S>(ankle_up);
      auto addPoint = [&](const Vec3d& local) {
        if (leg.pointCount >= 4) return;
        const auto i = static_cast<std::size_t>(leg.pointCount++);
        leg.points[i] = local.cast<S>();
        leg.clearance[i] = static_cast<S>(
            from_feet ? ankle_up + (standing * local).y()
                      : (rest_world_pos_[a] + rest_world_rot_[a] * local).y() - rest_floor);
      };
      for (int i = 0; i < foot_points[s]; ++i) addPoint(foot_local[s][static_cast<std::size_t>(i)]);
      // The heel: under the ankle on the sole of the standing foot; the ball: the toe joint
      // (or the foot's end), else the heel.
      const Vec3d heel = standing.transpose() * Vec3d(0.0, -ankle_up, 0.0);
      leg.heel = heel.cast<S>();
      leg.ball = foot_points[s] > 1 ? foot_local[s][1].cast<S>() : leg.heel;
      addPoint(heel);
      // The actor's heel and ball: its foot markers furthest back and forward in the base
      // pose, from its ankle,
      const Vec3d forward = detail::bodyFrame(up_a, left_a).col(2);
      const std::size_t foot_limb = Rig::foot[s];
      const auto first = static_cast<std::size_t>(Traits::markerOffset[foot_limb]);
      const auto count = static_cast<std::size_t>(Traits::limbMarkers[foot_limb]);
      const Vec3d ankle_a = b[Rig::ankleJoint[s]];
      Vec3d back = ankle_a, front = ankle_a;
      for (std::size_t m = first; m < first + count; ++m) {
        const Vec3d p = marker_template_[m];
        if ((p - ankle_a).dot(forward) < (back - ankle_a).dot(forward)) back = p;
        if ((p - ankle_a).dot(forward) > (front - ankle_a).dot(forward)) front = p;
      }
      // On the sole: under those markers, on the actor's floor (Kiip's y up). The heel pivots about the
      // sole under it and the foot rolls over the sole under its ball, so these points stay
      // put during the pivots where the markers above them swing.
      back.y() = front.y() = options_.actorFloorHeight;
      leg.actorPoint = {back - ankle_a, front - ankle_a};
      leg.actorHeight = {back.y(), front.y()};
    }
  }

  /// A roll joint shares `share` of its bone's twist (relative to the bone's parent limb):
  /// on the chain (the next joint lies under it), the bone keeps 1 - share and the roll
  /// joint adds the rest; off the chain, the roll joint turns back by 1 - share.
  void shareTwist(SkeletonRole bone_role, SkeletonRole roll_role, SkeletonRole next_role,
                  std::size_t limb, std::size_t parent_limb, const Vec3d& actor_axis,
                  double share, const Mat3d& bone_alignment, std::vector<Mat3d>& align) {
    const int bone_joint = role(bone_role), roll = role(roll_role), next = role(next_role);
    if (bone_joint < 0 || roll < 0 || !character().isAncestor(bone_joint, roll)) return;
    if (!(actor_axis.norm() > 0.0)) return;
    const Vec3<S> axis = actor_axis.normalized().cast<S>();
    const bool on_chain = next >= 0 && character().isAncestor(roll, next);
    const auto r = static_cast<std::size_t>(roll);
    drive_[r].kind = Kind::Limb;
    drive_[r].limb = limb;
    drive_[r].otherLimb = parent_limb;
    drive_[r].axis = axis;
    align[r] = bone_alignment;
    if (on_chain) {
      Drive& owner = drive_[static_cast<std::size_t>(bone_joint)];
      owner.twistShare = static_cast<S>(share);
      owner.otherLimb = parent_limb;
      owner.axis = axis;
      drive_[r].twistShare = S(0);
    } else {
      drive_[r].twistShare = static_cast<S>(1.0 - share);
    }
  }

  /// Spine (neck) joints k = 1..n take slerp(from, to, k / m), m = n + 1 with a chest (head)
  /// that takes `to` itself; without one, the last chain joint does (m = n).
  void chain(SkeletonRole link, SkeletonRole end, std::size_t from, std::size_t to) {
    const std::vector<int> links = character().findAll(link);
    const int last = role(end);
    const std::size_t m = links.size() + (last >= 0 ? 1 : 0);
    for (std::size_t k = 0; k < links.size(); ++k) {
      Drive& d = drive_[static_cast<std::size_t>(links[k])];
      d.kind = Kind::Chain;
      d.limb = from;
      d.otherLimb = to;
      d.fraction = static_cast<S>(static_cast<double>(k + 1) / static_cast<double>(m));
    }
    if (last >= 0) {
      Drive& d = drive_[static_cast<std::size_t>(last)];
      d.kind = Kind::Limb;
      d.limb = to;
    }
  }

  /// World positions from the world rotations, root outwards; the hips from the scaled
  /// pelvis.
  /// World positions from the rotations, the hips `drop` (character units) below the
  /// scaled actor's pelvis.
  void placeJoints(const State& state, CharacterPose<S>& out, S drop = S(0)) const noexcept {
    const S up_actor = static_cast<S>(options_.actorFloorHeight);
    const S up_character = static_cast<S>(options_.characterFloorHeight);
    Vec3<S> pelvis = state.pelvis;
    pelvis.y() -= up_actor;
    pelvis *= static_cast<S>(scale_);
    pelvis.y() += up_character - drop;
    for (std::size_t j = 0; j < joint_count_; ++j) {
      const int parent = character().joints[j].parent;
      if (static_cast<int>(j) == hips_) {
        out.worldPosition[j] = pelvis + state.limbDelta[Rig::lowerTorso] * hips_offset_;
      } else if (parent < 0) {
        out.worldPosition[j] = root_rest_pos_;
      } else {
        const auto p = static_cast<std::size_t>(parent);
        out.worldPosition[j] = out.worldPosition[p] + out.worldRotation[p] * offset_[j];
      }
    }
  }

  /// Keeps each foot above the floor and pinned while the actor's foot is on the floor: by
  /// its heel in the heel pivot, its ankle while flat, its ball in the toe pivot (the pinned
  /// point holds its place along the floor; its height follows the free foot), moving the
  /// hips where a pinned leg is nearly straight (FootPlantingOptions::straightLegReach) and
  /// easing the reach of a nearly straight leg (softReach).
  void plantFeet(const Pose& pose, State& state, CharacterPose<S>& out) const noexcept {
    const S floor = static_cast<S>(options_.characterFloorHeight);
    const FootPlantingOptions& o = options_.footPlanting;
    // Per side: the pin, and the hips' drop (negative: a rise) that keeps a nearly straight
    // leg's reach, weighted by how far planting has blended in and how straight the leg is,
    // so it comes and goes smoothly; both feet planted share it.
    std::array<S, 2> lowest_ankle{};
    S drop = S(0), drop_weight = S(0);
    for (std::size_t s = 0; s < 2; ++s) {
      const Leg& leg = legs_[s];
      typename State::Foot& foot = state.feet[s];
      FootState<S>& shown = out.feet[s];
      if (leg.ankle < 0) continue;
      const auto& actor_ankle = pose.joints[Rig::ankleJoint[s]];
      const auto& actor_foot = pose.limbs[Rig::foot[s]];
      if (actor_ankle.quality == Quality::Calculated && actor_ankle.position.allFinite()) {
        const Vec3d p = actor_ankle.position.template cast<double>();
        if (o.ankleContact) {
          state.detectors[s].update(p.y() - static_cast<double>(leg.actorAnkleHeight), p, pose.time);
        } else if (actor_foot.quality == Quality::Calculated && actor_foot.deltaRotation.allFinite()) {
          const Mat3d r = actor_foot.deltaRotation.template cast<double>();
          const Vec3d heel = p + r * leg.actorPoint[0], ball = p + r * leg.actorPoint[1];
          state.phases[s].update(heel, heel.y() - leg.actorHeight[0], ball,
                                 ball.y() - leg.actorHeight[1], pose.time);
        }
      }
      double dt = 0.0;
      if (foot.hasTime && pose.time > foot.lastTime) dt = pose.time - foot.lastTime;
      foot.hasTime = true;
      foot.lastTime = pose.time;

      const auto a = static_cast<std::size_t>(leg.ankle);
      const Mat3<S>& ra = out.worldRotation[a];
      // The lowest the ankle may go for every foot point to keep its clearance.
      S lowest = -std::numeric_limits<S>::infinity();
      for (int i = 0; i < leg.pointCount; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const S below = (ra * leg.points[k]).y();
        lowest = std::max(lowest, floor + leg.clearance[k] - below);
      }
      lowest_ankle[s] = lowest;
      Vec3<S> free = out.worldPosition[a];
      free.y() = std::max(free.y(), lowest);

      const FootPhase phase =
          o.ankleContact ? (state.detectors[s].inContact() ? FootPhase::Flat : FootPhase::Swing)
                         : state.phases[s].phase();
      const bool contact = inStance(phase);
      // The point that holds: heel, ankle or ball. A new stance, or a new point, pins where
      // the foot is shown now, so planting goes on without a jump.
      const int point = phase == FootPhase::HeelPivot ? 1 : phase == FootPhase::ToePivot ? 2 : 0;
      auto offset = [&](int which) -> Vec3<S> {
        return which == 1 ? Vec3<S>(ra * leg.heel) : which == 2 ? Vec3<S>(ra * leg.ball)
                                                                : Vec3<S>::Zero();
      };
      if (contact && (!foot.contact || point != foot.pinned)) {
        const Vec3<S> now = foot.planting > S(0) ? Vec3<S>(free + foot.planting * (foot.shown - free))
                                                 : free;
        foot.point = now + offset(point);
        foot.pinned = point;
      }
      foot.contact = contact;
      foot.phase = phase;
      const double blend_time = contact ? o.blendInSeconds : o.blendOutSeconds;
      const S blend = blend_time > 0.0 ? static_cast<S>(dt / blend_time) : S(1);
      foot.planting = std::clamp(foot.planting + (contact ? blend : -blend), S(0), S(1));
      const S soft_step = o.softBlendSeconds > 0.0 ? static_cast<S>(dt / o.softBlendSeconds) : S(1);
      foot.softness = std::clamp(foot.softness + (contact ? soft_step : -soft_step), S(0), foot.planting);
      // The pinned point holds its place on the floor; the ankle's height follows the free
      // foot (kept above the floor), so a heel that lifts may lift and a leg is never asked
      // to reach further down than the actor's does.
      foot.pin = foot.point - offset(foot.pinned);
      foot.pin.y() = free.y();
      foot.shown = foot.pin;
      shown.contact = contact;
      shown.phase = phase;
      shown.planting = foot.planting;
      shown.pin = foot.pin;

      if (hips_ < 0) continue;
      // A leg counts while planted, or while the floor holds its foot up (from the first
      // millimetres, so the weight grows from zero with the correction).
      const auto t = static_cast<std::size_t>(leg.thigh), k = static_cast<std::size_t>(leg.knee);
      const Vec3<S> hip = out.worldPosition[t];
      const S length = (out.worldPosition[k] - hip).norm() +
                       (out.worldPosition[a] - out.worldPosition[k]).norm();
      const S reach = (out.worldPosition[a] - hip).norm();
      const S held_up = std::clamp((free.y() - out.worldPosition[a].y()) / (S(0.005) * length),
                                   S(0), S(1));
      const S straight = static_cast<S>(o.straightLegReach);
      const S weight = std::max(foot.planting, held_up) *
                       std::clamp((reach / length - (straight - S(0.03))) / S(0.03), S(0), S(1));
      if (!(weight > S(0))) continue;
      // The hip height at which the foot's target is `reach` away (level with it if even
      // that is short).
      const Vec3<S> to_target = free + foot.planting * (foot.pin - free) - hip;
      const S across2 = to_target.x() * to_target.x() + to_target.z() * to_target.z();
      const S below = across2 < reach * reach ? std::sqrt(reach * reach - across2) : S(0);
      drop += weight * (-to_target.y() - below);
      drop_weight += weight;
    }
    if (drop_weight > S(1)) drop /= drop_weight;
    if (drop != S(0)) placeJoints(state, out, drop);

    bool changed = drop != S(0);
    const S soft = static_cast<S>(o.softReach);
    for (std::size_t s = 0; s < 2; ++s) {
      const Leg& leg = legs_[s];
      if (leg.ankle < 0) continue;
      const typename State::Foot& foot = state.feet[s];
      const auto a = static_cast<std::size_t>(leg.ankle);
      const Vec3<S> ankle = out.worldPosition[a];
      Vec3<S> free = ankle;
      free.y() = std::max(free.y(), lowest_ankle[s]);
      Vec3<S> target = free + foot.planting * (foot.pin - free);
      const auto t = static_cast<std::size_t>(leg.thigh), k = static_cast<std::size_t>(leg.knee);
      const Vec3<S>& hip = out.worldPosition[t];
      // Soft reach: beyond (1 - soft) of the leg's length the reach eases towards the full
      // length and never attains it; the foot lifts (keeping its place along the floor)
      // rather than the knee snapping straight. Weighted by foot.softness, which comes and
      // goes over softBlendSeconds, so a leg planted straight bends slowly, not in a pop.
      if (soft > S(0) && foot.softness > S(0)) {
        const S length = (out.worldPosition[k] - hip).norm() + (ankle - out.worldPosition[k]).norm();
        const Vec3<S> to = target - hip;
        const S wanted = to.norm(), knee_at = (S(1) - soft) * length;
        if (wanted > knee_at && to.y() < S(0)) {
          const S eased = knee_at + soft * length * (S(1) - std::exp(-(wanted - knee_at) / (soft * length)));
          const S across2 = to.x() * to.x() + to.z() * to.z();
          if (eased * eased > across2)
            target.y() += foot.softness * (hip.y() - std::sqrt(eased * eased - across2) - target.y());
        }
      }
      if ((target - ankle).norm() <= S(1e-9) * (S(1) + ankle.norm())) continue;

      const Vec3<S> forward = out.worldRotation[k] * leg.kneeForward;
      const TwoBoneTurn<S> turn =
          solveTwoBone(out.worldPosition[t], out.worldPosition[k], ankle, target, forward);
      out.worldRotation[t] = turn.thigh.toRotationMatrix() * out.worldRotation[t];
      out.worldRotation[k] = turn.shin.toRotationMatrix() * out.worldRotation[k];
      changed = true;
    }
    if (!changed) return;
    // Joints without a role under the turned bones follow them; then every position again.
    for (std::size_t j = 0; j < joint_count_; ++j) {
      const int parent = character().joints[j].parent;
      if (drive_[j].kind == Kind::Rest && parent >= 0)
        out.worldRotation[j] = out.worldRotation[static_cast<std::size_t>(parent)] * rest_local_rot_[j];
    }
    placeJoints(state, out, drop);
  }

  std::shared_ptr<const CharacterModel> model_;
  RetargetOptions options_;
  Rig rig_;
  std::size_t joint_count_ = 0;
  Mat3d alignment_ = Mat3d::Identity();
  std::vector<Mat3d> rest_world_rot_;
  std::vector<Vec3d> rest_world_pos_;
  std::vector<Mat3<S>> rest_local_rot_;
  std::vector<Vec3<S>> offset_;
  std::vector<Mat3<S>> target_;
  std::vector<Drive> drive_;
  Mat3<S> root_rest_rot_ = Mat3<S>::Identity();
  Vec3<S> root_rest_pos_ = Vec3<S>::Zero();
  int hips_ = -1;
  double scale_ = 1.0;
  Vec3<S> hips_offset_ = Vec3<S>::Zero();
  std::array<Leg, 2> legs_{};
  std::array<Vec3d, Traits::markerCount> marker_template_{};
  double actor_noise_ = 0.0;
  double rest_floor_ = 0.0;
};

}  // namespace kiip::retarget
