// SPDX-License-Identifier: MIT
// The retargeter (docs/retargeting.md): puts the solved actor's motion on a character of other
// proportions by copying world limb rotations as deltas from the base pose, aligned once at
// rest; splits spine and neck chains, shares twist with roll joints, scales the root and
// plants the feet. Retargeter owns one RetargetModel (set-up, read-only) and one
// RetargetState (the take); hosts that retarget several actors onto one character, or
// several takes at once, use CharacterModel, RetargetModel and RetargetState directly.
#pragma once

#include <cstddef>
#include <memory>

#include "kiip/calibration/calibration.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/character_model.hpp"
#include "kiip/retarget/character_pose.hpp"
#include "kiip/retarget/retarget_model.hpp"
#include "kiip/topology/presets.hpp"

namespace kiip::retarget {

/// A RetargetModel and the state of one take, behind the single-actor API. Set-up in the
/// constructor; retarget() is the frame path (noexcept, no allocation).
template <class S, class Topology = FullBody>
class Retargeter {
 public:
  using Model = RetargetModel<S, Topology>;
  using State = RetargetState<S, Topology>;
  using Pose = typename Model::Pose;

  /// Set-up: validates the character (kiip::fail on a broken one) and aligns it.
  template <class CalibrationScalar>
  Retargeter(const Character& character, const Calibration<CalibrationScalar, Topology>& calibration,
             const RetargetOptions& options = {})
      : model_(character, calibration, options), state_(model_.makeState()) {}
  /// Set-up: onto a character model shared with other retargeters.
  template <class CalibrationScalar>
  Retargeter(std::shared_ptr<const CharacterModel> character,
             const Calibration<CalibrationScalar, Topology>& calibration,
             const RetargetOptions& options = {})
      : model_(std::move(character), calibration, options), state_(model_.makeState()) {}

  /// An output pose sized for this character (set-up: allocates).
  [[nodiscard]] CharacterPose<S> makePose() const { return model_.makePose(); }
  [[nodiscard]] const Character& character() const noexcept { return model_.character(); }
  [[nodiscard]] const RetargetOptions& options() const noexcept { return model_.options(); }
  /// Character leg length / actor leg length: the root's scale (character units per metre).
  [[nodiscard]] double scale() const noexcept { return model_.scale(); }
  /// G: the rotation that turned the character's rest pose to face as the actor does.
  [[nodiscard]] const Mat3d& restAlignment() const noexcept { return model_.restAlignment(); }
  /// The character's rest pose after alignment: world rotation and position of joint j.
  [[nodiscard]] const Mat3d& alignedRestRotation(std::size_t j) const {
    return model_.alignedRestRotation(j);
  }
  [[nodiscard]] const Vec3d& alignedRestPosition(std::size_t j) const {
    return model_.alignedRestPosition(j);
  }
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] const State& state() const noexcept { return state_; }

  /// Forgets held orientations and foot contacts (a new take).
  void reset() noexcept { model_.reset(state_); }

  /// The frame path: the character's pose for one solved actor frame. `out` must come from
  /// makePose(). noexcept, no allocation.
  void retarget(const Pose& pose, CharacterPose<S>& out) noexcept {
    model_.retarget(pose, state_, out);
  }

 private:
  Model model_;
  State state_;
};

}  // namespace kiip::retarget
