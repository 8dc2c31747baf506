// SPDX-License-Identifier: MIT
// Real character skeletons (the hierarchies of the shared CMU and PyMO BVH files, roles
// detected from their names) retargeted from the synthetic actor: every limb bone follows
// the actor's true bone direction, the root scale is the file's leg length over the actor's
// in the file's units, outputs stay finite with foot planting, and retarget() does not
// allocate.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>

#include "allocation_counter.hpp"
#include "solved_take.hpp"
#include "tolerance.hpp"

namespace {

using kiip::FullBody;
using kiip::SkeletonRole;
using kiip::Vec3d;
using kiip::synth::detail::Fb;
namespace rt = kiip::retarget;
template <class S>
using Take = kiip::test::SolvedTake<S>;

constexpr double kDeg = 180.0 / 3.14159265358979323846;


template <class S>
const Take<S>& take() {
  // A walk over planted feet, so that foot planting has contacts to act on.
  static const Take<S> t({.seed = 7, .gymSeconds = 10.0, .performanceSeconds = 5.0,
                          .plantedFeet = true});
  return t;
}

struct File {
  const char* path;
  const char* units;
  double metresPerUnit;
};

// CMU's BVH files are in inches / 0.45 (a 0.8 m leg is 14 units); PyMO's Meredith take in
// inches (her hips stand 35 units high).
const File files[] = {
    {"/bvh/bvh11/131_01.bvh", "CMU units (inch / 0.45)", 0.0254 / 0.45},
    {"/bvh/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh", "inches", 0.0254},
};

struct LimbBone {
  SkeletonRole from, to;
  std::size_t actorFrom, actorTo;
};

std::vector<LimbBone> limbBones() {
  std::vector<LimbBone> out;
  for (std::size_t s = 0; s < 2; ++s) {
    out.push_back({kiip::SidedRoles::clavicle[s], kiip::SidedRoles::shoulder[s],
                   Fb::sternoclavicular[s], Fb::shoulder[s]});
    out.push_back({kiip::SidedRoles::shoulder[s], kiip::SidedRoles::elbow[s], Fb::shoulder[s], Fb::elbow[s]});
    out.push_back({kiip::SidedRoles::elbow[s], kiip::SidedRoles::wrist[s], Fb::elbow[s], Fb::wrist[s]});
    out.push_back({kiip::SidedRoles::hip[s], kiip::SidedRoles::knee[s], Fb::hip[s], Fb::knee[s]});
    out.push_back({kiip::SidedRoles::knee[s], kiip::SidedRoles::ankle[s], Fb::knee[s], Fb::ankle[s]});
  }
  return out;
}

double angleDeg(const Vec3d& a, const Vec3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg; }

/// The character's leg length as the retargeter defines it, computed here from the BVH
/// offsets alone: thigh + shin + the ankle's height above the lowest rest point, averaged
/// over the legs. The up axis is the file's y (both files are y-up).
double characterLegLength(const rt::Character& c) {
  const auto rest = c.restWorld();
  double lowest = rest[0].translation().y();
  for (std::size_t j = 0; j < c.size(); ++j) {
    lowest = std::min(lowest, rest[j].translation().y());
    if (c.joints[j].hasEnd) lowest = std::min(lowest, (rest[j] * c.joints[j].endOffset).y());
  }
  double sum = 0.0;
  for (std::size_t s = 0; s < 2; ++s) {
    const auto t = static_cast<std::size_t>(c.findRole(kiip::SidedRoles::hip[s]));
    const auto k = static_cast<std::size_t>(c.findRole(kiip::SidedRoles::knee[s]));
    const auto a = static_cast<std::size_t>(c.findRole(kiip::SidedRoles::ankle[s]));
    sum += (rest[k].translation() - rest[t].translation()).norm() +
           (rest[a].translation() - rest[k].translation()).norm() + (rest[a].translation().y() - lowest);
  }
  return 0.5 * sum;
}

/// The actor's true leg length (metres) from the ground truth of its base pose.
double actorLegLength(const kiip::synth::Actor& actor) {
  const auto base = actor.truth<double>(actor.basePoseFrame());
  double sum = 0.0;
  for (std::size_t s = 0; s < 2; ++s)
    sum += (base.joints[Fb::knee[s]] - base.joints[Fb::hip[s]]).norm() +
           (base.joints[Fb::ankle[s]] - base.joints[Fb::knee[s]]).norm() + base.joints[Fb::ankle[s]].y();
  return 0.5 * sum;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(real_characters)

BOOST_AUTO_TEST_CASE_TEMPLATE(limb_bones_follow_the_actor_within_a_degree, S, kiip::test::Scalars) {
  const Take<S>& t = take<S>();
  for (const File& file : files) {
    BOOST_TEST_CONTEXT(file.path) {
      const rt::Character c = rt::readCharacterBvh(std::string(KIIP_DATA_DIR) + file.path);
      const auto bones = limbBones();
      for (const LimbBone& b : bones) {
        BOOST_TEST_REQUIRE(c.findRole(b.from) >= 0, kiip::roleName(b.from));
        BOOST_TEST_REQUIRE(c.findRole(b.to) >= 0, kiip::roleName(b.to));
      }
      rt::RetargetOptions options;
      options.footPlanting.enabled = false;  // the IK bends legs away from the actor's
      rt::Retargeter<S> retargeter(c, t.calibration, options);
      auto out = retargeter.makePose();
      double worst = 0.0;
      std::vector<double> worst_of(bones.size(), 0.0);
      for (std::size_t k = 0; k < t.poses.size(); ++k) {
        retargeter.retarget(t.poses[k], out);
        for (std::size_t i = 0; i < bones.size(); ++i) {
          const LimbBone& b = bones[i];
          const auto from = static_cast<std::size_t>(c.findRole(b.from));
          const auto to = static_cast<std::size_t>(c.findRole(b.to));
          const Vec3d mine = (out.worldPosition[to] - out.worldPosition[from]).template cast<double>();
          const Vec3d actor = t.truth[k].joints[b.actorTo] - t.truth[k].joints[b.actorFrom];
          worst_of[i] = std::max(worst_of[i], angleDeg(mine, actor));
        }
      }
      std::string per_bone;
      for (std::size_t i = 0; i < bones.size(); ++i) {
        worst = std::max(worst, worst_of[i]);
        per_bone += " " + std::string(kiip::roleName(bones[i].from)) + " " + std::to_string(worst_of[i]);
      }
      BOOST_TEST_MESSAGE(file.path << " (" << sizeof(S) * 8 << "-bit): " << c.size()
                                   << " joints, worst limb bone direction " << worst << " deg;"
                                   << per_bone);
      BOOST_TEST(worst <= 1.0);
    }
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(root_scale_is_the_leg_ratio_in_the_files_units, S, kiip::test::Scalars) {
  const Take<S>& t = take<S>();
  const double actor_leg = actorLegLength(t.actor);
  for (const File& file : files) {
    BOOST_TEST_CONTEXT(file.path) {
      const rt::Character c = rt::readCharacterBvh(std::string(KIIP_DATA_DIR) + file.path);
      const double leg = characterLegLength(c);
      BOOST_TEST_MESSAGE(file.path << ": leg " << leg << " " << file.units << ", actor " << actor_leg
                                   << " m");
      // A human's leg, once the file's units are known.
      BOOST_TEST(leg * file.metresPerUnit >= 0.7);
      BOOST_TEST(leg * file.metresPerUnit <= 1.05);
      const rt::Retargeter<S> retargeter(c, t.calibration);
      const double scale = retargeter.scale();
      BOOST_TEST_MESSAGE("  root scale " << scale << " " << file.units << " per metre (x "
                                         << file.metresPerUnit << " m per unit: " << scale * file.metresPerUnit
                                         << "); leg ratio from the offsets " << leg / actor_leg);
      // A human-sized character on a 1.75 m actor: close to one in metres.
      BOOST_TEST(scale * file.metresPerUnit >= 0.75);
      BOOST_TEST(scale * file.metresPerUnit <= 1.15);
      // The leg ratio, within 3 %: the retargeter measures the ankle's height after turning
      // the character upright (CMU's rest leans), and the actor's leg as calibrated.
      BOOST_TEST(scale == leg / actor_leg, boost::test_tools::tolerance(0.03));
    }
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(planted_outputs_are_finite_and_retarget_does_not_allocate, S,
                              kiip::test::Scalars) {
  const Take<S>& t = take<S>();
  for (const File& file : files) {
    BOOST_TEST_CONTEXT(file.path) {
      const rt::Character c = rt::readCharacterBvh(std::string(KIIP_DATA_DIR) + file.path);
      rt::Retargeter<S> retargeter(c, t.calibration);  // foot planting on
      auto out = retargeter.makePose();
      bool finite = true;
      int contacts = 0;
      std::array<bool, 2> was{false, false};
      long long allocations = 0;
      {
        kiip::test::AllocationCounter counter;
        for (std::size_t k = 0; k < t.poses.size(); ++k) {
          retargeter.retarget(t.poses[k], out);
          for (std::size_t j = 0; j < c.size(); ++j)
            finite = finite && out.localRotation[j].allFinite() &&
                     out.localTranslation[j].allFinite() && out.worldRotation[j].allFinite() &&
                     out.worldPosition[j].allFinite();
          for (std::size_t s = 0; s < 2; ++s) {
            contacts += out.feet[s].contact && !was[s] ? 1 : 0;
            was[s] = out.feet[s].contact;
          }
        }
        allocations = counter.count();
      }
      BOOST_TEST_MESSAGE(file.path << " (" << sizeof(S) * 8 << "-bit), planting: " << contacts
                                   << " foot contacts");
      BOOST_TEST(finite);
      BOOST_TEST(contacts > 0);
      BOOST_TEST(allocations == 0);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
