// SPDX-License-Identifier: MIT
// The retargeting side of the kiip tool: the character of `--character CHAR.bvh` (roles
// found, or set by `--roles FILE`, and checked for legs), the summary printed for it, and
// the foot-planting figures measured while a take is retargeted (solve, demo).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include <kiip/core/types.hpp>
#include <kiip/retarget/character.hpp>
#include <kiip/retarget/character_pose.hpp>

namespace kiip::cli {

/// Reads CHAR.bvh (rest: the hierarchy's offsets) with roles detected from the names, or,
/// with `roles_path`, set from that mapping file instead. kiip::Error (exit 1) with a
/// one-line reason naming the file: unreadable or malformed files, a bad mapping file, and
/// a character without both legs (hip, knee, ankle per side), which cannot be retargeted.
retarget::Character loadCharacter(const std::string& path,
                                  const std::optional<std::string>& roles_path);

/// kiip::Error unless `character` has hip, knee and ankle on both sides; `what` names it.
void requireLegs(const retarget::Character& character, const std::string& what);

/// Prints "character: WHAT, N joints", the roles found (describeRoles) and the root scale.
void printCharacter(const retarget::Character& character, const std::string& what,
                    double scale, const char* units);

/// Foot-planting figures of a retargeted take, in character units: how many contacts
/// started, how far a foot went below the floor (the ankle below its rest height above the
/// floor, a toe's End Site below the floor) and how far a planted ankle slid along the
/// floor during one contact.
class FootFigures {
 public:
  /// `ankle_clearance[s]`: the ankle's rest height above the floor (aligned rest pose).
  FootFigures(const retarget::Character& character, double floor,
              std::array<double, 2> ankle_clearance);
  void add(const retarget::CharacterPose<double>& pose);
  [[nodiscard]] int contacts() const noexcept { return contacts_; }
  [[nodiscard]] double belowFloor() const noexcept { return below_; }
  [[nodiscard]] double slide() const noexcept { return slide_; }

 private:
  std::array<int, 2> ankle_{-1, -1}, toe_{-1, -1};
  std::array<Vec3d, 2> toe_end_{Vec3d::Zero(), Vec3d::Zero()};
  std::array<double, 2> clearance_{};
  std::array<Vec3d, 2> start_{Vec3d::Zero(), Vec3d::Zero()};
  std::array<bool, 2> in_contact_{false, false};
  double floor_ = 0.0;
  int contacts_ = 0;
  double below_ = 0.0, slide_ = 0.0;
};

/// Each ankle's rest height above the character's lowest rest point (joints and End
/// Sites), from a Retargeter's aligned rest pose: what FootFigures compares with.
template <class Retargeter>
std::array<double, 2> ankleClearances(const Retargeter& retargeter) {
  const retarget::Character& c = retargeter.character();
  double lowest = retargeter.alignedRestPosition(0).y();
  for (std::size_t j = 0; j < c.size(); ++j) {
    lowest = std::min(lowest, retargeter.alignedRestPosition(j).y());
    if (c.joints[j].hasEnd)
      lowest = std::min(lowest, (retargeter.alignedRestPosition(j) +
                                 retargeter.alignedRestRotation(j) * c.joints[j].endOffset).y());
  }
  std::array<double, 2> out{};
  for (std::size_t s = 0; s < 2; ++s)
    if (const int a = c.findRole(SidedRoles::ankle[s]); a >= 0)
      out[s] = retargeter.alignedRestPosition(static_cast<std::size_t>(a)).y() - lowest;
  return out;
}

/// Prints the figures, lengths multiplied by `to_shown` and labelled `unit`.
void printFootFigures(const FootFigures& feet, bool planting, double to_shown, const char* unit);

}  // namespace kiip::cli
