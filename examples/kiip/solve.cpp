// SPDX-License-Identifier: MIT
// `kiip solve INPUT --markerset FILE (--gym START:END | --load-calibration FILE)`:
// calibrates from a gym range of the take (or loads a saved calibration), solves every
// frame, prints the calibration report and a summary, and writes joints CSV, BVH and the
// calibration file on request. With --character CHAR.bvh the BVH is that character,
// retargeted from the solved actor, instead of the actor's skeleton.
#include <algorithm>
#include <atomic>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdarg>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <type_traits>
#include <variant>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/calibration/report.hpp>
#include <kiip/filter/causal.hpp>
#include <kiip/io/actor_bvh.hpp>
#include <kiip/io/bvh.hpp>
#include <kiip/io/calibration_file.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/retarget/character_bvh_writer.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/topology/runtime.hpp>
#include <kiip/version.hpp>

#include "character.hpp"
#include "cli.hpp"
#include "take_markers.hpp"

namespace kiip::cli {

const char* const solveHelp =
    "usage: kiip solve INPUT.(c3d|trc) --markerset FILE\n"
    "                  (--gym START:END | --load-calibration FILE)\n"
    "                  [--base-pose SECONDS] [--joints OUT.csv] [--bvh OUT.bvh]\n"
    "                  [--save-calibration FILE] [--rotation svd|triangle] [--up y|z]\n"
    "                  [--character CHAR.bvh [--roles FILE] [--no-foot-planting]]\n"
    "                  [--filter none|causal] [--refine] [--covariance-weights]\n"
    "                  [--predict-occluded SECONDS]\n"
    "       kiip solve TAKE... --markerset FILE --load-calibration FILE --out-dir DIR\n"
    "                  [--rotation svd|triangle] [--up y|z] [--filter none|causal] [--refine]\n"
    "                  [--covariance-weights] [--predict-occluded SECONDS]\n"
    "\n"
    "Calibrates the actor from a gym range of the take, or loads a saved calibration, then\n"
    "solves every frame. Prints the calibration report and a summary: frames solved, joint\n"
    "coverage, calibration time, solve time per frame. The skeleton is the marker set's own\n"
    "when it has 'joint NAME: PARENT CHILD' lines (any limbs, 3 or more markers each; see\n"
    "docs/formats.md), else FullBody (17 limbs, 16 joints, 62 markers).\n"
    "\n"
    "Batch: many takes of one subject with one calibration (--load-calibration), solved\n"
    "side by side on every core; each take's joints and BVH land in DIR as <take>.csv and\n"
    "<take>.bvh (byte for byte what --joints and --bvh write for that take alone), each\n"
    "take's report is printed in the order given, and on a terminal each take has its own\n"
    "progress bar. A take that fails does not stop the others; the exit code is then 1.\n"
    "\n"
    "options:\n"
    "  --markerset FILE         which file labels sit on which limb (limb: label ...),\n"
    "                           and optionally the skeleton (joint NAME: PARENT CHILD)\n"
    "  --gym START:END          the gym motion, seconds from the file's first frame (start\n"
    "                           inclusive, end exclusive), e.g. --gym 0:20\n"
    "  --load-calibration FILE  use a calibration saved by --save-calibration instead\n"
    "  --base-pose SECONDS      the base pose is the first frame at or after this time in\n"
    "                           which every marker is visible (default: the first such\n"
    "                           frame in the gym range)\n"
    "  --joints OUT.csv         joint centres: frame,time,<joint>.x,<joint>.y,<joint>.z,...\n"
    "                           in the input file's axes and units; empty where not\n"
    "                           calculated\n"
    "  --bvh OUT.bvh            the solved actor as BVH (y-up, the input file's units);\n"
    "                           with --character, the character retargeted instead\n"
    "  --save-calibration FILE  save the calibration (bit-exact) for --load-calibration\n"
    "  --rotation svd|triangle  rotation method of the per-frame solve (default svd; the\n"
    "                           calibration always uses svd)\n"
    "  --up y|z                 the input's up axis (default: C3D from POINT:Y_SCREEN, z-up\n"
    "                           without it; TRC y-up)\n"
    "  --filter none|causal     none (default): the raw per-frame solve; causal: every joint\n"
    "                           through constant-acceleration Kalman filters (the root\n"
    "                           point, each joint relative to it) that look only at past\n"
    "                           frames (docs/accuracy.md#causal-filter)\n"
    "  --refine                 the joint-constrained refinement: every frame's limb poses\n"
    "                           refined together, each joint tying its two limbs (18-28 %\n"
    "                           lower joint error on the synthetic actor, about 4x the solve's\n"
    "                           cost; docs/accuracy.md#joint-constrained-refinement-issue-12)\n"
    "  --covariance-weights     each joint from its two limbs' estimates weighted by their\n"
    "                           full 3x3 error models, not one number each (7-19 % lower\n"
    "                           joint error on the synthetic actors, about 1.3x the solve's\n"
    "                           cost; docs/accuracy.md#covariance-weighted-joints)\n"
    "  --predict-occluded SECONDS  a limb with no usable markers is held at its last\n"
    "                           measured pose relative to its parent limb, for at most\n"
    "                           SECONDS; the joints placed from it are written to --joints\n"
    "                           and named in its last column, 'predicted' (BVH, character\n"
    "                           and coverage use measured joints only;\n"
    "                           docs/accuracy.md#occlusion)\n"
    "  --character CHAR.bvh     retarget the solved actor (FullBody only) onto the character of this BVH\n"
    "                           file (its hierarchy, rest pose from the offsets) and write\n"
    "                           the character to --bvh (y-up, the character's units); the\n"
    "                           roles found from the joint names and the root scale are\n"
    "                           printed\n"
    "  --roles FILE             the character's roles from this mapping file (role: bone\n"
    "                           name per line; see docs/formats.md) instead of from names\n"
    "  --no-foot-planting       retarget without foot planting (feet neither pinned nor\n"
    "                           kept above the floor)\n"
    "  --out-dir DIR            write DIR/<take>.csv (joints) and DIR/<take>.bvh for each\n"
    "                           take (DIR is created when missing); with several takes,\n"
    "                           needed, and so is --load-calibration\n"
    "  --help                   this text\n";

namespace {

template <class Topology>
using FrameOf = MarkerFrame<double, TopologyTraitsOf<Topology>::markerCapacity>;


/// Where a take's report goes: straight to stdout, or (batch) into a buffer printed once
/// the take is done, so that takes solved side by side never interleave their lines.
class Report {
 public:
  explicit Report(std::string* buffer = nullptr) : buffer_(buffer) {}
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  void say(const char* format, ...) {
    va_list args;
    va_start(args, format);
    if (buffer_ == nullptr) {
      std::vprintf(format, args);
    } else {
      char line[512];
      va_list again;
      va_copy(again, args);
      const int n = std::vsnprintf(line, sizeof line, format, args);
      if (n >= 0 && static_cast<std::size_t>(n) < sizeof line) {
        buffer_->append(line, static_cast<std::size_t>(n));
      } else if (n > 0) {
        std::string long_line(static_cast<std::size_t>(n) + 1, '\0');
        std::vsnprintf(long_line.data(), long_line.size(), format, again);
        buffer_->append(long_line.data(), static_cast<std::size_t>(n));
      }
      va_end(again);
    }
    va_end(args);
  }
  void put(const std::string& text) {
    if (buffer_ == nullptr)
      std::fputs(text.c_str(), stdout);
    else
      *buffer_ += text;
  }
  /// Before a progress bar or anything else written to the terminal directly.
  void flush() {
    if (buffer_ == nullptr) std::fflush(stdout);
  }

