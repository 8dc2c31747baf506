// SPDX-License-Identifier: MIT
// characterFromBvh on a hand-written file: names, parents, units, End Sites, the rest from
// the offsets or from a frame (checked against transforms worked out by hand), roles on or
// off, and the errors.
#include <boost/test/unit_test.hpp>

#include <kiip/io/bvh.hpp>
#include <kiip/retarget/character_bvh.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "role_test_support.hpp"

namespace {

using kiip::Mat3d;
using kiip::SkeletonRole;
using kiip::Vec3d;
using kiip::retarget::Character;
using kiip::retarget::characterFromBvh;

constexpr double pi = 3.14159265358979323846;

// Millimetres, the root with a position channel order of its own and a joint with a
// position channel; two frames.
const char* small_bvh =
    "HIERARCHY\n"
    "ROOT mixamorig:Hips\n"
    "{\n"
    "  OFFSET 0 950 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT mixamorig:LeftUpLeg\n"
    "  {\n"
    "    OFFSET 90 -60 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT mixamorig:LeftLeg\n"
    "    {\n"
    "      OFFSET 0 -420 0\n"
    "      CHANNELS 4 Yposition Zrotation Xrotation Yrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 -400 0\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "  JOINT mixamorig:RightUpLeg\n"
    "  {\n"
    "    OFFSET -90 -60 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -820 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.01\n"
    "0 0 0  0 0 0  0 0 0  0 0 0 0  0 0 0\n"
    "10 -20 30  90 0 0  0 90 0  5 0 0 -90  0 0 45\n";

Mat3d rz(double deg) {
  const double c = std::cos(deg * pi / 180), s = std::sin(deg * pi / 180);
  Mat3d m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}
Mat3d rx(double deg) {
  const double c = std::cos(deg * pi / 180), s = std::sin(deg * pi / 180);
  Mat3d m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}
Mat3d ry(double deg) {
  const double c = std::cos(deg * pi / 180), s = std::sin(deg * pi / 180);
  Mat3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}

std::string failure(const kiip::io::BvhFile& file, int rest_frame) {
  try {
    (void)characterFromBvh(file, {rest_frame, true});
  } catch (const kiip::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

BOOST_AUTO_TEST_SUITE(character_bvh)

BOOST_AUTO_TEST_CASE(rest_from_the_offsets) {
  const Character c = characterFromBvh(kiip::io::parseBvh(small_bvh, "small.bvh"));
  BOOST_TEST_REQUIRE(c.size() == 4u);
  BOOST_TEST(c.joints[0].name == "mixamorig:Hips");
  BOOST_TEST(c.joints[1].name == "mixamorig:LeftUpLeg");
  BOOST_TEST(c.joints[2].name == "mixamorig:LeftLeg");
  BOOST_TEST(c.joints[3].name == "mixamorig:RightUpLeg");
  BOOST_TEST(c.joints[0].parent == -1);
  BOOST_TEST(c.joints[1].parent == 0);
  BOOST_TEST(c.joints[2].parent == 1);
  BOOST_TEST(c.joints[3].parent == 0);
  // The file's units (millimetres) and the root's offset as its rest position.
  BOOST_TEST((c.joints[0].offset - Vec3d(0, 950, 0)).norm() == 0.0);
  BOOST_TEST((c.joints[2].offset - Vec3d(0, -420, 0)).norm() == 0.0);
  for (const auto& j : c.joints) BOOST_TEST(j.rotation.isIdentity(0.0));
  BOOST_TEST(!c.joints[0].hasEnd);
  BOOST_TEST(!c.joints[1].hasEnd);
  BOOST_TEST(c.joints[2].hasEnd);
  BOOST_TEST((c.joints[2].endOffset - Vec3d(0, -400, 0)).norm() == 0.0);
  BOOST_TEST(c.joints[3].hasEnd);
  BOOST_TEST((c.joints[3].endOffset - Vec3d(0, -820, 0)).norm() == 0.0);
  const auto world = c.restWorld();
  BOOST_TEST((world[2].translation() - Vec3d(90, 470, 0)).norm() < 1e-12);
  // Roles from the names.
  BOOST_TEST(c.joints[0].role == SkeletonRole::Hips);
  BOOST_TEST(c.joints[1].role == SkeletonRole::HipLeft);
  BOOST_TEST(c.joints[2].role == SkeletonRole::KneeLeft);
  BOOST_TEST(c.joints[3].role == SkeletonRole::HipRight);
}

BOOST_AUTO_TEST_CASE(rest_from_a_frame) {
  const auto file = kiip::io::parseBvh(small_bvh, "small.bvh");
  const Character c = characterFromBvh(file, {1, true});
  // Frame 1 worked out by hand: the root at offset + (10, -20, 30), Rz(90); the left thigh
  // Rx(90); the left shin moved by 5 along y, Rz(0) Rx(0) Ry(-90); the right thigh Ry(45).
  BOOST_TEST((c.joints[0].offset - Vec3d(10, 930, 30)).norm() < 1e-12);
  BOOST_TEST((c.joints[0].rotation - rz(90)).norm() < 1e-12);
  BOOST_TEST((c.joints[1].offset - Vec3d(90, -60, 0)).norm() < 1e-12);
  BOOST_TEST((c.joints[1].rotation - rx(90)).norm() < 1e-12);
  BOOST_TEST((c.joints[2].offset - Vec3d(0, -415, 0)).norm() < 1e-12);
  BOOST_TEST((c.joints[2].rotation - ry(-90)).norm() < 1e-12);
  BOOST_TEST((c.joints[3].rotation - ry(45)).norm() < 1e-12);
  // The shin's world position: root + Rz(90) (thigh offset + Rx(90) shin offset).
  const Vec3d shin = Vec3d(10, 930, 30) + rz(90) * (Vec3d(90, -60, 0) + rx(90) * Vec3d(0, -415, 0));
  const auto world = c.restWorld();
  BOOST_TEST((world[2].translation() - shin).norm() < 1e-9);
  const auto reference = kiip::io::bvhWorldTransforms(file, 1);
  for (std::size_t j = 0; j < c.size(); ++j)
    BOOST_TEST((world[j].matrix() - reference[j].matrix()).norm() < 1e-9);
  // Frame 0 is all zeros: the same as the offsets.
  const Character zero = characterFromBvh(file, {0, true});
  const Character offsets = characterFromBvh(file);
  for (std::size_t j = 0; j < c.size(); ++j) {
    BOOST_TEST((zero.joints[j].offset - offsets.joints[j].offset).norm() == 0.0);
    BOOST_TEST(zero.joints[j].rotation.isIdentity(1e-15));
  }
}

BOOST_AUTO_TEST_CASE(roles_off) {
  const Character c =
      characterFromBvh(kiip::io::parseBvh(small_bvh, "small.bvh"), {-1, false});
  for (const auto& j : c.joints) BOOST_TEST(j.role == SkeletonRole::None);
}

BOOST_AUTO_TEST_CASE(bad_rest_frame) {
  const auto file = kiip::io::parseBvh(small_bvh, "small.bvh");
  BOOST_TEST(failure(file, 2) ==
             "characterFromBvh: rest frame 2 does not exist: the file has 2 frames, so use -1 "
             "(the hierarchy's offsets) or 0 to 1");
  BOOST_TEST(failure(file, -2).find("rest frame -2 does not exist") != std::string::npos);
  auto empty = file;
  empty.frames = 0;
  empty.values.clear();
  BOOST_TEST(failure(empty, 0) ==
             "characterFromBvh: rest frame 0 does not exist: the file has 0 frames, so use -1 "
             "(the hierarchy's offsets)");
  BOOST_CHECK_NO_THROW(characterFromBvh(empty));
  BOOST_TEST(failure(kiip::io::BvhFile{}, -1) == "characterFromBvh: the BVH file has no joints");
}

BOOST_AUTO_TEST_CASE(read_from_a_path) {
  BOOST_CHECK_THROW(kiip::retarget::readCharacterBvh("/nonexistent/kiip_character.bvh"),
                    kiip::Error);
}

BOOST_AUTO_TEST_SUITE_END()
