// SPDX-License-Identifier: MIT
// The pipeline's character stage: the character the host sets up (joint by joint from
// roles, or whole), the retargeter built for it once calibrated, and the retargeted pose of
// every solved frame, published in the host's convention for getSkeletonJoints().
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <exception>
#include <optional>
#include <span>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "kiip/calibration/calibration.hpp"
#include "kiip/config.hpp"
#include "kiip/convention/convert.hpp"
#include "kiip/core/quality.hpp"
#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"
#include "kiip/log/level.hpp"
#include "kiip/pipeline/user_types.hpp"
#include "kiip/retarget/actor_rig.hpp"
#include "kiip/retarget/character.hpp"
#include "kiip/retarget/character_from_roles.hpp"
#include "kiip/retarget/retargeter.hpp"
#include "kiip/retarget/role.hpp"
#include "kiip/runtime/triple_buffer.hpp"
#include "kiip/solve/pose.hpp"

namespace kiip::detail {

/// Threads: set-up (add, set, prepare) on the host's thread before calibration; build() and
/// retarget() on the stepping thread after it; the getters on the host's thread.
template <class S, class Topology, class Convention, std::size_t Capacity>
class CharacterStage {
 public:
  static constexpr bool canRetarget = retarget::isRetargetable<Topology>();
  using Host = Convert<Convention>;

  // --- set-up (host thread; the pipeline checks that calibration has not started) -----

  /// See Kiip::addSkeletonJoint.
  bool add(SkeletonRole role, const Mat4<S>& base_transform_host) {
    if (role_joint_count_ >= Capacity || character_set_) return false;
    if (role == SkeletonRole::None) return false;
    for (std::size_t i = 0; i < role_joint_count_; ++i)
      if (role_joints_[i].role == role && !isChainRole(role)) return false;
    const Mat4<double> m = Host::transformFromHost(base_transform_host).template cast<double>();
    const Mat3d r = m.topLeftCorner<3, 3>();
    if (!m.allFinite() || !(r.transpose() * r).isIdentity(1e-4) || r.determinant() < 0.0)
      return false;
    // Stored as an exact rotation (within the tolerance of r): characterFromRoles composes
    // these into parent-relative rotations that Character::check() tests to 1e-6, so a
    // rotation accepted here at 1e-4 must not fail there (an abort in prepare() without
    // exceptions).
    const Mat3d exact = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    role_joints_[role_joint_count_++] = {role, exact, m.topRightCorner<3, 1>()};
    return true;
  }

  /// See Kiip::setCharacter.
  Status set(const retarget::Character& character) {
    if (role_joint_count_ > 0)
      return {StatusCode::Busy, "setCharacter: set the character before calibrating, once"};
    if (character.size() > Capacity)
      return {StatusCode::InvalidInput, "setCharacter: more joints than UseSkeletonCapacity<> holds"};
    // check(), not validate(): the same test and message with or without exceptions, so a
    // build without them refuses here instead of aborting in the retargeter later.
    if (const Status checked = character.check(); !checked) return checked;
    character_ = character;
    output_index_.resize(character.size());
    for (std::size_t j = 0; j < character.size(); ++j) output_index_[j] = j;
    character_set_ = true;
    return Status::ok();
  }

  /// See Kiip::setRetargetOptions: options.check()'s status; refused options change nothing.
  Status setOptions(const retarget::RetargetOptions& options) {
    if (const Status checked = options.check(); !checked) return checked;
    options_ = options;
    return Status::ok();
  }

  /// Host thread, before handing calibration to the stepping thread: the character from the
  /// joints added one by one (a whole character was already checked by set()).
  Status prepare() {
    if (character_set_ || role_joint_count_ == 0) return Status::ok();
    if constexpr (!canRetarget) {
      return {StatusCode::InvalidInput,
              "addSkeletonJoint: this topology cannot drive a character (it does not name its "
              "parts as FullBody does)"};
    } else {
      bool hips = false;
      for (std::size_t i = 0; i < role_joint_count_; ++i)
        hips = hips || role_joints_[i].role == SkeletonRole::Hips;
      if (!hips) return {StatusCode::InvalidInput, "addSkeletonJoint: the character has no hips"};
      auto made = retarget::characterFromRoles(
          std::span<const retarget::RoleTransform>(role_joints_.data(), role_joint_count_));
      character_ = std::move(made.character);
      output_index_ = std::move(made.source);
      return Status::ok();
    }
  }

