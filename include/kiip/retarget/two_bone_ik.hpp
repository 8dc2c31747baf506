// SPDX-License-Identifier: MIT
// Analytic two-bone inverse kinematics (hip-knee-ankle): the turns of the thigh and the shin
// that bring the ankle onto a target, the knee staying in the plane of its current bend.
// Foot planting's solver; frame path, noexcept, no allocation.
#pragma once

#include <algorithm>
#include <cmath>

#include "kiip/core/shortest_arc.hpp"
#include "kiip/core/types.hpp"

namespace kiip::retarget {

template <class S>
struct TwoBoneTurn {
  Quat<S> thigh = Quat<S>::Identity();  ///< world turn of the upper bone about the hip
  Quat<S> shin = Quat<S>::Identity();   ///< world turn of the lower bone (its new origin: knee)
  Vec3<S> knee = Vec3<S>::Zero();       ///< the knee after the turns
  Vec3<S> ankle = Vec3<S>::Zero();      ///< the ankle after the turns (the target if reachable)
  bool reached = true;                  ///< false: the target is beyond the stretched leg
};

/// Bone lengths come from the current positions (rigid bones). The bend plane is the one
/// through hip, target and current knee, nudged towards `bend_hint` (the way the knee
/// points, e.g. the shin's forward axis): a bent knee keeps its plane, and a nearly straight
/// one (whose own plane is undefined and would flip from frame to frame) bends towards the
/// hint. The knee never straightens fully, so the plane stays defined.
template <class S>
[[nodiscard]] TwoBoneTurn<S> solveTwoBone(const Vec3<S>& hip, const Vec3<S>& knee,
                                          const Vec3<S>& ankle, const Vec3<S>& target,
                                          const Vec3<S>& bend_hint) noexcept {
  TwoBoneTurn<S> out;
  const Vec3<S> upper = knee - hip, lower = ankle - knee;
  const S a = upper.norm(), b = lower.norm();
  Vec3<S> reach = target - hip;
  const S wanted = reach.norm();
  if (!(a > S(0)) || !(b > S(0)) || !(wanted > S(0))) {
    out.knee = knee;
    out.ankle = ankle;
    out.reached = false;
    return out;
  }
  const Vec3<S> u = reach / wanted;
  const S longest = (a + b) * S(0.9999), shortest = std::abs(a - b) * S(1.0001) + S(1e-9);
  const S d = std::clamp(wanted, shortest, longest);
  out.reached = wanted <= longest && wanted >= shortest;

  Vec3<S> bend = upper - upper.dot(u) * u;
  const Vec3<S> hint = bend_hint - bend_hint.dot(u) * u;
  if (hint.norm() > S(1e-9)) bend += S(0.1) * a * hint.normalized();
  if (bend.norm() < S(1e-9) * a) bend = u.unitOrthogonal();
  bend.normalize();

  const S cos_hip = std::clamp((a * a + d * d - b * b) / (S(2) * a * d), S(-1), S(1));
  const S sin_hip = std::sqrt(std::max(S(0), S(1) - cos_hip * cos_hip));
  out.knee = hip + a * (cos_hip * u + sin_hip * bend);
  out.ankle = hip + d * u;
  out.thigh = shortestArc<S>(upper, out.knee - hip);
  out.shin = shortestArc<S>(lower, out.ankle - out.knee);
  return out;
}

}  // namespace kiip::retarget
