// SPDX-License-Identifier: MIT
// `kiip solve INPUT --markerset FILE (--gym START:END | --load-calibration FILE)`:
// calibrates from a gym range of the take (or loads a saved calibration), solves every
// frame, prints the calibration report and a summary, and writes joints CSV, BVH and the
// calibration file on request. With --character CHAR.bvh the BVH is that character,
// retargeted from the solved actor, instead of the actor's skeleton.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/calibration/report.hpp>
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
    "\n"
    "Calibrates the actor from a gym range of the take, or loads a saved calibration, then\n"
    "solves every frame. Prints the calibration report and a summary: frames solved, joint\n"
    "coverage, calibration time, solve time per frame. The skeleton is the marker set's own\n"
    "when it has 'joint NAME: PARENT CHILD' lines (any limbs, 3 or more markers each; see\n"
    "docs/formats.md), else FullBody (17 limbs, 16 joints, 62 markers).\n"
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
    "  --character CHAR.bvh     retarget the solved actor (FullBody only) onto the character of this BVH\n"
    "                           file (its hierarchy, rest pose from the offsets) and write\n"
    "                           the character to --bvh (y-up, the character's units); the\n"
    "                           roles found from the joint names and the root scale are\n"
    "                           printed\n"
    "  --roles FILE             the character's roles from this mapping file (role: bone\n"
    "                           name per line; see docs/formats.md) instead of from names\n"
    "  --no-foot-planting       retarget without foot planting (feet neither pinned nor\n"
    "                           kept above the floor)\n"
    "  --help                   this text\n";

