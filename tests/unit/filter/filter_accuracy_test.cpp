// SPDX-License-Identifier: MIT
// What the causal filter buys and costs, against the synthetic actor's ground truth: the
// walk's mean joint error over seeds and heights for each candidate estimator (the default
// must win), dropout and occlusions (coverage unchanged), and the lag on the fastest motion
// of the take and on a step, in milliseconds at the capture rate.
#include <boost/test/unit_test.hpp>

#include <kiip/filter/causal.hpp>
#include <kiip/filter/joint_filter.hpp>
#include <kiip/filter/constant_velocity.hpp>
#include <kiip/filter/one_euro.hpp>
#include <kiip/filter/pose_filter.hpp>

#include <algorithm>
#include <cmath>

#include "print.hpp"
#include "solved_take.hpp"

namespace {

using kiip::FullBody;
using kiip::Quality;
using kiip::Vec3d;
using Pose = kiip::ActorPose<double, FullBody>;
namespace kf = kiip::filter;
using Causal = kf::CausalFilter<double, FullBody>;
using World = kf::JointFilter<double, FullBody, kf::ConstantAcceleration<double>>;
using Velocity = kf::JointFilter<double, FullBody, kf::ConstantVelocity<double>>;
using OneEuro = kf::JointFilter<double, FullBody, kf::OneEuro<double>>;

struct Row {
  double raw = 0, causal = 0, world = 0, velocity = 0, oneEuro = 0;
};

Row measureWalk(const kiip::synth::ActorOptions& options) {
  const auto take = kiip::test::solveActor<double>(options);
  BOOST_TEST_REQUIRE(take.status.isOk());
  kf::NoFilter none;
  Causal causal;
  World world;
  Velocity velocity;
  OneEuro one_euro;
  return {kiip::test::measure(take, none).meanMm, kiip::test::measure(take, causal).meanMm,
          kiip::test::measure(take, world).meanMm, kiip::test::measure(take, velocity).meanMm,
          kiip::test::measure(take, one_euro).meanMm};
}

/// Seeds 1-4 at heights 1.5, 1.75 and 2 m (the proportions scale with the height), 1 mm
/// noise, the 10 s walk at `rate`: each actor's row printed, the averages returned.
Row walkAcrossActors(double rate, Row& worst) {
  Row sum;
  int n = 0;
  for (const std::uint64_t seed : {1, 2, 3, 4})
    for (const double height : {1.5, 1.75, 2.0}) {
      const Row r = measureWalk({.seed = seed, .height = height, .rate = rate, .noiseMm = 1.0});
      BOOST_TEST_MESSAGE("walk " << rate << " Hz, 1 mm noise, seed " << seed << ", " << height
                                 << " m: raw " << r.raw << ", causal (root-relative CA Kalman) "
                                 << r.causal << ", CA Kalman on world positions " << r.world
                                 << ", CV Kalman " << r.velocity << ", One-Euro " << r.oneEuro
                                 << " mm mean");
      // On every actor the filter must help, and the default must beat the other candidates.
      BOOST_TEST(r.causal < r.raw);
      BOOST_TEST(r.causal <= r.world);
      BOOST_TEST(r.causal <= r.velocity);
      BOOST_TEST(r.causal <= r.oneEuro);
      sum.raw += r.raw;
      sum.causal += r.causal;
      sum.world += r.world;
      sum.velocity += r.velocity;
      sum.oneEuro += r.oneEuro;
      worst.raw = std::max(worst.raw, r.raw);
      worst.causal = std::max(worst.causal, r.causal);
      worst.world = std::max(worst.world, r.world);
      worst.velocity = std::max(worst.velocity, r.velocity);
      worst.oneEuro = std::max(worst.oneEuro, r.oneEuro);
      ++n;
    }
  return {sum.raw / n, sum.causal / n, sum.world / n, sum.velocity / n, sum.oneEuro / n};
}

/// Truth of joint j at a time between frames (Catmull-Rom through the neighbouring frames:
/// its error on the actor's C2 motion is far below the lags measured).
Vec3d truthAt(const kiip::test::SolvedTake<double>& take, std::size_t j, double frame) {
  const auto last = static_cast<double>(take.truth.size() - 1);
  frame = std::clamp(frame, 1.0, last - 2.0);
  const auto k = static_cast<std::size_t>(frame);
  const double u = frame - static_cast<double>(k);
  const Vec3d& p0 = take.truth[k - 1][j];
  const Vec3d& p1 = take.truth[k][j];
  const Vec3d& p2 = take.truth[k + 1][j];
  const Vec3d& p3 = take.truth[k + 2][j];
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * u + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u * u +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * u * u * u);
}

