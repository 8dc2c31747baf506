// SPDX-License-Identifier: MIT
// Bodies of ActorSolver's occlusion prediction (SolveOptions::predictOccludedSeconds): a pass
// over the solved pose, after the plain solve, so that the plain solve's code is unchanged.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "kiip/core/shortest_arc.hpp"
#include "kiip/solve/solver.hpp"

namespace kiip {

template <class S, class Topology, class Rotation>
Status ActorSolver<S, Topology, Rotation>::solve(const Frame& frame, Pose& pose,
                                                 History& history) const noexcept {
  const Status status = solve(frame, pose);
  if (status && options_.predictOccludedSeconds > 0.0) predict(pose, history);
  return status;
}

template <class S, class Topology, class Rotation>
void ActorSolver<S, Topology, Rotation>::predict(Pose& pose, History& history) const noexcept {
  const Traits& topology = calibration_.topology;
  const double time = pose.time;
  // A stream replayed from its start (or a time that is not a number): what was remembered
  // belongs to other frames.
  if (!(time >= history.lastTime)) history.reset();
  history.lastTime = time;
  const double limit = options_.predictOccludedSeconds;
  auto holdable = [&](std::size_t l) {
    return pose.limbs[l].quality == Quality::NotCalculated && history.known[l] &&
           time - history.time[l] <= limit;
  };
  // A limb whose rotation was settled with its parent's (the bend below).
  std::array<bool, limbCount> settled{};
  std::array<Mat3<S>, limbCount> settled_rotation;
  // Root outwards, so a held limb's parent is final (measured or held) before it is used.
  for (std::size_t order = 0; order < topology.jointCount; ++order) {
    const auto j = static_cast<std::size_t>(topology.jointOrder[order]);
    const auto p = static_cast<std::size_t>(topology.jointParent[j]);
    const auto c = static_cast<std::size_t>(topology.jointChild[j]);
    const LimbState<S>& parent = pose.limbs[p];
    LimbState<S>& child = pose.limbs[c];
    const bool parent_held = parent.quality == Quality::Predicted;
    if (!calibration_.jointCalibrated[j] || !(parent.quality == Quality::Calculated || parent_held))
      continue;
    // Only a limb with no usable data is held: an Impossible one had data that disagreed,
    // and that verdict is not papered over.
    const bool hold = holdable(c);
    if (!hold && !parent_held) continue;
    JointState<S>& joint = pose.joints[j];
    // The held limb turns about its proximal joint: the joint as solved, or else where its
    // parent limb (measured or held) puts it.
    const Vec3<S> anchor = joint.quality == Quality::Calculated
                               ? joint.position
                               : Vec3<S>(parent.deltaRotation * calibration_.jointInParent[j] +
                                         parent.translation);
    if (hold) {
      Mat3<S> rotation = settled[c] ? settled_rotation[c] : Mat3<S>(parent.deltaRotation * history.relative[c]);
      // A distal joint measured this frame (from the limb beyond) fixes the held limb's
      // direction; only the twist about it is then a guess.
      bool swung = false;
      for (std::size_t k = 0; k < topology.jointCount && !swung; ++k) {
        if (topology.jointParent[k] != static_cast<int>(c) || !calibration_.jointCalibrated[k] ||
            pose.joints[k].quality != Quality::Calculated)
          continue;
        const Vec3<S> held = rotation * (calibration_.jointInParent[k] - calibration_.jointInChild[j]);
        const Vec3<S> seen = pose.joints[k].position - anchor;
        if (held.norm() > S(1e-6) && seen.norm() > S(1e-6))
          rotation = shortestArc(held, seen).toRotationMatrix() * rotation;
        swung = true;
      }
      // Two held limbs between measured joints (a thigh and a shank between the hip and an
      // ankle placed from the foot): the held chain is bent at the joint they share until it
      // spans the two, then swung onto the far one; only the plane of the bend is a guess.
      for (std::size_t k = 0; k < topology.jointCount && !swung && !settled[c]; ++k) {
        const auto d = static_cast<std::size_t>(topology.jointChild[k]);
        if (topology.jointParent[k] != static_cast<int>(c) || !calibration_.jointCalibrated[k] ||
            pose.joints[k].quality != Quality::NotCalculated || !holdable(d))
          continue;
        for (std::size_t m = 0; m < topology.jointCount && !swung; ++m) {
          if (topology.jointParent[m] != static_cast<int>(d) || !calibration_.jointCalibrated[m] ||
              pose.joints[m].quality != Quality::Calculated)
            continue;
          swung = true;
          Mat3<S> far = rotation * history.relative[d];
          const Vec3<S> upper = rotation * (calibration_.jointInParent[k] - calibration_.jointInChild[j]);
          Vec3<S> lower = far * (calibration_.jointInParent[m] - calibration_.jointInChild[k]);
          const Vec3<S> span = pose.joints[m].position - anchor;
          const S a = upper.norm(), b = lower.norm(), reach = span.norm();
          if (!(a > S(1e-6) && b > S(1e-6) && reach > S(1e-6))) break;
          // The angle between the two bones that makes the chain as long as the span (0:
          // straight), clamped where it cannot reach.
          const S wanted = std::acos(std::clamp((reach * reach - a * a - b * b) / (S(2) * a * b), S(-1), S(1)));
          const S now = std::acos(std::clamp(upper.dot(lower) / (a * b), S(-1), S(1)));
          Vec3<S> axis = upper.cross(lower);
          axis = axis.norm() > S(1e-9) * a * b ? Vec3<S>(axis.normalized()) : Vec3<S>(upper.unitOrthogonal());
          const Mat3<S> bend = Eigen::AngleAxis<S>(wanted - now, axis).toRotationMatrix();
          far = bend * far;
          lower = bend * lower;
          const Mat3<S> swing = shortestArc(Vec3<S>(upper + lower), span).toRotationMatrix();
          rotation = swing * rotation;
          settled[d] = true;
          settled_rotation[d] = swing * far;
        }
      }
      child.deltaRotation = rotation;
      child.worldOrientation = rotation * calibration_.anatomicalFrame[c];
      child.translation = anchor - rotation * calibration_.jointInChild[j];
      child.residual = S(0);
      child.quality = Quality::Predicted;
    }
    if (joint.quality == Quality::NotCalculated) {
      joint.position = anchor;
      joint.quality = Quality::Predicted;
    }
  }
  // The last good motion: each limb's rotation in its parent's frame, where both were
  // measured (a limb fitted from its joints included; a held one never).
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    const int parent = topology.parentLimb[l];
    if (parent < 0 || pose.limbs[l].quality != Quality::Calculated ||
        pose.limbs[static_cast<std::size_t>(parent)].quality != Quality::Calculated)
      continue;
    history.relative[l] =
        pose.limbs[static_cast<std::size_t>(parent)].deltaRotation.transpose() * pose.limbs[l].deltaRotation;
    history.time[l] = time;
    history.known[l] = true;
  }
}

}  // namespace kiip
