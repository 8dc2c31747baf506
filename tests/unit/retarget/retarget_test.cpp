// SPDX-License-Identifier: MIT
// Retargeting against the synthetic actor's ground truth: the actor's own skeleton, A-pose,
// other proportions, turned and z-up characters, spine and neck chains, roll joints, missing
// clavicles and necks, marker noise, lost limbs, and no allocation per frame.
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

#include "allocation_counter.hpp"
#include "solved_take.hpp"
#include "tolerance.hpp"

namespace {

using kiip::FullBody;
using kiip::Mat3d;
using kiip::Quality;
using kiip::SkeletonRole;
using kiip::Vec3d;
using kiip::synth::detail::Fb;
namespace rt = kiip::retarget;
template <class S>
using Take = kiip::test::SolvedTake<S>;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

double angleDeg(const Mat3d& a, const Mat3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * kDeg;
}
double angleDeg(const Vec3d& a, const Vec3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg;
}


const Take<double>& cleanTake() {
  static const Take<double> take({.seed = 3, .gymSeconds = 12.0, .performanceSeconds = 6.0});
  return take;
}

rt::RetargetOptions noPlanting() {
  rt::RetargetOptions o;
  o.footPlanting.enabled = false;
  return o;
}

/// Bones whose world direction must follow the actor's: character role pair, actor joint
/// pair.
struct BonePair {
  SkeletonRole from, to;
  std::size_t actorFrom, actorTo;
};
std::vector<BonePair> limbBones(bool clavicles = true) {
  std::vector<BonePair> out;
  for (std::size_t s = 0; s < 2; ++s) {
    if (clavicles)
      out.push_back({kiip::SidedRoles::clavicle[s], kiip::SidedRoles::shoulder[s],
                     Fb::sternoclavicular[s], Fb::shoulder[s]});
    out.push_back({kiip::SidedRoles::shoulder[s], kiip::SidedRoles::elbow[s], Fb::shoulder[s],
                   Fb::elbow[s]});
    out.push_back({kiip::SidedRoles::elbow[s], kiip::SidedRoles::wrist[s], Fb::elbow[s], Fb::wrist[s]});
    out.push_back({kiip::SidedRoles::hip[s], kiip::SidedRoles::knee[s], Fb::hip[s], Fb::knee[s]});
    out.push_back({kiip::SidedRoles::knee[s], kiip::SidedRoles::ankle[s], Fb::knee[s], Fb::ankle[s]});
  }
  return out;
}

/// The largest angle between a character bone and the actor's true bone over the take, and
/// the hands (wrist to End Site) against the true hand rotation applied to its base direction.
double worstBoneDirectionDeg(const Take<double>& take, const rt::Character& character,
                             const rt::RetargetOptions& options, bool clavicles = true) {
  rt::Retargeter<double> retargeter(character, take.calibration, options);
  auto out = retargeter.makePose();
  const auto bones = limbBones(clavicles);
  const auto base = take.actor.truth<double>(take.actor.basePoseFrame());
  double worst = 0.0;
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    retargeter.retarget(take.poses[k], out);
    const auto& truth = take.truth[k];
    for (const BonePair& b : bones) {
      const auto i = static_cast<std::size_t>(character.findRole(b.from));
      const auto j = static_cast<std::size_t>(character.findRole(b.to));
      const Vec3d mine = out.worldPosition[j] - out.worldPosition[i];
      const Vec3d actor = truth.joints[b.actorTo] - truth.joints[b.actorFrom];
      worst = std::max(worst, angleDeg(mine, actor));
    }
    for (std::size_t s = 0; s < 2; ++s) {
      const auto w = static_cast<std::size_t>(character.findRole(kiip::SidedRoles::wrist[s]));
      const Vec3d mine = out.worldRotation[w] * character.joints[w].endOffset;
      const Vec3d actor = truth.limbRotation[Fb::hand[s]] *
                          (base.joints[Fb::wrist[s]] - base.joints[Fb::elbow[s]]);
      worst = std::max(worst, angleDeg(mine, actor));
    }
  }
  return worst;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(retarget)

BOOST_AUTO_TEST_CASE(own_skeleton_reproduces_the_truth) {
  const Take<double>& take = cleanTake();
  const auto tc = kiip::synth::makeCharacter(take.actor.body(), {});
  rt::Retargeter<double> retargeter(tc.character, take.calibration, noPlanting());
  BOOST_TEST(retargeter.scale() == 1.0, boost::test_tools::tolerance(1e-9));
  auto out = retargeter.makePose();
  double worst_rotation = 0.0, worst_position = 0.0;
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    retargeter.retarget(take.poses[k], out);
    const auto& truth = take.truth[k];
    for (std::size_t j = 0; j < tc.character.size(); ++j) {
      BOOST_REQUIRE(out.quality[j] == Quality::Calculated);
      Mat3d expected = Mat3d::Identity();
      if (tc.hipsIsPelvis[j]) {
        expected = truth.limbRotation[Fb::lower_torso];
        const Vec3d pelvis = 0.5 * (truth.joints[Fb::hip[0]] + truth.joints[Fb::hip[1]]);
        worst_position = std::max(worst_position, (out.worldPosition[j] - pelvis).norm());
      } else if (tc.actorJoint[j] >= 0) {
        const auto a = static_cast<std::size_t>(tc.actorJoint[j]);
        expected = truth.localRotation[a];
        worst_position = std::max(worst_position, (out.worldPosition[j] - truth.joints[a]).norm());
      }
      worst_rotation = std::max(worst_rotation, angleDeg(out.localRotation[j], expected));
    }
  }
  BOOST_TEST_MESSAGE("own skeleton: worst local rotation " << worst_rotation << " deg, worst joint "
                                                           << worst_position * 1e3 << " mm");
  BOOST_TEST(worst_rotation <= 0.5);
  BOOST_TEST(worst_position <= 0.001);
}

