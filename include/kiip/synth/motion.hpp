// SPDX-License-Identifier: MIT
// The synthetic actor's motion as smooth functions of time: a lead-in near the T-pose, the
// base pose, a gym that moves every joint through each of its degrees of freedom, and a
// walk-like performance. Forward kinematics from the root turns joint angles into limb
// transforms; the actor places markers and ground truth with the same transforms.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "kiip/core/shortest_arc.hpp"
#include "kiip/core/types.hpp"
#include "kiip/synth/body.hpp"
#include "kiip/synth/rng.hpp"
#include "kiip/synth/walk.hpp"

namespace kiip::synth {

namespace detail {

inline constexpr double pi = 3.141592653589793;
inline constexpr double two_pi = 6.283185307179586;
inline constexpr double deg = pi / 180.0;

/// Rotation by `angle` radians about coordinate axis 0 (x), 1 (y) or 2 (z).
inline Mat3d axisRotation(int axis, double angle) noexcept {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3d r;
  switch (axis) {
    case 0: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

/// 0 below 0, 1 above 1, and 6x^5 - 15x^4 + 10x^3 between: C2, flat at both ends.
constexpr double smootherstep(double x) noexcept {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

/// A smooth random signal in [-1, 1]: a slow and a fast sinusoid, w1 + w2 = 1.
struct Signal {
  double w1 = 0, f1 = 0, p1 = 0, w2 = 0, f2 = 0, p2 = 0;
  [[nodiscard]] double value(double t) const noexcept {
    return w1 * std::sin(two_pi * f1 * t + p1) + w2 * std::sin(two_pi * f2 * t + p2);
  }
  /// Draws weights, frequencies (Hz) and phases from the seed. Slow in [slow_lo, slow_hi],
  /// fast in [fast_lo, fast_hi], slow weight in [0.78, 0.88].
  static Signal draw(const CounterRng& rng, std::uint64_t a, std::uint64_t b, double slow_lo,
                     double slow_hi, double fast_lo, double fast_hi) noexcept {
    Signal s;
    s.w1 = rng.uniform(0.78, 0.88, Stream::Motion, a, b, 0);
    s.w2 = 1.0 - s.w1;
    s.f1 = rng.uniform(slow_lo, slow_hi, Stream::Motion, a, b, 1);
    s.f2 = rng.uniform(fast_lo, fast_hi, Stream::Motion, a, b, 2);
    s.p1 = rng.uniform(0.0, two_pi, Stream::Motion, a, b, 3);
    s.p2 = rng.uniform(0.0, two_pi, Stream::Motion, a, b, 4);
    return s;
  }
};

/// One rotational degree of freedom of a joint, for the left side (or the centre line):
/// rotation about coordinate axis `axis` of the parent's base-pose frame by `sign` times
/// the anatomical angle, which ranges over [lo, hi] degrees (positive = flexion, abduction,
/// elevation, protraction, plantar flexion, inversion, radial deviation). The right side
/// mirrors the left (x -> -x), which negates rotations about y and z.
struct DofSpec {
  int axis = 0;
  double sign = 1.0;
  double lo = 0.0, hi = 0.0;
  [[nodiscard]] constexpr double centre() const noexcept { return 0.5 * (lo + hi); }
  [[nodiscard]] constexpr double half() const noexcept { return 0.5 * (hi - lo); }
  [[nodiscard]] constexpr bool oneSided() const noexcept { return lo == 0.0 && hi > 0.0; }
};

/// A joint's local rotation is R(dof[0]) R(dof[1]) R(dof[2]) (dof[2] acts first).
using JointDofs = std::array<DofSpec, 3>;

/// Anatomical ranges (degrees). Where anatomy gives less than 24 degrees each way (wrist
/// twist, sternoclavicular protraction and axial rotation, ankle abduction), the range is
/// widened to +-24 so that every degree of freedom is exercised by at least ~30 degrees.
/// Elbows and knees have no third degree of freedom (no varus/valgus).
inline JointDofs jointDofs(std::size_t joint) noexcept {
  const std::string_view n = FullBodyTraits::jointName(joint);
  auto is = [n](std::string_view prefix) { return n.substr(0, prefix.size()) == prefix; };
  if (is("waist")) return {{{0, 1, -20, 40}, {2, 1, -30, 30}, {1, 1, -35, 35}}};
  if (is("neck")) return {{{0, 1, -35, 45}, {2, 1, -35, 35}, {1, 1, -60, 60}}};
  if (is("sternoclavicular")) return {{{1, -1, -24, 24}, {2, 1, -12, 36}, {0, 1, -24, 24}}};
  if (is("shoulder")) return {{{1, -1, -30, 90}, {2, 1, -80, 60}, {0, 1, -60, 60}}};
  if (is("elbow")) return {{{1, -1, 0, 130}, {0, 1, -60, 60}, {2, 1, 0, 0}}};
  if (is("wrist")) return {{{2, -1, -60, 60}, {1, -1, -32, 22}, {0, 1, -24, 24}}};
  if (is("hip")) return {{{0, -1, -20, 80}, {2, 1, -22, 40}, {1, 1, -35, 35}}};
  if (is("knee")) return {{{0, 1, 0, 110}, {1, 1, -25, 25}, {2, 1, 0, 0}}};
  return {{{0, 1, -22, 45}, {2, -1, -20, 30}, {1, 1, -24, 24}}};  // ankle
}

/// Sign of a degree of freedom on one side: mirroring x -> -x keeps rotations about x and
/// negates those about y and z.
constexpr double sideSign(const DofSpec& d, int side) noexcept {
  return side == 1 && d.axis != 0 ? -d.sign : d.sign;
}

/// Frame counts of the actor's segments. Frame `leadIn` is the base pose and the gym's
/// first frame; the performance starts at leadIn + gym.
struct Layout {
  double rate = 120.0;
  std::size_t lead_in = 0, gym = 1, performance = 0;
  [[nodiscard]] constexpr std::size_t base() const noexcept { return lead_in; }
  [[nodiscard]] constexpr std::size_t performanceBegin() const noexcept { return lead_in + gym; }
  [[nodiscard]] constexpr std::size_t total() const noexcept { return lead_in + gym + performance; }
};

/// Every limb's transform in one frame, plus the joints: a rigid point with base-pose
/// position t is at R[l] t + d[l]; local[j] = R[parent]^T R[child]; joints[j] world.
struct Pose {
  std::array<Mat3d, Fb::limb_count> R;
  std::array<Vec3d, Fb::limb_count> d;
  std::array<Mat3d, Fb::joint_count> local;
  std::array<Vec3d, Fb::joint_count> joints;
};

}  // namespace detail

/// The motion of one actor: all its random parameters are drawn once, in the constructor;
/// evaluate() is then a pure function of the frame index.
class Motion {
 public:
  static constexpr std::size_t joint_count = detail::Fb::joint_count;
  /// Signals per segment: three per joint, then root yaw, pitch, roll, then root x, y, z.
  static constexpr std::size_t signal_count = 3 * joint_count + 6;

  Motion() = default;
  /// Set-up: draws parameters and integrates the performance's travel path. With
  /// `planted_feet` the travel is instead what the stance foot pushes: a foot on the floor
  /// stays where it is (a walk rather than a skate, for foot-contact work).
  /// With `walk.enabled` the performance is instead an overground walk over planned
  /// footprints (synth/walk.hpp): heel strike, foot flat with the foot exactly still, toe off.
  /// `gym_range_scale` scales every joint angle of the gym (Realism::gymRangeScale).
  Motion(const Body& body, const detail::Layout& layout, std::uint64_t seed, bool hinge_knees,
         bool hinge_elbows, bool planted_feet = false, const WalkOptions& walk = {},
         double gym_range_scale = 1.0);

  /// The pose at frame k (clamped to the last frame). Never allocates.
  void evaluate(std::size_t k, detail::Pose& pose) const noexcept;

  [[nodiscard]] const detail::Layout& layout() const noexcept { return layout_; }
  /// The anatomical degrees of freedom of a joint (left-side signs), as used by the gym.
  [[nodiscard]] const detail::JointDofs& dofs(std::size_t joint) const noexcept {
    return dofs_[joint];
  }
  /// True when a joint's degree of freedom is held at zero (a hinge option).
  [[nodiscard]] bool frozen(std::size_t joint, std::size_t dof) const noexcept {
    return dof_scale_[joint][dof] == 0.0;
  }
  /// Whether the performance is the planned walk, and its plan (stances, foot poses).
  [[nodiscard]] bool walking() const noexcept { return walking_; }
  [[nodiscard]] const detail::WalkPlan& walkPlan() const noexcept { return walk_; }

 private:
  struct Angles {
    std::array<std::array<double, 3>, joint_count> joint{};  // anatomical, radians
    std::array<double, 2> shoulder_down{};                    // performance arm drop, radians
    std::array<double, 2> shoulder_swing{};
    double yaw = 0, pitch = 0, roll = 0;                      // root, radians
    Vec3d offset = Vec3d::Zero();                             // root travel from the pivot
  };

  void leadInAngles(double t, Angles& a) const noexcept;
  void gymAngles(double t, Angles& a) const noexcept;
  void performanceAngles(double t, std::size_t frame, Angles& a) const noexcept;
  void forwardKinematics(const Angles& a, detail::Pose& pose) const noexcept;

  Body body_;
  detail::Layout layout_;
  std::array<detail::JointDofs, joint_count> dofs_{};
  std::array<std::array<double, 3>, joint_count> dof_scale_{};  // seed's amplitude factor; 0 = frozen
  std::array<detail::Signal, signal_count> lead_in_{}, gym_{}, perform_{};
  double gait_frequency_ = 0.9, gait_phase_ = 0.0;
  double turn_ = 0.0, weave_ = 0.0, weave_frequency_ = 0.15, weave_phase_ = 0.0;
  double speed_ = 1.1;
  double scale_ = 1.0;  // height / 1.75, for translations
  double ramp_gym_ = 1.5, ramp_perform_ = 2.0;
  double gym_range_scale_ = 1.0;
  std::vector<std::array<double, 2>> path_;  // performance root travel (x, z), per frame
  double rest_ankle_height_ = 0.0;
  double soft_ = 0.008;  // metres: softness of the min over the two ankles' heights
  bool planted_feet_ = false;
  bool walking_ = false;
  detail::WalkPlan walk_;
  std::vector<double> walk_drop_;  // metres the pelvis lowers, per performance frame

  void walkRoot(double t, std::size_t frame, Angles& a) const noexcept;
  void walkLegs(double t, detail::Pose& pose) const noexcept;
  void planWalk(const WalkOptions& walk, const CounterRng& rng);

  [[nodiscard]] double heading(double t) const noexcept;
  void plantFeet();
  /// Weight of the left foot's stance (1: the left foot carries the body), by gait phase.
  [[nodiscard]] double leftStance(double t) const noexcept {
    const double phase = detail::two_pi * gait_frequency_ * t + gait_phase_;
    return 1.0 / (1.0 + std::exp(std::cos(phase) / 0.08));
  }
  void levelFeet(detail::Pose& pose) const noexcept;
};

inline Motion::Motion(const Body& body, const detail::Layout& layout, std::uint64_t seed,
                      bool hinge_knees, bool hinge_elbows, bool planted_feet,
                      const WalkOptions& walk, double gym_range_scale)
    : body_(body), layout_(layout), gym_range_scale_(gym_range_scale),
      planted_feet_(planted_feet) {
  using detail::Fb;
  using detail::Signal;
  const CounterRng rng(seed);
  scale_ = body.height / 1.75;
  for (std::size_t j = 0; j < joint_count; ++j) {
    dofs_[j] = detail::jointDofs(j);
    for (std::size_t i = 0; i < 3; ++i) {
      const bool unused = dofs_[j][i].lo == 0.0 && dofs_[j][i].hi == 0.0;
      dof_scale_[j][i] = unused ? 0.0 : rng.uniform(0.92, 1.0, Stream::Motion, 100 + j, i, 9);
    }
  }
  for (std::size_t side = 0; side < 2; ++side) {
    if (hinge_knees) dof_scale_[Fb::knee[side]][1] = 0.0;
    if (hinge_elbows) dof_scale_[Fb::elbow[side]][1] = 0.0;
  }
  for (std::size_t s = 0; s < signal_count; ++s) {
    lead_in_[s] = Signal::draw(rng, 1000 + s, 0, 0.3, 0.6, 0.8, 1.4);
    gym_[s] = Signal::draw(rng, 2000 + s, 0, 0.14, 0.26, 0.45, 0.8);
    perform_[s] = Signal::draw(rng, 3000 + s, 0, 0.12, 0.3, 0.5, 1.0);
  }
  gait_frequency_ = rng.uniform(0.85, 0.95, Stream::Path, 0) / std::sqrt(scale_);
  gait_phase_ = rng.uniform(0.0, detail::two_pi, Stream::Path, 1);
  const double turn_sign = rng.uniform(Stream::Path, 2) < 0.5 ? -1.0 : 1.0;
  turn_ = turn_sign * rng.uniform(70.0, 110.0, Stream::Path, 3) * detail::deg;
  weave_ = rng.uniform(6.0, 12.0, Stream::Path, 4) * detail::deg;
  weave_frequency_ = rng.uniform(0.12, 0.2, Stream::Path, 5);
  weave_phase_ = rng.uniform(0.0, detail::two_pi, Stream::Path, 6);
  speed_ = rng.uniform(1.0, 1.25, Stream::Path, 7) * scale_;

  const double gym_seconds = static_cast<double>(layout.gym) / layout.rate;
  const double perform_seconds = static_cast<double>(layout.performance) / layout.rate;
  ramp_gym_ = std::min(1.5, gym_seconds / 4.0);
  ramp_perform_ = std::max(std::min(2.0, perform_seconds / 2.0), 1e-9);
  rest_ankle_height_ = body.joints[Fb::ankle[0]].y();
  soft_ = 0.008 * scale_;

  // The travel path: the heading and speed are analytic, the position their integral
  // (Simpson's rule on 8 sub-intervals per frame, far below any noise level).
  path_.assign(layout.performance, {0.0, 0.0});
  double x = 0.0, z = 0.0;
  const double h = 1.0 / layout.rate;
  auto velocity = [&](double t) {
    const double v = speed_ * detail::smootherstep(t / ramp_perform_);
    const double psi = heading(t);
    return std::array<double, 2>{v * std::sin(psi), v * std::cos(psi)};
  };
  for (std::size_t k = 0; k < layout.performance; ++k) {
    path_[k] = {x, z};
    const double t0 = static_cast<double>(k) * h;
    constexpr int n = 8;
    const double dt = h / n;
    double sx = 0.0, sz = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const auto v = velocity(t0 + i * dt);
      sx += w * v[0];
      sz += w * v[1];
    }
    x += sx * dt / 3.0;
    z += sz * dt / 3.0;
  }
  if (planted_feet_) plantFeet();
  if (walk.enabled) planWalk(walk, rng);
}

inline void Motion::planWalk(const WalkOptions& walk, const CounterRng& rng) {
  using detail::Fb;
  const double seconds = static_cast<double>(layout_.performance) / layout_.rate;
  walk_ = detail::WalkPlan(body_, walk, seconds, layout_.rate, layout_.performanceBegin(),
                           rng.uniform(Stream::Path, 20), rng.uniform(Stream::Path, 21),
                           rng.uniform(Stream::Path, 22), rng.uniform(Stream::Path, 23));
  walking_ = true;
  gait_frequency_ = 1.0 / walk_.stride();
  gait_phase_ = walk_.gaitPhase(0.0);
  // How far the pelvis must lower, frame by frame, for each leg to reach its foot without
  // stretching past (1 - 3.5 %) of its length once walking (fully straight in the T-pose);
  // then the largest need within +-0.1 s, smoothed by a raised cosine of that half-width, so
  // the pelvis moves smoothly and every frame gets at least what it needs.
  const std::size_t n = layout_.performance;
  std::vector<double> need(n, 0.0);
  walk_drop_.assign(n, 0.0);
  detail::Pose pose;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / layout_.rate;
    Angles a;
    performanceAngles(t, k, a);
    walkRoot(t, k, a);
    forwardKinematics(a, pose);
    const double e = detail::smootherstep(t / ramp_perform_);
    for (std::size_t s = 0; s < 2; ++s) {
      Mat3d r;
      Vec3d ankle;
      walk_.foot(static_cast<int>(s), t, r, ankle);
      const double length = (body_.joints[Fb::knee[s]] - body_.joints[Fb::hip[s]]).norm() +
                            (body_.joints[Fb::ankle[s]] - body_.joints[Fb::knee[s]]).norm();
      const double reach = length * (1.0 - 0.035 * e);
      const Vec3d to = pose.joints[Fb::hip[s]] - ankle;
      const double across2 = to.x() * to.x() + to.z() * to.z();
      const double up = reach * reach > across2 ? std::sqrt(reach * reach - across2) : 0.0;
      need[k] = std::max(need[k], to.y() - up);
    }
  }
  const auto w = static_cast<std::ptrdiff_t>(std::llround(0.1 * layout_.rate));
  std::vector<double> envelope(n, 0.0);
  const auto last = static_cast<std::ptrdiff_t>(n) - 1;
  for (std::ptrdiff_t k = 0; k <= last; ++k)
    for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(0, k - w); j <= std::min(last, k + w); ++j)
      envelope[static_cast<std::size_t>(k)] =
          std::max(envelope[static_cast<std::size_t>(k)], need[static_cast<std::size_t>(j)]);
  for (std::ptrdiff_t k = 0; k <= last; ++k) {
    double sum = 0.0, weight = 0.0;
    for (std::ptrdiff_t j = -w; j <= w; ++j) {
      const std::ptrdiff_t i = std::clamp(k + j, std::ptrdiff_t{0}, last);
      const double c = 0.5 * (1.0 + std::cos(detail::pi * static_cast<double>(j) /
                                               static_cast<double>(w + 1)));
      sum += c * envelope[static_cast<std::size_t>(i)];
      weight += c;
    }
    walk_drop_[static_cast<std::size_t>(k)] = sum / weight;
  }
}

inline void Motion::walkRoot(double t, std::size_t frame, Angles& a) const noexcept {
  // The pelvis follows the walk's path and heading; it sways over the stance foot and lowers
  // where a leg needs it (walk_drop_).
  const auto p = walk_.pelvis(t);
  const double walking = walk_.walking(t);
  const double phase = detail::two_pi * gait_frequency_ * t + gait_phase_;
  a.yaw += p[2] - heading(t);
  const Vec3d left(std::cos(p[2]), 0.0, -std::sin(p[2]));
  const double sway = 0.012 * scale_ * walking * std::cos(phase - 3.5);
  const double drop = frame < walk_drop_.size() ? walk_drop_[frame] : 0.0;
  a.offset = Vec3d(p[0], -drop, p[1]) + sway * left;
}

inline void Motion::walkLegs(double t, detail::Pose& pose) const noexcept {
  // Each leg reaches its planned foot by two-bone IK from the hip, the knee bending towards
  // the foot's forward direction (a hinge: the knee's local rotation is about one axis).
  using detail::Fb;
  const std::size_t root = static_cast<std::size_t>(FullBodyTraits::root);
  auto frame = [](const Vec3d& along, const Vec3d& normal) {
    Mat3d f;
    f.col(0) = along;
    f.col(1) = normal;
    f.col(2) = along.cross(normal);
    return f;
  };
  for (std::size_t s = 0; s < 2; ++s) {
    Mat3d foot_rotation;
    Vec3d target;
    walk_.foot(static_cast<int>(s), t, foot_rotation, target);
    const Vec3d& hip_b = body_.joints[Fb::hip[s]];
    const Vec3d& knee_b = body_.joints[Fb::knee[s]];
    const Vec3d& ankle_b = body_.joints[Fb::ankle[s]];
    const double l1 = (knee_b - hip_b).norm(), l2 = (ankle_b - knee_b).norm();
    const Vec3d hip = pose.joints[Fb::hip[s]];
    const Vec3d to = target - hip;
    const double d = std::min(to.norm(), (l1 + l2) * (1.0 - 1e-12));
    const Vec3d u = to.normalized();
    Vec3d w = foot_rotation * Vec3d::UnitZ();
    w -= w.dot(u) * u;
    w.normalize();
    const double c = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0);
    const Vec3d knee = hip + l1 * (c * u + std::sqrt(std::max(0.0, 1.0 - c * c)) * w);
    const Vec3d ankle = hip + d * u;
    const Vec3d n = u.cross(w).normalized();
    const Vec3d n_b = Vec3d(0.0, -1.0, 0.0).cross(Vec3d::UnitZ());
    const Mat3d thigh = frame((knee - hip).normalized(), n) *
                        frame((knee_b - hip_b).normalized(), n_b).transpose();
    const Mat3d shin = frame((ankle - knee).normalized(), n) *
                       frame((ankle_b - knee_b).normalized(), n_b).transpose();
    const std::size_t ul = Fb::upper_leg[s], ll = Fb::lower_leg[s], ft = Fb::foot[s];
    pose.R[ul] = thigh;
    pose.R[ll] = shin;
    pose.R[ft] = foot_rotation;
    pose.d[ul] = hip - thigh * hip_b;
    pose.d[ll] = knee - shin * knee_b;
    pose.d[ft] = ankle - foot_rotation * ankle_b;
    pose.joints[Fb::knee[s]] = knee;
    pose.joints[Fb::ankle[s]] = ankle;
    pose.local[Fb::hip[s]] = pose.R[root].transpose() * thigh;
    pose.local[Fb::knee[s]] = thigh.transpose() * shin;
    pose.local[Fb::ankle[s]] = shin.transpose() * foot_rotation;
  }
}

