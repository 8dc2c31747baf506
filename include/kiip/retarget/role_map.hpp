// SPDX-License-Identifier: MIT
// The role mapping file: which character bone carries which semantic role, one
// `role: bone name` per line, for characters whose names detectRoles cannot read (or to
// override it). Parse, apply to a character (kiip::fail, or a Status from the noexcept
// try* forms), and write back. Set-up code.
#pragma once

#include <string>
#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/retarget/character.hpp"

namespace kiip::retarget {

/// Sets the roles of `character` from a mapping file's text.
///
/// Format (docs/formats.md, "Role mapping file"): one `role: bone name` per line. The role
/// is a roleName ("hips", "spine", "shoulder_l", ...; case is ignored); the bone name is
/// everything after the first ':', trimmed, so it may contain blanks and further ':'
/// ("mixamorig:Hips"). A '#' at the start of a line or after a blank starts a comment;
/// blank lines are ignored. `spine` and `neck` may be given on several lines, listed from
/// the hips up (each bone below the one before); every other role once.
///
/// Every role is cleared first, then the mapped ones set; on error `character` is left
/// unchanged. Errors (kiip::fail "source_name:line: ..."): a line without ':' or without a
/// role or bone name; an unknown role (the message lists the known ones) or "none"; a bone
/// the character does not have; a role given twice or a bone given two roles (naming the
/// earlier line); a spine or neck bone that is not below the previous one.
/// Allocates.
///
/// **Example**
/// \code
/// kiip::retarget::Character c = kiip::retarget::readCharacterBvh("robot.bvh", {.detectRoles = false});
/// kiip::retarget::readRoleMap(c, "robot_roles.txt");
/// \endcode
inline void applyRoleMap(Character& character, std::string_view text,
                         std::string_view source_name = "<memory>");

/// applyRoleMap without exceptions: Ok, or InvalidInput with applyRoleMap's message (cut
/// to Status::kCapacity - 1 characters) and `character` unchanged. The same with
/// -fno-exceptions (docs/errors.md).
[[nodiscard]] inline Status tryApplyRoleMap(Character& character, std::string_view text,
                                            std::string_view source_name = "<memory>") noexcept;

/// Reads the mapping file at `path` and applies it (applyRoleMap); errors name the path.
inline void readRoleMap(Character& character, const std::string& path);

/// readRoleMap without exceptions, as tryApplyRoleMap (ReaderFailed when the file cannot
/// be read).
[[nodiscard]] inline Status tryReadRoleMap(Character& character, const std::string& path) noexcept;

/// The mapping file for the roles `character` carries now: a comment line, then one line
/// per mapped joint, roles in SkeletonRole order (spine and neck chains in joint order,
/// i.e. from the hips up). applyRoleMap(formatRoleMap(c)) gives c's roles back.
/// Errors (kiip::fail): a mapped joint whose name the format cannot carry (empty,
/// leading or trailing blanks, a line break, a '#' at its start or after a blank) or that
/// another joint also carries (the file could not say which is meant). Allocates.
inline std::string formatRoleMap(const Character& character);

}  // namespace kiip::retarget

#include "kiip/retarget/role_map.hxx"