BOOST_AUTO_TEST_CASE(a_pose_character_follows_a_t_pose_actor) {
  const Take<double>& take = cleanTake();
  for (double degrees : {45.0, 80.0}) {
    const auto tc = kiip::synth::makeCharacter(take.actor.body(), {.aPoseDegrees = degrees});
    const double worst = worstBoneDirectionDeg(take, tc.character, noPlanting());
    BOOST_TEST_MESSAGE("A-pose " << degrees << " deg: worst bone direction " << worst << " deg");
    BOOST_TEST(worst <= 0.5, "A-pose " << degrees);
  }
}

BOOST_AUTO_TEST_CASE(other_proportions_keep_directions_and_scale_the_root) {
  const Take<double>& take = cleanTake();
  struct Case {
    const char* name;
    kiip::synth::CharacterSpec spec;
    double legRatio;
  };
  const Case cases[] = {
      {"child 0.6x", {.scale = 0.6}, 0.6},
      {"tall 1.3x", {.scale = 1.3}, 1.3},
      {"long arms, short legs", {.armScale = 1.3, .legScale = 0.8}, 0.8},
  };
  for (const Case& c : cases) {
    const auto tc = kiip::synth::makeCharacter(take.actor.body(), c.spec);
    BOOST_TEST_CONTEXT(c.name) {
      BOOST_TEST(worstBoneDirectionDeg(take, tc.character, noPlanting()) <= 0.5);
      rt::Retargeter<double> retargeter(tc.character, take.calibration, noPlanting());
      BOOST_TEST(retargeter.scale() == c.legRatio, boost::test_tools::tolerance(1e-6));
      auto out = retargeter.makePose();
      const auto l = static_cast<std::size_t>(tc.character.findRole(SkeletonRole::HipLeft));
      const auto r = static_cast<std::size_t>(tc.character.findRole(SkeletonRole::HipRight));
      double worst = 0.0, travelled = 0.0;
      Vec3d start_c = Vec3d::Zero(), start_a = Vec3d::Zero();
      for (std::size_t k = 0; k < take.poses.size(); ++k) {
        retargeter.retarget(take.poses[k], out);
        const Vec3d pelvis_c = 0.5 * (out.worldPosition[l] + out.worldPosition[r]);
        const Vec3d pelvis_a =
            0.5 * (take.truth[k].joints[Fb::hip[0]] + take.truth[k].joints[Fb::hip[1]]);
        if (k == 0) {
          start_c = pelvis_c;
          start_a = pelvis_a;
        }
        const Vec3d expected = c.legRatio * (pelvis_a - start_a);
        worst = std::max(worst, (pelvis_c - start_c - expected).norm());
        travelled = std::max(travelled, (pelvis_a - start_a).norm());
        // Heights scale about the floor.
        BOOST_TEST(pelvis_c.y() == c.legRatio * pelvis_a.y(), boost::test_tools::tolerance(1e-6));
      }
      BOOST_TEST(travelled > 2.0);  // the actor walked: the check means something
      BOOST_TEST(worst <= 1e-6);
    }
  }
}

