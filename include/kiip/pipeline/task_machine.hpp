// SPDX-License-Identifier: MIT
// The pipeline's task state machine (the original design's Table 2): the host posts task
// requests; the stepping thread picks them up, polls the reader, and with each frame looks
// for the base pose, stores gym frames, calibrates, or solves the actor. The host's
// outputs and the character stage are handed each result.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <type_traits>
#include <vector>

#include "kiip/calibration/base_pose.hpp"
#include "kiip/calibration/calibrate.hpp"
#include "kiip/calibration/report.hpp"
#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/filter/causal.hpp"
#include "kiip/io/reader_concept.hpp"
#include "kiip/log/level.hpp"
#include "kiip/pipeline/task.hpp"
#include "kiip/runtime/triple_buffer.hpp"
#include "kiip/solve/pose.hpp"
#include "kiip/solve/solver.hpp"

namespace kiip::detail {

/// `Types` is a ResolvedPolicies. Threads: the request functions and the getters on the
/// host's thread; step() on the stepping thread (the host's in synchronous mode).
template <class Types>
class TaskMachine {
 public:
  using Scalar = typename Types::Scalar;
  using Topology = typename Types::Topology;
  using Rotation = typename Types::Rotation;
  using Frame = typename Types::Frame;
  using CalibrationType = typename Types::CalibrationType;
  using Report = typename Types::Report;
  using Traits = typename Types::Traits;
  static constexpr std::size_t markerCount = Types::markerCount;
  static constexpr std::size_t jointCount = Types::jointCount;
  static constexpr std::size_t gymCapacity = Types::gymCapacity;

  enum Request : unsigned {
    kFindBasePose = 1U,
    kStopSearch = 2U,
    kCapture = 4U,
    kProcess = 8U,
    kUseCalibration = 16U,
  };

  TaskMachine() { status_.write(Status::ok()); }

  /// Set-up, with a RuntimeTopology: the skeleton every calibration and solve uses.
  void setTopology(const Traits& topology) noexcept {
    topology_ = topology;
    calibration_ = CalibrationType(topology_);
    pending_calibration_ = calibration_;
    status_.write(topology_.limbCount == 0
                      ? Status(StatusCode::InvalidInput, "kiip: the run-time topology has no limbs")
                      : Status::ok());
  }
  [[nodiscard]] const Traits& topology() const noexcept { return topology_; }

  // --- host thread ---------------------------------------------------------------------

  void request(Request r) noexcept { requests_.fetch_or(r, std::memory_order_release); }

  /// Checks a gym capture request and sizes its storage (set-up: allocates without
  /// UseGymCapacity); the caller then posts kCapture. `frames` receives the frame count.
  Status prepareCapture(double seconds, double fps, std::size_t& frames) {
    if (!(seconds > 0.0) || !(fps > 0.0))
      return {StatusCode::InvalidInput, "captureGymMotion: seconds and fps must be positive"};
    if (!hasBasePose())
      return {StatusCode::NotCalibrated, "captureGymMotion: find a base pose first"};
    const Task now = task();
    if (now == Task::CaptureGymMotion || now == Task::ProcessGymMotion)
      return {StatusCode::Busy, "captureGymMotion: a capture or calibration is running"};
    frames = static_cast<std::size_t>(std::llround(seconds * fps));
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
    return Status::ok();
  }

  /// Whether calibration can be started from the captured gym motion.
  [[nodiscard]] Status canProcess() const noexcept {
    if (!hasBasePose()) return {StatusCode::NotCalibrated, "processGymMotion: no base pose"};
    if (task() == Task::CaptureGymMotion || getCaptureLength() <= 0)
      return {StatusCode::Busy, "processGymMotion: the gym capture is not complete"};
    return Status::ok();
  }

  /// Hands a saved calibration to the stepping thread (posts kUseCalibration).
  Status useCalibration(const CalibrationType& calibration) {
    if (!(calibration.topology == topology_))
      return {StatusCode::InvalidInput,
              "useCalibration: the calibration is for another topology than the pipeline's"};
    pending_calibration_ = calibration;
    request(kUseCalibration);
    return Status::ok();
  }

