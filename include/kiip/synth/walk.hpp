// SPDX-License-Identifier: MIT
// An overground walk for the synthetic actor (ActorOptions::walk): the feet follow planned
// footprints through heel strike, a heel pivot, foot flat (the foot exactly still), a toe
// pivot and toe off; the legs reach them by analytic IK from the hips, which lower where a
// leg would have to stretch. Standing still first, then a speed ramp and a turn. The stance
// phases are the ground truth of foot-contact work (Actor::stances()).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "kiip/core/types.hpp"
#include "kiip/synth/body.hpp"

namespace kiip::synth {

/// What the walk does. Zero or NaN: drawn from the seed.
struct WalkOptions {
  bool enabled = false;
  double speed = 0.0;          ///< m/s once up to speed (for a 1.75 m actor); 0: drawn in [1.0, 1.6]
  double turnDegrees = std::numeric_limits<double>::quiet_NaN();  ///< NaN: +-[30, 90] drawn
  double standSeconds = 1.0;   ///< standing still (both feet flat) before the first step
  double rampSeconds = 1.2;    ///< from standing to full speed
};

/// One stance of one foot, seconds from the start of the performance: the heel strikes, the
/// foot rolls onto its sole about the heel (heel pivot), stays flat and still from
/// `footFlat` to `heelOff`, rolls over the ball of the foot (toe pivot) and leaves at
/// `toeOff`. The first stance of each foot is the standing one (`initial`: flat from 0).
/// Frames: the foot is flat in [flatBegin, flatEnd) (absolute frame indices).
struct Stance {
  int side = 0;  ///< 0 left, 1 right
  double heelStrike = 0.0, footFlat = 0.0, heelOff = 0.0, toeOff = 0.0;
  std::size_t flatBegin = 0, flatEnd = 0;
  bool initial = false;
  Vec3d ankle = Vec3d::Zero();  ///< where the ankle is while flat (world, metres)
  double heading = 0.0;         ///< the foot's yaw while flat, radians (0: facing +z)
};

namespace detail {

/// The walk's plan: footprints, timing and the pelvis path (set-up), and the foot pose at
/// any time (frame path: no allocation).
class WalkPlan {
 public:
  WalkPlan() = default;

