// SPDX-License-Identifier: MIT
// Bodies of the role mapping file functions (role_map.hpp).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/detail/text_file.hpp"
#include "kiip/io/detail/text_parse.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/role.hpp"
#include "kiip/retarget/role_map.hpp"

namespace kiip::retarget {

namespace detail {

/// Every role name a mapping file takes, comma-separated, for "unknown role" messages.
inline std::string knownRoleNames() {
  std::string out;
  for (std::size_t r = 0; r < skeletonRoleCount; ++r) {
    if (r > 0) out += ", ";
    out += roleName(static_cast<SkeletonRole>(r));
  }
  return out;
}

/// The line without its comment: '#' at the start or after a blank, so that "Bone#2" is a
/// name and "hips: Hips  # pelvis" a comment.
inline std::string_view withoutRoleMapComment(std::string_view line) noexcept {
  for (std::size_t i = 0; i < line.size(); ++i)
    if (line[i] == '#' && (i == 0 || io::detail::isBlank(line[i - 1]))) return line.substr(0, i);
  return line;
}

}  // namespace detail

namespace detail {
/// applyRoleMap's parse; false at the first error (recorded in `error`, `character`
/// unchanged).
inline bool applyRoleMap(io::detail::ParseError& error, Character& character, std::string_view text,
                         std::string_view source_name) {
  using io::detail::trim;
  std::vector<SkeletonRole> roles(character.size(), SkeletonRole::None);
  std::vector<std::size_t> joint_line(character.size(), 0);
  std::size_t role_line[skeletonRoleCount] = {};
  int chain_last[skeletonRoleCount];
  for (int& j : chain_last) j = -1;

  io::detail::LineCursor lines(text);
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t at = lines.number();
    const std::string_view content = trim(detail::withoutRoleMapComment(line));
    if (content.empty()) continue;
    const std::size_t colon = content.find(':');
    if (colon == std::string_view::npos)
      return error.at(source_name, at,
                      "expected 'role: bone name', found " + io::detail::quoted(content));
    const std::string_view role_text = trim(content.substr(0, colon));
    const std::string_view bone = trim(content.substr(colon + 1));
    if (role_text.empty())
      return error.at(source_name, at, "expected 'role: bone name', found no role before ':'");
    if (bone.empty())
      return error.at(source_name, at, "no bone name after '" + std::string(role_text) + ":'");
    std::string lower(role_text);
    for (char& c : lower)
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    const auto parsed = roleFromName(lower);
    if (!parsed)
      return error.at(source_name, at,
                      "unknown role " + io::detail::quoted(role_text) +
                          "; known roles: " + detail::knownRoleNames());
    const SkeletonRole role = *parsed;
    if (role == SkeletonRole::None)
      return error.at(source_name, at,
                      "'none' is not a role to map: leave the bone out and it keeps no role");
    const int joint = character.find(bone);
    if (joint < 0)
      return error.at(source_name, at,
                      "the character has no bone named " + io::detail::quoted(bone));
    const auto j = static_cast<std::size_t>(joint);
    const auto r = static_cast<std::size_t>(role);
    if (joint_line[j] != 0)
      return error.at(source_name, at,
                      "bone '" + std::string(bone) + "' already has role '" +
                          std::string(roleName(roles[j])) + "' (line " +
                          std::to_string(joint_line[j]) + ")");
    if (!isChainRole(role) && role_line[r] != 0)
      return error.at(source_name, at,
                      "role '" + std::string(roleName(role)) + "' is already given on line " +
                          std::to_string(role_line[r]) +
                          " (only spine and neck may be given to several bones)");
    if (isChainRole(role) && chain_last[r] >= 0 &&
        !(joint != chain_last[r] && character.isAncestor(chain_last[r], joint)))
      return error.at(source_name, at,
                      "'" + std::string(roleName(role)) +
                          "' bones go from the hips up, each below the one before, but '" +
                          std::string(bone) + "' is not below '" +
                          character.joints[static_cast<std::size_t>(chain_last[r])].name +
                          "' (line " + std::to_string(role_line[r]) + ")");
    roles[j] = role;
    joint_line[j] = at;
    role_line[r] = at;
    chain_last[r] = joint;
  }
  for (std::size_t j = 0; j < character.size(); ++j) character.joints[j].role = roles[j];
  return true;
}

inline bool readRoleMap(io::detail::ParseError& error, Character& character,
                        const std::string& path) {
  std::string text;
  return io::detail::readTextFile(error, text, path) && applyRoleMap(error, character, text, path);
}
}  // namespace detail

inline void applyRoleMap(Character& character, std::string_view text,
                         std::string_view source_name) {
  io::detail::ParseError error;
  if (!detail::applyRoleMap(error, character, text, source_name)) fail(error.message());
}

inline Status tryApplyRoleMap(Character& character, std::string_view text,
                              std::string_view source_name) noexcept {
  return io::detail::statusOf([&](io::detail::ParseError& error) {
    return detail::applyRoleMap(error, character, text, source_name);
  });
}

inline void readRoleMap(Character& character, const std::string& path) {
  io::detail::ParseError error;
  if (!detail::readRoleMap(error, character, path)) fail(error.message());
}

inline Status tryReadRoleMap(Character& character, const std::string& path) noexcept {
  return io::detail::statusOf(
      [&](io::detail::ParseError& error) { return detail::readRoleMap(error, character, path); });
}

inline std::string formatRoleMap(const Character& character) {
  std::string out = "# Kiip role mapping file: 'role: bone name' per line (docs/formats.md)\n";
  for (std::size_t r = 0; r < skeletonRoleCount; ++r) {
    const auto role = static_cast<SkeletonRole>(r);
    for (const CharacterJoint& joint : character.joints) {
      if (joint.role != role) continue;
      const std::string& name = joint.name;
      const bool representable =
          !name.empty() && !io::detail::isBlank(name.front()) &&
          !io::detail::isBlank(name.back()) && name.find_first_of("\r\n") == std::string::npos &&
          detail::withoutRoleMapComment(name).size() == name.size();
      if (!representable)
        fail("formatRoleMap: the name of joint " + io::detail::quoted(name) + " (role '" +
             std::string(roleName(role)) +
             "') cannot be written in a role mapping file: it is empty, starts or ends with a "
             "blank, holds a line break, or has a '#' at its start or after a blank");
      int same = 0;
      for (const CharacterJoint& other : character.joints) same += other.name == name ? 1 : 0;
      if (same > 1)
        fail("formatRoleMap: " + std::to_string(same) + " joints are named '" + name +
             "', so a role mapping file cannot say which one has role '" +
             std::string(roleName(role)) + "'");
      out += roleName(role);
      out += ": ";
      out += name;
      out += '\n';
    }
  }
  return out;
}

}  // namespace kiip::retarget