 private:
  std::string* buffer_;
};

/// The progress of a batch on a terminal (stdout a tty; drawn on stderr): one bar per take,
/// each redrawn in its own line as its thread advances (at most once per percent).
class BatchProgress {
 public:
  explicit BatchProgress(std::vector<std::string> names)
      : enabled_(stdoutIsTerminal()), names_(std::move(names)), shown_(names_.size(), -1) {
    for (const std::string& name : names_) width_ = std::max(width_, std::min<std::size_t>(name.size(), 40));
    if (!enabled_) return;
    for (std::size_t i = 0; i < names_.size(); ++i) std::fprintf(stderr, "%s\n", line(i, 0).c_str());
    std::fflush(stderr);
  }
  /// Take `take` has solved `done` of `total` frames. Called by the take's own thread only.
  void update(std::size_t take, std::size_t done, std::size_t total) {
    if (!enabled_ || total == 0) return;
    const int percent = static_cast<int>(done * 100 / total);
    if (percent == shown_[take]) return;
    shown_[take] = percent;
    draw(take, line(take, percent));
  }
  void failed(std::size_t take) {
    if (enabled_) draw(take, line(take, shown_[take] < 0 ? 0 : shown_[take]) + " failed");
  }

 private:
  std::string line(std::size_t take, int percent) const {
    char bar[41];
    const int filled = percent * 40 / 100;
    for (int i = 0; i < 40; ++i) bar[i] = i < filled ? '#' : '.';
    bar[40] = '\0';
    char text[160];
    std::snprintf(text, sizeof text, "%-*.*s [%s] %3d%%", static_cast<int>(width_),
                  static_cast<int>(width_), names_[take].c_str(), bar, percent);
    return text;
  }
  void draw(std::size_t take, const std::string& text) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t up = names_.size() - take;  // the cursor sits below the last bar
    std::fprintf(stderr, "\033[%zuA\r%s\033[K\033[%zuB\r", up, text.c_str(), up);
    std::fflush(stderr);
  }