  /// `seconds`: the performance's length; `rate`: frames per second; `first_frame`: the
  /// absolute index of the performance's first frame; `u1`...: uniform draws in [0, 1).
  WalkPlan(const Body& body, const WalkOptions& options, double seconds, double rate,
           std::size_t first_frame, double u_speed, double u_turn, double u_sign,
           double u_side) {
    scale_ = body.height / 1.75;
    const double H = body.height;
    speed_ = (options.speed > 0.0 ? options.speed : 1.0 + 0.6 * u_speed) * std::sqrt(scale_);
    turn_ = (std::isnan(options.turnDegrees) ? (u_sign < 0.5 ? -1.0 : 1.0) * (30.0 + 60.0 * u_turn)
                                             : options.turnDegrees) *
            0.017453292519943295;
    stand_ = std::max(0.0, options.standSeconds);
    ramp_ = std::max(1e-3, options.rampSeconds);
    // Cadence rises with speed (about 105 steps/min at 1.2 m/s, 116 at 1.6).
    step_period_ = 1.0 / ((1.45 + 0.3 * speed_ / std::sqrt(scale_)) / std::sqrt(scale_));
    stride_ = 2.0 * step_period_;
    for (std::size_t s = 0; s < 2; ++s) {
      base_ankle_[s] = body.joints[Fb::ankle[s]];
      lateral_[s] = base_ankle_[s].x() - body.root_pivot.x();
    }
    ankle_height_ = base_ankle_[0].y();
    heel_ = Vec3d(0.0, -ankle_height_, -0.045 * H);  // sole under the heel, from the ankle
    ball_ = Vec3d(0.0, -ankle_height_, 0.063 * H);   // sole under the metatarsal heads
    clearance_ = 0.045 * scale_;
    pivot_ = body.root_pivot;

    // The path of the pelvis: arclength by time (the speed ramps in after standing), the
    // heading by arclength (a turn through turn_ in the middle), the position integrated.
    rate_ = rate;
    const std::size_t n = static_cast<std::size_t>(std::ceil(seconds * rate)) + 2;
    const std::size_t sub = 8;
    samples_ = n * sub;
    dt_ = 1.0 / (rate * static_cast<double>(sub));
    arc_.assign(samples_ + 1, 0.0);
    for (std::size_t i = 1; i <= samples_; ++i)
      arc_[i] = arc_[i - 1] + 0.5 * dt_ * (speedAt(static_cast<double>(i - 1) * dt_) +
                                           speedAt(static_cast<double>(i) * dt_));
    const double total = arc_.back();
    turn_begin_ = 0.3 * total;
    turn_length_ = std::max(0.5, std::min(0.35 * total, std::abs(turn_) * 2.5 * scale_));
    xz_.assign(samples_ + 1, {0.0, 0.0});
    for (std::size_t i = 1; i <= samples_; ++i) {
      const double ds = arc_[i] - arc_[i - 1];
      const double psi = headingAtArc(0.5 * (arc_[i] + arc_[i - 1]));
      xz_[i] = {xz_[i - 1][0] + ds * std::sin(psi), xz_[i - 1][1] + ds * std::cos(psi)};
    }

    // Footprints. Foot a (the first to step) lifts its heel when walking starts; its heel
    // strikes come every stride from first_strike; foot b's half a stride later.
    const int a = u_side < 0.5 ? 0 : 1, b = 1 - a;
    const double T = stride_;
    const double first_strike = stand_ + (kToeOff - kHeelOff) * T + kSwing * T;
    auto add = [&](int side, double strike, bool initial) {
      Stance st;
      st.side = side;
      st.initial = initial;
      if (initial) {
        st.heelStrike = st.footFlat = 0.0;
        st.heelOff = side == a ? stand_ : first_strike + 0.5 * T - T + kHeelOff * T;
        st.toeOff = st.heelOff + (kToeOff - kHeelOff) * T;
        st.ankle = base_ankle_[static_cast<std::size_t>(side)];
        st.heading = 0.0;
      } else {
        st.heelStrike = strike;
        st.footFlat = strike + kFlat * T;
        st.heelOff = strike + kHeelOff * T;
        st.toeOff = strike + kToeOff * T;
        const double s = arcAt(strike) + 0.5 * speedAt(strike) * step_period_;
        const double psi = headingAtArc(s);
        const auto p = positionAtArc(s);
        const Vec3d left(std::cos(psi), 0.0, -std::sin(psi));
        st.ankle = Vec3d(pivot_.x() + p[0], ankle_height_, pivot_.z() + p[1]) +
                   0.9 * lateral_[static_cast<std::size_t>(side)] * left;
        st.heading = psi + (side == 0 ? 1.0 : -1.0) * 4.0 * 0.017453292519943295;
      }
      st.flatBegin = first_frame + static_cast<std::size_t>(std::ceil(st.footFlat * rate - 1e-9));
      st.flatEnd = first_frame + static_cast<std::size_t>(std::ceil(st.heelOff * rate - 1e-9));
      stances_.push_back(st);
    };
    add(b, 0.0, true);
    add(a, 0.0, true);
    for (int k = 0;; ++k) {
      const double ta = first_strike + k * T, tb = ta + 0.5 * T;
      if (ta > seconds + T) break;
      add(a, ta, false);
      add(b, tb, false);
    }
    std::stable_sort(stances_.begin(), stances_.end(),
                     [](const Stance& x, const Stance& y) { return x.heelStrike < y.heelStrike; });
    for (std::size_t i = 0; i < stances_.size(); ++i)
      per_foot_[static_cast<std::size_t>(stances_[i].side)].push_back(i);
    gait_phase_ = 1.5707963267948966 - 6.283185307179586 * (first_strike / T) +
                  (a == 1 ? 3.141592653589793 : 0.0);
  }

