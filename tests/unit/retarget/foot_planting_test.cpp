// SPDX-License-Identifier: MIT
// Foot planting against an actor that walks over planted feet: the character's feet stay on
// or above the floor, a planted foot does not slide, and pinning never pops. Also the
// contact detector and the two-bone IK on their own.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <span>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/character.hpp>

#include "solved_take.hpp"

namespace {

using kiip::FullBody;
using kiip::Quality;
using kiip::SkeletonRole;
using kiip::Vec3d;
using kiip::synth::detail::Fb;
namespace rt = kiip::retarget;
using WalkTake = kiip::test::SolvedTake<double>;


const WalkTake& walk() {
  static const WalkTake take({.seed = 5, .gymSeconds = 12.0, .performanceSeconds = 10.0,
                              .noiseMm = 0.5, .plantedFeet = true});
  return take;
}

struct FootReport {
  double belowFloor = 0.0;  ///< deepest any foot point went below its rest clearance
  double slide = 0.0;       ///< largest horizontal ankle travel within one contact
  double pop = 0.0;         ///< largest frame-to-frame change of the ankle's planting correction
  double kneePop = 0.0;     ///< the same for the knee
  double hipsPop = 0.0;     ///< the same for the hips (moved to keep a straight leg's reach)
  int contacts = 0;
  double freeSlide = 0.0;   ///< the same travel without planting (what planting fixed)
};

FootReport measure(const WalkTake& take, const rt::Character& character) {
  rt::RetargetOptions on;
  rt::RetargetOptions off;
  off.footPlanting.enabled = false;
  rt::Retargeter<double> planted(character, take.calibration, on);
  rt::Retargeter<double> free(character, take.calibration, off);
  auto a = planted.makePose();
  auto b = free.makePose();
  FootReport r;
  const double floor = on.characterFloorHeight;
  std::array<Vec3d, 2> contact_start{}, free_start{}, previous_fix{}, previous_knee_fix{};
  std::array<bool, 2> in_contact{false, false};
  const auto hips = static_cast<std::size_t>(character.findRole(SkeletonRole::Hips));
  Vec3d previous_hips_fix = Vec3d::Zero();
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    planted.retarget(take.poses[k], a);
    free.retarget(take.poses[k], b);
    const Vec3d hips_fix = a.worldPosition[hips] - b.worldPosition[hips];
    if (k > 0) r.hipsPop = std::max(r.hipsPop, (hips_fix - previous_hips_fix).norm());
    previous_hips_fix = hips_fix;
    for (std::size_t s = 0; s < 2; ++s) {
      const auto ankle = static_cast<std::size_t>(character.findRole(kiip::SidedRoles::ankle[s]));
      const auto toe = static_cast<std::size_t>(character.findRole(kiip::SidedRoles::toe[s]));
      // Rest clearances: the ankle's and the toe's heights above the lowest rest point.
      const double ankle_clear = planted.alignedRestPosition(ankle).y();
      const double toe_end_y =
          (a.worldPosition[toe] + a.worldRotation[toe] * character.joints[toe].endOffset).y();
      r.belowFloor = std::max(r.belowFloor, floor + ankle_clear - a.worldPosition[ankle].y());
      r.belowFloor = std::max(r.belowFloor, floor - toe_end_y);
      // A pop: planting moves the ankle or the knee much further in one frame than the
      // unplanted character moves.
      const auto knee = static_cast<std::size_t>(character.findRole(kiip::SidedRoles::knee[s]));
      const Vec3d fix = a.worldPosition[ankle] - b.worldPosition[ankle];
      const Vec3d knee_fix = a.worldPosition[knee] - b.worldPosition[knee];
      if (k > 0) {
        r.pop = std::max(r.pop, (fix - previous_fix[s]).norm());
        r.kneePop = std::max(r.kneePop, (knee_fix - previous_knee_fix[s]).norm());
      }
      previous_fix[s] = fix;
      previous_knee_fix[s] = knee_fix;
      if (a.feet[s].contact && !in_contact[s]) {
        ++r.contacts;
        contact_start[s] = a.worldPosition[ankle];
        free_start[s] = b.worldPosition[ankle];
      }
      in_contact[s] = a.feet[s].contact;
      // Sliding is along the floor; the heel may rise (push-off) without sliding.
      auto along_floor = [](Vec3d v) {
        v.y() = 0.0;
        return v.norm();
      };
      if (in_contact[s]) {
        r.slide = std::max(r.slide, along_floor(a.worldPosition[ankle] - contact_start[s]));
        r.freeSlide = std::max(r.freeSlide, along_floor(b.worldPosition[ankle] - free_start[s]));
      }
    }
  }
  return r;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(foot_planting)

BOOST_AUTO_TEST_CASE(feet_stay_on_the_floor_and_planted_feet_stay_put) {
  const WalkTake& take = walk();
  struct Case {
    const char* name;
    kiip::synth::CharacterSpec spec;
  };
  const Case cases[] = {
      {"child 0.6x", {.scale = 0.6}},
      {"tall 1.3x", {.scale = 1.3}},
      {"long arms, short legs", {.armScale = 1.3, .legScale = 0.8}},
      {"long shins", {.shinScale = 1.25}},
      {"short shins, A-pose", {.shinScale = 0.8, .aPoseDegrees = 45.0, .randomRestRotations = true}},
  };
  for (const Case& c : cases) {
    const auto tc = kiip::synth::makeCharacter(take.actor.body(), c.spec);
    const FootReport r = measure(take, tc.character);
    BOOST_TEST_MESSAGE(c.name << ": " << r.contacts << " contacts, below floor "
                              << r.belowFloor * 1e3 << " mm, slide " << r.slide * 1e3
                              << " mm (without planting " << r.freeSlide * 1e3 << " mm), pop "
                              << r.pop * 1e3 << " mm (knee " << r.kneePop * 1e3 << " mm, hips "
                              << r.hipsPop * 1e3 << " mm)");
    BOOST_TEST_CONTEXT(c.name) {
      BOOST_TEST(r.contacts >= 10);  // ten seconds of walking: the detector found the steps
      BOOST_TEST(r.belowFloor <= 0.001);
      BOOST_TEST(r.slide <= 0.005);
      BOOST_TEST(r.pop <= 0.02);
      // 25 mm: the gait-phase detector pins from heel strike (the heel pivot), earlier in
      // the step than the ankle detector did, where the knee is more bent and the IK's
      // correction of it larger (16.5 mm before, 22.7 mm on the 1.3x character since).
      BOOST_TEST(r.kneePop <= 0.025);
      BOOST_TEST(r.hipsPop <= 0.02);
    }
  }
}

BOOST_AUTO_TEST_CASE(contact_needs_low_slow_and_long_enough) {
  rt::FootContactDetector d;
  double t = 0.0;
  const double dt = 1.0 / 120.0;
  // Still and low, but only for 3 frames: not yet.
  for (int i = 0; i < 4; ++i, t += dt) d.update(0.0, Vec3d::Zero(), t);
  BOOST_TEST(!d.inContact());
  for (int i = 0; i < 10; ++i, t += dt) d.update(0.0, Vec3d::Zero(), t);
  BOOST_TEST(d.inContact());
  // Hysteresis: rising slowly (5 cm/s) to 4 cm, above the entry height but below the exit
  // height, keeps the contact; passing the exit height ends it.
  double y = 0.0;
  for (; y < 0.04; y += 0.05 * dt, t += dt) d.update(y, Vec3d(0, y, 0), t);
  BOOST_TEST(d.inContact());
  for (; y < 0.052; y += 0.05 * dt, t += dt) d.update(y, Vec3d(0, y, 0), t);
  BOOST_TEST(!d.inContact());
  // Back down and still: contact again after the minimum duration, not before.
  for (int i = 0; i < 30; ++i, t += dt) d.update(0.0, Vec3d::Zero(), t);
  BOOST_TEST(d.inContact());
  // Low but fast (2 m/s): no contact.
  Vec3d p = Vec3d::Zero();
  for (int i = 0; i < 30; ++i, t += dt) {
    p.z() += 2.0 * dt;
    d.update(0.0, p, t);
  }
  BOOST_TEST(!d.inContact());
}

BOOST_AUTO_TEST_CASE(two_bone_ik_reaches_keeps_lengths_and_bend_plane) {
  const Vec3d hip(0, 1, 0), knee(0, 0.55, 0.05), ankle(0, 0.1, 0);
  const Vec3d target(0.05, 0.2, 0.15);
  const Vec3d u = (target - hip).normalized();
  const Vec3d before = (knee - hip) - (knee - hip).dot(u) * u;
  const auto turn = rt::solveTwoBone<double>(hip, knee, ankle, target, before);
  BOOST_TEST(turn.reached);
  BOOST_TEST((turn.ankle - target).norm() <= 1e-9);
  BOOST_TEST((turn.knee - hip).norm() == (knee - hip).norm(), boost::test_tools::tolerance(1e-9));
  BOOST_TEST((turn.ankle - turn.knee).norm() == (ankle - knee).norm(),
             boost::test_tools::tolerance(1e-9));
  // The turns move the bones where the positions say.
  BOOST_TEST((hip + turn.thigh * (knee - hip) - turn.knee).norm() <= 1e-9);
  BOOST_TEST((turn.knee + turn.shin * (ankle - knee) - turn.ankle).norm() <= 1e-9);
  // The knee stays in the plane of its bend, on the same side of the hip-target line.
  const Vec3d bend = (turn.knee - hip) - (turn.knee - hip).dot(u) * u;
  BOOST_TEST(bend.normalized().dot(before.normalized()) == 1.0, boost::test_tools::tolerance(1e-9));
  // A straight leg bends the way the hint says.
  const Vec3d straight_knee(0, 0.55, 0), straight_ankle(0, 0.1, 0);
  const auto bent = rt::solveTwoBone<double>(hip, straight_knee, straight_ankle, Vec3d(0, 0.2, 0),
                                             Vec3d::UnitZ());
  BOOST_TEST(bent.knee.z() > 0.05);
  // Out of reach: the leg points at the target, straight, and says so.
  const auto far = rt::solveTwoBone<double>(hip, knee, ankle, Vec3d(0, -1, 0), Vec3d::UnitZ());
  BOOST_TEST(!far.reached);
  BOOST_TEST(((far.ankle - hip).normalized() - Vec3d(0, -1, 0)).norm() <= 1e-9);
}

BOOST_AUTO_TEST_SUITE_END()
