// SPDX-License-Identifier: MIT
// The actor as the retargeter sees it: which topology limb drives each body part and where
// the actor's joints were in its base pose (from the calibration). Built once at set-up.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "kiip/calibration/calibration.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::retarget {

namespace detail {
inline constexpr std::array<std::string_view, 17> rig_limbs{
    "lower_torso", "upper_torso", "head",        "clavicle_l",  "clavicle_r", "upper_arm_l",
    "upper_arm_r", "lower_arm_l", "lower_arm_r", "hand_l",      "hand_r",     "upper_leg_l",
    "upper_leg_r", "lower_leg_l", "lower_leg_r", "foot_l",      "foot_r"};
inline constexpr std::array<std::string_view, 16> rig_joints{
    "waist",   "neck",    "sternoclavicular_l", "sternoclavicular_r", "shoulder_l", "shoulder_r",
    "elbow_l", "elbow_r", "wrist_l",            "wrist_r",            "hip_l",      "hip_r",
    "knee_l",  "knee_r",  "ankle_l",            "ankle_r"};
}  // namespace detail

/// Whether a topology names its limbs and joints as FullBody does, which is what the
/// retargeter reads (lower_torso ... foot_r; waist ... ankle_r). A RuntimeTopology is not
/// (its names are not known at compile time).
template <class Topology>
constexpr bool isRetargetable() noexcept {
  if constexpr (!TopologyDescription<Topology>) {
    return false;
  } else {
  using T = TopologyTraits<Topology>;
  for (std::string_view name : detail::rig_limbs)
    if (!T::findLimb(name)) return false;
  for (std::string_view name : detail::rig_joints)
    if (!T::findJoint(name)) return false;
  return true;
  }
}

/// Limb and joint indices by body part ([side]: 0 left, 1 right), and the base-pose joint
/// centres (world, metres).
template <class Topology>
struct ActorRig {
  static_assert(isRetargetable<Topology>(),
                "kiip::retarget: the topology must name its limbs and joints as FullBody does "
                "(lower_torso, upper_torso, head, clavicle_l, upper_arm_l, lower_arm_l, hand_l, "
                "upper_leg_l, lower_leg_l, foot_l and _r; waist, neck, sternoclavicular_l, "
                "shoulder_l, elbow_l, wrist_l, hip_l, knee_l, ankle_l and _r)");
  using Traits = TopologyTraits<Topology>;
  static constexpr std::size_t limb(std::string_view name) noexcept {
    return static_cast<std::size_t>(*Traits::findLimb(name));
  }
  static constexpr std::size_t joint(std::string_view name) noexcept {
    return static_cast<std::size_t>(*Traits::findJoint(name));
  }
  using Pair = std::array<std::size_t, 2>;

  static constexpr std::size_t lowerTorso = limb("lower_torso");
  static constexpr std::size_t upperTorso = limb("upper_torso");
  static constexpr std::size_t head = limb("head");
  static constexpr Pair clavicle{limb("clavicle_l"), limb("clavicle_r")};
  static constexpr Pair upperArm{limb("upper_arm_l"), limb("upper_arm_r")};
  static constexpr Pair lowerArm{limb("lower_arm_l"), limb("lower_arm_r")};
  static constexpr Pair hand{limb("hand_l"), limb("hand_r")};
  static constexpr Pair upperLeg{limb("upper_leg_l"), limb("upper_leg_r")};
  static constexpr Pair lowerLeg{limb("lower_leg_l"), limb("lower_leg_r")};
  static constexpr Pair foot{limb("foot_l"), limb("foot_r")};

  static constexpr std::size_t waistJoint = joint("waist");
  static constexpr std::size_t neckJoint = joint("neck");
  static constexpr Pair sternoclavicularJoint{joint("sternoclavicular_l"),
                                              joint("sternoclavicular_r")};
  static constexpr Pair shoulderJoint{joint("shoulder_l"), joint("shoulder_r")};
  static constexpr Pair elbowJoint{joint("elbow_l"), joint("elbow_r")};
  static constexpr Pair wristJoint{joint("wrist_l"), joint("wrist_r")};
  static constexpr Pair hipJoint{joint("hip_l"), joint("hip_r")};
  static constexpr Pair kneeJoint{joint("knee_l"), joint("knee_r")};
  static constexpr Pair ankleJoint{joint("ankle_l"), joint("ankle_r")};

  /// Base-pose joint centres: each joint in its parent limb's template, which is the world
  /// frame of the base pose.
  std::array<Vec3d, Traits::jointCount> base{};

  template <class S>
  explicit ActorRig(const Calibration<S, Topology>& calibration) noexcept {
    for (std::size_t j = 0; j < Traits::jointCount; ++j)
      base[j] = calibration.jointInParent[j].template cast<double>();
  }

  [[nodiscard]] Vec3d basePelvis() const noexcept {
    return 0.5 * (base[hipJoint[0]] + base[hipJoint[1]]);
  }
  /// Thigh + shin + the ankle's height above the floor, base pose, metres.
  [[nodiscard]] double legLength(double floor_height) const noexcept {
    double sum = 0.0;
    for (std::size_t s = 0; s < 2; ++s)
      sum += (base[kneeJoint[s]] - base[hipJoint[s]]).norm() +
             (base[ankleJoint[s]] - base[kneeJoint[s]]).norm() +
             (base[ankleJoint[s]].y() - floor_height);
    return 0.5 * sum;
  }
};

}  // namespace kiip::retarget