  // --- stepping thread ----------------------------------------------------------------

  /// Once calibrated: the retargeter for the character (set-up: allocates). A character the
  /// retargeter refuses is logged and left out; the actor solve goes on. The character and
  /// the options were checked on the host's thread (set(), setOptions(), add()), so without
  /// exceptions the only failure left here is the retargeter's own (a character whose legs
  /// have no length cannot scale the root), which goes to the fail handler.
  template <class Log>
  void build(const Calibration<S, Topology>& calibration, Log& log) noexcept {
    if constexpr (canRetarget) {
      if (!character_) return;
#if KIIP_USE_EXCEPTIONS
      try {
#endif
        retargeter_.emplace(*character_, calibration, options_);
        pose_ = retargeter_->makePose();
#if KIIP_USE_EXCEPTIONS
      } catch (const std::exception& e) {
        retargeter_.reset();
        log.postText(LogLevel::Error, e.what());
      }
#endif
    } else {
      (void)calibration;
      (void)log;
    }
  }

  /// Retargets one solved actor pose and publishes it. noexcept, no allocation.
  void retarget(const ActorPose<S, Topology>& actor) noexcept {
    if constexpr (canRetarget) {
      if (!retargeter_) return;
      retargeter_->retarget(actor, pose_);
      SkeletonOutput& out = output_.writeBuffer();
      const std::size_t n = pose_.size();
      for (std::size_t j = 0; j < n; ++j) {
        Mat4<S> world = Mat4<S>::Identity(), local = Mat4<S>::Identity();
        world.template topLeftCorner<3, 3>() = pose_.worldRotation[j];
        world.template topRightCorner<3, 1>() = pose_.worldPosition[j];
        local.template topLeftCorner<3, 3>() = pose_.localRotation[j];
        local.template topRightCorner<3, 1>() = pose_.localTranslation[j];
        const std::size_t i = output_index_[j];
        out.world[i] = Host::transformToHost(world);
        out.local[i] = Host::transformToHost(local);
        out.quality[i] = pose_.quality[j];
      }
      out.count = n;
      output_.publish();
    } else {
      (void)actor;
    }
  }

  // --- host thread ---------------------------------------------------------------------

  [[nodiscard]] bool hasRoleJoints() const noexcept { return role_joint_count_ > 0; }
  [[nodiscard]] std::size_t jointCount() const noexcept {
    return character_set_ ? character_->size() : role_joint_count_;
  }
  [[nodiscard]] bool hasNewJoints() const noexcept { return output_.hasNew(); }
  std::size_t getJoints(std::span<Mat4<S>> out, SkeletonSpace space) noexcept {
    const SkeletonOutput& s = output_.read();
    const auto& source = space == SkeletonSpace::World ? s.world : s.local;
    for (std::size_t i = 0; i < std::min(out.size(), s.count); ++i) out[i] = source[i];
    return s.count;
  }
  std::size_t getQuality(std::span<Quality> out) const noexcept {
    const SkeletonOutput& s = output_.current();
    for (std::size_t i = 0; i < std::min(out.size(), s.count); ++i) out[i] = s.quality[i];
    return s.count;
  }

 private:
  struct SkeletonOutput {
    std::array<Mat4<S>, Capacity> world{};
    std::array<Mat4<S>, Capacity> local{};
    std::array<Quality, Capacity> quality{};
    std::size_t count = 0;
  };
  using RetargeterType =
      std::conditional_t<canRetarget, retarget::Retargeter<S, Topology>, std::monostate>;

  // Set up by the host before calibration, then owned by the stepping thread.
  std::array<retarget::RoleTransform, Capacity> role_joints_{};
  std::size_t role_joint_count_ = 0;
  bool character_set_ = false;
  std::optional<retarget::Character> character_;
  std::vector<std::size_t> output_index_;  ///< character joint -> the host's index
  retarget::RetargetOptions options_;
  std::optional<RetargeterType> retargeter_;
  retarget::CharacterPose<S> pose_;
  TripleBuffer<SkeletonOutput> output_;
};

}  // namespace kiip::detail