  bool enabled_;
  std::vector<std::string> names_;
  std::vector<int> shown_;  ///< shown_[take]: written by that take's thread only
  std::size_t width_ = 4;
  std::mutex mutex_;
};

/// Where solveAll reports a take's progress: its own bar (one take), or a batch's line.
struct ProgressTarget {
  BatchProgress* batch = nullptr;
  std::size_t take = 0;
};

template <class Topology>
struct Setup {
  InputFile in;
  io::FileCoordinates coords;
  std::vector<int> columns;
  Calibration<double, Topology> calibration;
  CalibrationReport<Topology> report;
  bool calibrated = false;  ///< from a gym (else loaded)
  double calibrationMs = 0.0;
  std::size_t basePose = 0;
  std::size_t gymBegin = 0, gymEnd = 0;
};

/// The joints CSV, formatted on a thread of its own when `threaded` (one take alone): the
/// solve loop hands over chunks of solved frames and goes on while the thread writes them
/// with std::to_chars, the largest single cost of the outputs. Byte for byte the file the
/// loop would write itself (one writer, chunks in order). Opening the file fails here, on
/// the caller's thread, as before; write errors surface in close().
class JointsCsvWriter {
 public:
  /// With `predicted_column`, the last column lists the predicted joints of each row.
  JointsCsvWriter(const std::string& path, const std::vector<std::string_view>& names,
                  bool threaded, bool predicted_column = false)
      : csv_(path, names, predicted_column ? "predicted" : ""), names_(names),
        joints_(names.size()), predicted_column_(predicted_column) {
    if (threaded) thread_ = std::thread([this] { run(); });
  }
  ~JointsCsvWriter() { stop(); }
  JointsCsvWriter(const JointsCsvWriter&) = delete;
  JointsCsvWriter& operator=(const JointsCsvWriter&) = delete;

  /// Frame `frame` at `time`: joint j at positions[j] (file units) where calculated[j];
  /// `predicted` (with the predicted column) says which of those are predictions.
  void add(std::size_t frame, double time, const Vec3d* positions, const bool* calculated,
           const bool* predicted = nullptr) {
    Chunk& c = filling_;
    c.frames.push_back(frame);
    c.times.push_back(time);
    c.positions.insert(c.positions.end(), positions, positions + joints_);
    c.calculated.insert(c.calculated.end(), calculated, calculated + joints_);
    if (predicted_column_) c.predicted.insert(c.predicted.end(), predicted, predicted + joints_);
    if (c.frames.size() == kChunkFrames) handOver();
  }
  /// Writes what is left, waits for the thread, closes the file (kiip::fail on errors).
  void close() {
    stop();
    csv_.close();
  }

 private:
  static constexpr std::size_t kChunkFrames = 256;
  struct Chunk {
    std::vector<std::size_t> frames;
    std::vector<double> times;
    std::vector<Vec3d> positions;
    std::vector<unsigned char> calculated;
    std::vector<unsigned char> predicted;
  };

  void write(const Chunk& c) {
    for (std::size_t r = 0; r < c.frames.size(); ++r) {
      csv_.beginRow(c.frames[r], c.times[r]);
      for (std::size_t j = 0; j < joints_; ++j)
        csv_.joint(c.calculated[r * joints_ + j] != 0 ? &c.positions[r * joints_ + j] : nullptr);
      if (predicted_column_) {
        std::string names;
        for (std::size_t j = 0; j < joints_; ++j) {
          if (c.predicted[r * joints_ + j] == 0) continue;
          if (!names.empty()) names += ' ';
          names += names_[j];
        }
        csv_.cell(names);
      }
      csv_.endRow();
    }
  }
  void handOver() {
    if (!thread_.joinable()) {
      write(filling_);
    } else {
      const std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(filling_));
      wake_.notify_one();
    }
    filling_ = Chunk{};
  }
  void run() {
    for (;;) {
      Chunk c;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        c = std::move(queue_.front());
        queue_.pop_front();
      }
      write(c);
    }
  }
  void stop() {
    if (!filling_.frames.empty()) handOver();
    if (!thread_.joinable()) return;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
      wake_.notify_one();
    }
    thread_.join();
  }

  JointsCsv csv_;
  std::vector<std::string_view> names_;
  std::size_t joints_;
  bool predicted_column_;
  Chunk filling_;
  std::deque<Chunk> queue_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

/// What --character asks for.
struct CharacterTarget {
  std::string path;
  retarget::Character character;
  bool footPlanting = true;
};