struct Lag {
  std::size_t joint = 0;
  double time = 0;         ///< of the fastest frame, seconds from the base pose
  double speed = 0;        ///< m/s there
  double delayMs = 0;      ///< the time shift that best maps the truth onto the output
  double maxErrorMm = 0;   ///< the output's largest error in the window
  double meanErrorMm = 0;
};

/// The fastest joint-frame of the whole noise-free take (gym and walk): in the 0.5 s around
/// it, the filtered joint's error against the truth and its best-fit delay.
template <class Filter>
Lag lagOnTheFastestMotion(const kiip::test::SolvedTake<double>& take, Filter filter) {
  const double rate = take.options.rate;
  Lag lag;
  std::size_t fastest = 0;
  for (std::size_t k = 1; k + 1 < take.truth.size(); ++k)
    for (std::size_t j = 0; j < 16; ++j) {
      const double speed = (take.truth[k + 1][j] - take.truth[k - 1][j]).norm() * rate / 2.0;
      if (speed > lag.speed) {
        lag.speed = speed;
        lag.joint = j;
        fastest = k;
      }
    }
  lag.time = static_cast<double>(fastest) / rate;
  std::vector<Vec3d> output(take.poses.size());
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    Pose p = take.poses[k];
    filter.apply(p);
    BOOST_TEST_REQUIRE(p.joints[lag.joint].quality == Quality::Calculated);
    output[k] = p.joints[lag.joint].position;
  }
  const auto half = static_cast<std::size_t>(0.25 * rate);
  const std::size_t begin = fastest > half + 2 ? fastest - half : 2;
  const std::size_t end = std::min(fastest + half, take.poses.size() - 3);
  double sum = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const double e = (output[k] - take.truth[k][lag.joint]).norm() * 1e3;
    lag.maxErrorMm = std::max(lag.maxErrorMm, e);
    sum += e;
  }
  lag.meanErrorMm = sum / static_cast<double>(end - begin);
  double best = 1e300;
  for (double shift_ms = -20.0; shift_ms <= 100.0; shift_ms += 0.1) {
    double squares = 0;
    for (std::size_t k = begin; k < end; ++k)
      squares += (output[k] - truthAt(take, lag.joint, static_cast<double>(k) - shift_ms * 1e-3 * rate))
                     .squaredNorm();
    if (squares < best) {
      best = squares;
      lag.delayMs = shift_ms;
    }
  }
  return lag;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_causal_filter_lowers_the_walk_error_across_seeds_and_heights) {
  Row worst120, worst240;
  const Row at120 = walkAcrossActors(120.0, worst120);
  const Row at240 = walkAcrossActors(240.0, worst240);
  for (const auto& [rate, r, w] : {std::tuple{120, at120, worst120}, std::tuple{240, at240, worst240}})
    BOOST_TEST_MESSAGE("walk at " << rate << " Hz, 1 mm noise, seeds 1-4 x 1.5/1.75/2 m, mean (worst actor): raw "
                                  << r.raw << " (" << w.raw << "), causal " << r.causal << " ("
                                  << w.causal << "), CA Kalman on world positions " << r.world << " ("
                                  << w.world << "), CV Kalman " << r.velocity << " (" << w.velocity
                                  << "), One-Euro " << r.oneEuro << " (" << w.oneEuro << ") mm");
  // The 0.8 mm: at 240 Hz on every actor, at 120 Hz on average over the actors
  // (not on every one: docs/accuracy.md#causal-filter).
  BOOST_TEST(worst240.causal <= 0.8);
  BOOST_TEST(at120.causal <= 0.8);
  BOOST_TEST(at120.causal <= 0.85 * at120.raw);
  BOOST_TEST(at240.causal <= 0.75 * at240.raw);
}