BOOST_AUTO_TEST_CASE(turned_and_z_up_characters_follow_correctly) {
  const Take<double>& take = cleanTake();
  const Mat3d z_up = Eigen::AngleAxisd(3.14159265358979323846 / 2, Vec3d::UnitX()).toRotationMatrix();
  const Mat3d facing_back = Eigen::AngleAxisd(3.14159265358979323846, Vec3d::UnitY()).toRotationMatrix();
  const Mat3d odd = Eigen::AngleAxisd(2.0, Vec3d(0.3, -1.0, 0.5).normalized()).toRotationMatrix();
  for (const Mat3d& turn : {z_up, facing_back, odd}) {
    const auto tc = kiip::synth::makeCharacter(
        take.actor.body(), {.aPoseDegrees = 30.0, .randomRestRotations = true, .orientation = turn});
    BOOST_TEST(worstBoneDirectionDeg(take, tc.character, noPlanting()) <= 0.5);
  }
}

BOOST_AUTO_TEST_CASE(spine_and_neck_chains_share_evenly_and_end_exactly) {
  const Take<double>& take = cleanTake();
  const auto tc = kiip::synth::makeCharacter(take.actor.body(), {.spineJoints = 3, .neckJoints = 2,
                                                                 .randomRestRotations = true});
  const rt::Character& ch = tc.character;
  rt::Retargeter<double> retargeter(ch, take.calibration, noPlanting());
  auto out = retargeter.makePose();
  const auto chest = static_cast<std::size_t>(ch.findRole(SkeletonRole::Chest));
  const auto head = static_cast<std::size_t>(ch.findRole(SkeletonRole::Head));
  std::vector<int> spine = ch.findAll(SkeletonRole::Spine);
  spine.push_back(static_cast<int>(chest));
  std::vector<int> neck = ch.findAll(SkeletonRole::Neck);
  neck.push_back(static_cast<int>(head));
  BOOST_REQUIRE(spine.size() == 4 && neck.size() == 3);
  double worst_end = 0.0, worst_share = 0.0, largest_total = 0.0;
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    retargeter.retarget(take.poses[k], out);
    const auto& truth = take.truth[k];
    // Orientation relative to the aligned rest: the actor's upper torso and head exactly.
    worst_end = std::max(worst_end, angleDeg(out.worldRotation[chest] *
                                                 retargeter.alignedRestRotation(chest).transpose(),
                                             truth.limbRotation[Fb::upper_torso]));
    worst_end = std::max(worst_end, angleDeg(out.worldRotation[head] *
                                                 retargeter.alignedRestRotation(head).transpose(),
                                             truth.limbRotation[Fb::head]));
    // Each joint's local turn away from its rest carries 1/m of the chain's relative turn.
    auto shares = [&](const std::vector<int>& chain, std::size_t lower, std::size_t upper) {
      const double total =
          angleDeg(truth.limbRotation[lower], truth.limbRotation[upper]);
      largest_total = std::max(largest_total, total);
      for (int j : chain) {
        const auto i = static_cast<std::size_t>(j);
        const double turn = angleDeg(out.localRotation[i], ch.joints[i].rotation);
        worst_share = std::max(worst_share, std::abs(turn - total / static_cast<double>(chain.size())));
      }
    };
    shares(spine, Fb::lower_torso, Fb::upper_torso);
    shares(neck, Fb::upper_torso, Fb::head);
  }
  BOOST_TEST_MESSAGE("chains: end orientation " << worst_end << " deg, share error " << worst_share
                                                << " deg (largest chain turn " << largest_total << ")");
  BOOST_TEST(largest_total > 10.0);
  BOOST_TEST(worst_end <= 0.5);
  BOOST_TEST(worst_share <= 0.5);
}