/// The parsed command line of `kiip solve`.
struct SolveArgs {
  std::string input;
  std::optional<io::UpAxis> up;
  GymRange range;
  double basePoseSeconds = -1.0;
  std::string rotation = "svd";
  bool causalFilter = false;  ///< --filter causal
  /// --refine, --covariance-weights, --predict-occluded (0: off); the rest the defaults.
  SolveOptions solveOptions;
  Option gym, load, save, joints, bvh, character, roles, noPlanting;
};

template <class Rotation, class Topology>
void solveAll(const Setup<Topology>& s, const SolveArgs& a,
              const std::optional<CharacterTarget>& target, Report& out,
              const ProgressTarget& where) {
  const std::string& rotation_name = a.rotation;
  const bool causal = a.causalFilter;
  const SolveOptions& solve_options = a.solveOptions;
  const double predict_seconds = solve_options.predictOccludedSeconds;
  const Option& joints = a.joints;
  const Option& bvh = a.bvh;
  const io::MarkerTrajectories& t = s.in.trajectories;
  const std::size_t frames = t.frameCount();
  const auto& topology = s.calibration.topology;
  const std::size_t J = topology.jointCount;
  const ActorSolver<double, Topology, Rotation> solver(s.calibration, solve_options);
  OcclusionHistory<double, Topology> history;
  ActorPose<double, Topology> pose;
  filter::CausalFilter<double, Topology> causal_filter({}, {}, topology);
  FrameOf<Topology> frame;
  std::optional<JointsCsvWriter> csv;
  if (joints.value) {
    std::vector<std::string_view> names;
    for (std::size_t j = 0; j < J; ++j) names.push_back(topology.jointName(j));
    csv.emplace(*joints.value, names, where.batch == nullptr, predict_seconds > 0.0);
  }
  std::optional<io::ActorBvhWriter<double, Topology>> bvh_writer;
  if (bvh.value && !target)
    bvh_writer.emplace(s.calibration, 1.0 / t.rate, 1.0 / s.coords.metresPerUnit);
  // The character: set up once, before the frame loop.
  using RetargeterType = std::conditional_t<retarget::isRetargetable<Topology>(),
                                            retarget::Retargeter<double, Topology>, std::monostate>;
  std::optional<RetargeterType> retargeter;
  std::optional<retarget::CharacterPose<double>> character_pose;
  std::optional<retarget::CharacterBvhWriter> character_writer;
  std::optional<FootFigures> feet;
  double retarget_seconds = 0.0;
  if constexpr (retarget::isRetargetable<Topology>()) if (target) {
    retarget::RetargetOptions options;
    options.footPlanting.enabled = target->footPlanting;
    retargeter.emplace(target->character, s.calibration, options);
    character_pose.emplace(retargeter->makePose());
    character_writer.emplace(target->character, 1.0 / t.rate);
    feet.emplace(target->character, options.characterFloorHeight, ankleClearances(*retargeter));
    printCharacter(target->character, "'" + target->path + "'", retargeter->scale(),
                   "character units");
    out.flush();
  }

  std::vector<std::size_t> calculated(J, 0), predicted(J, 0);
  std::size_t any = 0, every = 0, failed = 0;
  // The marker consistency check's flags: frames with any, limb-frames per LabelCheck.
  std::size_t flagged_frames = 0;
  std::array<std::size_t, 4> label_checks{};
  double solve_seconds = 0.0, filter_seconds = 0.0;
  std::optional<Progress> progress;
  if (where.batch == nullptr) progress.emplace("solve", frames);
  for (std::size_t k = 0; k < frames; ++k) {
    io::markerFrame(t, k, std::span<const int>(s.columns), s.coords, frame);
    const auto begin = std::chrono::steady_clock::now();
    const Status status = solver.solve(frame, pose, history);
    solve_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (causal) {
      const auto filter_begin = std::chrono::steady_clock::now();
      causal_filter.apply(pose);
      filter_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - filter_begin).count();
    }
    if (!status) ++failed;
    std::size_t n = 0;
    for (std::size_t j = 0; j < J; ++j)
      if (pose.joints[j].quality == Quality::Calculated) {
        ++calculated[j];
        ++n;
      } else if (pose.joints[j].quality == Quality::Predicted) {
        ++predicted[j];
      }
    any += n > 0 ? 1 : 0;
    flagged_frames += pose.flaggedLimbs() > 0 ? 1 : 0;
    for (std::size_t l = 0; l < topology.limbCount; ++l)
      ++label_checks[static_cast<std::size_t>(pose.limbLabels[l].check)];
    every += n == J ? 1 : 0;
    if (csv) {
      std::array<Vec3d, TopologyTraitsOf<Topology>::jointCapacity> positions;
      std::array<bool, TopologyTraitsOf<Topology>::jointCapacity> calculated_now{}, predicted_now{};
      for (std::size_t j = 0; j < J; ++j) {
        // A prediction is written only beside the column that names it as one.
        predicted_now[j] = pose.joints[j].quality == Quality::Predicted;
        calculated_now[j] = pose.joints[j].quality == Quality::Calculated || predicted_now[j];
        positions[j] = calculated_now[j] ? Vec3d(s.coords.toFile(pose.joints[j].position))
                                         : Vec3d::Zero();
      }
      csv->add(k, frame.time, positions.data(), calculated_now.data(), predicted_now.data());
    }
    if (bvh_writer) bvh_writer->addFrame(pose);
    if constexpr (retarget::isRetargetable<Topology>()) if (retargeter) {
      const auto retarget_begin = std::chrono::steady_clock::now();
      retargeter->retarget(pose, *character_pose);
      retarget_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - retarget_begin).count();
      character_writer->addFrame(*character_pose);
      feet->add(*character_pose);
    }
    if (progress)
      progress->update(k + 1);
    else
      where.batch->update(where.take, k + 1, frames);
  }
  if (progress) progress->finish();
  // The BVH is encoded while the CSV thread finishes.
  if (bvh_writer) io::writeBvh(*bvh.value, bvh_writer->file());
  if (character_writer) io::writeBvh(*bvh.value, character_writer->file());
  if (csv) csv->close();

  std::size_t total = 0;
  for (std::size_t c : calculated) total += c;
  const double joint_frames = static_cast<double>(frames * J);
  out.say("solve: %zu frames, rotation %s\n", frames, rotation_name.c_str());
  out.say("  frames solved: %zu of %zu (every joint calculated: %zu)\n", any, frames, every);
  if (failed > 0) out.say("  frames rejected by the solver: %zu\n", failed);
  out.say("  label check: %zu frames flagged (limb-frames: %zu marker left out, %zu swap undone, "
          "%zu rejected)\n",
          flagged_frames, label_checks[static_cast<std::size_t>(LabelCheck::MarkerLeftOut)],
          label_checks[static_cast<std::size_t>(LabelCheck::SwapUndone)],
          label_checks[static_cast<std::size_t>(LabelCheck::Rejected)]);
  out.say("  joint coverage: %.2f%% (%zu of %zu joint-frames)\n",
              joint_frames > 0 ? 100.0 * static_cast<double>(total) / joint_frames : 0.0, total,
              frames * J);
  for (std::size_t j = 0; j < J; ++j)
    if (calculated[j] < frames) {
      const std::string_view name = topology.jointName(j);
      out.say("    %-20.*s %6.2f%%\n", static_cast<int>(name.size()), name.data(),
                  100.0 * static_cast<double>(calculated[j]) / static_cast<double>(frames));
    }
  if (predict_seconds > 0.0) {
    std::size_t total_predicted = 0;
    for (std::size_t c : predicted) total_predicted += c;
    out.say("  occlusion prediction: up to %g s; %zu joint-frames predicted (calculated or "
            "predicted: %.2f%%)\n",
            predict_seconds, total_predicted,
            joint_frames > 0 ? 100.0 * static_cast<double>(total + total_predicted) / joint_frames
                             : 0.0);
  }
  if (s.calibrated)
    out.say("  calibration time: %.3f ms\n", s.calibrationMs);
  out.say("  solve time: %.3f us per frame%s\n",
              frames > 0 ? solve_seconds * 1e6 / static_cast<double>(frames) : 0.0,
              solve_options.refineSkeleton      ? " (joint-constrained refinement on)"
              : solve_options.covarianceWeights ? " (covariance-weighted joints)"
                                                : "");
  if (causal)
    out.say("  filter: causal, %.*s; %.3f us per frame\n",
            static_cast<int>(filter::causalFilterDescription.size()),
            filter::causalFilterDescription.data(),
            frames > 0 ? filter_seconds * 1e6 / static_cast<double>(frames) : 0.0);
  if (feet) {
    out.say("retarget: %zu frames onto %zu character joints, %.3f us per frame\n", frames,
                target->character.size(),
                frames > 0 ? retarget_seconds * 1e6 / static_cast<double>(frames) : 0.0);
    printFootFigures(*feet, target->footPlanting, 1.0, "character units");
  }
  if (joints.value) out.say("wrote %s (joints)\n", joints.value->c_str());
  if (bvh.value && target)
    out.say("wrote %s (character BVH, %zu joints, y-up, the character's units)\n",
                bvh.value->c_str(), target->character.size());
  else if (bvh.value)
    out.say("wrote %s (BVH, y-up, %s)\n", bvh.value->c_str(), t.units.c_str());
}

