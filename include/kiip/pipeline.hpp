// SPDX-License-Identifier: MIT
// Kiip<Policies...>: the pipeline a host sees (DESIGN.md §1, §5). Reader → base pose → gym
// capture → calibration → per-frame actor solve, in the original's task states, run either
// by update() on the host's thread or on an owned thread, with non-blocking getters that
// convert everything to the host's convention.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "kiip/calibration/calibrate.hpp"
#include "kiip/convention/convert.hpp"
#include "kiip/convention/y_up_column.hpp"
#include "kiip/core/scalar_traits.hpp"
#include "kiip/io/reader_concept.hpp"
#include "kiip/log/log.hpp"
#include "kiip/pipeline/policies.hpp"
#include "kiip/pipeline/task.hpp"
#include "kiip/pipeline/user_types.hpp"
#include "kiip/retarget/character_from_roles.hpp"
#include "kiip/retarget/retargeter.hpp"
#include "kiip/rotation/rotation.hpp"
#include "kiip/runtime/async_runner.hpp"
#include "kiip/runtime/triple_buffer.hpp"
#include "kiip/solve/solver.hpp"
#include "kiip/synth/synthetic_reader.hpp"
#include "kiip/topology/presets.hpp"
#include "kiip/topology/runtime.hpp"

namespace kiip {

namespace detail {
template <class Topology, class S>
struct DefaultReaderFor {
  using type = NullReader<MarkerFrame<S, TopologyTraitsOf<Topology>::markerCapacity>>;
};
template <class S>
struct DefaultReaderFor<FullBody, S> {
  using type = synth::ActorReader<S>;
};
template <class S>
struct DefaultReaderFor<ArmJig, S> {
  using type = synth::ArmJigReader<S>;
};
}  // namespace detail

/// The Kiip pipeline, assembled from named policies given in any order:
/// UseReader<>, UseRotation<>, UseScalar<>, UseConvention<>, UseTopology<>, UseLog<>,
/// UseGymCapacity<>, UseSkeletonCapacity<>. `Kiip<>` is the synthetic actor on FullBody in double, SVD fits, a y-up
/// column-vector host, logging to kiip.log.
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
  static_assert(detail::checkPolicies<Policies...>());

 public:
  using Scalar = detail::policy_t<policy_kind::Scalar, double, Policies...>;
  using Topology = detail::policy_t<policy_kind::Topology, FullBody, Policies...>;
  using Rotation = detail::policy_t<policy_kind::Rotation, SvdRotation, Policies...>;
  using Convention = detail::policy_t<policy_kind::Convention, YUpColumn, Policies...>;
  using Log = detail::policy_t<policy_kind::Log, FileLog, Policies...>;
  using Reader = detail::policy_t<policy_kind::Reader,
                                  typename detail::DefaultReaderFor<Topology, Scalar>::type,
                                  Policies...>;
  static constexpr std::size_t gymCapacity =
      detail::capacity<policy_kind::GymCapacity, UseGymCapacity<0>, Policies...>();
  static constexpr std::size_t skeletonCapacity =
      detail::capacity<policy_kind::SkeletonCapacity, UseSkeletonCapacity<128>, Policies...>();
  /// Whether this topology can drive a character (it names its parts as FullBody does).
  static constexpr bool canRetarget = retarget::isRetargetable<Topology>();

  static_assert(kiip::Scalar<Scalar>, "kiip: UseScalar<> takes float or double");
  static_assert(KiipTopology<Topology>,
                "kiip: UseTopology<> needs a RuntimeTopology<> or a type with `static constexpr std::array limbs` of "
                "kiip::LimbSpec and `joints` of kiip::JointSpec");
  using Traits = TopologyTraitsOf<Topology>;
  /// Whether the skeleton is given at run time (UseTopology<RuntimeTopology<...>>).
  static constexpr bool runtimeTopology = Traits::isRuntime;
  /// The sizes of the getters' arrays: the topology's counts, or a RuntimeTopology's
  /// capacities (then topology().limbCount, jointCount and markerCount say how many of
  /// their entries are in use; the rest stay NotCalculated).
  static constexpr std::size_t limbCount = Traits::limbCapacity;
  static constexpr std::size_t jointCount = Traits::jointCapacity;
  static constexpr std::size_t markerCount = Traits::markerCapacity;
  using Frame = MarkerFrame<Scalar, markerCount>;
  using Host = Convert<Convention>;
  using Limbs = std::array<LimbState<Scalar>, limbCount>;
  using Joints = std::array<JointState<Scalar>, jointCount>;
  using CalibrationType = Calibration<Scalar, Topology>;
  using Report = CalibrationReport<Topology>;