BOOST_AUTO_TEST_CASE(roll_joints_take_their_share_of_the_twist) {
  const Take<double>& take = cleanTake();
  const auto tc = kiip::synth::makeCharacter(take.actor.body(),
                                            {.upperArmRoll = true, .forearmRoll = true});
  const rt::Character& ch = tc.character;
  const auto base = take.actor.truth<double>(take.actor.basePoseFrame());
  for (double share : {0.0, 0.3, 0.5, 1.0}) {
    rt::RetargetOptions options = noPlanting();
    options.upperArmRollShare = share;
    options.forearmRollShare = share;
    rt::Retargeter<double> retargeter(ch, take.calibration, options);
    auto out = retargeter.makePose();
    double worst = 0.0, largest = 0.0;
    for (std::size_t k = 0; k < take.poses.size(); ++k) {
      retargeter.retarget(take.poses[k], out);
      const auto& truth = take.truth[k];
      for (std::size_t s = 0; s < 2; ++s) {
        struct Bone {
          SkeletonRole roll;
          std::size_t parentLimb, limb, from, to;
        };
        const Bone bones[] = {
            {kiip::SidedRoles::upperArmRoll[s], Fb::clavicle[s], Fb::upper_arm[s], Fb::shoulder[s], Fb::elbow[s]},
            {kiip::SidedRoles::forearmRoll[s], Fb::upper_arm[s], Fb::lower_arm[s], Fb::elbow[s], Fb::wrist[s]}};
        for (const Bone& b : bones) {
          const Vec3d axis = (base.joints[b.to] - base.joints[b.from]).normalized();
          const Eigen::Quaterniond relative(truth.limbRotation[b.parentLimb].transpose() *
                                            truth.limbRotation[b.limb]);
          const double theta = rt::twistAngle(relative, axis) * kDeg;
          largest = std::max(largest, std::abs(theta));
          // The roll joint's local turn from rest, about its bone: share * theta.
          const auto r = static_cast<std::size_t>(ch.findRole(b.roll));
          const Eigen::Quaterniond turn(out.localRotation[r] * ch.joints[r].rotation.transpose());
          const Vec3d bone_axis = ch.joints[r].offset.normalized();
          const double roll = rt::twistAngle(turn, bone_axis) * kDeg;
          worst = std::max(worst, std::abs(roll - share * theta));
          worst = std::max(worst, angleDeg(turn.toRotationMatrix(),
                                           Eigen::AngleAxisd(roll / kDeg, bone_axis).toRotationMatrix()));
        }
      }
    }
    BOOST_TEST_MESSAGE("roll share " << share << ": worst split error " << worst
                                     << " deg (largest twist " << largest << " deg)");
    BOOST_TEST(largest > 5.0);
    BOOST_TEST(worst <= 0.5, "share " << share);
    // The hands still point where the actor's do.
    BOOST_TEST(worstBoneDirectionDeg(take, ch, options) <= 0.5, "share " << share);
  }
}

BOOST_AUTO_TEST_CASE(no_clavicle_no_neck_still_retargets) {
  const Take<double>& take = cleanTake();
  const auto tc = kiip::synth::makeCharacter(take.actor.body(), {.clavicles = false});
  BOOST_REQUIRE(tc.character.findRole(SkeletonRole::Neck) < 0);
  BOOST_TEST(worstBoneDirectionDeg(take, tc.character, noPlanting(), false) <= 1.0);
}

BOOST_AUTO_TEST_CASE(marker_noise_keeps_local_rotations_close) {
  static const Take<double> noisy({.seed = 4, .gymSeconds = 12.0, .performanceSeconds = 6.0,
                                   .noiseMm = 1.0});
  const auto tc = kiip::synth::makeCharacter(noisy.actor.body(), {});
  rt::Retargeter<double> retargeter(tc.character, noisy.calibration, noPlanting());
  auto out = retargeter.makePose();
  double sum = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < noisy.poses.size(); ++k) {
    retargeter.retarget(noisy.poses[k], out);
    for (std::size_t j = 0; j < tc.character.size(); ++j) {
      if (tc.actorJoint[j] < 0) continue;
      const double e = angleDeg(out.localRotation[j],
                                noisy.truth[k].localRotation[static_cast<std::size_t>(tc.actorJoint[j])]);
      sum += e * e;
      ++n;
    }
  }
  const double rms = std::sqrt(sum / static_cast<double>(n));
  BOOST_TEST_MESSAGE("1 mm noise: local rotations " << rms << " deg RMS");
  BOOST_TEST(rms <= 3.0);
}

