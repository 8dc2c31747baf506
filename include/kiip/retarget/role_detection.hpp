// SPDX-License-Identifier: MIT
// Finds each character joint's semantic role (docs/retargeting.md, "Roles") from its name and its
// place in the hierarchy, for the common naming schemes (CMU, Mixamo, Blender/Rigify, Unreal,
// MotionBuilder, Poser/DAZ), and summarises the result for people. Set-up code.
#pragma once

#include <string>

#include "kiip/retarget/character.hpp"

namespace kiip::retarget {

/// Gives every joint of `character` a role found from the names and the hierarchy;
/// joints that match nothing (fingers, End joints, CMU's LHipJoint, props) get
/// SkeletonRole::None. Roles already set are discarded.
///
/// Names are read with any namespace (`mixamorig:`) and Rigify layer prefix (`DEF-`,
/// `ORG-`, `MCH-`) removed, without leading words that name the rig when the whole name
/// means nothing (`Character1_LeftUpLeg`, `Bip01 L Thigh`), without case, the side taken from a
/// `Left`/`Right` or `L`/`R` word at the start (LeftArm, LThumb, lhand) or a separated
/// `l`/`r`/`left`/`right` anywhere (thigh.L, upperarm_l, Bip01 L Thigh); "lowerback" and
/// "lowerneck" stay on the centre line; DAZ's "Bend" halves (lShldrBend) are the bone, its "Twist"
/// halves roll joints. Then, structurally:
/// - legs and arms per side: the thigh, shin, foot and toe, and the clavicle, upper arm,
///   forearm and hand, each the candidate closest to the root that lies under the bone
///   before it; a joint named "hip" is a thigh only when no upleg/thigh name is present;
///   "shoulder" is the upper arm when a collar/clavicle lies above it, the clavicle when an
///   arm joint lies below it;
/// - roll joints (twist/roll names, or a second upper-arm or forearm segment such as
///   Rigify's upper_arm.L.001) only when they lie under the bone they roll with and not
///   under the next one;
/// - hips: the lowest common ancestor of the two thighs (widened to include the chest when
///   the chest is not below it; else a joint named hips or pelvis, else the root); chest: the
/// lowest common ancestor of the two arms' first joints;
///   spine: every joint strictly between hips and chest; head: a joint named head under the
///   chest (else the end of the centre-line chain above it); neck: every joint strictly
///   between chest and head.
/// The result satisfies Character::validate().
///
/// \post every role other than Spine, Neck and None is carried by one joint at most.
/// Allocates; never fails on a valid hierarchy (a skeleton it cannot read simply gets
/// fewer roles; see describeRoles).
///
/// **Example**
/// \code
/// kiip::retarget::Character c = kiip::retarget::readCharacterBvh("char.bvh");
/// kiip::retarget::detectRoles(c);              // readCharacterBvh already does this
/// std::fputs(kiip::retarget::describeRoles(c).c_str(), stdout);
/// \endcode
inline void detectRoles(Character& character);

/// A short summary for people (the command line): how many joints carry a role, each role
/// found with its joint name(s), and the roles missing. Several lines, each ending in '\n':
/// \code
/// roles: 23 of 25 on 38 joints
///   hips: Hips
///   spine: lowerback, Chest
///   ...
/// missing: upper_arm_roll_l, forearm_roll_l
/// \endcode
inline std::string describeRoles(const Character& character);

}  // namespace kiip::retarget

#include "kiip/retarget/role_detection.hxx"
