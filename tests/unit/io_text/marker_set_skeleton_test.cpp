// SPDX-License-Identifier: MIT
// A marker-set file with `joint` lines defines its own skeleton (a RuntimeTopology): the
// skeleton it gives, its round trip, label prefixes, and every error with its line.
#include <boost/test/unit_test.hpp>

#include <kiip/io/marker_set.hpp>
#include <kiip/topology/presets.hpp>
#include <kiip/topology/runtime.hpp>

#include <string>
#include <vector>

namespace {

using Runtime = kiip::RuntimeTopology<8, 40, 6>;
using TwoLimbs = kiip::RuntimeTopology<2, 40, 6>;
using TenMarkers = kiip::RuntimeTopology<4, 10, 6>;
using FullBodySized = kiip::RuntimeTopology<20, 64, 4>;

// btkdata's FunctionalLHip.c3d: a pelvis and a five-marker thigh cluster, one hip.
const std::string hip =
    "# pelvis and left thigh cluster\n"
    "pelvis: LASI RASI LPSI RPSI\n"
    "thigh_l: LF01 LF02 LF03 LF04 LF05\n"
    "\n"
    "joint hip_l: pelvis thigh_l   # the hip to calibrate\n";

template <class T = Runtime>
std::string errorOf(const std::string& text) {
  try {
    (void)kiip::io::parseMarkerSet<T>(text, "lab.txt");
  } catch (const kiip::Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

BOOST_AUTO_TEST_SUITE(marker_set_skeleton)

BOOST_AUTO_TEST_CASE(joint_lines_define_the_skeleton) {
  BOOST_TEST(kiip::io::definesSkeleton(hip));
  BOOST_TEST(!kiip::io::definesSkeleton("pelvis: A B C\n# joint x: a b\n"));
  const auto set = kiip::io::parseMarkerSet<Runtime>(hip, "lab.txt");
  const Runtime& t = set.topology;
  BOOST_TEST(t.limbCount == 2U);
  BOOST_TEST(t.jointCount == 1U);
  BOOST_TEST(t.markerCount == 9U);
  BOOST_TEST(t.limbName(0) == "pelvis");
  BOOST_TEST(t.limbMarkers[1] == 5);
  BOOST_TEST(t.jointName(0) == "hip_l");
  BOOST_TEST(t.jointParent[0] == 0);
  BOOST_TEST(t.jointChild[0] == 1);
  BOOST_TEST(!t.jointHinge[0]);
  BOOST_TEST((set.labels[1] == std::vector<std::string>{"LF01", "LF02", "LF03", "LF04", "LF05"}));
}

BOOST_AUTO_TEST_CASE(joints_may_come_first_and_carry_hinge) {
  const auto set = kiip::io::parseMarkerSet<Runtime>(
      "joint knee_l: thigh_l shank_l hinge\n"
      "joint hip_l: pelvis thigh_l\n"
      "shank_l: S1 S2 S3\n"
      "thigh_l: T1 T2 T3 T4\n"
      "pelvis: P1 P2 P3 P4 P5 P6\n");
  const Runtime& t = set.topology;
  BOOST_TEST(t.root == 2);  // pelvis, listed last
  BOOST_TEST(t.jointHinge[0]);
  BOOST_TEST(t.jointOrder[0] == 1);  // hip before knee
  BOOST_TEST(t.markerOffset[2] == 7);
}

BOOST_AUTO_TEST_CASE(without_joint_lines_a_runtime_set_is_full_body) {
  std::string text;
  using F = kiip::TopologyTraits<kiip::FullBody>;
  for (std::size_t l = 0; l < F::limbCount; ++l) {
    text += std::string(F::limbName(l)) + ":";
    for (int m = 0; m < F::limbMarkers[l]; ++m) text += " M" + std::to_string(F::markerOffset[l] + m);
    text += '\n';
  }
  const auto set = kiip::io::parseMarkerSet<FullBodySized>(text);
  BOOST_TEST((set.topology == FullBodySized::of<kiip::FullBody>()));
  BOOST_TEST(errorOf<FullBodySized>("head: A B C\n") ==
             "lab.txt:1: limb 'head' has 3 labels but the topology puts 4 markers on it");
}

BOOST_AUTO_TEST_CASE(round_trips_and_maps_prefixed_labels) {
  const auto set = kiip::io::parseMarkerSet<Runtime>(
      "pelvis: LASI RASI LPSI RPSI\nthigh_l: LF01 LF02 LF03 LF04 LF05\n"
      "shank_l: LS1 LS2 LS3\njoint hip_l: pelvis thigh_l\njoint knee_l: thigh_l shank_l hinge\n",
      "lab.txt");
  const std::string text = kiip::io::encodeMarkerSet(set);
  BOOST_TEST(text.find("joint knee_l: thigh_l shank_l hinge\n") != std::string::npos);
  const auto back = kiip::io::parseMarkerSet<Runtime>(text, "again.txt");
  BOOST_TEST((back.topology == set.topology));
  BOOST_TEST(back.labels == set.labels);

  const std::vector<std::string> file = {"Subject:LS3", "Subject:LASI", "Subject:RASI",
                                         "Subject:LPSI", "Subject:RPSI", "Subject:LF01",
                                         "Subject:LF02", "Subject:LF03", "Subject:LF04",
                                         "Subject:LF05", "Subject:LS1",  "Subject:LS2"};
  const std::vector<int> column = kiip::io::mapMarkers(set, file);
  const std::vector<int> expected = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0};
  BOOST_TEST(column == expected, boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(each_skeleton_error_names_its_line) {
  const std::string limbs = "pelvis: A B C D\nthigh_l: E F G\n";
  BOOST_TEST(errorOf(limbs + "joint hip_l: pelvis\n") ==
             "lab.txt:3: expected 'joint NAME: PARENT_LIMB CHILD_LIMB' (optionally followed by "
             "'hinge'), found 'joint hip_l: pelvis'");
  BOOST_TEST(errorOf(limbs + "joint hip_l: pelvis thigh_l ball\n") ==
             "lab.txt:3: expected 'joint NAME: PARENT_LIMB CHILD_LIMB' (optionally followed by "
             "'hinge'), found 'joint hip_l: pelvis thigh_l ball'");
  BOOST_TEST(errorOf(limbs + "joint hip_l: pelvis thigh_l\njoint hip_l: thigh_l pelvis\n") ==
             "lab.txt:4: joint 'hip_l' is already defined on line 3");
  BOOST_TEST(errorOf(limbs + "joint hip_l: pelvis thigh\n") ==
             "lab.txt:3: joint 'hip_l' names limb 'thigh', which is not a limb");
  BOOST_TEST(errorOf(limbs + "joint Hip: pelvis thigh_l\n") ==
             "lab.txt:3: joint name 'Hip' is not snake_case ([a-z][a-z0-9_]*)");
  BOOST_TEST(errorOf(limbs + "joint hip_l: pelvis pelvis\n") ==
             "lab.txt:3: joint 'hip_l' joins limb 'pelvis' to itself");
  BOOST_TEST(errorOf("Pelvis: A B C D\nthigh_l: E F G\njoint hip_l: Pelvis thigh_l\n") ==
             "lab.txt:1: limb name 'Pelvis' is not snake_case ([a-z][a-z0-9_]*)");
  BOOST_TEST(errorOf(limbs + "shank_l: H I J\njoint hip_l: pelvis thigh_l\n") ==
             "lab.txt:3: limbs 'pelvis' and 'shank_l' are both roots (no joint's child); the "
             "joints must connect all limbs into one tree");
  BOOST_TEST(errorOf(limbs + "shank_l: H I J\njoint hip_l: pelvis thigh_l\n"
                             "joint knee_l: thigh_l shank_l\njoint other: pelvis shank_l\n") ==
             "lab.txt:6: limb 'shank_l' is the child of joints 'knee_l' and 'other'; a limb has "
             "one parent");
  BOOST_TEST(errorOf("a: A B C\nb: D E F\njoint ab: a b\njoint ba: b a\n") ==
             "lab.txt: every limb is some joint's child, so there is no root: the joints form "
             "a cycle");
  BOOST_TEST(errorOf("pelvis: A B\nthigh_l: E F G\njoint hip_l: pelvis thigh_l\n") ==
             "lab.txt:1: limb 'pelvis' has 2 label(s); a rigid fit needs at least 3");
  BOOST_TEST(errorOf("pelvis: A B C D E F G\nthigh_l: E1 F1 G1\njoint hip_l: pelvis thigh_l\n") ==
             "lab.txt:1: limb 'pelvis' has 7 labels, but this RuntimeTopology holds at most 6 "
             "markers on one limb (MaxLimbMarkers)");
  BOOST_TEST(errorOf<TwoLimbs>(limbs + "shank_l: H I J\njoint hip_l: pelvis thigh_l\n") ==
             "lab.txt:3: limb 'shank_l' is limb 3, but this RuntimeTopology holds at most 2 "
             "limbs (MaxLimbs)");
  BOOST_TEST(errorOf<TenMarkers>(
                 "a: A1 A2 A3 A4\nb: B1 B2 B3 B4\nc: C1 C2 C3\njoint ab: a b\njoint bc: b c\n") ==
             "lab.txt:3: limb 'c' takes the markers to 11, but this RuntimeTopology holds at "
             "most 10 (MaxMarkers)");
  BOOST_TEST(errorOf(limbs + "pelvis: X Y Z\njoint hip_l: pelvis thigh_l\n") ==
             "lab.txt:3: limb 'pelvis' is already listed on line 1");
  BOOST_TEST(errorOf(limbs + "shank_l: H A J\njoint hip_l: pelvis thigh_l\n") ==
             "lab.txt:3: label 'A' is already used on line 1 (pelvis)");
  // A compile-time topology has its own joints: a joint line is an error there.
  BOOST_TEST(errorOf<kiip::ArmJig>("clavicle: A B C\njoint x: clavicle upper_arm\n") ==
             "lab.txt:2: a joint line defines the file's own skeleton, but this marker set is "
             "read for a compile-time topology; read it with a RuntimeTopology");
}

BOOST_AUTO_TEST_SUITE_END()