BOOST_AUTO_TEST_CASE(a_lost_limb_holds_and_says_so) {
  const Take<double>& take = cleanTake();
  const auto tc = kiip::synth::makeCharacter(take.actor.body(), {});
  rt::Retargeter<double> retargeter(tc.character, take.calibration);
  auto out = retargeter.makePose();
  retargeter.retarget(take.poses[10], out);
  const auto elbow = static_cast<std::size_t>(tc.character.findRole(SkeletonRole::ElbowLeft));
  const auto wrist = static_cast<std::size_t>(tc.character.findRole(SkeletonRole::WristLeft));
  const Mat3d held = out.worldRotation[elbow];
  auto pose = take.poses[11];
  pose.limbs[Fb::lower_arm[0]].quality = Quality::NotCalculated;
  pose.limbs[Fb::lower_arm[0]].deltaRotation.setConstant(std::nan(""));
  retargeter.retarget(pose, out);
  BOOST_TEST((out.quality[elbow] == Quality::NotCalculated));
  BOOST_TEST((out.quality[wrist] == Quality::Calculated));  // the hand is still solved
  BOOST_TEST(angleDeg(out.worldRotation[elbow], held) == 0.0, boost::test_tools::tolerance(1e-9));
  for (std::size_t j = 0; j < tc.character.size(); ++j) {
    BOOST_TEST(out.worldPosition[j].allFinite());
    BOOST_TEST(out.localRotation[j].allFinite());
  }
  retargeter.retarget(take.poses[12], out);
  BOOST_TEST((out.quality[elbow] == Quality::Calculated));
  // A limb the solver's occlusion prediction held (finite, but a guess) is lost too: the
  // character holds its own last measured pose.
  const Mat3d held_again = out.worldRotation[elbow];
  auto predicted = take.poses[13];
  predicted.limbs[Fb::lower_arm[0]].quality = Quality::Predicted;
  predicted.limbs[Fb::lower_arm[0]].deltaRotation = Mat3d::Identity();
  retargeter.retarget(predicted, out);
  BOOST_TEST((out.quality[elbow] == Quality::NotCalculated));
  BOOST_TEST(angleDeg(out.worldRotation[elbow], held_again) == 0.0, boost::test_tools::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(retarget_does_not_allocate) {
  const Take<double>& take = cleanTake();
  const auto tc = kiip::synth::makeCharacter(take.actor.body(), {.spineJoints = 3, .neckJoints = 2,
                                                                 .upperArmRoll = true});
  rt::Retargeter<double> d(tc.character, take.calibration);
  rt::Retargeter<float> f(tc.character, take.calibration.cast<float>());
  auto out_d = d.makePose();
  auto out_f = f.makePose();
  std::vector<kiip::ActorPose<float, FullBody>> poses_f(take.poses.size());
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    poses_f[k].time = take.poses[k].time;
    for (std::size_t l = 0; l < 17; ++l) {
      poses_f[k].limbs[l].deltaRotation = take.poses[k].limbs[l].deltaRotation.cast<float>();
      poses_f[k].limbs[l].quality = take.poses[k].limbs[l].quality;
    }
    for (std::size_t j = 0; j < 16; ++j) {
      poses_f[k].joints[j].position = take.poses[k].joints[j].position.cast<float>();
      poses_f[k].joints[j].quality = take.poses[k].joints[j].quality;
    }
  }
  kiip::test::AllocationCounter counter;
  for (std::size_t k = 0; k < take.poses.size(); ++k) {
    d.retarget(take.poses[k], out_d);
    f.retarget(poses_f[k], out_f);
  }
  BOOST_TEST(counter.count() == 0);
  // float agrees with double: to 0.5 mm, because foot planting holds nearly straight legs,
  // where the knee moves ~10x the rounding of the reach.
  double worst = 0.0;
  for (std::size_t j = 0; j < out_d.size(); ++j)
    worst = std::max(worst, (out_d.worldPosition[j] - out_f.worldPosition[j].cast<double>()).norm());
  BOOST_TEST(worst <= 5e-4);
}

BOOST_AUTO_TEST_SUITE_END()
