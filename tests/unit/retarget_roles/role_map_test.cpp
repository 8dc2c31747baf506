// SPDX-License-Identifier: MIT
// The role mapping file: parsing (comments, blanks, names with blanks and ':', CRLF),
// detect -> format -> apply round trips, every error with its file:line and reason, and
// the character left untouched by a file that fails.
#include <boost/test/unit_test.hpp>

#include <kiip/retarget/role_detection.hpp>
#include <kiip/retarget/role_map.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "role_test_support.hpp"

namespace {

using kiip::SkeletonRole;
using kiip::retarget::applyRoleMap;
using kiip::retarget::Character;
using kiip::retarget::formatRoleMap;
using kiip::test::checkRoles;
using kiip::test::makeCharacter;
using kiip::test::RoleJoint;

// A character with awkward names: blanks, ':' and a '#' inside a word.
const std::vector<RoleJoint> robot = {
    {"Robot:Pelvis Main", "", 0, 1, 0, "hips"},
    {"Torso A", "Robot:Pelvis Main", 0, 0.2, 0, "spine"},
    {"Torso B", "Torso A", 0, 0.2, 0, "spine"},
    {"Torso#3", "Torso B", 0, 0.2, 0, "chest"},
    {"Neck Low", "Torso#3", 0, 0.1, 0, "neck"},
    {"Neck High", "Neck Low", 0, 0.1, 0, "neck"},
    {"Dome", "Neck High", 0, 0.1, 0, "head"},
    {"Arm Mount L", "Torso#3", 0.1, 0.1, 0, "clavicle_l"},
    {"Arm L 1", "Arm Mount L", 0.15, 0, 0, "shoulder_l"},
    {"Arm L 2", "Arm L 1", 0.3, 0, 0, "elbow_l"},
    {"Gripper L", "Arm L 2", 0.25, 0, 0, "wrist_l"},
    {"Claw", "Gripper L", 0.05, 0, 0, "none"},
    {"Leg L 1", "Robot:Pelvis Main", 0.1, 0, 0, "hip_l"},
    {"Leg L 2", "Leg L 1", 0, -0.45, 0, "knee_l"},
    {"Pad L", "Leg L 2", 0, -0.45, 0, "ankle_l"},
};

const char* robot_map =
    "# roles for the robot\n"
    "\n"
    "hips: Robot:Pelvis Main\n"
    "spine: Torso A   # lower\n"
    "  spine :  Torso B\n"
    "chest: Torso#3\n"
    "neck: Neck Low\n"
    "neck: Neck High\n"
    "head: Dome\n"
    "\t# left arm\n"
    "clavicle_l: Arm Mount L\n"
    "Shoulder_L: Arm L 1\n"
    "elbow_l: Arm L 2\n"
    "wrist_l: Gripper L\n"
    "hip_l: Leg L 1\n"
    "knee_l: Leg L 2\n"
    "ankle_l: Pad L\n";

// Expects applyRoleMap(text) to fail with a message that contains every part.
void expectError(const std::string& text, const std::vector<std::string>& parts) {
  Character c = makeCharacter(robot);
  c.joints[0].role = SkeletonRole::Hips;  // must survive a failed apply
  bool failed = false;
  try {
    applyRoleMap(c, text, "robot_roles.txt");
  } catch (const kiip::Error& e) {
    failed = true;
    const std::string message = e.what();
    for (const std::string& part : parts)
      BOOST_TEST(message.find(part) != std::string::npos,
                 "'" << message << "' should contain '" << part << "'");
  }
  BOOST_TEST(failed, "expected an error for: " << text);
  BOOST_TEST(c.joints[0].role == SkeletonRole::Hips);
  for (std::size_t j = 1; j < c.size(); ++j) BOOST_TEST(c.joints[j].role == SkeletonRole::None);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(role_map)

BOOST_AUTO_TEST_CASE(parses_comments_blanks_and_awkward_names) {
  Character c = makeCharacter(robot);
  c.joints[11].role = SkeletonRole::WristRight;  // cleared by the map
  applyRoleMap(c, robot_map, "robot_roles.txt");
  checkRoles(c, robot);
  BOOST_TEST(c.findAll(SkeletonRole::Spine) == (std::vector<int>{1, 2}));
  BOOST_TEST(c.findAll(SkeletonRole::Neck) == (std::vector<int>{4, 5}));
}

BOOST_AUTO_TEST_CASE(crlf_and_lone_cr_line_endings) {
  std::string crlf, cr;
  for (const char* p = robot_map; *p != '\0'; ++p) {
    if (*p == '\n') {
      crlf += "\r\n";
      cr += '\r';
    } else {
      crlf += *p;
      cr += *p;
    }
  }
  for (const std::string& text : {crlf, cr}) {
    Character c = makeCharacter(robot);
    applyRoleMap(c, text, "robot_roles.txt");
    checkRoles(c, robot);
  }
}

BOOST_AUTO_TEST_CASE(format_then_apply_round_trips) {
  Character c = makeCharacter(robot);
  applyRoleMap(c, robot_map);
  const std::string text = formatRoleMap(c);
  const std::string expected =
      "# Kiip role mapping file: 'role: bone name' per line (docs/formats.md)\n"
      "hips: Robot:Pelvis Main\n"
      "spine: Torso A\n"
      "spine: Torso B\n"
      "chest: Torso#3\n"
      "neck: Neck Low\n"
      "neck: Neck High\n"
      "head: Dome\n"
      "clavicle_l: Arm Mount L\n"
      "shoulder_l: Arm L 1\n"
      "elbow_l: Arm L 2\n"
      "wrist_l: Gripper L\n"
      "hip_l: Leg L 1\n"
      "knee_l: Leg L 2\n"
      "ankle_l: Pad L\n";
  BOOST_TEST(text == expected);
  Character again = makeCharacter(robot);
  applyRoleMap(again, text);
  checkRoles(again, robot);
}

BOOST_AUTO_TEST_CASE(detect_format_apply_round_trips) {
  // A full humanoid with roll joints and chains, detected, written and read back.
  const std::vector<RoleJoint> rig = {
      {"pelvis", "", 0, 96, 0, "hips"},
      {"spine_01", "pelvis", 0, 11, 0, "spine"},
      {"spine_02", "spine_01", 0, 19, 0, "spine"},
      {"spine_03", "spine_02", 0, 13, 0, "chest"},
      {"neck_01", "spine_03", 0, 16, 0, "neck"},
      {"neck_02", "neck_01", 0, 5, 0, "neck"},
      {"head", "neck_02", 0, 9, 0, "head"},
      {"clavicle_l", "spine_03", 4, 12, 0, "clavicle_l"},
      {"upperarm_l", "clavicle_l", 16, 0, 0, "shoulder_l"},
      {"upperarm_twist_01_l", "upperarm_l", 1, 0, 0, "upper_arm_roll_l"},
      {"lowerarm_l", "upperarm_l", 30, 0, 0, "elbow_l"},
      {"lowerarm_twist_01_l", "lowerarm_l", 14, 0, 0, "forearm_roll_l"},
      {"hand_l", "lowerarm_l", 27, 0, 0, "wrist_l"},
      {"clavicle_r", "spine_03", -4, 12, 0, "clavicle_r"},
      {"upperarm_r", "clavicle_r", -16, 0, 0, "shoulder_r"},
      {"upperarm_twist_01_r", "upperarm_r", -1, 0, 0, "upper_arm_roll_r"},
      {"lowerarm_r", "upperarm_r", -30, 0, 0, "elbow_r"},
      {"lowerarm_twist_01_r", "lowerarm_r", -14, 0, 0, "forearm_roll_r"},
      {"hand_r", "lowerarm_r", -27, 0, 0, "wrist_r"},
      {"thigh_l", "pelvis", 9, -1, 0, "hip_l"},
      {"calf_l", "thigh_l", 0, -43, 0, "knee_l"},
      {"foot_l", "calf_l", 0, -40, 0, "ankle_l"},
      {"ball_l", "foot_l", 0, -5, 14, "toe_l"},
      {"thigh_r", "pelvis", -9, -1, 0, "hip_r"},
      {"calf_r", "thigh_r", 0, -43, 0, "knee_r"},
      {"foot_r", "calf_r", 0, -40, 0, "ankle_r"},
      {"ball_r", "foot_r", 0, -5, 14, "toe_r"},
  };
  Character c = makeCharacter(rig);
  kiip::retarget::detectRoles(c);
  checkRoles(c, rig);
  const std::string text = formatRoleMap(c);
  Character again = makeCharacter(rig);
  applyRoleMap(again, text);
  checkRoles(again, rig);
  BOOST_TEST(formatRoleMap(again) == text);
}

BOOST_AUTO_TEST_CASE(empty_file_clears_every_role) {
  Character c = makeCharacter(robot);
  kiip::retarget::detectRoles(c);
  applyRoleMap(c, "# nothing mapped\n\n");
  for (const auto& j : c.joints) BOOST_TEST(j.role == SkeletonRole::None);
  BOOST_TEST(formatRoleMap(c) ==
             "# Kiip role mapping file: 'role: bone name' per line (docs/formats.md)\n");
}

BOOST_AUTO_TEST_CASE(read_from_a_file) {
  const auto path = std::filesystem::temp_directory_path() / "kiip_retarget_roles_test.txt";
  {
    std::ofstream out(path, std::ios::binary);
    out << robot_map;
  }
  Character c = makeCharacter(robot);
  kiip::retarget::readRoleMap(c, path.string());
  checkRoles(c, robot);
  std::filesystem::remove(path);
  BOOST_CHECK_THROW(kiip::retarget::readRoleMap(c, path.string()), kiip::Error);
}

BOOST_AUTO_TEST_CASE(malformed_lines) {
  expectError("hips: Robot:Pelvis Main\nTorso A\n",
              {"robot_roles.txt:2:", "expected 'role: bone name'", "'Torso A'"});
  expectError("\n: Torso A\n", {"robot_roles.txt:2:", "no role before ':'"});
  expectError("hips:   # the pelvis\n", {"robot_roles.txt:1:", "no bone name after 'hips:'"});
}

BOOST_AUTO_TEST_CASE(unknown_role) {
  expectError("hips: Robot:Pelvis Main\npelvis: Torso A\n",
              {"robot_roles.txt:2:", "unknown role 'pelvis'", "known roles: hips, spine, chest",
               "toe_r"});
  expectError("none: Claw\n", {"robot_roles.txt:1:", "'none' is not a role to map"});
}

BOOST_AUTO_TEST_CASE(unknown_bone) {
  expectError("hips: Robot:Pelvis Main\n\nhead: Helmet\n",
              {"robot_roles.txt:3:", "no bone named 'Helmet'"});
  // Names are matched exactly: no case folding, no namespace stripping.
  expectError("hips: Pelvis Main\n", {"robot_roles.txt:1:", "no bone named 'Pelvis Main'"});
}

BOOST_AUTO_TEST_CASE(role_given_twice) {
  expectError("head: Dome\n# again\nhead: Neck High\n",
              {"robot_roles.txt:3:", "role 'head' is already given on line 1"});
}

BOOST_AUTO_TEST_CASE(bone_given_two_roles) {
  expectError("neck: Neck High\nhead: Neck High\n",
              {"robot_roles.txt:2:", "bone 'Neck High' already has role 'neck' (line 1)"});
}

BOOST_AUTO_TEST_CASE(chain_out_of_order) {
  expectError("spine: Torso B\nspine: Torso A\n",
              {"robot_roles.txt:2:", "'spine' bones go from the hips up",
               "'Torso A' is not below 'Torso B' (line 1)"});
  // Below, but on another branch: not a chain either.
  expectError("neck: Neck Low\nneck: Arm Mount L\n",
              {"robot_roles.txt:2:", "'Arm Mount L' is not below 'Neck Low'"});
}

BOOST_AUTO_TEST_CASE(format_rejects_names_it_cannot_write) {
  Character c = makeCharacter(robot);
  c.joints[6].name = " Dome";
  c.joints[6].role = SkeletonRole::Head;
  BOOST_CHECK_THROW(formatRoleMap(c), kiip::Error);
  c.joints[6].name = "Dome #2";
  BOOST_CHECK_THROW(formatRoleMap(c), kiip::Error);
  c.joints[6].name = "Claw";  // as joint 11: ambiguous
  try {
    (void)formatRoleMap(c);
    BOOST_TEST(false, "expected an error");
  } catch (const kiip::Error& e) {
    BOOST_TEST(std::string(e.what()).find("2 joints are named 'Claw'") != std::string::npos);
  }
  // A joint without a role may have any name: it is not written.
  c.joints[6].name = "Dome";
  c.joints[11].name = " odd # name ";
  BOOST_CHECK_NO_THROW(formatRoleMap(c));
}

BOOST_AUTO_TEST_SUITE_END()
