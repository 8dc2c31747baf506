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

/// Foot-planting figures of a retargeted take, in character units, over every frame (not
/// only the frames detected as contact): how many stances started; how far any foot point
/// went below the floor (the sole under the ankle, a toe, a toe's End Site); and, for every
/// detected flat phase, how far the ankle slid along the floor from its first flat frame
/// over the phase and the 3 frames after it (the worst phase and the mean over phases).
class FootFigures {
 public:
  /// `ankle_clearance[s]`: the ankle's rest height above the floor (aligned rest pose).
  FootFigures(const retarget::Character& character, double floor,
              std::array<double, 2> ankle_clearance);
  void add(const retarget::CharacterPose<double>& pose);
  [[nodiscard]] int contacts() const noexcept { return contacts_; }
  [[nodiscard]] double belowFloor() const noexcept { return below_; }
  [[nodiscard]] double slide() const noexcept;
  [[nodiscard]] int flatPhases() const noexcept { return flat_phases_; }
  [[nodiscard]] double meanSlide() const noexcept;

 private:
  std::array<int, 2> ankle_{-1, -1}, toe_{-1, -1};
  std::array<Vec3d, 2> toe_end_{Vec3d::Zero(), Vec3d::Zero()};
  std::array<double, 2> clearance_{};
  std::array<Vec3d, 2> start_{Vec3d::Zero(), Vec3d::Zero()};
  std::array<bool, 2> in_contact_{false, false};
  std::array<int, 2> after_flat_{-1, -1};  ///< frames since the flat phase ended (-1: none open)
  std::array<double, 2> phase_slide_{};
  double floor_ = 0.0;
  int contacts_ = 0, flat_phases_ = 0;
  double below_ = 0.0, slide_ = 0.0, slide_sum_ = 0.0;
};

/// Each ankle's height above the floor when the actor stands in its base pose, as the
/// retargeter's model has it (the floor under the feet as they stand): what FootFigures
/// compares with.
template <class Retargeter>
std::array<double, 2> ankleClearances(const Retargeter& retargeter) {
  return {retargeter.model().ankleClearance(0), retargeter.model().ankleClearance(1)};
}

/// Prints the figures, lengths multiplied by `to_shown` and labelled `unit`.
void printFootFigures(const FootFigures& feet, bool planting, double to_shown, const char* unit);

}  // namespace kiip::cli
