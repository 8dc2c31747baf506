// SPDX-License-Identifier: MIT
// A character from a list of (role, rest world transform) pairs, as a host gives them one
// by one through Kiip::addSkeletonJoint: the hierarchy follows from the roles (a shoulder
// hangs from its clavicle, else the chest, ...). Set-up code.
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/types.hpp"
#include "kiip/retarget/character.hpp"

namespace kiip::retarget {

/// A character joint as a host describes it: its role and its rest transform in the world
/// (Kiip's frame, metres).
struct RoleTransform {
  SkeletonRole role = SkeletonRole::None;
  Mat3d rotation = Mat3d::Identity();
  Vec3d position = Vec3d::Zero();
};

/// The character made from `joints`, and for each character joint the index in `joints`
/// it came from (the character lists parents first, so its order can differ).
struct CharacterFromRoles {
  Character character;
  std::vector<std::size_t> source;
};

/// Parents by role: Hips is the root; spine joints chain up from the hips in the order
/// given, then the chest, neck joints, the head; a clavicle hangs from the chest (or the
/// nearest torso joint present), an upper arm from its clavicle, a roll joint from its bone,
/// the forearm from the upper arm's roll joint or the upper arm, and so on down to the toes.
/// Fails (kiip::fail) without hips, with a role other than Spine or Neck given twice, with
/// None, or with a rest rotation that is not a rotation.
inline CharacterFromRoles characterFromRoles(std::span<const RoleTransform> joints) {
  using R = SkeletonRole;
  CharacterFromRoles out;
  std::array<int, skeletonRoleCount> placed{};
  placed.fill(-1);
  int last_spine = -1, last_neck = -1;
  auto first = [&](std::initializer_list<int> candidates) {
    for (int c : candidates)
      if (c >= 0) return c;
    return -1;
  };
  auto at = [&](R role) { return placed[static_cast<std::size_t>(role)]; };
  auto add = [&](std::size_t source, int parent) {
    const RoleTransform& given = joints[source];
    if (!(given.rotation.transpose() * given.rotation).isIdentity(1e-4) ||
        given.rotation.determinant() < 0.0 || !given.position.allFinite())
      fail("addSkeletonJoint: the rest transform of '" + std::string(roleName(given.role)) +
           "' is not a rotation and a position");
    CharacterJoint joint;
    joint.name = std::string(roleName(given.role));
    joint.role = given.role;
    joint.parent = parent;
    if (parent < 0) {
      joint.rotation = given.rotation;
      joint.offset = given.position;
    } else {
      const RoleTransform& p = joints[out.source[static_cast<std::size_t>(parent)]];
      joint.rotation = p.rotation.transpose() * given.rotation;
      joint.offset = p.rotation.transpose() * (given.position - p.position);
    }
    out.character.joints.push_back(joint);
    out.source.push_back(source);
    return static_cast<int>(out.character.joints.size()) - 1;
  };
  auto count = [&](R role) {
    int n = 0;
    for (const RoleTransform& j : joints) n += j.role == role ? 1 : 0;
    return n;
  };
  for (const RoleTransform& j : joints) {
    if (j.role == R::None)
      fail("addSkeletonJoint: every joint needs a role (use a full Character for others)");
    if (!isChainRole(j.role) && count(j.role) > 1)
      fail("addSkeletonJoint: role '" + std::string(roleName(j.role)) + "' given twice");
  }
  auto addRole = [&](R role, int parent) {
    for (std::size_t i = 0; i < joints.size(); ++i)
      if (joints[i].role == role) placed[static_cast<std::size_t>(role)] = add(i, parent);
  };
  addRole(R::Hips, -1);
  if (at(R::Hips) < 0) fail("addSkeletonJoint: a character needs a joint with the role hips");
  last_spine = at(R::Hips);
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].role == R::Spine) last_spine = add(i, last_spine);
  addRole(R::Chest, last_spine);
  const int torso = first({at(R::Chest), last_spine});
  last_neck = torso;
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].role == R::Neck) last_neck = add(i, last_neck);
  addRole(R::Head, last_neck);
  for (std::size_t s = 0; s < 2; ++s) {
    addRole(SidedRoles::clavicle[s], torso);
    addRole(SidedRoles::shoulder[s], first({at(SidedRoles::clavicle[s]), torso}));
    const int shoulder = first({at(SidedRoles::shoulder[s]), at(SidedRoles::clavicle[s]), torso});
    addRole(SidedRoles::upperArmRoll[s], shoulder);
    addRole(SidedRoles::elbow[s], first({at(SidedRoles::upperArmRoll[s]), shoulder}));
    const int elbow = first({at(SidedRoles::elbow[s]), at(SidedRoles::upperArmRoll[s]), shoulder});
    addRole(SidedRoles::forearmRoll[s], elbow);
    addRole(SidedRoles::wrist[s], first({at(SidedRoles::forearmRoll[s]), elbow}));
    addRole(SidedRoles::hip[s], at(R::Hips));
    const int hip = first({at(SidedRoles::hip[s]), at(R::Hips)});
    addRole(SidedRoles::knee[s], hip);
    const int knee = first({at(SidedRoles::knee[s]), hip});
    addRole(SidedRoles::ankle[s], knee);
    addRole(SidedRoles::toe[s], first({at(SidedRoles::ankle[s]), knee}));
  }
  out.character.validate();
  return out;
}

}  // namespace kiip::retarget
