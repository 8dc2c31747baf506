// SPDX-License-Identifier: MIT
// Foot planting on the synthetic actor's overground walk (heel strike -> foot flat -> toe
// off, each foot exactly still while flat), measured against the walk's truth: the flat
// phases are found from noisy markers within 2 frames of their start, the character's ankle
// does not slide during them, no foot point goes below the floor, and the knee does not
// flick while standing still. Onto the synthetic A-pose character and, when the shared data
// is there, the CMU and Meredith BVH characters.
// Kiip's BVH reader before Boost.Test: io's encodeBvh calls quoted(std::string) unqualified,
// and with <iomanip> seen first, argument-dependent lookup picks std::quoted instead.
#include <kiip/retarget/character_bvh.hpp>

#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <kiip/retarget/retargeter.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/character.hpp>

#include "solved_take.hpp"

namespace {

using kiip::SkeletonRole;
using kiip::Vec3d;
using kiip::synth::detail::Fb;
namespace rt = kiip::retarget;
using Take = kiip::test::SolvedTake<double>;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct Walk {
  std::uint64_t seed;
  double speed;
  double noiseMm;
};

const Take& walkTake(const Walk& w) {
  // One take per (seed, speed, noise), kept for every test that uses it.
  static std::vector<std::pair<std::array<double, 3>, std::unique_ptr<Take>>> cache;
  const std::array<double, 3> key{static_cast<double>(w.seed), w.speed, w.noiseMm};
  for (auto& [k, t] : cache)
    if (k == key) return *t;
  cache.emplace_back(key, std::make_unique<Take>(kiip::synth::ActorOptions{
                              .seed = w.seed,
                              .gymSeconds = 12.0,
                              .performanceSeconds = 10.0,
                              .noiseMm = w.noiseMm,
                              .walk = {.enabled = true, .speed = w.speed}}));
  return *cache.back().second;
}

struct Subject {
  std::string name;
  rt::Character character;
  double metresPerUnit = 1.0;
};

std::vector<Subject> subjects(const Take& take) {
  std::vector<Subject> out;
  out.push_back({"synthetic A-pose",
                 kiip::synth::makeCharacter(take.actor.body(),
                                            {.legScale = 1.1, .shinScale = 0.9,
                                             .aPoseDegrees = 45.0, .randomRestRotations = true})
                     .character,
                 1.0});
  const std::string data = KIIP_DATA_DIR;
  const std::array<std::pair<const char*, double>, 2> files{
      {{"/bvh/bvh11/131_01.bvh", 0.0254 / 0.45}, {"/bvh/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh", 0.0254}}};
  for (const auto& [path, metres] : files) {
    if (!std::filesystem::exists(data + path)) {
      BOOST_TEST_MESSAGE("skipped (no data): " << path);
      continue;
    }
    out.push_back({path, rt::readCharacterBvh(data + path), metres});
  }
  return out;
}

struct Figures {
  int flatPhases = 0, detected = 0, onTime = 0;  ///< on time: within 2 frames of the true start
  int worstEarly = 0, worstLate = 0;             ///< frames
  double worstSlide = 0.0, meanSlide = 0.0;      ///< metres, over true flat phases
  double worstFreeSlide = 0.0;                   ///< the same without planting
  double belowFloor = 0.0;                       ///< metres, any foot point, every frame
  double kneeStanding = 0.0, kneeFlat = 0.0;     ///< degrees per frame, largest
};

double kneeAngle(const rt::CharacterPose<double>& p, int hip, int knee, int ankle) {
  const Vec3d a = p.worldPosition[static_cast<std::size_t>(knee)] - p.worldPosition[static_cast<std::size_t>(hip)];
  const Vec3d b = p.worldPosition[static_cast<std::size_t>(ankle)] - p.worldPosition[static_cast<std::size_t>(knee)];
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg;
}

Figures measure(const Take& take, const Subject& subject) {
  const rt::Character& c = subject.character;
  rt::RetargetOptions off;
  off.footPlanting.enabled = false;
  rt::Retargeter<double> planted(c, take.calibration), free(c, take.calibration, off);
  auto out = planted.makePose(), ref = free.makePose();
  const std::size_t n = take.poses.size();
  const std::size_t first = take.actor.performanceBegin();
  std::array<std::vector<Vec3d>, 2> ankle, free_ankle;
  std::array<std::vector<rt::FootPhase>, 2> phase;
  std::array<std::vector<double>, 2> knee;
  Figures f;
  const double floor = planted.options().characterFloorHeight;
  for (std::size_t k = 0; k < n; ++k) {
    planted.retarget(take.poses[k], out);
    free.retarget(take.poses[k], ref);
    for (std::size_t s = 0; s < 2; ++s) {
      const int h = c.findRole(kiip::SidedRoles::hip[s]), kn = c.findRole(kiip::SidedRoles::knee[s]);
      const int a = c.findRole(kiip::SidedRoles::ankle[s]), toe = c.findRole(kiip::SidedRoles::toe[s]);
      const auto ai = static_cast<std::size_t>(a);
      ankle[s].push_back(out.worldPosition[ai]);
      free_ankle[s].push_back(ref.worldPosition[ai]);
      phase[s].push_back(out.feet[s].phase);
      knee[s].push_back(kneeAngle(out, h, kn, a));
      // The sole under the ankle, the toe and the toe's end.
      double lowest = out.worldPosition[ai].y() - planted.model().ankleClearance(s);
      if (toe >= 0) {
        const auto ti = static_cast<std::size_t>(toe);
        lowest = std::min(lowest, out.worldPosition[ti].y());
        if (c.joints[ti].hasEnd)
          lowest = std::min(lowest, (out.worldPosition[ti] + out.worldRotation[ti] * c.joints[ti].endOffset).y());
      }
      f.belowFloor = std::max(f.belowFloor, (floor - lowest) * subject.metresPerUnit);
    }
  }
  auto along = [](Vec3d v) {
    v.y() = 0.0;
    return v.norm();
  };
  double slide_sum = 0.0;
  for (const auto& st : take.actor.stances()) {
    const auto s = static_cast<std::size_t>(st.side);
    if (st.flatBegin < first || st.flatEnd > first + n) continue;
    // The standing start: measured from 0.1 s on (the detector needs a few frames first).
    const std::size_t begin = st.initial ? first + 12 : st.flatBegin;
    const std::size_t b = begin - first, e = st.flatEnd - first;
    double slide = 0.0, free_slide = 0.0;
    for (std::size_t k = b; k < e; ++k) {
      slide = std::max(slide, along(ankle[s][k] - ankle[s][b]) * subject.metresPerUnit);
      free_slide = std::max(free_slide, along(free_ankle[s][k] - free_ankle[s][b]) * subject.metresPerUnit);
      if (k > b) f.kneeFlat = std::max(f.kneeFlat, std::abs(knee[s][k] - knee[s][k - 1]));
    }
    ++f.flatPhases;
    f.worstSlide = std::max(f.worstSlide, slide);
    f.worstFreeSlide = std::max(f.worstFreeSlide, free_slide);
    slide_sum += slide;
    if (st.initial) continue;
    // Detection: the first Flat frame from 6 frames before the true start on.
    const std::size_t from = b >= 6 ? b - 6 : 0;
    for (std::size_t k = from; k < e; ++k)
      if (phase[s][k] == rt::FootPhase::Flat) {
        ++f.detected;
        const int latency = static_cast<int>(k) - static_cast<int>(b);
        f.worstEarly = std::min(f.worstEarly, latency);
        f.worstLate = std::max(f.worstLate, latency);
        if (std::abs(latency) <= 2) ++f.onTime;
        break;
      }
  }
  f.meanSlide = f.flatPhases > 0 ? slide_sum / f.flatPhases : 0.0;
  // Standing still: the walk's first second, from 0.1 s on.
  const auto stand = static_cast<std::size_t>(0.95 * take.actor.rate());
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t k = 13; k < std::min(stand, n); ++k)
      f.kneeStanding = std::max(f.kneeStanding, std::abs(knee[s][k] - knee[s][k - 1]));
  return f;
}

