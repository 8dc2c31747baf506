// SPDX-License-Identifier: MIT
// Kiip<Policies...>: the pipeline a host sees (docs/pipeline.md). Reader → base pose → gym
// capture → calibration → per-frame actor solve, in the original's task states, run either
// by update() on the host's thread or on an owned thread, with non-blocking getters that
// convert everything to the host's convention. This class is the host's interface; its
// parts live in kiip/pipeline/: policy resolution, the task state machine, the host's
// outputs and the character stage. Kiip<>'s default reader, the synthetic actor, comes with
// <kiip/kiip.hpp> or <kiip/synth/synthetic_reader.hpp>.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

#include "kiip/core/status.hpp"
#include "kiip/pipeline/character_stage.hpp"
#include "kiip/pipeline/host_outputs.hpp"
#include "kiip/pipeline/policies.hpp"
#include "kiip/pipeline/resolved_policies.hpp"
#include "kiip/pipeline/task.hpp"
#include "kiip/pipeline/task_machine.hpp"
#include "kiip/pipeline/user_types.hpp"
#include "kiip/runtime/async_runner.hpp"

namespace kiip {

/// The Kiip pipeline, assembled from named policies given in any order:
/// UseReader<>, UseRotation<>, UseScalar<>, UseConvention<>, UseTopology<>, UseLog<>,
/// UseGymCapacity<>, UseSkeletonCapacity<>. `Kiip<>` is the synthetic actor on FullBody in
/// double, SVD fits, a y-up column-vector host, logging to kiip.log; the actor's definition
/// comes with <kiip/kiip.hpp> (or <kiip/synth/synthetic_reader.hpp>), and without it
/// Kiip<> stops with a static_assert saying so.
///
/// Threads: the host calls everything from one thread. In asynchronous mode (start()) the
/// pipeline polls and solves on its own thread; the getters never block and return the
/// latest complete value; task requests are picked up by that thread.
///
/// **Example**
/// \code
///   kiip::Kiip<> kiip;                        // synthetic actor, as fast as polled
///   kiip.findBasePose();
///   while (!kiip.hasBasePose()) kiip.update();
///   kiip.captureGymMotion(10.0, 60.0);
///   while (kiip.getCaptureLength() < 600) kiip.update();
///   kiip.processGymMotion();
///   while (!kiip.isGymMotionProcessed()) kiip.update();
///   std::array<kiip::JointState<double>, 16> joints;
///   for (;;) { kiip.update(); if (kiip.hasNewActorJoints()) kiip.getActorJoints(joints); }
/// \endcode
template <class... Policies>
class Kiip {
  using Types = detail::ResolvedPolicies<Policies...>;

 public:
  using Scalar = typename Types::Scalar;
  using Topology = typename Types::Topology;
  using Rotation = typename Types::Rotation;
  using Convention = typename Types::Convention;
  using Log = typename Types::Log;
  using Reader = typename Types::Reader;
  static constexpr std::size_t gymCapacity = Types::gymCapacity;
  static constexpr std::size_t skeletonCapacity = Types::skeletonCapacity;
  /// Whether this topology can drive a character (it names its parts as FullBody does).
  static constexpr bool canRetarget = Types::canRetarget;

  using Traits = typename Types::Traits;
  /// Whether the skeleton is given at run time (UseTopology<RuntimeTopology<...>>).
  static constexpr bool runtimeTopology = Types::runtimeTopology;
  static constexpr std::size_t limbCount = Types::limbCount;
  static constexpr std::size_t jointCount = Types::jointCount;
  static constexpr std::size_t markerCount = Types::markerCount;
  using Frame = typename Types::Frame;
  using Host = typename Types::Host;
  using Limbs = typename Types::Limbs;
  using Joints = typename Types::Joints;
  using CalibrationType = typename Types::CalibrationType;
  using Report = typename Types::Report;

