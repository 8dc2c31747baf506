// SPDX-License-Identifier: MIT
// Characters from the shared BVH files: the role of every joint, read off the files'
// hierarchies by hand; the rest from frame 0 against the BVH forward kinematics; and the
// detected roles through the mapping file and back.
#include <boost/test/unit_test.hpp>

#include <kiip/io/bvh.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/retarget/role_detection.hpp>
#include <kiip/retarget/role_map.hpp>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace {

using kiip::retarget::Character;
using Expected = std::vector<std::pair<std::string, std::string>>;

const std::string bvh11_path = std::string(KIIP_DATA_DIR) + "/bvh/bvh11/131_01.bvh";
const std::string pymo_path =
    std::string(KIIP_DATA_DIR) + "/bvh/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh";

// bvh/bvh11/131_01.bvh, in file order.
const Expected bvh11_roles = {
    {"Hips", "hips"},           {"LHipJoint", "none"},       {"LeftHip", "hip_l"},
    {"LeftKnee", "knee_l"},     {"LeftAnkle", "ankle_l"},    {"LeftToe", "toe_l"},
    {"RHipJoint", "none"},      {"RightHip", "hip_r"},       {"RightKnee", "knee_r"},
    {"RightAnkle", "ankle_r"},  {"RightToe", "toe_r"},       {"lowerback", "spine"},
    {"Chest", "spine"},         {"Chest2", "chest"},         {"lowerneck", "neck"},
    {"Neck", "neck"},           {"Head", "head"},            {"LeftCollar", "clavicle_l"},
    {"LeftShoulder", "shoulder_l"}, {"LeftElbow", "elbow_l"}, {"LeftWrist", "wrist_l"},
    {"lhand", "none"},          {"LFingers", "none"},        {"LThumb", "none"},
    {"RightCollar", "clavicle_r"}, {"RightShoulder", "shoulder_r"}, {"RightElbow", "elbow_r"},
    {"RightWrist", "wrist_r"},  {"rhand", "none"},           {"RFingers", "none"},
    {"RThumb", "none"},
};

// bvh/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh, in file order: one Spine joint where head and
// arms meet (so it is the chest), no neck.
const Expected pymo_roles = {
    {"Hips", "hips"},
    {"Spine", "chest"},
    {"Head", "head"},
    {"LeftShoulder", "clavicle_l"},
    {"LeftArm", "shoulder_l"},
    {"LeftForeArm", "elbow_l"},
    {"LeftHand", "wrist_l"},
    {"LeftHandThumb1", "none"},
    {"LeftHand_End", "none"},
    {"RightShoulder", "clavicle_r"},
    {"RightArm", "shoulder_r"},
    {"RightForeArm", "elbow_r"},
    {"RightHand", "wrist_r"},
    {"RightHandThumb1", "none"},
    {"RightHand_End", "none"},
    {"LeftUpLeg", "hip_l"},
    {"LeftLeg", "knee_l"},
    {"LeftFoot", "ankle_l"},
    {"LeftToeBase", "toe_l"},
    {"RightUpLeg", "hip_r"},
    {"RightLeg", "knee_r"},
    {"RightFoot", "ankle_r"},
    {"RightToeBase", "toe_r"},
};

void checkFileOrder(const Character& c, const Expected& expected) {
  BOOST_TEST_REQUIRE(c.size() == expected.size());
  for (std::size_t j = 0; j < c.size(); ++j) {
    BOOST_TEST_CONTEXT("joint " << j << " '" << expected[j].first << "'") {
      BOOST_TEST(c.joints[j].name == expected[j].first);
      BOOST_TEST(std::string(kiip::roleName(c.joints[j].role)) == expected[j].second);
    }
  }
  BOOST_CHECK_NO_THROW(c.validate());
}