namespace {

template <class Topology>
using FrameOf = MarkerFrame<double, TopologyTraitsOf<Topology>::markerCapacity>;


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

/// What --character asks for.
struct CharacterTarget {
  std::string path;
  retarget::Character character;
  bool footPlanting = true;
};

template <class Rotation, class Topology>
void solveAll(const Setup<Topology>& s, const std::string& rotation_name, const Option& joints,
              const Option& bvh, const std::optional<CharacterTarget>& target) {
  const io::MarkerTrajectories& t = s.in.trajectories;
  const std::size_t frames = t.frameCount();
  const auto& topology = s.calibration.topology;
  const std::size_t J = topology.jointCount;
  const ActorSolver<double, Topology, Rotation> solver(s.calibration);
  ActorPose<double, Topology> pose;
  FrameOf<Topology> frame;
  std::optional<JointsCsv> csv;
  if (joints.value) {
    std::vector<std::string_view> names;
    for (std::size_t j = 0; j < J; ++j) names.push_back(topology.jointName(j));
    csv.emplace(*joints.value, names);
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
    std::fflush(stdout);
  }

  std::vector<std::size_t> calculated(J, 0);
  std::size_t any = 0, every = 0, failed = 0;
  double solve_seconds = 0.0;
  Progress progress("solve", frames);
  for (std::size_t k = 0; k < frames; ++k) {
    io::markerFrame(t, k, std::span<const int>(s.columns), s.coords, frame);
    const auto begin = std::chrono::steady_clock::now();
    const Status status = solver.solve(frame, pose);
    solve_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (!status) ++failed;
    std::size_t n = 0;
    for (std::size_t j = 0; j < J; ++j)
      if (pose.joints[j].quality == Quality::Calculated) {
        ++calculated[j];
        ++n;
      }
    any += n > 0 ? 1 : 0;
    every += n == J ? 1 : 0;
    if (csv) {
      csv->beginRow(k, frame.time);
      for (std::size_t j = 0; j < J; ++j) {
        if (pose.joints[j].quality != Quality::Calculated) {
          csv->joint(nullptr);
          continue;
        }
        const Vec3d p = s.coords.toFile(pose.joints[j].position);
        csv->joint(&p);
      }
      csv->endRow();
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
    progress.update(k + 1);
  }
  progress.finish();
  if (csv) csv->close();
  if (bvh_writer) io::writeBvh(*bvh.value, bvh_writer->file());
  if (character_writer) io::writeBvh(*bvh.value, character_writer->file());

  std::size_t total = 0;
  for (std::size_t c : calculated) total += c;
  const double joint_frames = static_cast<double>(frames * J);
  std::printf("solve: %zu frames, rotation %s\n", frames, rotation_name.c_str());
  std::printf("  frames solved: %zu of %zu (every joint calculated: %zu)\n", any, frames, every);
  if (failed > 0) std::printf("  frames rejected by the solver: %zu\n", failed);
  std::printf("  joint coverage: %.2f%% (%zu of %zu joint-frames)\n",
              joint_frames > 0 ? 100.0 * static_cast<double>(total) / joint_frames : 0.0, total,
              frames * J);
  for (std::size_t j = 0; j < J; ++j)
    if (calculated[j] < frames) {
      const std::string_view name = topology.jointName(j);
      std::printf("    %-20.*s %6.2f%%\n", static_cast<int>(name.size()), name.data(),
                  100.0 * static_cast<double>(calculated[j]) / static_cast<double>(frames));
    }
  if (s.calibrated)
    std::printf("  calibration time: %.3f ms\n", s.calibrationMs);
  std::printf("  solve time: %.3f us per frame\n",
              frames > 0 ? solve_seconds * 1e6 / static_cast<double>(frames) : 0.0);
  if (feet) {
    std::printf("retarget: %zu frames onto %zu character joints, %.3f us per frame\n", frames,
                target->character.size(),
                frames > 0 ? retarget_seconds * 1e6 / static_cast<double>(frames) : 0.0);
    printFootFigures(*feet, target->footPlanting, 1.0, "character units");
  }
  if (joints.value) std::printf("wrote %s (joints)\n", joints.value->c_str());
  if (bvh.value && target)
    std::printf("wrote %s (character BVH, %zu joints, y-up, the character's units)\n",
                bvh.value->c_str(), target->character.size());
  else if (bvh.value)
    std::printf("wrote %s (BVH, y-up, %s)\n", bvh.value->c_str(), t.units.c_str());
}

/// The parsed command line of `kiip solve`.
struct SolveArgs {
  std::string input;
  std::optional<io::UpAxis> up;
  GymRange range;
  double basePoseSeconds = -1.0;
  std::string rotation = "svd";
  Option gym, load, save, joints, bvh, character, roles, noPlanting;
};

/// The run after the command line: failures are failed runs (exit 1).
template <class Topology>
int solveTake(const SolveArgs& a, const io::MarkerSet<Topology>& given) {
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
  std::printf("input: %s (%s, %zu frames at %g Hz, %s, %s-up from %s)\n", s.in.path.c_str(),
              s.in.format.c_str(), frames, t.rate, t.units.c_str(),
              std::string(io::toString(s.in.axes.up)).c_str(), s.in.axesSource.c_str());
  if (!s.in.axesNote.empty()) std::printf("warning: %s\n", s.in.axesNote.c_str());
  if constexpr (TopologyTraitsOf<Topology>::isRuntime) {
    const auto& topology = set.topology;
    std::printf("skeleton: %zu limbs, %zu joints, %zu markers, from %s\n", topology.limbCount,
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
    std::printf("calibration: gym %g s to %g s (frames %zu to %zu), base pose frame %zu (%g s)\n",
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
    std::fputs(formatReport(s.report).c_str(), stdout);
  } else {
    if constexpr (TopologyTraitsOf<Topology>::isRuntime)
      s.calibration =
          io::loadCalibration<double, Topology>(*a.load.value, set.topology, runtimeTopologyName);
    else
      s.calibration = io::loadCalibration<double, Topology>(*a.load.value, topologyName);
    std::printf("calibration: loaded from %s\n", a.load.value->c_str());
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
    std::printf("wrote %s (calibration)\n", a.save.value->c_str());
  }

  std::fflush(stdout);
  if (a.rotation == "svd")
    solveAll<SvdRotation>(s, a.rotation, a.joints, a.bvh, target);
  else
    solveAll<TriangleRotation>(s, a.rotation, a.joints, a.bvh, target);
  return 0;
}


}  // namespace

int runSolve(int argc, char** argv) {
  std::vector<Option> options{{"markerset"}, {"gym"},  {"load-calibration"}, {"base-pose"},
                              {"joints"},    {"bvh"},  {"save-calibration"}, {"rotation"},
                              {"up"},        {"character"}, {"roles"},
                              {"no-foot-planting", false}};
  const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
  if (positional.empty()) throw UsageError("no INPUT file given");
  if (positional.size() > 1) throw UsageError("one INPUT file only, found '" + positional[1] + "'");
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
  if (extensionOf(positional[0]) != "c3d" && extensionOf(positional[0]) != "trc")
    throw UsageError("'" + positional[0] + "': the input must be a .c3d or .trc file");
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
  a.character = character;
  a.roles = roles;
  a.noPlanting = no_planting;

  // From here on, failures are failed runs (exit 1). A marker set with joint lines is its
  // own skeleton; one without is FullBody's.
  const std::string text = io::detail::readTextFile(*markerset.value);
  if (io::definesSkeleton(text))
    return solveTake(a, io::parseMarkerSet<RuntimeSkeleton>(text, *markerset.value));
  return solveTake(a, io::parseMarkerSet<Topology>(text, *markerset.value));
}

}  // namespace kiip::cli
