// SPDX-License-Identifier: MIT
// `kiip live`'s solve thread (live.cpp): the original's task flow (gym capture, calibration on
// its own thread, solve, retarget) on frames from a source, handing every frame to the
// publisher through a lock-free queue. Its frame path, process(), allocates nothing, takes
// no lock and makes no system call (tests/unit/live checks the allocations).
#pragma once

#include <chrono>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <kiip/calibration/base_pose.hpp>
#include <kiip/calibration/calibrate.hpp>
#include <kiip/calibration/report.hpp>
#include <kiip/filter/causal.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>

#include "live.hpp"
#include "live_osc.hpp"

namespace kiip::cli::live {

/// A calibration with what solves with it, made off the solve thread.
struct Engine {
  Calibration<double, Topology> calibration;
  CalibrationReport<Topology> report;
  std::optional<ActorSolver<double, Topology, SvdRotation>> solver;
  std::optional<retarget::Retargeter<double, Topology>> retargeter;
  retarget::CharacterPose<double> characterPose;
  std::uint32_t generation = 0;
};

struct GymPlan {
  bool indexBased = false;          ///< a file: frame indices [begin, end) of the first pass
  std::int64_t begin = 0, end = 0;
  double startTime = 0, endTime = 0;  ///< else: stream time [start, end)
};

/// The solve thread's state machine: the original's task flow, decoupled from publishing.
class SolveLoop {
 public:
  SolveLoop(Shared& shared, PublishQueue& queue, const retarget::Character* character,
            const retarget::RetargetOptions& retarget_options, std::size_t gym_capacity)
      : shared_(shared), queue_(queue), character_(character), retarget_options_(retarget_options) {
    gym_.reserve(gym_capacity);
  }
  ~SolveLoop() {
    if (calibration_thread_.joinable()) calibration_thread_.join();
  }

  void useEngine(std::unique_ptr<Engine> engine) {
    engine_ = std::move(engine);
    phase_ = Phase::Solving;
  }
  /// --filter causal: every solved pose through the causal filter before it is retargeted
  /// and published. Set-up only (before the first frame).
  void useCausalFilter(bool on) noexcept { filter_on_ = on; }
  /// --refine: the solver's joint-constrained refinement. Set-up only.
  void useRefinement(bool on) noexcept { solve_options_.refineSkeleton = on; }
  /// --covariance-weights: joints from their limbs' 3 x 3 error models. Set-up only.
  void useCovarianceWeights(bool on) noexcept { solve_options_.covarianceWeights = on; }
  [[nodiscard]] const SolveOptions& solveOptions() const noexcept { return solve_options_; }

  void planGym(GymPlan plan) {
    plan_ = plan;
    phase_ = Phase::WaitingForGym;
  }