BOOST_AUTO_TEST_CASE(dropout_and_occlusions_keep_their_coverage_and_lose_error) {
  for (const std::uint64_t seed : {1, 2, 3}) {
    const auto take = kiip::test::solveActor<double>(
        {.seed = seed, .noiseMm = 1.0, .dropout = 0.1, .occlusions = 6});
    BOOST_TEST_REQUIRE(take.status.isOk());
    kf::NoFilter none;
    Causal causal;
    const auto raw = kiip::test::measure(take, none);
    const auto filtered = kiip::test::measure(take, causal);
    BOOST_TEST_MESSAGE("walk 120 Hz, 1 mm noise, 10 % dropout, 6 x 0.3 s occlusions, seed "
                       << seed << ", 1.75 m: raw mean " << raw.meanMm << " max " << raw.maxMm
                       << ", causal mean " << filtered.meanMm << " max " << filtered.maxMm
                       << " mm; joint-frames calculated " << filtered.calculated << " of 19200");
    BOOST_TEST(filtered.calculated == raw.calculated);  // nothing made up, nothing lost
    BOOST_TEST(filtered.meanMm < raw.meanMm);
    BOOST_TEST(filtered.maxMm <= raw.maxMm + 1.0);
  }
}

BOOST_AUTO_TEST_CASE(lag_on_the_fastest_motion_of_the_take) {
  const auto say = [](const char* what, double rate, std::uint64_t seed, const Lag& lag) {
    BOOST_TEST_MESSAGE("fastest motion, noise-free, " << rate << " Hz, seed " << seed << ": "
                       << kiip::TopologyTraits<FullBody>::jointName(lag.joint) << " at "
                       << lag.time << " s, " << lag.speed << " m/s; " << what << " delay "
                       << lag.delayMs << " ms, error over the 0.5 s around it mean "
                       << lag.meanErrorMm << " max " << lag.maxErrorMm << " mm");
  };
  for (const double rate : {120.0, 240.0})
    for (const std::uint64_t seed : {1, 2, 3}) {
      const auto take = kiip::test::solveActor<double>({.seed = seed, .rate = rate}, true);
      BOOST_TEST_REQUIRE(take.status.isOk());
      const Lag lag = lagOnTheFastestMotion(take, Causal());
      say("causal (root-relative CA Kalman)", rate, seed, lag);
      say("CA Kalman on world positions", rate, seed, lagOnTheFastestMotion(take, World()));
      say("CV Kalman", rate, seed, lagOnTheFastestMotion(take, Velocity()));
      say("One-Euro", rate, seed, lagOnTheFastestMotion(take, OneEuro()));
      // A constant-acceleration model follows smooth motion with next to no delay: well
      // under one frame, and a few mm at worst on the fastest foot.
      BOOST_TEST(std::abs(lag.delayMs) < 1000.0 / rate);
      BOOST_TEST(lag.maxErrorMm < 5.0);
      // The control: a plain 5 Hz first-order low-pass (One-Euro without its speed term)
      // delays slow motion by 1 / (2 pi 5 Hz) = 32 ms (28.6 ms at 3 Hz); the same
      // measurement must find that.
      const Lag low_pass = lagOnTheFastestMotion(take, OneEuro({.minCutoffHz = 5.0, .beta = 0.0}));
      say("control, a 5 Hz low-pass", rate, seed, low_pass);
      BOOST_TEST(low_pass.delayMs > 20.0);
      BOOST_TEST(low_pass.delayMs < 40.0);
    }
}