/// The run after the command line: failures are failed runs (exit 1).
template <class Topology>
int solveTake(const SolveArgs& a, const io::MarkerSet<Topology>& given, Report& out,
              const ProgressTarget& where = {}) {
  Setup<Topology> s;
  s.in = readInput(a.input, a.up);
  const io::MarkerTrajectories& t = s.in.trajectories;
  if (!(t.rate > 0.0)) fail(("'" + s.in.path + "' has no frame rate").c_str());
  if (t.frameCount() == 0) fail(("'" + s.in.path + "' has no frames").c_str());
  s.coords = io::fileCoordinates(t, s.in.axes);
  // Labels the take lacks: dropped from their limbs, or missing in every frame of a solve
  // with a loaded calibration (take_markers.hpp).
  TakeMarkers<Topology> take = takeMarkers(given, s.in, a.load.value);
  const io::MarkerSet<Topology>& set = take.set;
  s.columns = std::move(take.columns);
  s.calibration = Calibration<double, Topology>(set.topology);
  std::optional<CharacterTarget> target;
  if (a.character.value) {
    if (!retarget::isRetargetable<Topology>())
      fail(("--character: the marker set '" + set.source +
            "' defines its own skeleton; a character is retargeted from FullBody only")
               .c_str());
    target.emplace();
    target->path = *a.character.value;
    target->character = loadCharacter(*a.character.value, a.roles.value);
    target->footPlanting = !a.noPlanting.given;
  }
  const std::size_t frames = t.frameCount();
  out.say("input: %s (%s, %zu frames at %g Hz, %s, %s-up from %s)\n", s.in.path.c_str(),
              s.in.format.c_str(), frames, t.rate, t.units.c_str(),
              std::string(io::toString(s.in.axes.up)).c_str(), s.in.axesSource.c_str());
  if (!s.in.axesNote.empty()) out.say("warning: %s\n", s.in.axesNote.c_str());
  if constexpr (TopologyTraitsOf<Topology>::isRuntime) {
    const auto& topology = set.topology;
    out.say("skeleton: %zu limbs, %zu joints, %zu markers, from %s\n", topology.limbCount,
                topology.jointCount, topology.markerCount, set.source.c_str());
  }

  using Frame = FrameOf<Topology>;
  const std::size_t markers = set.topology.markerCount;
  if (a.gym.given) {
    s.gymBegin = firstFrameAt(a.range.start, t.rate);
    s.gymEnd = std::min(firstFrameAt(a.range.end, t.rate), frames);
    if (s.gymBegin >= frames)
      fail(("--gym starts at " + std::to_string(a.range.start) + " s, after the last frame (" +
            std::to_string(static_cast<double>(frames - 1) / t.rate) + " s)")
               .c_str());
    if (s.gymEnd <= s.gymBegin) fail("--gym holds no frame");
    std::vector<Frame> gym_frames(s.gymEnd - s.gymBegin);
    for (std::size_t k = s.gymBegin; k < s.gymEnd; ++k)
      io::markerFrame(t, k, std::span<const int>(s.columns), s.coords, gym_frames[k - s.gymBegin]);
    const std::size_t search = a.basePoseSeconds >= 0.0 ? firstFrameAt(a.basePoseSeconds, t.rate)
                                                        : s.gymBegin;
    // Without --base-pose the base pose must lie in the gym range.
    const std::size_t search_end = a.basePoseSeconds >= 0.0 ? frames : s.gymEnd;
    Frame base;
    bool found = false;
    for (std::size_t k = search; k < search_end && !found; ++k) {
      io::markerFrame(t, k, std::span<const int>(s.columns), s.coords, base);
      if (isBasePose(base, markers)) {
        s.basePose = k;
        found = true;
      }
    }
    if (!found)
      fail(("no base pose: no frame " +
            (a.basePoseSeconds >= 0.0
                 ? "at or after " + std::to_string(static_cast<double>(search) / t.rate) + " s"
                 : std::string("in the gym range")) +
            " has every marker of the marker set visible")
               .c_str());
    out.say("calibration: gym %g s to %g s (frames %zu to %zu), base pose frame %zu (%g s)\n",
                static_cast<double>(s.gymBegin) / t.rate, static_cast<double>(s.gymEnd) / t.rate,
                s.gymBegin, s.gymEnd, s.basePose, static_cast<double>(s.basePose) / t.rate);
    const auto begin = std::chrono::steady_clock::now();
    const Status status = calibrate<SvdRotation>(
        base, std::span<const Frame>(gym_frames), s.calibration, s.report);
    s.calibrationMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
    if (!status) fail(("calibration failed: " + std::string(status.reason())).c_str());
    s.report.basePoseFrame = static_cast<int>(s.basePose);
    s.calibrated = true;
    out.put(formatReport(s.report));
  } else {
    if constexpr (TopologyTraitsOf<Topology>::isRuntime)
      s.calibration =
          io::loadCalibration<double, Topology>(*a.load.value, set.topology, runtimeTopologyName);
    else
      s.calibration = io::loadCalibration<double, Topology>(*a.load.value, topologyName);
    out.say("calibration: loaded from %s\n", a.load.value->c_str());
  }
  if (a.save.value) {
    std::string comment = "saved by kiip " + std::to_string(KIIP_VERSION_MAJOR) + "." +
                          std::to_string(KIIP_VERSION_MINOR) + "." +
                          std::to_string(KIIP_VERSION_PATCH) + " from " + s.in.path;
    if (s.calibrated) {
      char line[160];
      std::snprintf(line, sizeof line, ", gym %g s to %g s, base pose frame %zu\n",
                    static_cast<double>(s.gymBegin) / t.rate,
                    static_cast<double>(s.gymEnd) / t.rate, s.basePose);
      comment += line;
      comment += formatReport(s.report);
    } else {
      comment += " (re-saved from " + *a.load.value + ")";
    }
    io::saveCalibration(*a.save.value, s.calibration,
                        TopologyTraitsOf<Topology>::isRuntime ? runtimeTopologyName : topologyName,
                        comment);
    out.say("wrote %s (calibration)\n", a.save.value->c_str());
  }

  out.flush();
  if (a.rotation == "svd")
    solveAll<SvdRotation>(s, a, target, out, where);
  else
    solveAll<TriangleRotation>(s, a, target, out, where);
  return 0;
}

