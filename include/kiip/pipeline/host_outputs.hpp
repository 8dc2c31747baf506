// SPDX-License-Identifier: MIT
// The pipeline's actor outputs on the host's side: the latest markers, limbs and joints,
// published by the stepping thread into triple buffers and read by the host's getters,
// which convert them to the host's convention (or to the plain-array User* structs).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "kiip/convention/convert.hpp"
#include "kiip/core/limb_state.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/core/types.hpp"
#include "kiip/pipeline/user_types.hpp"
#include "kiip/runtime/triple_buffer.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::detail {

template <class V>
void putVector(const V& v, float (&out)[3]) noexcept {
  for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(v[i]);
}
template <class S>
void putMatrix(const Mat3<S>& m, float (&out)[9]) noexcept {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = static_cast<float>(m(r, c));
}

/// Threads: publish*() from the stepping thread, everything else from the host's thread.
/// Non-blocking; reading clears the matching hasNew flag.
template <class S, class Topology, class Convention>
class HostOutputs {
 public:
  using Traits = TopologyTraitsOf<Topology>;
  static constexpr std::size_t limbCount = Traits::limbCapacity;
  static constexpr std::size_t jointCount = Traits::jointCapacity;
  static constexpr std::size_t markerCount = Traits::markerCapacity;
  using Frame = MarkerFrame<S, markerCount>;
  using Limbs = std::array<LimbState<S>, limbCount>;
  using Joints = std::array<JointState<S>, jointCount>;
  using Host = Convert<Convention>;

  // --- stepping thread ---------------------------------------------------------------
  void publishMarkers(const Frame& frame) noexcept { markers_.write(frame); }
  void publishPose(const ActorPose<S, Topology>& pose) noexcept {
    limbs_.write(pose.limbs);
    joints_.write(pose.joints);
  }

  // --- host thread -------------------------------------------------------------------
  [[nodiscard]] bool hasNewMarkers() const noexcept { return markers_.hasNew(); }
  bool getMarkers(Frame& out) noexcept {
    const bool fresh = markers_.hasNew();
    out = markers_.read();
    for (std::size_t m = 0; m < markerCount; ++m)
      out.markers[m].position = Host::pointToHost(out.markers[m].position);
    return fresh;
  }
  bool getMarkers(std::array<UserMarker, markerCount>& out) noexcept {
    const bool fresh = markers_.hasNew();
    const Frame& frame = markers_.read();
    for (std::size_t m = 0; m < markerCount; ++m) {
      putVector(Host::pointToHost(frame.markers[m].position), out[m].position);
      out[m].quality = static_cast<std::int32_t>(frame.markers[m].quality);
    }
    return fresh;
  }

  [[nodiscard]] bool hasNewLimbs() const noexcept { return limbs_.hasNew(); }
  bool getLimbs(Limbs& out) noexcept {
    const bool fresh = limbs_.hasNew();
    out = limbs_.read();
    for (auto& limb : out) {
      limb.deltaRotation = Host::rotationToHost(limb.deltaRotation);
      limb.worldOrientation = Host::rotationToHost(limb.worldOrientation);
      limb.translation = Host::pointToHost(limb.translation);
      limb.length = Host::lengthToHost(limb.length);
      limb.residual = Host::lengthToHost(limb.residual);
    }
    return fresh;
  }
  bool getLimbs(std::array<UserLimb, limbCount>& out) noexcept {
    Limbs limbs;
    const bool fresh = getLimbs(limbs);
    for (std::size_t l = 0; l < limbCount; ++l) {
      putMatrix(limbs[l].deltaRotation, out[l].deltaRotation);
      putMatrix(limbs[l].worldOrientation, out[l].worldOrientation);
      putVector(limbs[l].translation, out[l].translation);
      out[l].length = static_cast<float>(limbs[l].length);
      out[l].quality = static_cast<std::int32_t>(limbs[l].quality);
      out[l].visibleMarkers = limbs[l].visibleMarkers;
    }
    return fresh;
  }

  [[nodiscard]] bool hasNewActorJoints() const noexcept { return joints_.hasNew(); }
  bool getActorJoints(Joints& out) noexcept {
    const bool fresh = joints_.hasNew();
    out = joints_.read();
    for (auto& joint : out) joint.position = Host::pointToHost(joint.position);
    return fresh;
  }
  bool getActorJoints(std::array<UserJoint, jointCount>& out) noexcept {
    Joints joints;
    const bool fresh = getActorJoints(joints);
    for (std::size_t j = 0; j < jointCount; ++j) {
      putVector(joints[j].position, out[j].position);
      out[j].quality = static_cast<std::int32_t>(joints[j].quality);
    }
    return fresh;
  }

 private:
  TripleBuffer<Frame> markers_;
  TripleBuffer<Limbs> limbs_;
  TripleBuffer<Joints> joints_;
};

}  // namespace kiip::detail