inline void Motion::plantFeet() {
  // Walk the body over its feet: each frame, the root moves by minus the horizontal motion of
  // the stance ankle, so the stance foot does not move. A leg is in stance while its hip
  // extends (the gait phase's cosine is negative); the weight switches feet smoothly over a
  // few frames at double support, where both feet are equally low.
  using detail::Fb;
  std::vector<std::array<double, 2>> path(path_.size(), {0.0, 0.0});
  for (auto& p : path_) p = {0.0, 0.0};
  std::array<Vec3d, 2> previous{Vec3d::Zero(), Vec3d::Zero()};
  double x = 0.0, z = 0.0;
  detail::Pose pose;
  for (std::size_t k = 0; k < path_.size(); ++k) {
    const double t = static_cast<double>(k) / layout_.rate;
    Angles a;
    performanceAngles(t, k, a);
    forwardKinematics(a, pose);
    const Vec3d left = pose.joints[Fb::ankle[0]], right = pose.joints[Fb::ankle[1]];
    if (k > 0) {
      const double w = leftStance(t);
      x -= w * (left.x() - previous[0].x()) + (1.0 - w) * (right.x() - previous[1].x());
      z -= w * (left.z() - previous[0].z()) + (1.0 - w) * (right.z() - previous[1].z());
    }
    path[k] = {x, z};
    previous = {left, right};
  }
  path_ = std::move(path);
}