/// A take's name in a batch: its file name without the extension ("walk" for a/walk.c3d).
std::string takeName(const std::string& path) { return std::filesystem::path(path).stem().string(); }

/// Many takes with one calibration, on every core: each take solved exactly as alone with
/// --joints DIR/<take>.csv --bvh DIR/<take>.bvh, its report buffered and printed in the
/// order given once every take is done (on a terminal the bars are drawn meanwhile).
template <class Topology>
int solveBatch(const SolveArgs& a, const std::vector<std::string>& inputs,
               const std::string& out_dir, const io::MarkerSet<Topology>& set) {
  const std::size_t n = inputs.size();
  std::vector<std::string> names(n), reports(n), errors(n);
  for (std::size_t i = 0; i < n; ++i) names[i] = takeName(inputs[i]);
  BatchProgress progress(names);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      SolveArgs take = a;
      take.input = inputs[i];
      take.joints.value = (std::filesystem::path(out_dir) / (names[i] + ".csv")).string();
      take.bvh.value = (std::filesystem::path(out_dir) / (names[i] + ".bvh")).string();
      take.joints.given = take.bvh.given = true;
      Report out(&reports[i]);
      try {
        solveTake(take, set, out, ProgressTarget{&progress, i});
      } catch (const std::exception& e) {
        errors[i] = oneLine(e.what());
        progress.failed(i);
      }
    }
  };
  const auto begin = std::chrono::steady_clock::now();
  const std::size_t threads =
      std::min<std::size_t>(n, std::max(1U, std::thread::hardware_concurrency()));
  {
    std::vector<std::jthread> pool;
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::size_t failed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::fputs(reports[i].c_str(), stdout);
    if (!errors[i].empty()) {
      ++failed;
      std::fflush(stdout);
      std::fprintf(stderr, "kiip solve: %s: %s\n", inputs[i].c_str(), errors[i].c_str());
    }
  }
  std::printf("batch: %zu takes solved, %zu failed, %.3f s on %zu threads\n", n - failed,
              failed, seconds, threads);
  return failed > 0 ? 1 : 0;
}


}  // namespace

