// SPDX-License-Identifier: MIT
// The synthetic actor's overground walk (ActorOptions::walk): each foot is exactly still
// while flat, its sole on the floor; no sole point ever goes below the floor; the speed is
// what was asked, the walk turns, and the stances alternate heel strike -> foot flat ->
// heel off -> toe off with flat phases of about a quarter of a second, across seeds.
#include <boost/test/unit_test.hpp>

#include <kiip/synth/actor.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace {

using kiip::Vec3d;
using kiip::synth::Actor;
using kiip::synth::detail::Fb;

Actor walker(std::uint64_t seed, double speed = 0.0) {
  return Actor({.seed = seed,
                .gymSeconds = 1.0,
                .performanceSeconds = 12.0,
                .walk = {.enabled = true, .speed = speed}});
}

}  // namespace

BOOST_AUTO_TEST_SUITE(synthetic_walk)

BOOST_AUTO_TEST_CASE(flat_feet_are_still_and_on_the_floor) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const Actor actor = walker(seed);
    const auto stances = actor.stances();
    BOOST_TEST_REQUIRE(stances.size() >= 16u);
    const auto& plan = actor.walkPlan();
    double worst_move = 0.0, worst_height = 0.0;
    for (const auto& st : stances) {
      if (st.flatBegin >= actor.frameCount()) continue;
      const std::size_t end = std::min(st.flatEnd, actor.frameCount());
      BOOST_TEST_REQUIRE(end > st.flatBegin + 20);  // flat for at least 1/6 s
      const std::size_t l = Fb::foot[static_cast<std::size_t>(st.side)];
      const auto first = actor.truth<double>(st.flatBegin);
      for (std::size_t k = st.flatBegin; k < end; ++k) {
        const auto t = actor.truth<double>(k);
        worst_move = std::max(worst_move, (t.limbRotation[l] - first.limbRotation[l]).norm());
        worst_move = std::max(worst_move, (t.limbTranslation[l] - first.limbTranslation[l]).norm());
        const Vec3d ankle = t.joints[Fb::ankle[static_cast<std::size_t>(st.side)]];
        worst_move = std::max(worst_move, (ankle - st.ankle).norm());
        const auto& r = t.limbRotation[l];
        worst_height = std::max(worst_height, std::abs(plan.heelPoint(r, ankle).y()));
        worst_height = std::max(worst_height, std::abs(plan.ballPoint(r, ankle).y()));
      }
    }
    BOOST_TEST_CONTEXT("seed " << seed) {
      BOOST_TEST(worst_move <= 1e-9);
      BOOST_TEST(worst_height <= 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(soles_never_go_below_the_floor_and_legs_keep_their_length) {
  const Actor actor = walker(5);
  const auto& plan = actor.walkPlan();
  double lowest = 1.0, length_error = 0.0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    const auto t = actor.truth<double>(k);
    for (std::size_t s = 0; s < 2; ++s) {
      const auto& r = t.limbRotation[Fb::foot[s]];
      const Vec3d ankle = t.joints[Fb::ankle[s]];
      lowest = std::min({lowest, plan.heelPoint(r, ankle).y(), plan.ballPoint(r, ankle).y()});
      const Vec3d hip = t.joints[Fb::hip[s]], knee = t.joints[Fb::knee[s]];
      const Vec3d hip_b = actor.restJoint(Fb::hip[s]), knee_b = actor.restJoint(Fb::knee[s]);
      const Vec3d ankle_b = actor.restJoint(Fb::ankle[s]);
      length_error = std::max(length_error, std::abs((knee - hip).norm() - (knee_b - hip_b).norm()));
      length_error =
          std::max(length_error, std::abs((ankle - knee).norm() - (ankle_b - knee_b).norm()));
      // The leg limbs' transforms agree with the joints (markers and truth are one body).
      length_error = std::max(length_error, (r * ankle_b + t.limbTranslation[Fb::foot[s]] - ankle).norm());
    }
  }
  BOOST_TEST(lowest >= -1e-9);
  BOOST_TEST(length_error <= 1e-9);
}

BOOST_AUTO_TEST_CASE(walks_at_the_speed_asked_and_turns) {
  for (double speed : {1.0, 1.3, 1.6}) {
    const Actor actor = walker(7, speed);
    const auto& plan = actor.walkPlan();
    // Full speed from standSeconds + rampSeconds (2.2 s) on: the pelvis's path length over
    // the time (it turns, so the chord is shorter).
    const double t0 = 3.0, t1 = 11.0;
    double length = 0.0;
    for (double t = t0; t < t1 - 1e-9; t += 0.01) {
      const auto a = plan.pelvis(t), b = plan.pelvis(t + 0.01);
      length += std::hypot(b[0] - a[0], b[1] - a[1]);
    }
    BOOST_TEST_CONTEXT("speed " << speed) {
      BOOST_TEST(length / (t1 - t0) <= speed * 1.001);
      BOOST_TEST(length / (t1 - t0) >= speed * 0.999);
      BOOST_TEST(std::abs(plan.turn()) * 57.29577951308232 >= 30.0);
      // Cadence 100-125 steps per minute.
      const double cadence = 120.0 / plan.stride();
      BOOST_TEST(cadence >= 100.0);
      BOOST_TEST(cadence <= 125.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(stances_follow_the_gait_phases) {
  const Actor actor = walker(9);
  int left = 0, right = 0;
  for (const auto& st : actor.stances()) {
    (st.side == 0 ? left : right) += 1;
    if (st.initial) continue;
    BOOST_TEST(st.heelStrike < st.footFlat);
    BOOST_TEST(st.footFlat < st.heelOff);
    BOOST_TEST(st.heelOff < st.toeOff);
    const double flat = st.heelOff - st.footFlat;
    BOOST_TEST(flat >= 0.2);
    BOOST_TEST(flat <= 0.35);
  }
  BOOST_TEST(std::abs(left - right) <= 1);
}

BOOST_AUTO_TEST_SUITE_END()