inline double Motion::heading(double t) const noexcept {
  const double perform_seconds = static_cast<double>(layout_.performance) / layout_.rate;
  const double u = perform_seconds > 0.0 ? t / perform_seconds : 0.0;
  // A slow turn through turn_ over the whole performance, plus a weave that fades in.
  return turn_ * detail::smootherstep(u) +
         detail::smootherstep(t / ramp_perform_) * weave_ *
             std::sin(detail::two_pi * weave_frequency_ * t + weave_phase_);
}

inline void Motion::leadInAngles(double t, Angles& a) const noexcept {
  // Near the T-pose, fading into it with zero velocity at the base pose: w(1) = w'(1) = 0.
  const double seconds = static_cast<double>(layout_.lead_in) / layout_.rate;
  const double u = 1.0 - t / seconds;
  const double w = u * u;
  const double amplitude = 4.0 * detail::deg;
  for (std::size_t j = 0; j < joint_count; ++j)
    for (std::size_t i = 0; i < 3; ++i) {
      const double v = lead_in_[3 * j + i].value(t);
      const double shape = dofs_[j][i].oneSided() ? 0.5 * (1.0 + v) : v;
      a.joint[j][i] = dof_scale_[j][i] == 0.0 ? 0.0 : w * amplitude * shape;
    }
  const std::size_t r = 3 * joint_count;
  a.yaw = w * 3.0 * detail::deg * lead_in_[r].value(t);
  a.pitch = w * 2.0 * detail::deg * lead_in_[r + 1].value(t);
  a.roll = w * 2.0 * detail::deg * lead_in_[r + 2].value(t);
  for (int i = 0; i < 3; ++i)
    a.offset[i] = w * 0.01 * scale_ * lead_in_[r + 3 + static_cast<std::size_t>(i)].value(t);
}