int runSolve(int argc, char** argv) {
  std::vector<Option> options{{"markerset"}, {"gym"},  {"load-calibration"}, {"base-pose"},
                              {"joints"},    {"bvh"},  {"save-calibration"}, {"rotation"},
                              {"up"},        {"character"}, {"roles"},
                              {"no-foot-planting", false}, {"out-dir"}, {"filter"},
                              {"refine", false}, {"covariance-weights", false},
                              {"predict-occluded"}};
  const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
  if (positional.empty()) throw UsageError("no INPUT file given");
  const Option& out_dir = option(options, "out-dir");
  if (positional.size() > 1 && !out_dir.given)
    throw UsageError("several INPUT files need --out-dir DIR (where each take's outputs go)");
  const Option& markerset = option(options, "markerset");
  const Option& gym = option(options, "gym");
  const Option& load = option(options, "load-calibration");
  const Option& base_pose = option(options, "base-pose");
  const Option& save = option(options, "save-calibration");
  if (!markerset.value) throw UsageError("--markerset FILE is required");
  if (gym.given == load.given)
    throw UsageError(gym.given ? "--gym and --load-calibration exclude each other"
                               : "either --gym START:END or --load-calibration FILE is required");
  if (base_pose.given && !gym.given)
    throw UsageError("--base-pose needs --gym (a loaded calibration has its base pose)");
  SolveArgs a;
  if (gym.value) a.range = parseGymRange(*gym.value);
  if (base_pose.value) {
    a.basePoseSeconds = parseNumber("--base-pose", *base_pose.value);
    if (a.basePoseSeconds < 0.0) throw UsageError("--base-pose must not be negative");
  }
  if (const Option& r = option(options, "rotation"); r.value) {
    a.rotation = *r.value;
    if (a.rotation != "svd" && a.rotation != "triangle")
      throw UsageError("--rotation: expected svd or triangle, found '" + a.rotation + "'");
  }
  a.up = upOption(option(options, "up"));
  a.causalFilter = filterOption(option(options, "filter"));
  a.solveOptions.refineSkeleton = option(options, "refine").given;
  a.solveOptions.covarianceWeights = option(options, "covariance-weights").given;
  if (const Option& p = option(options, "predict-occluded"); p.value) {
    double& seconds = a.solveOptions.predictOccludedSeconds;
    seconds = parseNumber("--predict-occluded", *p.value);
    if (!(seconds > 0.0) || !std::isfinite(seconds))
      throw UsageError("--predict-occluded: expected a positive number of seconds, found '" +
                       *p.value + "'");
  }
  for (const std::string& input : positional)
    if (extensionOf(input) != "c3d" && extensionOf(input) != "trc")
      throw UsageError("'" + input + "': the input must be a .c3d or .trc file");
  if (out_dir.given) {
    if (option(options, "joints").given || option(options, "bvh").given)
      throw UsageError("--out-dir names the outputs itself (DIR/<take>.csv, DIR/<take>.bvh); "
                       "drop --joints and --bvh");
    if (option(options, "character").given)
      throw UsageError("--character takes one INPUT with --bvh, not --out-dir");
  }
  if (positional.size() > 1) {
    if (!load.given)
      throw UsageError("several takes need --load-calibration FILE (one calibration for all)");
    if (save.given) throw UsageError("--save-calibration takes one INPUT");
    std::vector<std::string> names;
    for (const std::string& input : positional) names.push_back(takeName(input));
    std::sort(names.begin(), names.end());
    if (const auto twin = std::adjacent_find(names.begin(), names.end()); twin != names.end())
      throw UsageError("two takes are named '" + *twin + "': their outputs would collide in --out-dir");
  }
  const Option& character = option(options, "character");
  const Option& roles = option(options, "roles");
  const Option& no_planting = option(options, "no-foot-planting");
  if (roles.given && !character.given) throw UsageError("--roles needs --character CHAR.bvh");
  if (no_planting.given && !character.given)
    throw UsageError("--no-foot-planting needs --character CHAR.bvh");
  if (character.given && !option(options, "bvh").given)
    throw UsageError("--character needs --bvh OUT.bvh (where to write the character)");
  if (character.value && extensionOf(*character.value) != "bvh")
    throw UsageError("--character: '" + *character.value + "' must be a .bvh file");

  a.input = positional[0];
  a.gym = gym;
  a.load = load;
  a.save = save;
  a.joints = option(options, "joints");
  a.bvh = option(options, "bvh");
  if (out_dir.value && positional.size() == 1) {
    a.joints.value = (std::filesystem::path(*out_dir.value) / (takeName(a.input) + ".csv")).string();
    a.bvh.value = (std::filesystem::path(*out_dir.value) / (takeName(a.input) + ".bvh")).string();
    a.joints.given = a.bvh.given = true;
  }
  a.character = character;
  a.roles = roles;
  a.noPlanting = no_planting;

  // From here on, failures are failed runs (exit 1). A marker set with joint lines is its
  // own skeleton; one without is FullBody's.
  if (out_dir.value) {
    std::error_code error;
    std::filesystem::create_directories(*out_dir.value, error);
    if (error) fail(("--out-dir: cannot create '" + *out_dir.value + "': " + error.message()).c_str());
  }
  const std::string text = io::detail::readTextFile(*markerset.value);
  Report out;
  if (positional.size() > 1) {
    if (io::definesSkeleton(text))
      return solveBatch(a, positional, *out_dir.value,
                        io::parseMarkerSet<RuntimeSkeleton>(text, *markerset.value));
    return solveBatch(a, positional, *out_dir.value, io::parseMarkerSet<Topology>(text, *markerset.value));
  }
  if (io::definesSkeleton(text))
    return solveTake(a, io::parseMarkerSet<RuntimeSkeleton>(text, *markerset.value), out);
  return solveTake(a, io::parseMarkerSet<Topology>(text, *markerset.value), out);
}

}  // namespace kiip::cli
