// SPDX-License-Identifier: MIT
// RuntimeTopology: the same tables as TopologyTraits for a topology loaded at run time, and
// every validation error as a Status (or a kiip::Error) naming the limb or joint.
#include <boost/test/unit_test.hpp>

#include <kiip/topology/presets.hpp>
#include <kiip/topology/runtime.hpp>

#include <string>
#include <vector>

namespace {

using Runtime = kiip::RuntimeTopology<20, 80>;
using Small = kiip::RuntimeTopology<3, 12, 5>;
using kiip::JointSpec;
using kiip::LimbSpec;

template <class R = Runtime>
std::string reasonOf(const std::vector<LimbSpec>& limbs, const std::vector<JointSpec>& joints) {
  R out;
  const kiip::Status s = R::make(limbs, joints, out);
  return s ? std::string("ok") : std::string(s.reason());
}

template <kiip::TopologyDescription T>
void expectSameTables() {
  using C = kiip::TopologyTraits<T>;
  const Runtime r = Runtime::of<T>();
  BOOST_TEST(r.limbCount == C::limbCount);
  BOOST_TEST(r.jointCount == C::jointCount);
  BOOST_TEST(r.markerCount == C::markerCount);
  BOOST_TEST(r.maxLimbMarkers == C::maxLimbMarkers);
  BOOST_TEST(r.maxAdjacentJoints == C::maxAdjacentJoints);
  BOOST_TEST(r.root == C::root);
  for (std::size_t l = 0; l < C::limbCount; ++l) {
    BOOST_TEST(r.limbName(l) == C::limbName(l));
    BOOST_TEST(r.limbMarkers[l] == C::limbMarkers[l]);
    BOOST_TEST(r.markerOffset[l] == C::markerOffset[l]);
    BOOST_TEST(r.proximalJoint[l] == C::proximalJoint[l]);
    BOOST_TEST(r.parentLimb[l] == C::parentLimb[l]);
    BOOST_TEST(r.distalJointCount[l] == C::distalJointCount[l]);
    BOOST_TEST(r.firstDistalJoint[l] == C::firstDistalJoint[l]);
    BOOST_TEST(r.limbOrder[l] == C::limbOrder[l]);
    BOOST_TEST(*r.findLimb(C::limbName(l)) == static_cast<int>(l));
  }
  for (std::size_t j = 0; j < C::jointCount; ++j) {
    BOOST_TEST(r.jointName(j) == C::jointName(j));
    BOOST_TEST(r.jointParent[j] == C::jointParent[j]);
    BOOST_TEST(r.jointChild[j] == C::jointChild[j]);
    BOOST_TEST(r.jointOrder[j] == C::jointOrder[j]);
    BOOST_TEST(r.jointHinge[j] == C::jointHinge[j]);
    BOOST_TEST(r.jointIndex(C::jointName(j)) == static_cast<int>(j));
  }
  for (std::size_t m = 0; m < C::markerCount; ++m) BOOST_TEST(r.markerLimb[m] == C::markerLimb[m]);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(runtime_topology)

BOOST_AUTO_TEST_CASE(full_body_and_arm_jig_give_the_compile_time_tables) {
  expectSameTables<kiip::FullBody>();
  expectSameTables<kiip::ArmJig>();
}

BOOST_AUTO_TEST_CASE(a_lab_skeleton_with_shuffled_joints_and_a_hinge) {
  const std::vector<LimbSpec> limbs{{"shank", 4}, {"pelvis", 6}, {"thigh", 5}};
  const std::vector<JointSpec> joints{{"knee", "thigh", "shank", true},
                                      {"hip", "pelvis", "thigh"}};
  const Runtime r = Runtime::from(limbs, joints);
  BOOST_TEST(r.root == 1);
  BOOST_TEST(r.markerCount == 15U);
  BOOST_TEST(r.maxLimbMarkers == 6);
  BOOST_TEST(r.markerOffset[2] == 10);
  BOOST_TEST(r.jointOrder[0] == 1);  // hip before knee
  BOOST_TEST(r.jointOrder[1] == 0);
  BOOST_TEST(r.jointHinge[0]);
  BOOST_TEST(!r.jointHinge[1]);
  BOOST_TEST(r.parentLimb[0] == 2);
  BOOST_TEST(!r.findLimb("femur"));
  const Runtime copy = r;
  BOOST_TEST((copy == r));
  BOOST_TEST(copy.limbName(2) == "thigh");
}

BOOST_AUTO_TEST_CASE(a_single_rigid_body_has_no_joints) {
  const Runtime r = Runtime::from(std::vector<LimbSpec>{{"sword", 5}}, {});
  BOOST_TEST(r.jointCount == 0U);
  BOOST_TEST(r.limbOrder[0] == 0);
}

BOOST_AUTO_TEST_CASE(every_check_names_what_is_wrong) {
  BOOST_TEST(reasonOf({}, {}) == "it has no limbs");
  BOOST_TEST(reasonOf({{"Upper Arm", 3}}, {}) ==
             "limb name 'Upper Arm' is not snake_case ([a-z][a-z0-9_]*)");
  BOOST_TEST(reasonOf({{"", 3}}, {}) == "limb name '' is not snake_case ([a-z][a-z0-9_]*)");
  BOOST_TEST(reasonOf({{"a_name_that_is_much_too_long_for_it", 3}}, {}) ==
             "limb name 'a_name_that_is_much_too_long_for_it' is longer than 31 characters");
  BOOST_TEST(reasonOf({{"a", 3}, {"a", 3}}, {{"ab", "a", "a"}}) == "two limbs are named 'a'");
  BOOST_TEST(reasonOf({{"a", 2}}, {}) == "limb 'a' has 2 marker(s); a rigid fit needs at least 3");
  BOOST_TEST(reasonOf<Small>({{"a", 6}}, {}) ==
             "limb 'a' has 6 markers, but this RuntimeTopology holds at most 5 on one limb "
             "(MaxLimbMarkers)");
  BOOST_TEST(reasonOf<Small>({{"a", 5}, {"b", 5}, {"c", 3}}, {{"ab", "a", "b"}, {"bc", "b", "c"}}) ==
             "limb 'c' takes the markers to 13, but this RuntimeTopology holds at most 12 "
             "(MaxMarkers)");
  BOOST_TEST(reasonOf<Small>({{"a", 3}, {"b", 3}, {"c", 3}, {"d", 3}}, {}) ==
             "4 limbs, but this RuntimeTopology holds at most 3 (MaxLimbs)");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}}, {{"Ab", "a", "b"}}) ==
             "joint name 'Ab' is not snake_case ([a-z][a-z0-9_]*)");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}, {"c", 3}}, {{"j", "a", "b"}, {"j", "b", "c"}}) ==
             "two joints are named 'j'");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}}, {{"ab", "a", "bb"}}) ==
             "joint 'ab' names limb 'bb', which is not a limb");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}}, {{"aa", "a", "a"}}) ==
             "joint 'aa' joins limb 'a' to itself");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}, {"c", 3}}, {{"ac", "a", "c"}, {"bc", "b", "c"}}) ==
             "limb 'c' is the child of joints 'ac' and 'bc'; a limb has one parent");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}, {"c", 3}}, {{"ab", "a", "b"}}) ==
             "limbs 'a' and 'c' are both roots (no joint's child); the joints must connect all "
             "limbs into one tree");
  BOOST_TEST(reasonOf({{"a", 3}, {"b", 3}}, {{"ab", "a", "b"}, {"ba", "b", "a"}}) ==
             "every limb is some joint's child, so there is no root: the joints form a cycle");
  BOOST_TEST(reasonOf<Small>({{"a", 3}, {"b", 3}}, {{"ab", "a", "b"}, {"ba", "b", "a"},
                                                 {"aa", "a", "b"}}) ==
             "3 joints for 2 limbs; a tree of limbs has one joint fewer than limbs");
}