void checkRestFrame(const std::string& path) {
  const kiip::io::BvhFile file = kiip::io::readBvh(path);
  BOOST_TEST_REQUIRE(file.frames > 0u);
  const Character c = kiip::retarget::characterFromBvh(file, {0, true});
  const auto world = c.restWorld();
  const auto reference = kiip::io::bvhWorldTransforms(file, 0);
  BOOST_TEST_REQUIRE(world.size() == reference.size());
  double worst = 0.0;
  for (std::size_t j = 0; j < world.size(); ++j)
    worst = std::max(worst, (world[j].matrix() - reference[j].matrix()).cwiseAbs().maxCoeff());
  BOOST_TEST(worst <= 1e-9);
  // Frame 0 of these files is not the hierarchy pose, so the check above is not vacuous.
  const auto offsets = kiip::retarget::characterFromBvh(file).restWorld();
  double moved = 0.0;
  for (std::size_t j = 0; j < world.size(); ++j)
    moved = std::max(moved, (world[j].matrix() - offsets[j].matrix()).cwiseAbs().maxCoeff());
  BOOST_TEST(moved > 1e-3);
  BOOST_TEST_MESSAGE(path << ": rest from frame 0 vs bvhWorldTransforms, largest difference "
                          << worst << "; vs the offsets pose " << moved);
  // The roles do not depend on the rest pose.
  const Character by_offsets = kiip::retarget::characterFromBvh(file);
  for (std::size_t j = 0; j < c.size(); ++j)
    BOOST_TEST(kiip::roleName(c.joints[j].role) == kiip::roleName(by_offsets.joints[j].role));
}

void checkMapRoundTrip(const std::string& path) {
  const Character detected = kiip::retarget::readCharacterBvh(path);
  Character mapped = kiip::retarget::readCharacterBvh(path, {-1, false});
  kiip::retarget::applyRoleMap(mapped, kiip::retarget::formatRoleMap(detected), "roles.txt");
  for (std::size_t j = 0; j < detected.size(); ++j)
    BOOST_TEST(kiip::roleName(mapped.joints[j].role) == kiip::roleName(detected.joints[j].role));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(character_files)

BOOST_AUTO_TEST_CASE(bvh11_roles_of_every_joint) {
  const Character c = kiip::retarget::readCharacterBvh(bvh11_path);
  checkFileOrder(c, bvh11_roles);
  // The file's units (centimetres-ish, as written) are kept: Hips' offset and LeftKnee's.
  const kiip::io::BvhFile file = kiip::io::readBvh(bvh11_path);
  for (std::size_t j = 0; j < c.size(); ++j) {
    BOOST_TEST((c.joints[j].offset - file.joints[j].offset).norm() == 0.0);
    BOOST_TEST(c.joints[j].hasEnd == file.joints[j].endSite);
    BOOST_TEST((c.joints[j].endOffset - file.joints[j].endOffset).norm() == 0.0);
    BOOST_TEST(c.joints[j].parent == file.joints[j].parent);
  }
}

BOOST_AUTO_TEST_CASE(pymo_roles_of_every_joint) {
  checkFileOrder(kiip::retarget::readCharacterBvh(pymo_path), pymo_roles);
}

BOOST_AUTO_TEST_CASE(bvh11_rest_from_frame_0) { checkRestFrame(bvh11_path); }
BOOST_AUTO_TEST_CASE(pymo_rest_from_frame_0) { checkRestFrame(pymo_path); }

BOOST_AUTO_TEST_CASE(mapping_file_round_trip) {
  checkMapRoundTrip(bvh11_path);
  checkMapRoundTrip(pymo_path);
}

BOOST_AUTO_TEST_CASE(scaled_bvh11_reads_the_same_roles) {
  // The same hierarchy in metres.
  checkFileOrder(kiip::retarget::readCharacterBvh(std::string(KIIP_DATA_DIR) +
                                                  "/bvh/bvh11/scaled_131_01.bvh"),
                 bvh11_roles);
}

BOOST_AUTO_TEST_SUITE_END()
