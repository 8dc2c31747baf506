// SPDX-License-Identifier: MIT
// Helpers for the role tests: characters written as literals (name, parent, offset and the
// role each joint must get), and a check that names the expected role of every joint.
#pragma once

#include <boost/test/unit_test.hpp>

#include <kiip/retarget/character.hpp>
#include <kiip/retarget/role.hpp>

#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace kiip {
/// Boost.Test prints roles by name.
inline std::ostream& operator<<(std::ostream& os, SkeletonRole role) { return os << roleName(role); }
}  // namespace kiip

namespace kiip::test {

/// One joint of a literal character and the role it must get ("none" for no role).
struct RoleJoint {
  const char* name;
  const char* parent;  ///< "" for the root
  double x, y, z;      ///< offset from the parent
  const char* role;
};

inline retarget::Character makeCharacter(const std::vector<RoleJoint>& joints) {
  retarget::Character c;
  for (const RoleJoint& j : joints) {
    retarget::CharacterJoint joint;
    joint.name = j.name;
    joint.parent = std::string_view(j.parent).empty() ? -1 : c.find(j.parent);
    BOOST_REQUIRE_MESSAGE(std::string_view(j.parent).empty() || joint.parent >= 0,
                          "test literal: parent '" << j.parent << "' of '" << j.name
                                                   << "' must come first");
    joint.offset = Vec3d(j.x, j.y, j.z);
    c.joints.push_back(std::move(joint));
  }
  c.validate();
  return c;
}

/// Every joint of `c` has the role `expected` lists for it, and `expected` lists every joint.
inline void checkRoles(const retarget::Character& c,
                       const std::vector<std::pair<std::string, std::string>>& expected) {
  BOOST_TEST(expected.size() == c.size());
  for (const auto& [name, role] : expected) {
    const int j = c.find(name);
    BOOST_TEST_CONTEXT("joint '" << name << "'") {
      BOOST_TEST_REQUIRE(j >= 0);
      BOOST_TEST(std::string(roleName(c.joints[static_cast<std::size_t>(j)].role)) == role);
    }
  }
  BOOST_CHECK_NO_THROW(c.validate());
}

inline void checkRoles(const retarget::Character& c, const std::vector<RoleJoint>& joints) {
  std::vector<std::pair<std::string, std::string>> expected;
  for (const RoleJoint& j : joints) expected.emplace_back(j.name, j.role);
  checkRoles(c, expected);
}

}  // namespace kiip::test

namespace kiip::test {

/// BVH text for a literal character: the hierarchy with the literal's offsets, three
/// rotation channels per joint (six on the root), an End Site on every leaf, and one frame of
/// zeros. Lets a scheme's test go through the BVH reader as a real file would.
inline std::string bvhText(const std::vector<RoleJoint>& joints) {
  const retarget::Character c = makeCharacter(joints);
  std::vector<std::vector<std::size_t>> children(c.size());
  for (std::size_t j = 1; j < c.size(); ++j)
    children[static_cast<std::size_t>(c.joints[j].parent)].push_back(j);
  std::string out = "HIERARCHY\n";
  std::size_t channels = 0;
  auto write = [&](auto&& self, std::size_t j, std::size_t depth) -> void {
    const std::string pad(depth, '\t');
    const auto& joint = c.joints[j];
    out += pad + (j == 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + pad + "{\n";
    out += pad + "\tOFFSET " + std::to_string(joint.offset.x()) + " " +
           std::to_string(joint.offset.y()) + " " + std::to_string(joint.offset.z()) + "\n";
    out += pad + (j == 0 ? "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                         : "\tCHANNELS 3 Zrotation Xrotation Yrotation\n");
    channels += j == 0 ? 6 : 3;
    for (std::size_t k : children[j]) self(self, k, depth + 1);
    if (children[j].empty())
      out += pad + "\tEnd Site\n" + pad + "\t{\n" + pad + "\t\tOFFSET 0 5 0\n" + pad + "\t}\n";
    out += pad + "}\n";
  };
  write(write, 0, 0);
  out += "MOTION\nFrames: 1\nFrame Time: 0.0333333\n";
  for (std::size_t i = 0; i < channels; ++i) out += i == 0 ? "0" : " 0";
  out += "\n";
  return out;
}

}  // namespace kiip::test