  [[nodiscard]] const std::vector<Stance>& stances() const noexcept { return stances_; }
  [[nodiscard]] double speed() const noexcept { return speed_; }
  [[nodiscard]] double turn() const noexcept { return turn_; }
  [[nodiscard]] double stride() const noexcept { return stride_; }
  /// Of the left leg: pi/2 at its heel strike (the hip most flexed), for the arm swing.
  [[nodiscard]] double gaitPhase(double t) const noexcept {
    return 6.283185307179586 * t / stride_ + gait_phase_;
  }
  /// 0 standing ... 1 walking at full speed.
  [[nodiscard]] double walking(double t) const noexcept { return speedAt(t) / speed_; }

  /// The pelvis pivot's travel (x, z) and heading at time t.
  [[nodiscard]] std::array<double, 3> pelvis(double t) const noexcept {
    const double s = arcAt(t);
    const auto p = positionAtArc(s);
    return {p[0], p[1], headingAtArc(s)};
  }

  /// The world pose of one foot at time t: its rotation from the base pose and its ankle.
  void foot(int side, double t, Mat3d& rotation, Vec3d& ankle) const noexcept {
    const auto& list = per_foot_[static_cast<std::size_t>(side)];
    // The stance that holds t, or the swing that ends at the next stance.
    std::size_t i = 0;
    while (i + 1 < list.size() && stances_[list[i + 1]].heelStrike <= t) ++i;
    const Stance& st = stances_[list[i]];
    if (t <= st.toeOff || i + 1 >= list.size()) {
      stancePose(st, std::min(t, st.toeOff), rotation, ankle);
      return;
    }
    const Stance& next = stances_[list[i + 1]];
    // Swing: a cubic Hermite from the toe-off pose to the heel-strike pose, matching the
    // ankle's velocity at both, lifted clear of the floor; pitch and heading ease across.
    const double duration = next.heelStrike - st.toeOff;
    const double u = std::clamp((t - st.toeOff) / duration, 0.0, 1.0);
    constexpr double h = 1e-4;
    Mat3d r0, r1, rtmp;
    Vec3d p0, p1, q0, q1;
    stancePose(st, st.toeOff, r0, p0);
    stancePose(st, st.toeOff - h, rtmp, q0);
    stancePose(next, next.heelStrike, r1, p1);
    stancePose(next, next.heelStrike + h, rtmp, q1);
    const Vec3d v0 = (p0 - q0) / h * duration, v1 = (q1 - p1) / h * duration;
    const double u2 = u * u, u3 = u2 * u;
    ankle = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * v0 + (-2 * u3 + 3 * u2) * p1 +
            (u3 - u2) * v1;
    const double lift = std::sin(3.141592653589793 * u);
    ankle.y() += clearance_ * lift * lift;
    const double w = u2 * u * (u * (6.0 * u - 15.0) + 10.0);
    const double pitch = (1.0 - w) * -kToePitch + w * kHeelPitch;
    const double heading = (1.0 - w) * st.heading + w * next.heading;
    rotation = footRotation(heading, pitch);
  }

  /// Sole points of a foot in its pose (world): the heel and the ball.
  [[nodiscard]] Vec3d heelPoint(const Mat3d& r, const Vec3d& ankle) const noexcept {
    return ankle + r * heel_;
  }
  [[nodiscard]] Vec3d ballPoint(const Mat3d& r, const Vec3d& ankle) const noexcept {
    return ankle + r * ball_;
  }

  static constexpr double kFlat = 0.08;     ///< foot flat, fraction of the stride after heel strike
  static constexpr double kHeelOff = 0.32;  ///< heel off
  static constexpr double kToeOff = 0.62;   ///< toe off
  static constexpr double kSwing = 1.0 - kToeOff;
  static constexpr double kHeelPitch = 16.0 * 0.017453292519943295;  ///< toes up at heel strike
  static constexpr double kToePitch = 32.0 * 0.017453292519943295;   ///< heel up at toe off

 private:
  [[nodiscard]] static Mat3d footRotation(double heading, double pitch) noexcept {
    // Yaw about +y, then pitch about the foot's lateral axis (positive: toes up).
    const double cy = std::cos(heading), sy = std::sin(heading);
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    Mat3d yaw, tilt;
    yaw << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
    tilt << 1, 0, 0, 0, cp, sp, 0, -sp, cp;
    return yaw * tilt;
  }

