// SPDX-License-Identifier: MIT
// The VMC protocol (protocol.vmc.info, Marionette spec V2.7) over OSC: the retargeted
// character as /VMC/Ext/Root/Pos and /VMC/Ext/Bone/Pos with Unity HumanBodyBones names, one
// bundle per frame, so EVMC4U, VMC4UE and VMC4B drive an avatar. Encoding and decoding
// into caller buffers; the coordinate change from Kiip (right-handed, y up) to Unity's
// left-handed y-up frame; the Kiip role -> humanoid bone table.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include <Eigen/Geometry>

#include "kiip/retarget/role.hpp"
#include "kiip/stream/osc.hpp"

namespace kiip::stream::vmc {

/// The port Marionettes (receivers) listen on by default.
inline constexpr std::uint16_t defaultPort = 39539;

/// /VMC/Ext/OK's calibration state.
enum class CalibrationState : std::int32_t {
  Uncalibrated = 0,
  WaitingForCalibrating = 1,
  Calibrating = 2,
  Calibrated = 3,
};

/// A position and rotation in Unity's frame: left-handed, y up, x right, z forward, metres;
/// quaternion (x, y, z, w) as Unity's Quaternion.
struct UnityTransform {
  std::array<float, 3> p{};
  std::array<float, 4> q{0.f, 0.f, 0.f, 1.f};
};

/// Kiip (right-handed, y up, metres) to Unity: the x axis is mirrored, p -> (-x, y, z). A
/// rotation R becomes S R S with S = diag(-1, 1, 1): about the mirrored axis by the opposite
/// angle, i.e. the quaternion (x, y, z, w) -> (x, -y, -z, w).
template <class S>
UnityTransform toUnity(const Eigen::Matrix<S, 3, 1>& position,
                       const Eigen::Quaternion<S>& rotation) noexcept {
  UnityTransform t;
  t.p = {static_cast<float>(-position.x()), static_cast<float>(position.y()),
         static_cast<float>(position.z())};
  t.q = {static_cast<float>(rotation.x()), static_cast<float>(-rotation.y()),
         static_cast<float>(-rotation.z()), static_cast<float>(rotation.w())};
  return t;
}

/// The inverse of toUnity (what a decoder applies to get Kiip's frame back).
inline void fromUnity(const UnityTransform& t, Eigen::Vector3d& position,
                      Eigen::Quaterniond& rotation) noexcept {
  position = Eigen::Vector3d(-double(t.p[0]), double(t.p[1]), double(t.p[2]));
  rotation = Eigen::Quaterniond(double(t.q[3]), double(t.q[0]), -double(t.q[1]), -double(t.q[2]));
}

/// Unity's HumanBodyBones names of the bones Kiip's roles can drive, or nullopt for a role
/// with no humanoid bone (the roll joints, None). A Spine/Neck chain: its first joint is
/// Spine/Neck; with `chainIndex` 1 a second spine joint is UpperChest only when the
/// character has no Chest role (callers pass hasChest).
constexpr std::optional<std::string_view> humanBoneName(SkeletonRole role) noexcept {
  switch (role) {
    case SkeletonRole::Hips: return "Hips";
    case SkeletonRole::Spine: return "Spine";
    case SkeletonRole::Chest: return "Chest";
    case SkeletonRole::Neck: return "Neck";
    case SkeletonRole::Head: return "Head";
    case SkeletonRole::ClavicleLeft: return "LeftShoulder";
    case SkeletonRole::ShoulderLeft: return "LeftUpperArm";
    case SkeletonRole::ElbowLeft: return "LeftLowerArm";
    case SkeletonRole::WristLeft: return "LeftHand";
    case SkeletonRole::ClavicleRight: return "RightShoulder";
    case SkeletonRole::ShoulderRight: return "RightUpperArm";
    case SkeletonRole::ElbowRight: return "RightLowerArm";
    case SkeletonRole::WristRight: return "RightHand";
    case SkeletonRole::HipLeft: return "LeftUpperLeg";
    case SkeletonRole::KneeLeft: return "LeftLowerLeg";
    case SkeletonRole::AnkleLeft: return "LeftFoot";
    case SkeletonRole::ToeLeft: return "LeftToes";
    case SkeletonRole::HipRight: return "RightUpperLeg";
    case SkeletonRole::KneeRight: return "RightLowerLeg";
    case SkeletonRole::AnkleRight: return "RightFoot";
    case SkeletonRole::ToeRight: return "RightToes";
    default: return std::nullopt;
  }
}

/// /VMC/Ext/OK loaded, calibration state, calibration mode (0: normal), tracking status
/// (V2.7; 1 tracked, 0 not).
inline void writeAvailable(osc::Writer& w, bool loaded, CalibrationState state,
                           bool tracking) noexcept {
  w.message("/VMC/Ext/OK", std::int32_t(loaded ? 1 : 0), static_cast<std::int32_t>(state),
            std::int32_t(0), std::int32_t(tracking ? 1 : 0));
}

/// /VMC/Ext/T: the sender's relative time, seconds.
inline void writeTime(osc::Writer& w, float seconds) noexcept {
  w.message("/VMC/Ext/T", seconds);
}

/// /VMC/Ext/Root/Pos "root" p q (V2.0 form: no MR scale and offset).
inline void writeRoot(osc::Writer& w, const UnityTransform& t) noexcept {
  w.message("/VMC/Ext/Root/Pos", std::string_view("root"), t.p[0], t.p[1], t.p[2], t.q[0],
            t.q[1], t.q[2], t.q[3]);
}

/// /VMC/Ext/Bone/Pos NAME p q: the bone's local position and rotation (relative to its
/// parent humanoid bone; Hips relative to the root).
inline void writeBone(osc::Writer& w, std::string_view name, const UnityTransform& t) noexcept {
  w.message("/VMC/Ext/Bone/Pos", name, t.p[0], t.p[1], t.p[2], t.q[0], t.q[1], t.q[2], t.q[3]);
}

/// A decoded /VMC/Ext/Root/Pos or /VMC/Ext/Bone/Pos. `name` refers into the packet.
struct BoneSample {
  std::string_view name{};
  UnityTransform transform{};
  bool root = false;
};

/// Decodes a Root/Pos or Bone/Pos message (string and seven floats; more arguments, as the
/// V2.1 MR scale and offset, are ignored as the spec allows). False for other addresses or
/// arguments of the wrong type or number.
inline bool decodeBone(osc::Message message, BoneSample& out) noexcept {
  const std::string_view address = message.address();
  if (address != "/VMC/Ext/Bone/Pos" && address != "/VMC/Ext/Root/Pos") return false;
  if (message.typeTags().substr(0, 8) != "sfffffff") return false;
  out.root = address == "/VMC/Ext/Root/Pos";
  osc::Argument a;
  if (!message.next(a)) return false;
  out.name = a.text;
  for (std::size_t k = 0; k < 7; ++k) {
    if (!message.next(a)) return false;
    const auto v = static_cast<float>(a.real);
    if (k < 3) out.transform.p[k] = v;
    else out.transform.q[k - 3] = v;
  }
  return true;
}

}  // namespace kiip::stream::vmc