/// A joint (the left wrist, not one of the root point's) at rest that starts moving at `speed` (a kink: the acceleration is a spike): the
/// largest distance the output falls behind, as it is and as time at that speed, and how
/// long until it is within 1 mm of the truth again.
template <class Filter>
void rampStart(const char* what, double rate, double speed, double& behind_mm, double& lag_ms,
               double& settle_ms) {
  Filter filter;
  behind_mm = 0;
  settle_ms = 0;
  const int start = static_cast<int>(rate / 2);
  for (int k = 0; k < static_cast<int>(rate); ++k) {
    Pose p;
    p.time = k / rate;
    for (auto& joint : p.joints) {
      joint.quality = Quality::Calculated;
      joint.position = Vec3d(0.0, 1.0, 0.0);
    }
    const double truth = k > start ? speed * (k - start) / rate : 0.0;
    p.joints[5].position.x() = truth;
    filter.apply(p);
    const double off = std::abs(p.joints[5].position.x() - truth);
    behind_mm = std::max(behind_mm, off * 1e3);
    if (off > 1e-3) settle_ms = 1000.0 * (k - start) / rate;
  }
  lag_ms = behind_mm / speed;
  BOOST_TEST_MESSAGE("joint starting at " << speed << " m/s, " << rate << " Hz, " << what
                     << ": at most " << behind_mm << " mm off (" << lag_ms
                     << " ms at that speed), within 1 mm after " << settle_ms << " ms");
}

BOOST_AUTO_TEST_CASE(lag_when_a_joint_starts_moving_fast) {
  for (const double rate : {120.0, 240.0}) {
    double behind = 0, lag = 0, settle = 0, other_behind = 0, other_lag = 0, other_settle = 0;
    rampStart<Causal>("causal (root-relative CA Kalman)", rate, 4.0, behind, lag, settle);
    rampStart<World>("CA Kalman on world positions", rate, 4.0, other_behind, other_lag, other_settle);
    rampStart<Velocity>("CV Kalman", rate, 4.0, other_behind, other_lag, other_settle);
    rampStart<OneEuro>("One-Euro", rate, 4.0, other_behind, other_lag, other_settle);
    // 4 m/s is the fastest joint speed of the take; the filter trails by at most 2 frames'
    // worth and has caught up within 0.15 s (measured 133 / 125 ms at 120 / 240 Hz; the
    // world-position CA filter settles in 75 ms but is 0.025 mm worse on the walk).
    BOOST_TEST(lag <= 2 * 1000.0 / rate);
    BOOST_TEST(settle <= 150.0);
    BOOST_TEST(behind > 0.0);  // it is a filter: a kink is not followed exactly
  }
}

BOOST_AUTO_TEST_CASE(step_response) {
  for (const double rate : {120.0, 240.0}) {
    Causal filter;
    const double step = 0.05;  // 5 cm of the left wrist: below ReseedOptions::jumpMm, so filtered
    int to90 = -1;
    double overshoot = 0;
    for (int k = 0; k < static_cast<int>(rate); ++k) {
      Pose p;
      p.time = k / rate;
      for (auto& joint : p.joints) {
        joint.quality = Quality::Calculated;
        joint.position = Vec3d(0.0, 1.0, 0.0);
      }
      const int at = static_cast<int>(rate / 2);
      if (k >= at) p.joints[5].position.x() += step;
      filter.apply(p);
      const double x = p.joints[5].position.x();
      if (k >= at && to90 < 0 && x >= 0.9 * step) to90 = k - at;
      overshoot = std::max(overshoot, x - step);
    }
    BOOST_TEST_MESSAGE("5 cm step at " << rate << " Hz: 90 % after " << to90 << " frames ("
                                       << 1000.0 * to90 / rate << " ms), overshoot "
                                       << overshoot * 1e3 << " mm");
    BOOST_TEST(to90 >= 0);
    BOOST_TEST(1000.0 * to90 / rate <= 30.0);
  }
}