  void stancePose(const Stance& st, double t, Mat3d& rotation, Vec3d& ankle) const noexcept {
    const Mat3d flat = footRotation(st.heading, 0.0);
    if (t < st.footFlat && !st.initial) {
      const double u = std::clamp((t - st.heelStrike) / (st.footFlat - st.heelStrike), 0.0, 1.0);
      const double pitch = kHeelPitch * (1.0 - u) * (1.0 - u);
      rotation = footRotation(st.heading, pitch);
      const Vec3d heel = st.ankle + flat * heel_;
      ankle = heel - rotation * heel_;
    } else if (t <= st.heelOff) {
      rotation = flat;
      ankle = st.ankle;
    } else {
      const double u = std::clamp((t - st.heelOff) / (st.toeOff - st.heelOff), 0.0, 1.0);
      const double pitch = -kToePitch * u * u;
      rotation = footRotation(st.heading, pitch);
      const Vec3d ball = st.ankle + flat * ball_;
      ankle = ball - rotation * ball_;
    }
  }

  [[nodiscard]] double speedAt(double t) const noexcept {
    const double x = (t - stand_) / ramp_;
    const double w = x <= 0.0 ? 0.0 : x >= 1.0 ? 1.0 : x * x * x * (x * (6.0 * x - 15.0) + 10.0);
    return speed_ * w;
  }
  [[nodiscard]] double headingAtArc(double s) const noexcept {
    const double x = (s - turn_begin_) / turn_length_;
    const double w = x <= 0.0 ? 0.0 : x >= 1.0 ? 1.0 : x * x * x * (x * (6.0 * x - 15.0) + 10.0);
    return turn_ * w;
  }
  [[nodiscard]] double arcAt(double t) const noexcept {
    const double x = std::clamp(t / dt_, 0.0, static_cast<double>(samples_));
    const auto i = std::min(static_cast<std::size_t>(x), samples_ - 1);
    const double f = x - static_cast<double>(i);
    const double s = arc_[i] + f * (arc_[i + 1] - arc_[i]);
    return t > static_cast<double>(samples_) * dt_
               ? s + (t - static_cast<double>(samples_) * dt_) * speed_
               : s;
  }
  [[nodiscard]] std::array<double, 2> positionAtArc(double s) const noexcept {
    // arc_ is increasing (strictly once walking): find the sample by bisection.
    if (s <= 0.0) return {0.0, 0.0};
    std::size_t lo = 0, hi = samples_;
    if (s >= arc_[hi]) {
      const double psi = headingAtArc(s);
      const double extra = s - arc_[hi];
      return {xz_[hi][0] + extra * std::sin(psi), xz_[hi][1] + extra * std::cos(psi)};
    }
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (arc_[mid] <= s ? lo : hi) = mid;
    }
    const double span = arc_[hi] - arc_[lo];
    const double f = span > 0.0 ? (s - arc_[lo]) / span : 0.0;
    return {xz_[lo][0] + f * (xz_[hi][0] - xz_[lo][0]), xz_[lo][1] + f * (xz_[hi][1] - xz_[lo][1])};
  }

  double scale_ = 1.0, speed_ = 1.2, turn_ = 0.0, stand_ = 1.0, ramp_ = 1.2;
  double step_period_ = 0.55, stride_ = 1.1, gait_phase_ = 0.0;
  double ankle_height_ = 0.068, clearance_ = 0.045, rate_ = 120.0;
  double turn_begin_ = 0.0, turn_length_ = 1.0, dt_ = 1.0;
  std::size_t samples_ = 0;
  std::array<Vec3d, 2> base_ankle_{};
  std::array<double, 2> lateral_{};
  Vec3d heel_ = Vec3d::Zero(), ball_ = Vec3d::Zero(), pivot_ = Vec3d::Zero();
  std::vector<double> arc_;
  std::vector<std::array<double, 2>> xz_;
  std::vector<Stance> stances_;
  std::array<std::vector<std::size_t>, 2> per_foot_;
};

}  // namespace detail

}  // namespace kiip::synth