  /// Set-up: the reader is default-constructed in place. The log is always built in place
  /// (use log() to set a FileLog's path before anything is logged).
  Kiip()
    requires(!runtimeTopology)
      : Kiip(std::in_place) {}
  /// Set-up: takes a reader by value (it must be movable).
  explicit Kiip(Reader reader)
    requires std::move_constructible<Reader> && (!runtimeTopology)
      : reader_(std::move(reader)) {}
  /// Set-up: builds the reader in place from `args`, for readers that cannot move (a vendor
  /// SDK holding a pointer to them).
  template <class... Args>
    requires(!runtimeTopology)
  explicit Kiip(std::in_place_t, Args&&... args) : reader_(std::forward<Args>(args)...) {}
  /// Set-up, with a RuntimeTopology: the skeleton (RuntimeTopology::make or a marker-set
  /// file's) and the reader, by value or built in place from `args`.
  Kiip(const Traits& topology, Reader reader)
    requires std::move_constructible<Reader> && runtimeTopology
      : reader_(std::move(reader)) {
    machine_.setTopology(topology);
  }
  template <class... Args>
    requires runtimeTopology
  explicit Kiip(const Traits& topology, std::in_place_t, Args&&... args)
      : reader_(std::forward<Args>(args)...) {
    machine_.setTopology(topology);
  }
  /// The limbs and joints solved (for a compile-time topology, an empty object whose
  /// members are TopologyTraits' constants).
  [[nodiscard]] const Traits& topology() const noexcept { return machine_.topology(); }
  /// Options for the next calibration and solver (set-up; call before processGymMotion() or
  /// useCalibration()). Returns options.check()'s status (InvalidInput naming the option out
  /// of range), or Busy once calibration has started; refused options change nothing. The
  /// same checks with or without exceptions.
  Status setCalibrationOptions(const CalibrationOptions& options) {
    if (!machine_.acceptsSetUp())
      return {StatusCode::Busy, "setCalibrationOptions: set the options before calibrating"};
    return machine_.setCalibrationOptions(options);
  }
  Status setSolveOptions(const SolveOptions& options) {
    if (!machine_.acceptsSetUp())
      return {StatusCode::Busy, "setSolveOptions: set the options before calibrating"};
    return machine_.setSolveOptions(options);
  }
  /// The causal filter (kiip/filter/causal.hpp) on every solved pose before its limbs and
  /// joints are published and retargeted; off by default (the raw solve). Set-up, like
  /// setSolveOptions: options.check()'s status, or Busy once calibration has started.
  Status setCausalFilter(bool on, const filter::CausalFilterOptions& options = {}) {
    if (!machine_.acceptsSetUp())
      return {StatusCode::Busy, "setCausalFilter: set the filter before calibrating"};
    return machine_.setCausalFilter(on, options);
  }

  Kiip(const Kiip&) = delete;
  Kiip& operator=(const Kiip&) = delete;
  ~Kiip() {
    stop();
    log_.flush();
  }

  // --- tasks -------------------------------------------------------------------------

  /// Starts (search = true) or abandons (false) the search for a base pose: the first frame
  /// in which every marker is visible. hasBasePose() turns true when found.
  void findBasePose(bool search = true) {
    machine_.request(search ? Machine::kFindBasePose : Machine::kStopSearch);
    log_.write(LogLevel::Info, search ? "kiip: searching for a base pose" : "kiip: base-pose search abandoned");
  }
  [[nodiscard]] bool hasBasePose() const noexcept { return machine_.hasBasePose(); }

  /// Stores seconds × fps gym frames, sampled from the stream at `fps` (frame times).
  /// Needs a base pose. With UseGymCapacity<N> the storage is inside the pipeline and
  /// seconds × fps must fit in it; otherwise it is allocated here (set-up).
  Status captureGymMotion(double seconds, double fps) {
    std::size_t frames = 0;
    if (const Status prepared = machine_.prepareCapture(seconds, fps, frames); !prepared)
      return prepared;
    machine_.request(Machine::kCapture);
    log_.write(LogLevel::Info, "kiip: capturing %u gym frames at %.1f fps", frames, fps);
    return Status::ok();
  }
  /// Gym frames captured so far; -1 before captureGymMotion() started.
  [[nodiscard]] int getCaptureLength() const noexcept { return machine_.getCaptureLength(); }

  /// Calibrates from the base pose and the captured gym motion, off the caller's thread:
  /// on the pipeline's thread when running asynchronously, otherwise in the next update().
  /// Meanwhile task() is ProcessGymMotion; then isGymMotionProcessed() turns true and the
  /// task becomes ProcessMotion by itself.
  Status processGymMotion() {
    if (const Status ready = machine_.canProcess(); !ready) return ready;
    if (const Status character = character_.prepare(); !character) return character;
    machine_.request(Machine::kProcess);
    return Status::ok();
  }
  [[nodiscard]] bool isGymMotionProcessed() const noexcept {
    return machine_.isGymMotionProcessed();
  }

  /// Uses a calibration saved earlier instead of a gym motion; processing starts at once.
  Status useCalibration(const CalibrationType& calibration) {
    if (const Status character = character_.prepare(); !character) return character;
    if (const Status used = machine_.useCalibration(calibration); !used) return used;
    log_.write(LogLevel::Info, "kiip: using a saved calibration");
    return Status::ok();
  }

  /// The calibration and its report; meaningful once isGymMotionProcessed().
  [[nodiscard]] const CalibrationType& calibration() const noexcept {
    return machine_.calibration();
  }
  [[nodiscard]] const Report& calibrationReport() const noexcept {
    return machine_.calibrationReport();
  }

  [[nodiscard]] Task task() const noexcept { return machine_.task(); }
  /// Ok, or why the pipeline stopped: the reader ended or failed, or calibration failed.
  [[nodiscard]] Status status() noexcept { return machine_.status(); }

  // --- running ------------------------------------------------------------------------

  /// Synchronous mode: polls the reader once and advances on the caller's thread. Returns
  /// the pipeline's status. noexcept; no allocation, lock or system call after set-up (with
  /// a null log and UseGymCapacity, not even during calibration).
  Status update() noexcept {
    if (runner_.running()) return {StatusCode::Busy, "update: the pipeline runs asynchronously"};
    step();
    return machine_.lastStatus();
  }

