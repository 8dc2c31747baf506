// SPDX-License-Identifier: MIT
// Small rigid marker clusters for the synthetic actor: a limb's anatomical markers replaced
// by a 3-8 cm plate strapped to the skin, its markers on stand-offs, as many real marker
// sets do on the long bones. Set-up code on a Body (synth/body.hpp).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "kiip/core/types.hpp"
#include "kiip/synth/body.hpp"
#include "kiip/synth/motion.hpp"
#include "kiip/synth/realism.hpp"
#include "kiip/synth/rng.hpp"

namespace kiip::synth {

/// Where a cluster sits on its limb in the base pose: its base on the skin, the skin's
/// outward normal there, and the limb's long direction (proximal to distal, or forward for
/// a foot), all world, metres.
struct ClusterSite {
  Vec3d base = Vec3d::Zero();
  Vec3d normal = Vec3d::UnitY();
  Vec3d along = Vec3d::UnitX();
};

/// The site of limb `limb`'s cluster (a paired limb: clavicle, arm, hand, leg, foot; any
/// other limb gets a site above its markers' centroid). Skin radii are fractions of the
/// height: upper arm 0.024, forearm 0.018, thigh 0.045, shank 0.030 (4.2, 3.2, 7.9 and
/// 5.3 cm at 1.75 m); upper-arm and forearm plates on the lateral (upper, in the palm-down
/// T-pose) side, thigh plates lateral, shank plates antero-lateral.
inline ClusterSite clusterSite(const Body& body, std::size_t limb) {
  using detail::Fb;
  const double H = body.height;
  const auto& J = body.joints;
  for (std::size_t side = 0; side < 2; ++side) {
    const double mirror = side == 0 ? 1.0 : -1.0;  // the left is +x
    auto cylinder = [&](std::size_t proximal, std::size_t distal, const Vec3d& u, const Vec3d& v,
                        double s, double azimuth_deg, double radius) {
      ClusterSite site;
      const double a = azimuth_deg * detail::deg;
      const Vec3d radial = std::cos(a) * u + std::sin(a) * v;
      site.along = (J[distal] - J[proximal]).normalized();
      site.normal = (radial - radial.dot(site.along) * site.along).normalized();
      site.base = J[proximal] + s * (J[distal] - J[proximal]) + radius * H * site.normal;
      return site;
    };
    const Vec3d lateral = mirror * Vec3d::UnitX(), up = Vec3d::UnitY(), forward = Vec3d::UnitZ();
    if (limb == Fb::upper_arm[side])
      return cylinder(Fb::shoulder[side], Fb::elbow[side], up, forward, 0.5, 0.0, 0.024);
    if (limb == Fb::lower_arm[side])
      return cylinder(Fb::elbow[side], Fb::wrist[side], up, forward, 0.6, 0.0, 0.018);
    if (limb == Fb::upper_leg[side])
      return cylinder(Fb::hip[side], Fb::knee[side], lateral, forward, 0.55, 0.0, 0.045);
    if (limb == Fb::lower_leg[side])
      return cylinder(Fb::knee[side], Fb::ankle[side], lateral, forward, 0.5, 30.0, 0.030);
    if (limb == Fb::clavicle[side]) {
      ClusterSite site;
      const Vec3d sc = J[Fb::sternoclavicular[side]], sh = J[Fb::shoulder[side]];
      site.along = (sh - sc).normalized();
      site.normal = Vec3d(0.0, 0.6, 0.8);  // up and forward, over the shaft
      site.base = sc + 0.5 * (sh - sc) + H * Vec3d(0.0, 0.008, 0.012);
      return site;
    }
    if (limb == Fb::hand[side]) {
      ClusterSite site;  // back of the hand, palm down
      site.along = lateral;
      site.normal = up;
      site.base = J[Fb::wrist[side]] + H * Vec3d(mirror * 0.4 * Proportions::hand_length, 0.014, 0.0);
      return site;
    }
    if (limb == Fb::foot[side]) {
      ClusterSite site;  // dorsum of the mid-foot, 0.034 H above the floor
      site.along = forward;
      site.normal = up;
      site.base = J[Fb::ankle[side]] + H * Vec3d(0.0, -0.005, 0.045);
      return site;
    }
  }
  ClusterSite site;
  const auto first = static_cast<std::size_t>(FullBodyTraits::markerOffset[limb]);
  const auto count = static_cast<std::size_t>(FullBodyTraits::limbMarkers[limb]);
  for (std::size_t m = first; m < first + count; ++m) site.base += body.markers[m];
  site.base /= static_cast<double>(count);
  return site;
}

/// The drawn size ("across", metres) of limb `limb`'s cluster: uniform in
/// [clusterMinMm, clusterMaxMm].
inline double clusterAcross(std::size_t limb, const Realism& realism, const CounterRng& rng) noexcept {
  return 1e-3 * rng.uniform(realism.clusterMinMm, realism.clusterMaxMm, Stream::Realism, 2, limb, 0);
}

/// Replaces the markers of every limb in realism.clusterLimbs by a cluster at its site:
/// the shown markers on a circle of diameter `across` in the plate's plane, raised
/// standoffMm along the skin normal. The first two are diametrically opposite, so the
/// largest marker-to-marker distance is exactly `across`; the others sit between them, a
/// quarter turn either way give or take 25 degrees; the whole pattern turned by a random
/// angle. A three-marker limb's absent marker is put at the plate's centre, never shown.
/// Set-up; no effect without clusterLimbs.
inline void placeClusters(Body& body, const Realism& realism, const CounterRng& rng) {
  if (!realism.clusters()) return;
  for (std::size_t l = 0; l < detail::Fb::limb_count; ++l) {
    if ((realism.clusterLimbs & limbBit(l)) == 0) continue;
    const ClusterSite site = clusterSite(body, l);
    const Vec3d across_axis = site.normal.cross(site.along).normalized();
    const Vec3d along = across_axis.cross(site.normal);
    const Vec3d top = site.base + 1e-3 * realism.standoffMm * site.normal;
    const double radius = 0.5 * clusterAcross(l, realism, rng);
    const double turn = rng.uniform(0.0, detail::two_pi, Stream::Realism, 2, l, 1);
    const bool three = (realism.threeMarkerLimbs & limbBit(l)) != 0;
    const auto first = static_cast<std::size_t>(FullBodyTraits::markerOffset[l]);
    const auto count = static_cast<std::size_t>(FullBodyTraits::limbMarkers[l]);
    // Angles of the shown markers, in order: 0, 180, then 90 (and 270) +- 25 degrees.
    std::array<double, 4> angle{0.0, detail::pi, 0.5 * detail::pi, 1.5 * detail::pi};
    for (std::size_t i = 2; i < 4; ++i)
      angle[i] += rng.uniform(-25.0, 25.0, Stream::Realism, 2, l, 2 + i) * detail::deg;
    std::size_t shown = 0;
    for (std::size_t i = 0; i < count; ++i) {
      Vec3d& marker = body.markers[first + i];
      if (three && i == Realism::absentMarkerInLimb) {
        marker = top;
        continue;
      }
      const double a = angle[shown++] + turn;
      marker = top + radius * (std::cos(a) * along + std::sin(a) * across_axis);
    }
  }
}

}  // namespace kiip::synth