  /// Whether set-up (the character, the options) may still change: no calibration has
  /// started or finished, so the stepping thread does not read them yet.
  [[nodiscard]] bool acceptsSetUp() const noexcept {
    const Task now = task();
    return !isGymMotionProcessed() && now != Task::ProcessGymMotion &&
           (requests_.load(std::memory_order_acquire) & (kProcess | kUseCalibration)) == 0U;
  }

  /// Set-up: the options for the next calibration and solver once check() accepts them.
  Status setCalibrationOptions(const CalibrationOptions& options) noexcept {
    if (const Status checked = options.check(); !checked) return checked;
    calibration_options_ = options;
    return Status::ok();
  }
  Status setSolveOptions(const SolveOptions& options) noexcept {
    if (const Status checked = options.check(); !checked) return checked;
    solve_options_ = options;
    return Status::ok();
  }
  Status setCausalFilter(bool on, const filter::CausalFilterOptions& options) noexcept {
    if (const Status checked = options.check(); !checked) return checked;
    if (on)
      filter_options_ = options;
    else
      filter_options_.reset();
    return Status::ok();
  }

  [[nodiscard]] bool hasBasePose() const noexcept {
    return has_base_pose_.load(std::memory_order_acquire);
  }
  [[nodiscard]] int getCaptureLength() const noexcept {
    return capture_length_.load(std::memory_order_acquire);
  }
  [[nodiscard]] bool isGymMotionProcessed() const noexcept {
    return gym_processed_.load(std::memory_order_acquire);
  }
  [[nodiscard]] const CalibrationType& calibration() const noexcept { return calibration_; }
  [[nodiscard]] const Report& calibrationReport() const noexcept { return report_; }
  [[nodiscard]] Task task() const noexcept { return task_.load(std::memory_order_acquire); }
  [[nodiscard]] Status status() noexcept { return status_.read(); }
  [[nodiscard]] std::uint64_t framesRead() const noexcept { return frames_read_.load(); }
  [[nodiscard]] std::uint64_t framesRejected() const noexcept { return frames_rejected_.load(); }

  // --- stepping thread -----------------------------------------------------------------

  /// The stepping thread's copy of the status last published.
  [[nodiscard]] const Status& lastStatus() const noexcept { return last_status_; }

  /// One step of the loop; true when it did work (a frame or a calibration). `outputs`
  /// takes every frame's markers and solved pose; `character` builds its retargeter once
  /// calibrated and retargets every solved pose.
  template <class Reader, class Log, class Outputs, class Character>
  bool step(Reader& reader, Log& log, Outputs& outputs, Character& character) noexcept {
    applyRequests(character, log);
    if (task() == Task::ProcessGymMotion) {
      runCalibration(character, log);
      return true;
    }
    if (!last_status_.isOk()) return false;  // the reader ended or failed: stay put
    switch (reader.poll(frame_)) {
      case ReadResult::NoData: return false;
      case ReadResult::End:
        setStatus({StatusCode::EndOfStream, "reader: end of stream"});
        log.postText(LogLevel::Info, "kiip: the reader reached the end of its stream");
        return false;
      case ReadResult::Error: {
        setStatus({StatusCode::ReaderFailed, reader.error()});
        log.postText(LogLevel::Error, reader.error());
        return false;
      }
      case ReadResult::Frame: break;
    }
    frames_read_.fetch_add(1, std::memory_order_relaxed);
    if (frame_.count != topology_.markerCount) {
      frames_rejected_.fetch_add(1, std::memory_order_relaxed);
      log.post(LogLevel::Warning, "kiip: frame at %.3f s rejected: %u markers, expected %u",
               frame_.time, frame_.count, topology_.markerCount);
      return true;
    }
    outputs.publishMarkers(frame_);
    switch (task()) {
      case Task::FindBasePose:
        if (isBasePose(frame_, topology_.markerCount)) {
          base_pose_ = frame_;
          has_base_pose_.store(true, std::memory_order_release);
          setTask(Task::None);
          log.post(LogLevel::Info, "kiip: base pose found at %.3f s", frame_.time);
        }
        break;
      case Task::CaptureGymMotion: captureFrame(log); break;
      case Task::ProcessMotion: solveFrame(log, outputs, character); break;
      default: break;
    }
    return true;
  }