inline void Motion::gymAngles(double t, Angles& a) const noexcept {
  const double seconds = static_cast<double>(layout_.gym) / layout_.rate;
  const double e = detail::smootherstep(t / ramp_gym_) *
                   detail::smootherstep((seconds - t) / ramp_gym_);
  for (std::size_t j = 0; j < joint_count; ++j)
    for (std::size_t i = 0; i < 3; ++i) {
      const detail::DofSpec& d = dofs_[j][i];
      const double v = gym_[3 * j + i].value(t);
      a.joint[j][i] =
          e * (d.centre() + dof_scale_[j][i] * d.half() * v) * detail::deg *
          (dof_scale_[j][i] == 0.0 ? 0.0 : 1.0);
      // Apart, so that the default (1) leaves the expression above, and its rounding, as is.
      if (gym_range_scale_ != 1.0) a.joint[j][i] *= gym_range_scale_;
    }
  // The actor stays in place, swaying a little.
  const std::size_t r = 3 * joint_count;
  a.yaw = e * 12.0 * detail::deg * gym_[r].value(t);
  a.pitch = e * 6.0 * detail::deg * gym_[r + 1].value(t);
  a.roll = e * 6.0 * detail::deg * gym_[r + 2].value(t);
  a.offset = e * scale_ *
             Vec3d(0.02 * gym_[r + 3].value(t), 0.01 * gym_[r + 4].value(t),
                   0.02 * gym_[r + 5].value(t));
}