void report(const std::string& what, const Figures& f) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%s: flat phases %d, detected %d, within 2 frames %d (earliest %+d, latest %+d); "
                "slide worst %.2f mm, mean %.2f mm (without planting %.1f mm); below floor %.2f mm; "
                "knee change standing %.2f deg, flat %.2f deg",
                what.c_str(), f.flatPhases, f.detected, f.onTime, f.worstEarly, f.worstLate,
                f.worstSlide * 1e3, f.meanSlide * 1e3, f.worstFreeSlide * 1e3, f.belowFloor * 1e3,
                f.kneeStanding, f.kneeFlat);
  BOOST_TEST_MESSAGE(line);
}

void check(const Walk& w, double worst_slide, double mean_slide) {
  const Take& take = walkTake(w);
  for (const Subject& subject : subjects(take)) {
    const Figures f = measure(take, subject);
    char what[256];
    std::snprintf(what, sizeof what, "seed %llu, %.1f m/s, %.1f mm noise, %s",
                  static_cast<unsigned long long>(w.seed), take.actor.walkPlan().speed(), w.noiseMm,
                  subject.name.c_str());
    report(what, f);
    BOOST_TEST_CONTEXT(what) {
      const int steps = f.flatPhases - 2;  // without the two standing ones
      BOOST_TEST(steps >= 10);
      BOOST_TEST(f.onTime >= 0.95 * steps);
      BOOST_TEST(f.worstSlide <= worst_slide);
      BOOST_TEST(f.meanSlide <= mean_slide);
      BOOST_TEST(f.belowFloor <= 0.001);
      BOOST_TEST(f.kneeStanding <= 3.0);
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(walk_planting)

BOOST_AUTO_TEST_CASE(one_mm_noise_across_seeds_and_speeds) {
  for (const Walk& w : {Walk{1, 1.0, 1.0}, Walk{2, 1.3, 1.0}, Walk{3, 1.6, 1.0}})
    check(w, 0.005, 0.002);
}

BOOST_AUTO_TEST_CASE(half_mm_noise) {
  for (const Walk& w : {Walk{4, 1.2, 0.5}, Walk{5, 1.5, 0.5}}) check(w, 0.003, 0.002);
}

BOOST_AUTO_TEST_SUITE_END()
