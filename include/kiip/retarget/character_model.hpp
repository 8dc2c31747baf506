// SPDX-License-Identifier: MIT
// CharacterModel: a character's rest data, validated and computed once, shared by every
// actor retargeted onto it (pinocchio's Model: read-only after construction, so any number
// of RetargetModels, on any threads, may read it at once).
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/retarget/character.hpp"

namespace kiip::retarget {

/// Class invariant: the character passed check() and everything here is fixed at
/// construction. Share it with std::shared_ptr<const CharacterModel> (makeCharacterModel).
class CharacterModel {
 public:
  /// Set-up: validates the character (kiip::fail on a broken one), keeps a copy and its
  /// rest world transforms. Allocates.
  explicit CharacterModel(Character character) : character_(std::move(character)) {
    character_.validate();
    rest_world_ = character_.restWorld();
  }

  [[nodiscard]] const Character& character() const noexcept { return character_; }
  [[nodiscard]] std::size_t size() const noexcept { return character_.size(); }
  [[nodiscard]] int parent(std::size_t j) const noexcept { return character_.joints[j].parent; }
  /// Rest world transform of joint j, in the character's own axes (before any alignment).
  [[nodiscard]] const Eigen::Isometry3d& restWorld(std::size_t j) const noexcept {
    return rest_world_[j];
  }
  [[nodiscard]] const std::vector<Eigen::Isometry3d>& restWorld() const noexcept {
    return rest_world_;
  }

 private:
  Character character_;
  std::vector<Eigen::Isometry3d> rest_world_;
};

/// A shared, read-only model of `character` (set-up: allocates; kiip::fail on a broken one).
[[nodiscard]] inline std::shared_ptr<const CharacterModel> makeCharacterModel(Character character) {
  return std::make_shared<const CharacterModel>(std::move(character));
}

}  // namespace kiip::retarget
