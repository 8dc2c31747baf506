// SPDX-License-Identifier: MIT
// Semantic roles of a character's joints (docs/retargeting.md, "Roles"): what each joint stands
// for, so the retargeter knows which actor limb drives it. A role names the bone that starts at the
// joint: ShoulderLeft is the left upper arm, KneeLeft the left shin, AnkleLeft the left foot.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace kiip {

/// The semantic role of a character joint. Spine and Neck may be given to several joints
/// (a chain, ordered from the hips up); every other role to one joint at most. None: a
/// joint without a role (fingers, props, helper bones) keeps its rest pose relative to its
/// parent.
enum class SkeletonRole : std::uint8_t {
  Hips, Spine, Chest, Neck, Head,
  ClavicleLeft, ShoulderLeft, UpperArmRollLeft, ElbowLeft, ForearmRollLeft, WristLeft,
  ClavicleRight, ShoulderRight, UpperArmRollRight, ElbowRight, ForearmRollRight, WristRight,
  HipLeft, KneeLeft, AnkleLeft, ToeLeft,
  HipRight, KneeRight, AnkleRight, ToeRight,
  None,
};

inline constexpr std::size_t skeletonRoleCount = static_cast<std::size_t>(SkeletonRole::None);

namespace detail {
inline constexpr std::array<std::string_view, skeletonRoleCount + 1> role_names{
    "hips",         "spine",         "chest",    "neck",
    "head",         "clavicle_l",    "shoulder_l", "upper_arm_roll_l",
    "elbow_l",      "forearm_roll_l", "wrist_l",  "clavicle_r",
    "shoulder_r",   "upper_arm_roll_r", "elbow_r", "forearm_roll_r",
    "wrist_r",      "hip_l",         "knee_l",   "ankle_l",
    "toe_l",        "hip_r",         "knee_r",   "ankle_r",
    "toe_r",        "none"};
}  // namespace detail

/// The role's name in mapping files and messages: "hips", "shoulder_l", "toe_r", "none".
constexpr std::string_view roleName(SkeletonRole role) noexcept {
  const auto i = static_cast<std::size_t>(role);
  return i <= skeletonRoleCount ? detail::role_names[i] : std::string_view("?");
}

/// The role with this name (as roleName writes it), or nothing.
constexpr std::optional<SkeletonRole> roleFromName(std::string_view name) noexcept {
  for (std::size_t i = 0; i <= skeletonRoleCount; ++i)
    if (detail::role_names[i] == name) return static_cast<SkeletonRole>(i);
  return std::nullopt;
}

/// Spine and Neck form chains: several joints may carry them.
constexpr bool isChainRole(SkeletonRole role) noexcept {
  return role == SkeletonRole::Spine || role == SkeletonRole::Neck;
}

/// 0 for a left role, 1 for a right one, -1 for a centre-line role (or None).
constexpr int roleSide(SkeletonRole role) noexcept {
  const auto i = static_cast<int>(role);
  if (i >= static_cast<int>(SkeletonRole::ClavicleLeft) &&
      i <= static_cast<int>(SkeletonRole::WristLeft))
    return 0;
  if (i >= static_cast<int>(SkeletonRole::ClavicleRight) &&
      i <= static_cast<int>(SkeletonRole::WristRight))
    return 1;
  if (i >= static_cast<int>(SkeletonRole::HipLeft) && i <= static_cast<int>(SkeletonRole::ToeLeft))
    return 0;
  if (i >= static_cast<int>(SkeletonRole::HipRight) &&
      i <= static_cast<int>(SkeletonRole::ToeRight))
    return 1;
  return -1;
}

/// Sided roles by part, indexed [side] (0 left, 1 right).
struct SidedRoles {
  static constexpr std::array<SkeletonRole, 2> clavicle{SkeletonRole::ClavicleLeft,
                                                        SkeletonRole::ClavicleRight};
  static constexpr std::array<SkeletonRole, 2> shoulder{SkeletonRole::ShoulderLeft,
                                                        SkeletonRole::ShoulderRight};
  static constexpr std::array<SkeletonRole, 2> upperArmRoll{SkeletonRole::UpperArmRollLeft,
                                                            SkeletonRole::UpperArmRollRight};
  static constexpr std::array<SkeletonRole, 2> elbow{SkeletonRole::ElbowLeft,
                                                     SkeletonRole::ElbowRight};
  static constexpr std::array<SkeletonRole, 2> forearmRoll{SkeletonRole::ForearmRollLeft,
                                                           SkeletonRole::ForearmRollRight};
  static constexpr std::array<SkeletonRole, 2> wrist{SkeletonRole::WristLeft,
                                                     SkeletonRole::WristRight};
  static constexpr std::array<SkeletonRole, 2> hip{SkeletonRole::HipLeft, SkeletonRole::HipRight};
  static constexpr std::array<SkeletonRole, 2> knee{SkeletonRole::KneeLeft,
                                                    SkeletonRole::KneeRight};
  static constexpr std::array<SkeletonRole, 2> ankle{SkeletonRole::AnkleLeft,
                                                     SkeletonRole::AnkleRight};
  static constexpr std::array<SkeletonRole, 2> toe{SkeletonRole::ToeLeft, SkeletonRole::ToeRight};
};

}  // namespace kiip