inline void Motion::performanceAngles(double t, std::size_t frame, Angles& a) const noexcept {
  using detail::Fb;
  using detail::deg;
  const double e = detail::smootherstep(t / ramp_perform_);
  // Every degree of freedom moves a little at random: the legs least, so the walk shows,
  // the small-ranged clavicles most, so they move visibly too.
  for (std::size_t j = 0; j < joint_count; ++j) {
    const bool leg = j == Fb::hip[0] || j == Fb::hip[1] || j == Fb::knee[0] ||
                     j == Fb::knee[1] || j == Fb::ankle[0] || j == Fb::ankle[1];
    const bool clavicle = j == Fb::sternoclavicular[0] || j == Fb::sternoclavicular[1];
    const double fraction = leg ? 0.12 : clavicle ? 0.5 : 0.3;
    for (std::size_t i = 0; i < 3; ++i) {
      const detail::DofSpec& d = dofs_[j][i];
      const double v = perform_[3 * j + i].value(t);
      const double shape = d.oneSided() ? 0.5 * (1.0 + v) : v;
      a.joint[j][i] = dof_scale_[j][i] * fraction * d.half() * shape * deg;
    }
  }
  // Gait: the right leg half a cycle behind the left; each arm swings with the other leg.
  const double phase = detail::two_pi * gait_frequency_ * t + gait_phase_;
  for (std::size_t side = 0; side < 2; ++side) {
    const double p = phase + (side == 1 ? detail::pi : 0.0);
    const double q = p + detail::pi;  // the opposite leg
    const double knee_shape = 0.5 * (1.0 + std::cos(p));
    a.joint[Fb::hip[side]][0] += (6.0 + 18.0 * std::sin(p)) * deg;
    a.joint[Fb::hip[side]][1] += 3.0 * std::sin(p) * deg;
    a.joint[Fb::knee[side]][0] += (5.0 + 55.0 * knee_shape * knee_shape * knee_shape) * deg;
    a.joint[Fb::ankle[side]][0] += (5.0 - 12.0 * std::sin(p)) * deg;
    a.joint[Fb::elbow[side]][0] += (22.0 + 12.0 * std::sin(q)) * deg;
    a.shoulder_down[side] = e * 75.0 * deg;
    a.shoulder_swing[side] = e * 18.0 * std::sin(q) * deg;
  }
  a.joint[Fb::waist][2] += -5.0 * std::sin(phase) * deg;
  for (auto& joint : a.joint)
    for (double& angle : joint) angle *= e;

  const std::size_t r = 3 * joint_count;
  a.yaw = heading(t) + e * (5.0 * std::sin(phase) + 4.0 * perform_[r].value(t)) * deg;
  a.pitch = e * (2.0 * std::sin(2.0 * phase) + 3.0 * perform_[r + 1].value(t)) * deg;
  a.roll = e * (3.0 * std::sin(2.0 * phase) + 3.0 * perform_[r + 2].value(t)) * deg;
  const std::size_t k = frame < path_.size() ? frame : path_.size() - 1;
  a.offset = Vec3d(path_[k][0], 0.0, path_[k][1]);
  if (!planted_feet_)
    a.offset += e * scale_ * Vec3d(0.01 * perform_[r + 3].value(t), 0.0, 0.01 * perform_[r + 5].value(t));
}