BOOST_AUTO_TEST_CASE(a_cycle_beside_a_root_is_found) {
  // r is the root; a -> b -> c -> a loops without reaching it (3 joints, 4 limbs).
  BOOST_TEST(reasonOf({{"r", 3}, {"a", 3}, {"b", 3}, {"c", 3}},
                      {{"ab", "a", "b"}, {"bc", "b", "c"}, {"ca", "c", "a"}}) ==
             "the joints form a cycle through limb 'b'");
}

BOOST_AUTO_TEST_CASE(a_failed_make_leaves_the_topology_unchanged_and_from_throws) {
  Runtime r = Runtime::of<kiip::ArmJig>();
  const Runtime before = r;
  BOOST_TEST(!Runtime::make(std::vector<LimbSpec>{{"a", 1}}, {}, r));
  BOOST_TEST((r == before));
  try {
    (void)Runtime::from(std::vector<LimbSpec>{{"a", 1}}, {});
    BOOST_FAIL("no error");
  } catch (const kiip::Error& e) {
    BOOST_TEST(std::string(e.what()) == "topology: limb 'a' has 1 marker(s); a rigid fit needs at least 3");
  }
  try {
    (void)r.limbIndex("hnd");
    BOOST_FAIL("no error");
  } catch (const kiip::Error& e) {
    BOOST_TEST(std::string(e.what()) ==
               "unknown limb 'hnd'; known limbs: clavicle, upper_arm, lower_arm, hand");
  }
}

BOOST_AUTO_TEST_SUITE_END()
