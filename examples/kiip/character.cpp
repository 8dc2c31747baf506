// SPDX-License-Identifier: MIT
// The retargeting side of the kiip tool (character.hpp): loading and checking the
// character, its summary, and the foot-planting figures.
#include "character.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include <kiip/config.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/retarget/role_detection.hpp>
#include <kiip/retarget/role_map.hpp>

namespace kiip::cli {

void requireLegs(const retarget::Character& character, const std::string& what) {
  std::string missing;
  for (std::size_t s = 0; s < 2; ++s)
    for (SkeletonRole role : {SidedRoles::hip[s], SidedRoles::knee[s], SidedRoles::ankle[s]})
      if (character.findRole(role) < 0) {
        if (!missing.empty()) missing += ", ";
        missing += roleName(role);
      }
  if (!missing.empty())
    fail((what + ": no legs to retarget onto: no joint for " + missing +
          " (name them in a mapping file and give it with --roles FILE)")
             .c_str());
}

retarget::Character loadCharacter(const std::string& path,
                                  const std::optional<std::string>& roles_path) {
  retarget::Character character =
      retarget::readCharacterBvh(path, {.restFrame = -1, .detectRoles = !roles_path});
  if (roles_path) retarget::readRoleMap(character, *roles_path);
  requireLegs(character, "'" + path + "'" + (roles_path ? " with '" + *roles_path + "'" : ""));
  return character;
}

void printCharacter(const retarget::Character& character, const std::string& what,
                    double scale, const char* units) {
  std::printf("character: %s, %zu joints\n", what.c_str(), character.size());
  const std::string roles = retarget::describeRoles(character);
  // Indented under the character line.
  std::size_t start = 0;
  while (start < roles.size()) {
    const std::size_t end = roles.find('\n', start);
    const std::string line = roles.substr(start, end == std::string::npos ? end : end - start);
    std::printf("  %s\n", line.c_str());
    if (end == std::string::npos) break;
    start = end + 1;
  }
  std::printf("  root scale: %.6g %s per actor metre (character leg length / actor leg length)\n",
              scale, units);
}

FootFigures::FootFigures(const retarget::Character& character, double floor,
                         std::array<double, 2> ankle_clearance)
    : clearance_(ankle_clearance), floor_(floor) {
  for (std::size_t s = 0; s < 2; ++s) {
    ankle_[s] = character.findRole(SidedRoles::ankle[s]);
    toe_[s] = character.findRole(SidedRoles::toe[s]);
    if (toe_[s] >= 0 && character.joints[static_cast<std::size_t>(toe_[s])].hasEnd)
      toe_end_[s] = character.joints[static_cast<std::size_t>(toe_[s])].endOffset;
    else
      toe_[s] = -1;
  }
}

void FootFigures::add(const retarget::CharacterPose<double>& pose) {
  for (std::size_t s = 0; s < 2; ++s) {
    if (ankle_[s] < 0) continue;
    const Vec3d& ankle = pose.worldPosition[static_cast<std::size_t>(ankle_[s])];
    below_ = std::max(below_, floor_ + clearance_[s] - ankle.y());
    if (toe_[s] >= 0) {
      const auto t = static_cast<std::size_t>(toe_[s]);
      below_ = std::max(below_, floor_ - pose.worldPosition[t].y());
      const double tip = (pose.worldPosition[t] + pose.worldRotation[t] * toe_end_[s]).y();
      below_ = std::max(below_, floor_ - tip);
    }
    if (pose.feet[s].contact && !in_contact_[s]) ++contacts_;
    in_contact_[s] = pose.feet[s].contact;
    const bool flat = pose.feet[s].phase == retarget::FootPhase::Flat;
    if (flat && after_flat_[s] != 0) {
      if (after_flat_[s] > 0) {  // a new flat phase within 3 frames of the last: close it
        slide_ = std::max(slide_, phase_slide_[s]);
        slide_sum_ += phase_slide_[s];
      }
      after_flat_[s] = 0;
      start_[s] = ankle;
      phase_slide_[s] = 0.0;
      ++flat_phases_;
    } else if (!flat && after_flat_[s] >= 0) {
      ++after_flat_[s];
    }
    if (after_flat_[s] >= 0) {
      Vec3d along = ankle - start_[s];
      along.y() = 0.0;  // the heel may rise at push-off without sliding
      phase_slide_[s] = std::max(phase_slide_[s], along.norm());
      if (after_flat_[s] >= 3) {
        slide_ = std::max(slide_, phase_slide_[s]);
        slide_sum_ += phase_slide_[s];
        after_flat_[s] = -1;
      }
    }
  }
}

double FootFigures::slide() const noexcept {
  double worst = slide_;
  for (std::size_t s = 0; s < 2; ++s)
    if (after_flat_[s] >= 0) worst = std::max(worst, phase_slide_[s]);
  return worst;
}

double FootFigures::meanSlide() const noexcept {
  double sum = slide_sum_;
  for (std::size_t s = 0; s < 2; ++s)
    if (after_flat_[s] >= 0) sum += phase_slide_[s];
  return flat_phases_ > 0 ? sum / flat_phases_ : 0.0;
}

void printFootFigures(const FootFigures& feet, bool planting, double to_shown, const char* unit) {
  std::printf("  foot planting: %s; stances: %d, flat phases: %d\n", planting ? "on" : "off",
              feet.contacts(), feet.flatPhases());
  std::printf("  max foot below floor (every frame): %.3f %s; ankle slide per flat phase "
              "(and 3 frames after): worst %.3f %s, mean %.3f %s\n",
              feet.belowFloor() * to_shown, unit, feet.slide() * to_shown, unit,
              feet.meanSlide() * to_shown, unit);
}

}  // namespace kiip::cli