  /// The frame path: no allocation, lock, system call or wait.
  void process(const InputFrame& in) noexcept {
    shared_.framesIn.fetch_add(1, std::memory_order_relaxed);
    ++sequence_;
    const std::int64_t read_ns = in.readNs;
    if (sequence_ == 1) shared_.firstInNs.store(read_ns, std::memory_order_relaxed);
    shared_.lastInNs.store(read_ns, std::memory_order_relaxed);
    adoptFinishedCalibration();
    if (shared_.calibrateRequest.exchange(false, std::memory_order_acq_rel) &&
        phase_ != Phase::Calibrating && phase_ != Phase::CapturingGym) {
      plan_ = GymPlan{};
      plan_.startTime = in.frame.time;
      plan_.endTime = in.frame.time + shared_.calibrateSeconds.load(std::memory_order_relaxed);
      resume_phase_ = engine_ ? Phase::Solving : Phase::Uncalibrated;
      phase_ = Phase::WaitingForGym;
    }
    if (phase_ == Phase::WaitingForGym || phase_ == Phase::CapturingGym) capture(in);

    LiveFrame* out = queue_.tryPush();
    Engine* e = engine_.get();
    bool solved = false;
    if (e != nullptr) {
      const Status status = e->solver->solve(in.frame, pose_);
      if (filter_on_) {
        // A new calibration moves every joint, a looped file starts over: the filter starts
        // again rather than drag the joints from where they were.
        if (e->generation != filtered_generation_ || in.pass != filtered_pass_) causal_filter_.reset();
        filtered_generation_ = e->generation;
        filtered_pass_ = in.pass;
        causal_filter_.apply(pose_);
      }
      solved = true;
      if (!status) shared_.framesRejected.fetch_add(1, std::memory_order_relaxed);
      shared_.framesSolved.fetch_add(1, std::memory_order_relaxed);
      if (e->retargeter) e->retargeter->retarget(pose_, e->characterPose);
      const int calculated = pose_.calculatedJoints();
      shared_.calculatedJoints.store(calculated, std::memory_order_relaxed);
      double sum = 0;
      int n = 0;
      for (const auto& limb : pose_.limbs)
        if (limb.quality == Quality::Calculated) {
          sum += double(limb.residual);
          ++n;
        }
      shared_.meanResidualMm.store(n > 0 ? float(sum / n * 1000.0) : 0.f, std::memory_order_relaxed);
    }
    shared_.phase.store(static_cast<int>(phase_), std::memory_order_relaxed);
    if (out == nullptr) {
      // The publisher is behind by a whole queue: count it, never wait.
      shared_.framesDropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    out->sequence = sequence_;
    out->sourceFrame = in.index;
    out->inNs = in.inNs;
    out->markers = in.frame;
    out->phase = phase_;
    out->gymProgress = progress_;
    out->solved = solved;
    out->calibration = e != nullptr ? e->generation : 0;
    if (solved) {
      out->pose = pose_;
      for (std::size_t m = 0; m < M; ++m) {
        const Marker<double>& marker = in.frame.markers[m];
        const auto& limb = pose_.limbs[static_cast<std::size_t>(Traits::markerLimb[m])];
        if (!marker.visible()) out->markerResidual[m] = std::numeric_limits<float>::quiet_NaN();
        else if (limb.quality != Quality::Calculated) out->markerResidual[m] = -1.f;
        else
          out->markerResidual[m] = static_cast<float>(
              (limb.deltaRotation * e->calibration.markerTemplate[m] + limb.translation -
               marker.position)
                  .norm());
      }
      out->hasCharacter = e->retargeter.has_value();
      if (out->hasCharacter) {
        out->character = e->characterPose;
        out->characterScale = e->retargeter->scale();
      }
    } else {
      for (std::size_t m = 0; m < M; ++m)
        out->markerResidual[m] =
            in.frame.markers[m].visible() ? -1.f : std::numeric_limits<float>::quiet_NaN();
      out->hasCharacter = false;
    }
    queue_.push();
    shared_.framesPublished.fetch_add(1, std::memory_order_relaxed);
  }

  void finish() {
    if (calibration_thread_.joinable()) calibration_thread_.join();
  }

 private:
  bool inGym(const InputFrame& in) const noexcept {
    if (plan_.indexBased) return in.pass == 0 && in.index >= plan_.begin && in.index < plan_.end;
    return in.frame.time >= plan_.startTime && in.frame.time < plan_.endTime;
  }
  bool pastGym(const InputFrame& in) const noexcept {
    if (plan_.indexBased) return in.pass > 0 || in.index >= plan_.end - 1;
    return in.frame.time >= plan_.endTime;
  }

  void capture(const InputFrame& in) noexcept {
    if (inGym(in)) {
      if (phase_ == Phase::WaitingForGym) {
        gym_.clear();
        phase_ = Phase::CapturingGym;
      }
      if (gym_.size() < gym_.capacity()) gym_.push_back(in.frame);  // within the reserve
      const double span = plan_.indexBased ? double(plan_.end - plan_.begin)
                                           : plan_.endTime - plan_.startTime;
      const double done = plan_.indexBased ? double(in.index - plan_.begin + 1)
                                           : in.frame.time - plan_.startTime;
      progress_ = span > 0 ? float(std::min(1.0, done / span)) : 1.f;
      shared_.gymProgress.store(progress_, std::memory_order_relaxed);
    }
    if (phase_ == Phase::CapturingGym && pastGym(in)) startCalibration();
  }

  // Set-up work on its own thread: calibration, the solver and the retargeter (which
  // allocate) are built there; the solve thread adopts the result with one atomic flag.
  void startCalibration() noexcept {
    phase_ = Phase::Calibrating;
    if (calibration_thread_.joinable()) calibration_thread_.join();  // long finished
    calibration_done_.store(false, std::memory_order_relaxed);
    const std::uint32_t generation = ++generation_;
    calibration_thread_ = std::thread([this, generation] {
      std::unique_ptr<Engine> engine;
      std::string status;
      try {
        const auto base = findBasePose(std::span<const Frame>(gym_));
        if (!base) {
          status = "calibration failed: no gym frame has every marker of the set visible (no base pose)";
        } else {
          engine = std::make_unique<Engine>();
          const auto begin = std::chrono::steady_clock::now();
          const Status s = calibrate<SvdRotation>(gym_[*base], std::span<const Frame>(gym_),
                                                  engine->calibration, engine->report);
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
          if (!s) {
            status = "calibration failed: " + std::string(s.reason());
            engine.reset();
          } else {
            engine->report.basePoseFrame = static_cast<int>(*base);
            engine->generation = generation;
            engine->solver.emplace(engine->calibration, solve_options_);
            if (character_ != nullptr) {
              engine->retargeter.emplace(*character_, engine->calibration, retarget_options_);
              engine->characterPose = engine->retargeter->makePose();
            }
            char line[200];
            std::snprintf(line, sizeof line,
                          "calibrated from %zu gym frames (base pose: gym frame %zu) in %.1f ms",
                          gym_.size(), *base, ms);
            status = line;
          }
        }
      } catch (const std::exception& e) {
        status = std::string("calibration failed: ") + e.what();
        engine.reset();
      }
      std::fprintf(stderr, "kiip live: %s\n", status.c_str());
      shared_.setReport(status, engine ? formatReport(engine->report) : std::string());
      pending_ = std::move(engine);
      calibration_done_.store(true, std::memory_order_release);
    });
  }

  void adoptFinishedCalibration() noexcept {
    if (phase_ != Phase::Calibrating || !calibration_done_.load(std::memory_order_acquire)) return;
    if (pending_) {
      retired_ = std::move(engine_);  // freed with the next calibration, not here
      engine_ = std::move(pending_);
      phase_ = Phase::Solving;
    } else {
      phase_ = engine_ ? Phase::Solving : resume_phase_;  // the old calibration is kept
      if (!engine_) phase_ = Phase::Uncalibrated;
    }
    progress_ = 0.f;
  }

  Shared& shared_;
  PublishQueue& queue_;
  const retarget::Character* character_;
  retarget::RetargetOptions retarget_options_;
  std::vector<Frame> gym_;
  GymPlan plan_;
  Phase phase_ = Phase::Uncalibrated;
  Phase resume_phase_ = Phase::Uncalibrated;
  float progress_ = 0.f;
  std::uint64_t sequence_ = 0;
  ActorPose<double, Topology> pose_;
  bool filter_on_ = false;
  SolveOptions solve_options_{};
  filter::CausalFilter<double, Topology> causal_filter_;
  std::uint32_t filtered_generation_ = 0;
  decltype(InputFrame::pass) filtered_pass_{};
  std::unique_ptr<Engine> engine_, pending_, retired_;
  std::thread calibration_thread_;
  std::atomic<bool> calibration_done_{false};
  std::uint32_t generation_ = 0;
};

}  // namespace kiip::cli::live
