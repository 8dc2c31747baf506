// SPDX-License-Identifier: MIT
// Synthetic characters built from the synthetic actor's own skeleton, for retargeting demos,
// tests and benchmarks: the same proportions, or scaled, A-posed, turned, with more or fewer
// spine, neck, clavicle, roll and finger joints, and arbitrary rest rotations. Set-up code.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/retarget/character.hpp"
#include "kiip/synth/body.hpp"

namespace kiip::synth {

struct CharacterSpec {
  double scale = 1.0;       ///< every length
  double armScale = 1.0;    ///< arm bones (on top of scale)
  double legScale = 1.0;    ///< leg bones (on top of scale)
  double shinScale = 1.0;   ///< the shin alone (on top of legScale): other thigh/shin ratio
  double aPoseDegrees = 0;  ///< arms lowered this far about the shoulder at rest
  int spineJoints = 0;      ///< joints between the hips and the chest
  int neckJoints = 0;       ///< joints between the chest and the head
  bool clavicles = true;
  bool upperArmRoll = false;  ///< a roll joint half way down the upper arm (on the chain)
  bool forearmRoll = false;
  int fingerJoints = 0;       ///< per hand: five fingers of this many joints each
  bool randomRestRotations = false;  ///< rest rotations that are not the identity
  unsigned seed = 1;
  Mat3d orientation = Mat3d::Identity();  ///< the whole character turned at rest
};

/// A character visibly unlike the actor: 0.85x, arms 1.15x, legs 0.9x, a 40 degree A-pose,
/// three spine joints and one neck joint, forearm roll joints, three-joint fingers
/// (`kiip demo`'s character, and the foot-contact plot's in docs/retargeting.md).
inline CharacterSpec unlikeActorSpec() {
  return {.scale = 0.85,
          .armScale = 1.15,
          .legScale = 0.9,
          .aPoseDegrees = 40.0,
          .spineJoints = 3,
          .neckJoints = 1,
          .forearmRoll = true,
          .fingerJoints = 3};
}

/// A character and, per joint, what it stands on in the actor.
struct SyntheticCharacter {
  retarget::Character character;
  std::vector<int> actorJoint;  ///< FullBody joint at the same place with the default spec, -1 if none
  std::vector<int> hipsIsPelvis;  ///< 1 for the hips (at the actor's pelvis centre)
};

/// The actor's skeleton as a character (names like `shoulder_l`, metres, feet on y = 0),
/// changed as `spec` says. With the default spec its rest pose is the actor's base pose.
inline SyntheticCharacter makeCharacter(const Body& body, const CharacterSpec& spec = {}) {
  using detail::Fb;
  using retarget::CharacterJoint;
  struct Item {
    std::string name;
    int parent;
    SkeletonRole role;
    Vec3d position;
    int group;  // 0 torso, 1 left arm, 2 right arm, 3 leg
    int actor;
    bool hasEnd = false;
    Vec3d end = Vec3d::Zero();  // world end point
  };
  std::vector<Item> items;
  const double H = body.height;
  const auto& J = body.joints;
  auto add = [&](std::string name, int parent, SkeletonRole role, Vec3d p, int group, int actor) {
    items.push_back({std::move(name), parent, role, p, group, actor});
    return static_cast<int>(items.size()) - 1;
  };
  const int hips = add("hips", -1, SkeletonRole::Hips, body.root_pivot, 0, -1);
  const Vec3d waist = J[Fb::waist], neck = J[Fb::neck];
  int below = hips;
  for (int k = 0; k < spec.spineJoints; ++k)
    below = add("spine_" + std::to_string(k + 1), below, SkeletonRole::Spine,
                waist + (static_cast<double>(k) / spec.spineJoints) * 0.6 * (neck - waist), 0,
                k == 0 ? static_cast<int>(Fb::waist) : -1);
  const Vec3d chest_at = spec.spineJoints > 0 ? Vec3d(waist + 0.6 * (neck - waist)) : waist;
  const int chest = add("chest", below, SkeletonRole::Chest, chest_at, 0,
                        spec.spineJoints > 0 ? -1 : static_cast<int>(Fb::waist));
  below = chest;
  const Vec3d up = Vec3d::UnitY() * 0.05 * H;
  for (int k = 0; k < spec.neckJoints; ++k)
    below = add("neck_" + std::to_string(k + 1), below, SkeletonRole::Neck,
                neck + static_cast<double>(k) * up, 0, k == 0 ? static_cast<int>(Fb::neck) : -1);
  const int head = add("head", below, SkeletonRole::Head,
                       neck + static_cast<double>(spec.neckJoints) * up, 0,
                       spec.neckJoints > 0 ? -1 : static_cast<int>(Fb::neck));
  items[static_cast<std::size_t>(head)].hasEnd = true;
  items[static_cast<std::size_t>(head)].end = items[static_cast<std::size_t>(head)].position + 0.12 * H * Vec3d::UnitY();

  for (std::size_t s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "_l" : "_r";
    const int arm = s == 0 ? 1 : 2;
    int parent = chest;
    if (spec.clavicles)
      parent = add("clavicle" + side, chest, SidedRoles::clavicle[s],
                   J[Fb::sternoclavicular[s]], 0, static_cast<int>(Fb::sternoclavicular[s]));
    const int shoulder = add("shoulder" + side, parent, SidedRoles::shoulder[s],
                             J[Fb::shoulder[s]], arm, static_cast<int>(Fb::shoulder[s]));
    parent = shoulder;
    if (spec.upperArmRoll)
      parent = add("upper_arm_roll" + side, shoulder, SidedRoles::upperArmRoll[s],
                   0.5 * (J[Fb::shoulder[s]] + J[Fb::elbow[s]]), arm, -1);
    const int elbow = add("elbow" + side, parent, SidedRoles::elbow[s], J[Fb::elbow[s]],
                          arm, static_cast<int>(Fb::elbow[s]));
    parent = elbow;
    if (spec.forearmRoll)
      parent = add("forearm_roll" + side, elbow, SidedRoles::forearmRoll[s],
                   0.5 * (J[Fb::elbow[s]] + J[Fb::wrist[s]]), arm, -1);
    const int wrist = add("wrist" + side, parent, SidedRoles::wrist[s], J[Fb::wrist[s]],
                          arm, static_cast<int>(Fb::wrist[s]));
    Item& w = items[static_cast<std::size_t>(wrist)];
    w.hasEnd = true;
    w.end = w.position + (J[Fb::wrist[s]] - J[Fb::elbow[s]]).normalized() *
                             Proportions::hand_length * H;
    const Vec3d along = (J[Fb::wrist[s]] - J[Fb::elbow[s]]).normalized();
    for (int f = 0; f < (spec.fingerJoints > 0 ? 5 : 0); ++f) {
      int finger_parent = wrist;
      Vec3d at = J[Fb::wrist[s]] + 0.4 * Proportions::hand_length * H * along +
                 Vec3d(0.0, 0.0, (f - 2) * 0.011 * H);
      for (int i = 0; i < spec.fingerJoints; ++i) {
        finger_parent = add("finger" + std::to_string(f + 1) + "_" + std::to_string(i + 1) + side,
                            finger_parent, SkeletonRole::None, at, arm, -1);
        at += (0.6 / spec.fingerJoints) * Proportions::hand_length * H * along;
      }
      Item& tip = items[static_cast<std::size_t>(finger_parent)];
      tip.hasEnd = true;
      tip.end = at;
    }
    const int thigh = add("hip" + side, hips, SidedRoles::hip[s], J[Fb::hip[s]], 3,
                          static_cast<int>(Fb::hip[s]));
    const int knee = add("knee" + side, thigh, SidedRoles::knee[s], J[Fb::knee[s]], 3,
                         static_cast<int>(Fb::knee[s]));
    const int ankle = add("ankle" + side, knee, SidedRoles::ankle[s], J[Fb::ankle[s]],
                          3, static_cast<int>(Fb::ankle[s]));
    const Vec3d a = J[Fb::ankle[s]];
    const int toe = add("toe" + side, ankle, SidedRoles::toe[s],
                        Vec3d(a.x(), 0.015 * H, a.z() + 0.10 * H), 3, -1);
    Item& t = items[static_cast<std::size_t>(toe)];
    t.hasEnd = true;
    t.end = t.position + Vec3d(0.0, -0.015 * H, 0.04 * H);
  }

  // Proportions: scale each bone vector by its group, rebuilding positions from the root.
  std::vector<Vec3d> bone(items.size()), end_bone(items.size());
  for (std::size_t j = 0; j < items.size(); ++j) {
    const Item& it = items[j];
    const double shin = it.role == SkeletonRole::AnkleLeft || it.role == SkeletonRole::AnkleRight
                            ? spec.shinScale
                            : 1.0;
    const double g = it.group == 3 && it.parent != hips ? spec.legScale * shin
                     : (it.group == 1 || it.group == 2) && it.role != SkeletonRole::ShoulderLeft &&
                               it.role != SkeletonRole::ShoulderRight
                         ? spec.armScale
                         : 1.0;
    bone[j] = it.parent < 0 ? it.position
                            : Vec3d(g * (it.position - items[static_cast<std::size_t>(it.parent)].position));
    const double ge = it.group == 3 ? spec.legScale : (it.group == 1 || it.group == 2) ? spec.armScale : 1.0;
    end_bone[j] = ge * (it.end - it.position);
  }
  std::vector<Vec3d> p(items.size());
  for (std::size_t j = 0; j < items.size(); ++j)
    p[j] = items[j].parent < 0 ? bone[j] : Vec3d(p[static_cast<std::size_t>(items[j].parent)] + bone[j]);
  std::vector<Vec3d> e(items.size());
  for (std::size_t j = 0; j < items.size(); ++j) e[j] = p[j] + end_bone[j];
  // A-pose: each arm turned down about its shoulder.
  for (std::size_t j = 0; j < items.size(); ++j) {
    if (items[j].group != 1 && items[j].group != 2) continue;
    const double sign = items[j].group == 1 ? -1.0 : 1.0;
    const Mat3d turn =
        Eigen::AngleAxisd(sign * spec.aPoseDegrees * 3.14159265358979323846 / 180.0, Vec3d::UnitZ())
            .toRotationMatrix();
    std::size_t s = j;
    while (items[s].role != SkeletonRole::ShoulderLeft && items[s].role != SkeletonRole::ShoulderRight)
      s = static_cast<std::size_t>(items[s].parent);
    p[j] = p[s] + turn * (p[j] - p[s]);
    e[j] = p[s] + turn * (e[j] - p[s]);
  }
  // Feet on the floor, then scale and turn the whole.
  double lowest = 1e9;
  for (std::size_t j = 0; j < items.size(); ++j) {
    lowest = std::min(lowest, p[j].y());
    if (items[j].hasEnd) lowest = std::min(lowest, e[j].y());
  }
  for (std::size_t j = 0; j < items.size(); ++j) {
    p[j].y() -= lowest;
    e[j].y() -= lowest;
    p[j] = spec.orientation * (spec.scale * p[j]);
    e[j] = spec.orientation * (spec.scale * e[j]);
  }

  SyntheticCharacter out;
  std::vector<Mat3d> world(items.size());
  unsigned state = spec.seed * 2654435761U + 1U;
  auto uniform = [&state] {
    state = state * 1664525U + 1013904223U;
    return static_cast<double>(state >> 8) / 16777216.0;
  };
  for (std::size_t j = 0; j < items.size(); ++j) {
    Mat3d r = Mat3d::Identity();
    if (spec.randomRestRotations)
      r = Eigen::Quaterniond(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5, uniform() - 0.5)
              .normalized()
              .toRotationMatrix();
    world[j] = spec.orientation * r;
    CharacterJoint joint;
    joint.name = items[j].name;
    joint.parent = items[j].parent;
    joint.role = items[j].role;
    if (joint.parent < 0) {
      joint.offset = p[j];
      joint.rotation = world[j];
    } else {
      const auto q = static_cast<std::size_t>(joint.parent);
      joint.offset = world[q].transpose() * (p[j] - p[q]);
      joint.rotation = world[q].transpose() * world[j];
    }
    joint.hasEnd = items[j].hasEnd;
    joint.endOffset = world[j].transpose() * (e[j] - p[j]);
    out.character.joints.push_back(joint);
    out.actorJoint.push_back(items[j].actor);
    out.hipsIsPelvis.push_back(static_cast<int>(j) == hips ? 1 : 0);
  }
  return out;
}

}  // namespace kiip::synth