  /// Asynchronous mode: runs the loop on an owned thread until stop() or destruction.
  void start() {
    log_.flush();
    runner_.start([this] { return step(); });
  }
  void stop() {
    runner_.stop();
    log_.flush();
  }
  [[nodiscard]] bool running() const noexcept { return runner_.running(); }

  /// Writes queued log lines (the frame path only queues them). Call from a non-real-time
  /// thread now and then; stop() and the destructor do it too.
  void flushLog() { log_.flush(); }
  [[nodiscard]] Log& log() noexcept { return log_; }
  [[nodiscard]] Reader& reader() noexcept { return reader_; }

  // --- data (host thread; non-blocking; reading clears the matching hasNew flag) --------

  [[nodiscard]] bool hasNewMarkers() const noexcept { return outputs_.hasNewMarkers(); }
  /// The latest markers, in host axes and units. Returns whether they were new.
  bool getMarkers(Frame& out) noexcept { return outputs_.getMarkers(out); }
  bool getMarkers(std::array<UserMarker, markerCount>& out) noexcept {
    return outputs_.getMarkers(out);
  }

  [[nodiscard]] bool hasNewLimbs() const noexcept { return outputs_.hasNewLimbs(); }
  bool getLimbs(Limbs& out) noexcept { return outputs_.getLimbs(out); }
  bool getLimbs(std::array<UserLimb, limbCount>& out) noexcept { return outputs_.getLimbs(out); }

  [[nodiscard]] bool hasNewActorJoints() const noexcept { return outputs_.hasNewActorJoints(); }
  bool getActorJoints(Joints& out) noexcept { return outputs_.getActorJoints(out); }
  bool getActorJoints(std::array<UserJoint, jointCount>& out) noexcept {
    return outputs_.getActorJoints(out);
  }

  // --- the character (retargeting, docs/retargeting.md) --------------------------------

  /// Adds a character joint: its role and its rest (bind) transform in the host's world, in
  /// the host's convention. The hierarchy follows from the roles (see
  /// retarget::characterFromRoles); getSkeletonJoints() returns the joints in the order
  /// added. Set-up, before processGymMotion() or useCalibration(). Returns false (and adds
  /// nothing) when the capacity is full, the role is None or already given (only spine and
  /// neck may repeat), the rotation part is not a rotation, calibration has started, or a
  /// whole character was set.
  bool addSkeletonJoint(SkeletonRole role, const Mat4<Scalar>& base_transform_host) {
    return machine_.acceptsSetUp() && character_.add(role, base_transform_host);
  }
  /// A whole character instead (fingers, props, helper joints), e.g. from
  /// retarget::readCharacterBvh: in Kiip's axes (or any, the retargeter aligns them) and
  /// metres. getSkeletonJoints() returns its joints in its order. Set-up, like
  /// addSkeletonJoint().
  Status setCharacter(const retarget::Character& character) {
    if (!machine_.acceptsSetUp())
      return {StatusCode::Busy, "setCharacter: set the character before calibrating, once"};
    return character_.set(character);
  }
  /// Retargeting options (roll shares, floors, foot planting). Set-up, like
  /// addSkeletonJoint(): returns options.check()'s status, or Busy once calibration has
  /// started; refused options change nothing.
  Status setRetargetOptions(const retarget::RetargetOptions& options) {
    if (!machine_.acceptsSetUp())
      return {StatusCode::Busy, "setRetargetOptions: set the options before calibrating"};
    return character_.setOptions(options);
  }

  [[nodiscard]] std::size_t skeletonJointCount() const noexcept { return character_.jointCount(); }
  /// True once a retargeted pose arrived since the last getSkeletonJoints().
  [[nodiscard]] bool hasNewSkeletonJoints() const noexcept { return character_.hasNewJoints(); }
  /// The latest retargeted pose: each joint's world transform (or its local one, relative to
  /// its parent) in the host's convention, in the order the joints were given. Returns the
  /// number of joints (0 before the first retargeted frame); writes at most out.size().
  std::size_t getSkeletonJoints(std::span<Mat4<Scalar>> out,
                                SkeletonSpace space = SkeletonSpace::World) noexcept {
    return character_.getJoints(out, space);
  }
  /// Each joint's quality in the latest retargeted pose (Calculated when every actor limb
  /// that drives it was solved). Does not clear the new flag.
  std::size_t getSkeletonQuality(std::span<Quality> out) const noexcept {
    return character_.getQuality(out);
  }

  /// Frames read and frames rejected (wrong marker count, unusable) since construction.
  [[nodiscard]] std::uint64_t framesRead() const noexcept { return machine_.framesRead(); }
  [[nodiscard]] std::uint64_t framesRejected() const noexcept {
    return machine_.framesRejected();
  }

 private:
  using Machine = detail::TaskMachine<Types>;

  /// One step of the loop; true when it did work (a frame or a calibration).
  bool step() noexcept { return machine_.step(reader_, log_, outputs_, character_); }

  Reader reader_;
  Log log_;
  AsyncRunner runner_;
  Machine machine_;
  detail::CharacterStage<Scalar, Topology, Convention, skeletonCapacity> character_;
  detail::HostOutputs<Scalar, Topology, Convention> outputs_;
};

}  // namespace kiip