inline void Motion::evaluate(std::size_t k, detail::Pose& pose) const noexcept {
  const std::size_t last = layout_.total() - 1;
  if (k > last) k = last;
  Angles a;
  const double rate = layout_.rate;
  const bool performing = k >= layout_.performanceBegin();
  if (k < layout_.base())
    leadInAngles(static_cast<double>(k) / rate, a);
  else if (!performing)
    gymAngles(static_cast<double>(k - layout_.base()) / rate, a);
  else
    performanceAngles(static_cast<double>(k - layout_.performanceBegin()) / rate,
                      k - layout_.performanceBegin(), a);
  if (performing && walking_) {
    const double t = static_cast<double>(k - layout_.performanceBegin()) / rate;
    walkRoot(t, k - layout_.performanceBegin(), a);
    forwardKinematics(a, pose);
    walkLegs(t, pose);
    return;
  }
  forwardKinematics(a, pose);
  if (performing && planted_feet_) levelFeet(pose);
  if (performing) {
    // Stand on the lower foot: lift or lower everything so that the lower ankle (a smooth
    // minimum of the two) is at its rest height. Zero in the T-pose, so the walk starts
    // without a jump; it gives the walk its bobbing.
    using detail::Fb;
    const double yl = pose.joints[Fb::ankle[0]].y(), yr = pose.joints[Fb::ankle[1]].y();
    const double lo = std::min(yl, yr);
    const double smooth_min =
        lo - soft_ * std::log(std::exp(-(yl - lo) / soft_) + std::exp(-(yr - lo) / soft_));
    const double shift = (rest_ankle_height_ - soft_ * std::log(2.0)) - smooth_min;
    const Vec3d up(0.0, shift, 0.0);
    for (auto& d : pose.d) d += up;
    for (auto& j : pose.joints) j += up;
  }
}