 private:
  using GymStorage = std::conditional_t<(gymCapacity > 0), std::array<Frame, gymCapacity>,
                                        std::vector<Frame>>;

  void setTask(Task task) noexcept { task_.store(task, std::memory_order_release); }
  void setStatus(const Status& status) noexcept {
    last_status_ = status;
    status_.write(status);
  }

  template <class Character, class Log>
  void applyRequests(Character& character, Log& log) noexcept {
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
      history_.reset();
      makeFilter();
      character.build(calibration_, log);
      gym_processed_.store(true, std::memory_order_release);
      setTask(Task::ProcessMotion);
    }
  }

  template <class Log>
  void captureFrame(Log& log) noexcept {
    if (frame_.time + 1e-9 < next_sample_time_) return;
    gym_[captured_++] = frame_;
    next_sample_time_ =
        (std::isfinite(next_sample_time_) ? next_sample_time_ : frame_.time) + sample_period_;
    capture_length_.store(static_cast<int>(captured_), std::memory_order_release);
    if (captured_ == gym_target_) {
      setTask(Task::None);
      log.post(LogLevel::Info, "kiip: gym capture complete: %u frames", captured_);
    }
  }

  template <class Character, class Log>
  void runCalibration(Character& character, Log& log) noexcept {
    const std::span<const Frame> gym(gym_.data(), captured_);
    const Status result =
        calibrate<Rotation>(base_pose_, gym, calibration_, report_, calibration_options_);
    if (!result) {
      setStatus(result);
      log.postText(LogLevel::Error, result.reason());
      setTask(Task::None);
      return;
    }
    if (log.enabled(LogLevel::Info)) {
#if KIIP_USE_EXCEPTIONS
      try {
        log.write(LogLevel::Info, formatReport(report_));
      } catch (...) {  // the report is a courtesy; never let it stop the pipeline
      }
#else
      log.write(LogLevel::Info, formatReport(report_));  // nothing in it fails but memory
#endif
    }
    for (std::size_t j = 0; j < topology_.jointCount; ++j) {
      char warning[192];
      if (describeWarning(report_, j, warning, sizeof warning) > 0)
        log.postText(LogLevel::Warning, warning);
    }
    solver_.emplace(calibration_, solve_options_);
    history_.reset();
    makeFilter();
    character.build(calibration_, log);
    gym_processed_.store(true, std::memory_order_release);
    setTask(Task::ProcessMotion);
  }

  /// With the solver: a filter for the new calibration, nothing carried over from the last.
  void makeFilter() noexcept {
    if (filter_options_)
      filter_.emplace(*filter_options_, filter::ReseedOptions{}, topology_);
    else
      filter_.reset();
  }

  template <class Log, class Outputs, class Character>
  void solveFrame(Log& log, Outputs& outputs, Character& character) noexcept {
    // With SolveOptions::predictOccludedSeconds at 0 (the default) the history is unused.
    const Status result = solver_->solve(frame_, pose_, history_);
    if (!result) {
      frames_rejected_.fetch_add(1, std::memory_order_relaxed);
      log.postText(LogLevel::Warning, result.reason());
    }
    if (filter_) filter_->apply(pose_);
    outputs.publishPose(pose_);
    character.retarget(pose_);
  }

  CalibrationOptions calibration_options_;
  SolveOptions solve_options_;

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
  [[no_unique_address]] Traits topology_{};
  CalibrationType calibration_{};
  CalibrationType pending_calibration_{};
  Report report_{};
  std::optional<ActorSolver<Scalar, Topology, Rotation>> solver_;
  /// The last good motion for occlusion prediction; a new calibration starts it afresh.
  OcclusionHistory<Scalar, Topology> history_{};
  std::optional<filter::CausalFilterOptions> filter_options_;  ///< setCausalFilter(true)
  std::optional<filter::CausalFilter<Scalar, Topology>> filter_;
  ActorPose<Scalar, Topology> pose_{};
};

}  // namespace kiip::detail