  static_assert(detail::checkRotationMethod<Rotation, double, limbPointCapacity<Topology>>());
  static_assert(detail::checkConvention<Convention>());
  static_assert(detail::checkReader<Reader, Frame>());
  static_assert(detail::checkLogPolicy<Log>());

  /// Set-up: the reader is default-constructed in place. The log is always built in place
  /// (use log() to set a FileLog's path before anything is logged).
  Kiip()
    requires(!runtimeTopology)
      : Kiip(std::in_place) {}
  /// Set-up: takes a reader by value (it must be movable).
  explicit Kiip(Reader reader)
    requires std::move_constructible<Reader> && (!runtimeTopology)
      : reader_(std::move(reader)) {
    status_.write(Status::ok());
  }
  /// Set-up: builds the reader in place from `args`, for readers that cannot move (a vendor
  /// SDK holding a pointer to them).
  template <class... Args>
    requires(!runtimeTopology)
  explicit Kiip(std::in_place_t, Args&&... args) : reader_(std::forward<Args>(args)...) {
    status_.write(Status::ok());
  }
  /// Set-up, with a RuntimeTopology: the skeleton (RuntimeTopology::make or a marker-set
  /// file's) and the reader, by value or built in place from `args`.
  Kiip(const Traits& topology, Reader reader)
    requires std::move_constructible<Reader> && runtimeTopology
      : reader_(std::move(reader)), topology_(topology) {
    setTopology();
  }
  template <class... Args>
    requires runtimeTopology
  explicit Kiip(const Traits& topology, std::in_place_t, Args&&... args)
      : reader_(std::forward<Args>(args)...), topology_(topology) {
    setTopology();
  }
  /// The limbs and joints solved (for a compile-time topology, an empty object whose
  /// members are TopologyTraits' constants).
  [[nodiscard]] const Traits& topology() const noexcept { return topology_; }
  /// Options for the next calibration and solver (set-up; call before processGymMotion()).
  void setCalibrationOptions(const CalibrationOptions& options) { calibration_options_ = options; }
  void setSolveOptions(const SolveOptions& options) { solve_options_ = options; }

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
    request(search ? kFindBasePose : kStopSearch);
    log_.write(LogLevel::Info, search ? "kiip: searching for a base pose" : "kiip: base-pose search abandoned");
  }
  [[nodiscard]] bool hasBasePose() const noexcept {
    return has_base_pose_.load(std::memory_order_acquire);
  }

  /// Stores seconds × fps gym frames, sampled from the stream at `fps` (frame times).
  /// Needs a base pose. With UseGymCapacity<N> the storage is inside the pipeline and
  /// seconds × fps must fit in it; otherwise it is allocated here (set-up).
  Status captureGymMotion(double seconds, double fps) {
    if (!(seconds > 0.0) || !(fps > 0.0))
      return {StatusCode::InvalidInput, "captureGymMotion: seconds and fps must be positive"};
    if (!hasBasePose())
      return {StatusCode::NotCalibrated, "captureGymMotion: find a base pose first"};
    const Task now = task();
    if (now == Task::CaptureGymMotion || now == Task::ProcessGymMotion)
      return {StatusCode::Busy, "captureGymMotion: a capture or calibration is running"};
    const auto frames = static_cast<std::size_t>(std::llround(seconds * fps));
    if (frames == 0) return {StatusCode::InvalidInput, "captureGymMotion: no frames to capture"};
    if constexpr (gymCapacity > 0) {
      if (frames > gymCapacity)
        return {StatusCode::InvalidInput,
                "captureGymMotion: more frames than UseGymCapacity<> holds"};
    } else {
      gym_.resize(frames);
    }
    gym_target_ = frames;
    sample_period_ = 1.0 / fps;
    request(kCapture);
    log_.write(LogLevel::Info, "kiip: capturing %u gym frames at %.1f fps", frames, fps);
    return Status::ok();
  }
  /// Gym frames captured so far; -1 before captureGymMotion() started.
  [[nodiscard]] int getCaptureLength() const noexcept {
    return capture_length_.load(std::memory_order_acquire);
  }

  /// Calibrates from the base pose and the captured gym motion, off the caller's thread:
  /// on the pipeline's thread when running asynchronously, otherwise in the next update().
  /// Meanwhile task() is ProcessGymMotion; then isGymMotionProcessed() turns true and the
  /// task becomes ProcessMotion by itself.
  Status processGymMotion() {
    if (!hasBasePose()) return {StatusCode::NotCalibrated, "processGymMotion: no base pose"};
    if (task() == Task::CaptureGymMotion || getCaptureLength() <= 0)
      return {StatusCode::Busy, "processGymMotion: the gym capture is not complete"};
    if (const Status character = prepareCharacter(); !character) return character;
    request(kProcess);
    return Status::ok();
  }
  [[nodiscard]] bool isGymMotionProcessed() const noexcept {
    return gym_processed_.load(std::memory_order_acquire);
  }

  /// Uses a calibration saved earlier instead of a gym motion; processing starts at once.
  Status useCalibration(const CalibrationType& calibration) {
    if (!(calibration.topology == topology_))
      return {StatusCode::InvalidInput,
              "useCalibration: the calibration is for another topology than the pipeline's"};
    if (const Status character = prepareCharacter(); !character) return character;
    pending_calibration_ = calibration;
    request(kUseCalibration);
    log_.write(LogLevel::Info, "kiip: using a saved calibration");
    return Status::ok();
  }

  /// The calibration and its report; meaningful once isGymMotionProcessed().
  [[nodiscard]] const CalibrationType& calibration() const noexcept { return calibration_; }
  [[nodiscard]] const Report& calibrationReport() const noexcept { return report_; }

  [[nodiscard]] Task task() const noexcept { return task_.load(std::memory_order_acquire); }
  /// Ok, or why the pipeline stopped: the reader ended or failed, or calibration failed.
  [[nodiscard]] Status status() noexcept { return status_.read(); }

  // --- running ------------------------------------------------------------------------

  /// Synchronous mode: polls the reader once and advances on the caller's thread. Returns
  /// the pipeline's status. noexcept; no allocation, lock or system call after set-up (with
  /// a null log and UseGymCapacity, not even during calibration).
  Status update() noexcept {
    if (runner_.running()) return {StatusCode::Busy, "update: the pipeline runs asynchronously"};
    step();
    return last_status_;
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

  [[nodiscard]] bool hasNewMarkers() const noexcept { return markers_.hasNew(); }
  /// The latest markers, in host axes and units. Returns whether they were new.
  bool getMarkers(Frame& out) noexcept {
    const bool fresh = markers_.hasNew();
    out = markers_.read();
    for (std::size_t m = 0; m < markerCount; ++m)
      out.markers[m].position = Host::pointToHost(out.markers[m].position);
    return fresh;
  }
  bool getMarkers(std::array<UserMarker, markerCount>& out) noexcept {
    const bool fresh = markers_.hasNew();
    const Frame& frame = markers_.read();
    for (std::size_t m = 0; m < markerCount; ++m) {
      putVector(Host::pointToHost(frame.markers[m].position), out[m].position);
      out[m].quality = static_cast<std::int32_t>(frame.markers[m].quality);
    }
    return fresh;
  }

  [[nodiscard]] bool hasNewLimbs() const noexcept { return limbs_.hasNew(); }
  bool getLimbs(Limbs& out) noexcept {
    const bool fresh = limbs_.hasNew();
    out = limbs_.read();
    for (auto& limb : out) {
      limb.deltaRotation = Host::rotationToHost(limb.deltaRotation);
      limb.worldOrientation = Host::rotationToHost(limb.worldOrientation);
      limb.translation = Host::pointToHost(limb.translation);
      limb.length = Host::lengthToHost(limb.length);
      limb.residual = Host::lengthToHost(limb.residual);
    }
    return fresh;
  }
  bool getLimbs(std::array<UserLimb, limbCount>& out) noexcept {
    Limbs limbs;
    const bool fresh = getLimbs(limbs);
    for (std::size_t l = 0; l < limbCount; ++l) {
      putMatrix(limbs[l].deltaRotation, out[l].deltaRotation);
      putMatrix(limbs[l].worldOrientation, out[l].worldOrientation);
      putVector(limbs[l].translation, out[l].translation);
      out[l].length = static_cast<float>(limbs[l].length);
      out[l].quality = static_cast<std::int32_t>(limbs[l].quality);
      out[l].visibleMarkers = limbs[l].visibleMarkers;
    }
    return fresh;
  }

  [[nodiscard]] bool hasNewActorJoints() const noexcept { return joints_.hasNew(); }
  bool getActorJoints(Joints& out) noexcept {
    const bool fresh = joints_.hasNew();
    out = joints_.read();
    for (auto& joint : out) joint.position = Host::pointToHost(joint.position);
    return fresh;
  }
  bool getActorJoints(std::array<UserJoint, jointCount>& out) noexcept {
    Joints joints;
    const bool fresh = getActorJoints(joints);
    for (std::size_t j = 0; j < jointCount; ++j) {
      putVector(joints[j].position, out[j].position);
      out[j].quality = static_cast<std::int32_t>(joints[j].quality);
    }
    return fresh;
  }

  // --- the character (retargeting, DESIGN.md §3.5) ------------------------------------

  /// Adds a character joint: its role and its rest (bind) transform in the host's world, in
  /// the host's convention. The hierarchy follows from the roles (see
  /// retarget::characterFromRoles); getSkeletonJoints() returns the joints in the order
  /// added. Set-up, before processGymMotion() or useCalibration(). Returns false (and adds
  /// nothing) when the capacity is full, the role is None or already given (only spine and
  /// neck may repeat), the rotation part is not a rotation, calibration has started, or a
  /// whole character was set.
  bool addSkeletonJoint(SkeletonRole role, const Mat4<Scalar>& base_transform_host) {
    if (!acceptsCharacter() || role_joint_count_ >= skeletonCapacity || character_set_)
      return false;
    if (role == SkeletonRole::None) return false;
    for (std::size_t i = 0; i < role_joint_count_; ++i)
      if (role_joints_[i].role == role && !isChainRole(role)) return false;
    const Mat4d m = Host::transformFromHost(base_transform_host).template cast<double>();
    const Mat3d r = m.topLeftCorner<3, 3>();
    if (!m.allFinite() || !(r.transpose() * r).isIdentity(1e-4) || r.determinant() < 0.0)
      return false;
    role_joints_[role_joint_count_++] = {role, r, m.topRightCorner<3, 1>()};
    return true;
  }
  /// A whole character instead (fingers, props, helper joints), e.g. from
  /// retarget::readCharacterBvh: in Kiip's axes (or any, the retargeter aligns them) and
  /// metres. getSkeletonJoints() returns its joints in its order. Set-up, like
  /// addSkeletonJoint().
  Status setCharacter(const retarget::Character& character) {
    if (!acceptsCharacter() || role_joint_count_ > 0)
      return {StatusCode::Busy, "setCharacter: set the character before calibrating, once"};
    if (character.size() > skeletonCapacity)
      return {StatusCode::InvalidInput, "setCharacter: more joints than UseSkeletonCapacity<> holds"};
#if KIIP_USE_EXCEPTIONS
    try {
      character.validate();
    } catch (const Error& e) {
      return {StatusCode::InvalidInput, e.what()};
    }
#endif
    character_ = character;
    output_index_.resize(character.size());
    for (std::size_t j = 0; j < character.size(); ++j) output_index_[j] = j;
    character_set_ = true;
    return Status::ok();
  }
  /// Retargeting options (roll shares, floors, foot planting). Set-up.
  void setRetargetOptions(const retarget::RetargetOptions& options) { retarget_options_ = options; }

  [[nodiscard]] std::size_t skeletonJointCount() const noexcept {
    return character_set_ ? character_->size() : role_joint_count_;
  }
  /// True once a retargeted pose arrived since the last getSkeletonJoints().
  [[nodiscard]] bool hasNewSkeletonJoints() const noexcept { return skeleton_out_.hasNew(); }
  /// The latest retargeted pose: each joint's world transform (or its local one, relative to
  /// its parent) in the host's convention, in the order the joints were given. Returns the
  /// number of joints (0 before the first retargeted frame); writes at most out.size().
  std::size_t getSkeletonJoints(std::span<Mat4<Scalar>> out,
                                SkeletonSpace space = SkeletonSpace::World) noexcept {
    const SkeletonOutput& s = skeleton_out_.read();
    const auto& source = space == SkeletonSpace::World ? s.world : s.local;
    for (std::size_t i = 0; i < std::min(out.size(), s.count); ++i) out[i] = source[i];
    return s.count;
  }
  /// Each joint's quality in the latest retargeted pose (Calculated when every actor limb
  /// that drives it was solved). Does not clear the new flag.
  std::size_t getSkeletonQuality(std::span<Quality> out) const noexcept {
    const SkeletonOutput& s = skeleton_out_.current();
    for (std::size_t i = 0; i < std::min(out.size(), s.count); ++i) out[i] = s.quality[i];
    return s.count;
  }

  /// Frames read and frames rejected (wrong marker count, unusable) since construction.
  [[nodiscard]] std::uint64_t framesRead() const noexcept { return frames_read_.load(); }
  [[nodiscard]] std::uint64_t framesRejected() const noexcept { return frames_rejected_.load(); }

 private:
  enum Request : unsigned {
    kFindBasePose = 1U,
    kStopSearch = 2U,
    kCapture = 4U,
    kProcess = 8U,
    kUseCalibration = 16U,
  };
  struct SkeletonOutput {
    std::array<Mat4<Scalar>, skeletonCapacity> world{};
    std::array<Mat4<Scalar>, skeletonCapacity> local{};
    std::array<Quality, skeletonCapacity> quality{};
    std::size_t count = 0;
  };
  using Mat4d = Mat4<double>;
  using RetargeterType =
      std::conditional_t<canRetarget, retarget::Retargeter<Scalar, Topology>, std::monostate>;

  [[nodiscard]] bool acceptsCharacter() const noexcept {
    const Task now = task();
    return !isGymMotionProcessed() && now != Task::ProcessGymMotion &&
           (requests_.load(std::memory_order_acquire) & (kProcess | kUseCalibration)) == 0U;
  }

  /// Host thread, before handing calibration to the stepping thread: the character from the
  /// joints added one by one (a whole character was already checked by setCharacter()).
  Status prepareCharacter() {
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

  /// Stepping thread, once calibrated: the retargeter for the character (set-up: allocates).
  void buildRetargeter() noexcept {
    if constexpr (canRetarget) {
      if (!character_) return;
#if KIIP_USE_EXCEPTIONS
      try {
#endif
        retargeter_.emplace(*character_, calibration_, retarget_options_);
        character_pose_ = retargeter_->makePose();
#if KIIP_USE_EXCEPTIONS
      } catch (const std::exception& e) {
        retargeter_.reset();
        log_.postText(LogLevel::Error, e.what());
      }
#endif
    }
  }

  void retargetFrame() noexcept {
    if constexpr (canRetarget) {
      if (!retargeter_) return;
      retargeter_->retarget(pose_, character_pose_);
      SkeletonOutput& out = skeleton_out_.writeBuffer();
      const std::size_t n = character_pose_.size();
      for (std::size_t j = 0; j < n; ++j) {
        Mat4<Scalar> world = Mat4<Scalar>::Identity(), local = Mat4<Scalar>::Identity();
        world.template topLeftCorner<3, 3>() = character_pose_.worldRotation[j];
        world.template topRightCorner<3, 1>() = character_pose_.worldPosition[j];
        local.template topLeftCorner<3, 3>() = character_pose_.localRotation[j];
        local.template topRightCorner<3, 1>() = character_pose_.localTranslation[j];
        const std::size_t i = output_index_[j];
        out.world[i] = Host::transformToHost(world);
        out.local[i] = Host::transformToHost(local);
        out.quality[i] = character_pose_.quality[j];
      }
      out.count = n;
      skeleton_out_.publish();
    }
  }
  using GymStorage = std::conditional_t<(gymCapacity > 0), std::array<Frame, gymCapacity>,
                                        std::vector<Frame>>;

  void request(Request r) noexcept { requests_.fetch_or(r, std::memory_order_release); }
  void setTask(Task task) noexcept { task_.store(task, std::memory_order_release); }
  void setStatus(const Status& status) noexcept {
    last_status_ = status;
    status_.write(status);
  }

  template <class V>
  static void putVector(const V& v, float (&out)[3]) noexcept {
    for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(v[i]);
  }
  static void putMatrix(const Mat3<Scalar>& m, float (&out)[9]) noexcept {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out[3 * r + c] = static_cast<float>(m(r, c));
  }

  void applyRequests() noexcept {
    const unsigned requests = requests_.exchange(0U, std::memory_order_acquire);
    if (requests & kStopSearch) setTask(Task::None);
    if (requests & kFindBasePose) setTask(Task::FindBasePose);
    if (requests & kCapture) {
      captured_ = 0;
      next_sample_time_ = -std::numeric_limits<double>::infinity();
      capture_length_.store(0, std::memory_order_release);
      setTask(Task::CaptureGymMotion);
    }
    if (requests & kProcess) setTask(Task::ProcessGymMotion);
    if (requests & kUseCalibration) {
      calibration_ = pending_calibration_;
      solver_.emplace(calibration_, solve_options_);
      buildRetargeter();
      gym_processed_.store(true, std::memory_order_release);
      setTask(Task::ProcessMotion);
    }
  }

  /// One step of the loop; true when it did work (a frame or a calibration).
  bool step() noexcept {
    applyRequests();
    if (task() == Task::ProcessGymMotion) {
      runCalibration();
      return true;
    }
    if (!last_status_.isOk()) return false;  // the reader ended or failed: stay put
    switch (reader_.poll(frame_)) {
      case ReadResult::NoData: return false;
      case ReadResult::End:
        setStatus({StatusCode::EndOfStream, "reader: end of stream"});
        log_.postText(LogLevel::Info, "kiip: the reader reached the end of its stream");
        return false;
      case ReadResult::Error: {
        setStatus({StatusCode::ReaderFailed, reader_.error()});
        log_.postText(LogLevel::Error, reader_.error());
        return false;
      }
      case ReadResult::Frame: break;
    }
    frames_read_.fetch_add(1, std::memory_order_relaxed);
    if (frame_.count != topology_.markerCount) {
      frames_rejected_.fetch_add(1, std::memory_order_relaxed);
      log_.post(LogLevel::Warning, "kiip: frame at %.3f s rejected: %u markers, expected %u",
                frame_.time, frame_.count, topology_.markerCount);
      return true;
    }
    markers_.write(frame_);
    switch (task()) {
      case Task::FindBasePose:
        if (isBasePose(frame_, topology_.markerCount)) {
          base_pose_ = frame_;
          has_base_pose_.store(true, std::memory_order_release);
          setTask(Task::None);
          log_.post(LogLevel::Info, "kiip: base pose found at %.3f s", frame_.time);
        }
        break;
      case Task::CaptureGymMotion: captureFrame(); break;
      case Task::ProcessMotion: solveFrame(); break;
      default: break;
    }
    return true;
  }

  void captureFrame() noexcept {
    if (frame_.time + 1e-9 < next_sample_time_) return;
    gym_[captured_++] = frame_;
    next_sample_time_ =
        (std::isfinite(next_sample_time_) ? next_sample_time_ : frame_.time) + sample_period_;
    capture_length_.store(static_cast<int>(captured_), std::memory_order_release);
    if (captured_ == gym_target_) {
      setTask(Task::None);
      log_.post(LogLevel::Info, "kiip: gym capture complete: %u frames", captured_);
    }
  }

  void runCalibration() noexcept {
    const std::span<const Frame> gym(gym_.data(), captured_);
    const Status result =
        calibrate<Rotation>(base_pose_, gym, calibration_, report_, calibration_options_);
    if (!result) {
      setStatus(result);
      log_.postText(LogLevel::Error, result.reason());
      setTask(Task::None);
      return;
    }
    if (log_.enabled(LogLevel::Info)) {
#if KIIP_USE_EXCEPTIONS
      try {
        log_.write(LogLevel::Info, formatReport(report_));
      } catch (...) {  // the report is a courtesy; never let it stop the pipeline
      }
#endif
    }
    for (std::size_t j = 0; j < topology_.jointCount; ++j) {
      char warning[192];
      if (describeWarning(report_, j, warning, sizeof warning) > 0)
        log_.postText(LogLevel::Warning, warning);
    }
    solver_.emplace(calibration_, solve_options_);
    buildRetargeter();
    gym_processed_.store(true, std::memory_order_release);
    setTask(Task::ProcessMotion);
  }

  void solveFrame() noexcept {
    const Status result = solver_->solve(frame_, pose_);
    if (!result) {
      frames_rejected_.fetch_add(1, std::memory_order_relaxed);
      log_.postText(LogLevel::Warning, result.reason());
    }
    limbs_.write(pose_.limbs);
    joints_.write(pose_.joints);
    retargetFrame();
  }

  void setTopology() noexcept {
    calibration_ = CalibrationType(topology_);
    pending_calibration_ = calibration_;
    setStatus(topology_.limbCount == 0
                  ? Status(StatusCode::InvalidInput, "kiip: the run-time topology has no limbs")
                  : Status::ok());
  }

  Reader reader_;
  [[no_unique_address]] Traits topology_{};
  Log log_;
  CalibrationOptions calibration_options_;
  SolveOptions solve_options_;
  AsyncRunner runner_;

  std::atomic<unsigned> requests_{0U};
  std::atomic<Task> task_{Task::None};
  std::atomic<bool> has_base_pose_{false};
  std::atomic<bool> gym_processed_{false};
  std::atomic<int> capture_length_{-1};
  std::atomic<std::uint64_t> frames_read_{0};
  std::atomic<std::uint64_t> frames_rejected_{0};
  TripleBuffer<Status> status_;
  Status last_status_;  ///< the stepping thread's copy of what status_ last published

  // Owned by the thread that runs step(); the host touches them only before posting the
  // request that hands them over (capture set-up, a saved calibration).
  Frame frame_{};
  Frame base_pose_{};
  GymStorage gym_{};
  std::size_t gym_target_ = 0;
  std::size_t captured_ = 0;
  double sample_period_ = 0.0;
  double next_sample_time_ = 0.0;
  CalibrationType calibration_{};
  CalibrationType pending_calibration_{};
  Report report_{};
  std::optional<ActorSolver<Scalar, Topology, Rotation>> solver_;
  ActorPose<Scalar, Topology> pose_{};
  // The character: set up by the host before calibration, then owned by the stepping thread.
  std::array<retarget::RoleTransform, skeletonCapacity> role_joints_{};
  std::size_t role_joint_count_ = 0;
  bool character_set_ = false;
  std::optional<retarget::Character> character_;
  std::vector<std::size_t> output_index_;  ///< character joint -> the host's index
  retarget::RetargetOptions retarget_options_;
  std::optional<RetargeterType> retargeter_;
  retarget::CharacterPose<Scalar> character_pose_;
  TripleBuffer<SkeletonOutput> skeleton_out_;

  TripleBuffer<Frame> markers_;
  TripleBuffer<Limbs> limbs_;
  TripleBuffer<Joints> joints_;
};

}  // namespace kiip