inline void Motion::levelFeet(detail::Pose& pose) const noexcept {
  // Flat-footed: each sole stays level (keeping its heading), so a foot on the floor
  // neither digs its toes in nor lifts its heel, and a swinging foot clears the floor.
  using detail::Fb;
  for (std::size_t side = 0; side < 2; ++side) {
    const std::size_t foot = Fb::foot[side], shin = Fb::lower_leg[side];
    const std::size_t ankle = Fb::ankle[side];
    const Eigen::Quaterniond level =
        shortestArc<double>(pose.R[foot] * Vec3d::UnitY(), Vec3d::UnitY());
    pose.R[foot] = level.toRotationMatrix() * pose.R[foot];
    pose.local[ankle] = pose.R[shin].transpose() * pose.R[foot];
    pose.d[foot] = pose.joints[ankle] - pose.R[foot] * body_.joints[ankle];
  }
}

inline void Motion::forwardKinematics(const Angles& a, detail::Pose& pose) const noexcept {
  using detail::axisRotation;
  using detail::Fb;
  const std::size_t root = static_cast<std::size_t>(FullBodyTraits::root);
  pose.R[root] = axisRotation(1, a.yaw) * axisRotation(0, a.pitch) * axisRotation(2, a.roll);
  pose.d[root] = body_.root_pivot + a.offset - pose.R[root] * body_.root_pivot;
  for (std::size_t i = 0; i < joint_count; ++i) {
    const std::size_t j = static_cast<std::size_t>(FullBodyTraits::jointOrder[i]);
    const int side = Fb::sideOfJoint(j);
    Mat3d q = Mat3d::Identity();
    if (j == Fb::shoulder[static_cast<std::size_t>(side)]) {
      // The performance's arm drop and swing, about the parent's fixed axes.
      const double mirror = side == 1 ? -1.0 : 1.0;
      const std::size_t s = static_cast<std::size_t>(side);
      q = axisRotation(0, -a.shoulder_swing[s]) * axisRotation(2, -mirror * a.shoulder_down[s]);
    }
    for (std::size_t dof = 0; dof < 3; ++dof) {
      const detail::DofSpec& d = dofs_[j][dof];
      const double angle = a.joint[j][dof];
      if (angle != 0.0) q = q * axisRotation(d.axis, detail::sideSign(d, side) * angle);
    }
    const std::size_t parent = static_cast<std::size_t>(FullBodyTraits::jointParent[j]);
    const std::size_t child = static_cast<std::size_t>(FullBodyTraits::jointChild[j]);
    const Vec3d& c = body_.joints[j];
    pose.local[j] = q;
    pose.R[child] = pose.R[parent] * q;
    pose.joints[j] = pose.R[parent] * c + pose.d[parent];
    pose.d[child] = pose.joints[j] - pose.R[child] * c;
  }
}

}  // namespace kiip::synth
