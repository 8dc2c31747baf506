// SPDX-License-Identifier: MIT
// `kiip calibrate --markerset F TRIAL[:START:END]... --save-calibration OUT.kcal
//                 [--base-pose TRIAL:SECONDS] [--report OUT.json]`:
// calibrates the actor from several trials (a static pose, a hip trial, a knee trial, ...)
// with calibrateTrials: each joint from the trials in which it moves, with its measured
// uncertainty; a joint no trial moves is reported and left uncalibrated. The calibration is
// saved for `kiip solve TAKE --load-calibration OUT.kcal`.
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <kiip/calibration/trials.hpp>
#include <kiip/io/absent_markers.hpp>
#include <kiip/io/calibration_file.hpp>
#include <kiip/io/calibration_report_json.hpp>
#include <kiip/io/detail/text_file.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/rotation/svd.hpp>
#include <kiip/topology/runtime.hpp>
#include <kiip/version.hpp>

#include "cli.hpp"
#include "take_markers.hpp"

namespace kiip::cli {

const char* const calibrateHelp =
    "usage: kiip calibrate --markerset FILE TRIAL[:START:END]... --save-calibration OUT.kcal\n"
    "                      [--base-pose TRIAL:SECONDS] [--report OUT.json] [--up y|z]\n"
    "\n"
    "Calibrates the actor from several trials of one subject (a static pose, a hip trial, a\n"
    "knee trial, ...; .c3d or .trc, each whole or a range START:END in seconds). Every joint\n"
    "is calibrated from the trials in which it moves, with its uncertainty in mm; a joint no\n"
    "trial moves is reported and left uncalibrated (never solved). The templates are refined\n"
    "over every trial. Then 'kiip solve TAKE --markerset FILE --load-calibration OUT.kcal'\n"
    "solves any other take of the subject. A label of the marker set that no trial has (or\n"
    "that is missing in all their frames) is dropped from its limb when the limb keeps 3\n"
    "markers; else the run fails naming the limb.\n"
    "\n"
    "options:\n"
    "  --markerset FILE         which file labels sit on which limb (limb: label ...), and\n"
    "                           the skeleton (joint NAME: PARENT CHILD [hinge]); without\n"
    "                           joint lines FullBody\n"
    "  --save-calibration FILE  where to save the calibration (required)\n"
    "  --base-pose TRIAL:SECONDS  the base pose is the first frame of TRIAL (a static trial)\n"
    "                           at or after SECONDS with every marker visible; TRIAL joins\n"
    "                           the trials when it is not one of them (default: the first\n"
    "                           such frame of the trials, in order)\n"
    "  --report OUT.json        the calibration report as JSON: per joint its centre in each\n"
    "                           limb's frame (the base-pose file's units and axes), rank,\n"
    "                           uncertainty, hinge, range of motion, frames, warnings\n"
    "  --up y|z                 the inputs' up axis (default: C3D from POINT:Y_SCREEN, z-up\n"
    "                           without it; TRC y-up)\n"
    "  --help                   this text\n";

namespace {

/// One TRIAL[:START:END] argument.
struct TrialArg {
  std::string text;  ///< as given
  std::string path;
  bool ranged = false;
  double start = 0.0, end = 0.0;
};

bool isMarkerFile(const std::string& path) {
  const std::string ext = extensionOf(path);
  return ext == "c3d" || ext == "trc";
}

/// PATH or PATH:START:END. A path may hold ':' itself; the range is the last two fields
/// when the path before them is a .c3d or .trc file.
TrialArg parseTrial(const std::string& text) {
  TrialArg t;
  t.text = text;
  t.path = text;
  const std::size_t second = text.rfind(':');
  const std::size_t first = second == std::string::npos || second == 0
                                ? std::string::npos
                                : text.rfind(':', second - 1);
  if (first != std::string::npos && isMarkerFile(text.substr(0, first))) {
    t.path = text.substr(0, first);
    t.ranged = true;
    t.start = parseNumber("'" + text + "': START", text.substr(first + 1, second - first - 1));
    t.end = parseNumber("'" + text + "': END", text.substr(second + 1));
    if (t.start < 0.0) throw UsageError("'" + text + "': START must not be negative");
    if (!(t.end > t.start)) throw UsageError("'" + text + "': END must be after START");
  }
  if (!isMarkerFile(t.path))
    throw UsageError("'" + text + "': a trial must be a .c3d or .trc file, optionally with "
                     ":START:END in seconds");
  return t;
}

struct CalibrateArgs {
  std::vector<TrialArg> trials;
  std::optional<io::UpAxis> up;
  std::optional<std::string> basePosePath;
  double basePoseSeconds = 0.0;
  std::string save;
  std::optional<std::string> report;
};

/// The name of a trial in the report: the file name, with its range.
std::string trialName(const TrialArg& t) {
  const std::size_t slash = t.path.find_last_of("/\\");
  std::string name = slash == std::string::npos ? t.path : t.path.substr(slash + 1);
  if (t.ranged) {
    std::string range;
    appendNumber(range, t.start);
    range += '-';
    appendNumber(range, t.end);
    name += " " + range + " s";
  }
  return name;
}

template <class Topology>
int calibrateTakes(const CalibrateArgs& a, const io::MarkerSet<Topology>& given) {
  using Frame = MarkerFrame<double, TopologyTraitsOf<Topology>::markerCapacity>;
  // Every file once (a file may be given with several ranges), the base-pose trial joining
  // the trials when it is not one of them.
  std::vector<TrialArg> trials = a.trials;
  std::size_t base_trial = 0;
  if (a.basePosePath) {
    base_trial = trials.size();
    for (std::size_t i = 0; i < trials.size(); ++i)
      if (trials[i].path == *a.basePosePath && base_trial == trials.size()) base_trial = i;
    if (base_trial == trials.size()) trials.push_back(parseTrial(*a.basePosePath));
  }
  std::map<std::string, std::unique_ptr<InputFile>> files;
  for (const TrialArg& t : trials)
    if (!files.count(t.path)) {
      auto in = std::make_unique<InputFile>(readInput(t.path, a.up));
      const io::MarkerTrajectories& tr = in->trajectories;
      if (!(tr.rate > 0.0)) fail(("'" + t.path + "' has no frame rate").c_str());
      if (tr.frameCount() == 0) fail(("'" + t.path + "' has no frames").c_str());
      std::printf("trial: %s (%s, %zu frames at %g Hz, %s, %s-up from %s)\n", t.path.c_str(),
                  in->format.c_str(), tr.frameCount(), tr.rate, tr.units.c_str(),
                  std::string(io::toString(in->axes.up)).c_str(), in->axesSource.c_str());
      if (!in->axesNote.empty()) std::printf("warning: %s\n", in->axesNote.c_str());
      files.emplace(t.path, std::move(in));
    }

  // Labels no trial has are dropped; a label only some trials lack is missing in those.
  std::vector<io::AbsentMarker> everywhere;
  bool first_file = true;
  for (const auto& [path, in] : files) {
    const std::vector<io::AbsentMarker> absent = io::absentMarkers(given, in->trajectories);
    if (first_file) {
      everywhere = absent;
    } else {
      std::vector<io::AbsentMarker> both;
      for (const io::AbsentMarker& e : everywhere)
        for (const io::AbsentMarker& b : absent)
          if (e.limb == b.limb && e.marker == b.marker) both.push_back(e);
      everywhere = both;
    }
    first_file = false;
  }
  const io::MarkerSet<Topology> set =
      io::withoutAbsentMarkers(given, everywhere, files.size() == 1 ? "'" + files.begin()->first + "': " : std::string("every trial: "));
  if (!everywhere.empty())
    warnAbsent(given, everywhere, files.size() == 1 ? "'" + files.begin()->first + "': " : "every trial: ",
               "dropped from it");
  const auto& topology = set.topology;
  if constexpr (TopologyTraitsOf<Topology>::isRuntime)
    std::printf("skeleton: %zu limbs, %zu joints, %zu markers, from %s\n", topology.limbCount,
                topology.jointCount, topology.markerCount, set.source.c_str());
  std::map<std::string, std::vector<int>> columns;
  for (const auto& [path, in] : files) {
    const std::vector<io::AbsentMarker> absent = io::absentMarkers(set, in->trajectories);
    const std::string where = "'" + path + "': ";
    columns[path] = io::mapMarkersAllowingAbsent(set, in->trajectories.labels, absent, where, false);
    if (!absent.empty()) warnAbsent(set, absent, where, "missing in every frame of this trial");
  }

  // The frames of each trial (its range), and the base pose.
  std::vector<std::vector<Frame>> frames(trials.size());
  std::vector<std::string> names;
  std::vector<CalibrationTrial<double, TopologyTraitsOf<Topology>::markerCapacity>> spans;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const TrialArg& t = trials[i];
    const InputFile& in = *files.at(t.path);
    const io::MarkerTrajectories& tr = in.trajectories;
    const io::FileCoordinates coords = io::fileCoordinates(tr, in.axes);
    const std::size_t count = tr.frameCount();
    std::size_t begin = 0, end = count;
    if (t.ranged) {
      begin = firstFrameAt(t.start, tr.rate);
      end = std::min(firstFrameAt(t.end, tr.rate), count);
      if (begin >= count)
        fail(("'" + t.text + "': the range starts after the last frame (" +
              std::to_string(static_cast<double>(count - 1) / tr.rate) + " s)")
                 .c_str());
      if (end <= begin) fail(("'" + t.text + "': the range holds no frame").c_str());
    }
    frames[i].resize(end - begin);
    for (std::size_t k = begin; k < end; ++k)
      io::markerFrame(tr, k, std::span<const int>(columns.at(t.path)), coords, frames[i][k - begin]);
    names.push_back(trialName(t));
  }
  for (std::size_t i = 0; i < trials.size(); ++i)
    spans.push_back({std::span<const Frame>(frames[i]), names[i]});

  Frame base;
  bool found = false;
  std::string base_where;
  const std::size_t markers = topology.markerCount;
  if (a.basePosePath) {
    const InputFile& in = *files.at(*a.basePosePath);
    const io::MarkerTrajectories& tr = in.trajectories;
    const io::FileCoordinates coords = io::fileCoordinates(tr, in.axes);
    const std::size_t from = firstFrameAt(a.basePoseSeconds, tr.rate);
    for (std::size_t k = from; k < tr.frameCount() && !found; ++k) {
      io::markerFrame(tr, k, std::span<const int>(columns.at(*a.basePosePath)), coords, base);
      if (isBasePose(base, markers)) {
        found = true;
        char line[64];
        std::snprintf(line, sizeof line, " frame %zu (%g s)", k, static_cast<double>(k) / tr.rate);
        base_where = *a.basePosePath + line;
      }
    }
    if (!found)
      fail(("no base pose: no frame of '" + *a.basePosePath + "' at or after " +
            std::to_string(a.basePoseSeconds) +
            " s has every marker of the marker set visible")
               .c_str());
  } else {
    for (std::size_t i = 0; i < trials.size() && !found; ++i)
      for (std::size_t k = 0; k < frames[i].size() && !found; ++k)
        if (isBasePose(frames[i][k], markers)) {
          base = frames[i][k];
          base_trial = i;
          found = true;
          base_where = names[i] + ", frame " + std::to_string(k) + " of the trial";
        }
    if (!found)
      fail("no base pose: no frame of the trials has every marker of the marker set visible; "
           "give --base-pose STATIC.c3d:SECONDS");
  }
  std::printf("base pose: %s\n", base_where.c_str());

  Calibration<double, Topology> calibration(topology);
  CalibrationReport<Topology> report;
  const auto begin = std::chrono::steady_clock::now();
  const Status status = calibrateTrials<SvdRotation>(
      base, std::span<const CalibrationTrial<double, TopologyTraitsOf<Topology>::markerCapacity>>(spans),
      calibration, report);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  if (!status) fail(("calibration failed: " + std::string(status.reason())).c_str());
  const std::string text = formatTrialsReport(report, spans);
  std::fputs(text.c_str(), stdout);
  std::printf("  calibration time: %.3f ms\n", ms);

  std::string comment = "saved by kiip " + std::to_string(KIIP_VERSION_MAJOR) + "." +
                        std::to_string(KIIP_VERSION_MINOR) + "." +
                        std::to_string(KIIP_VERSION_PATCH) + " calibrate, base pose " +
                        base_where + "\n";
  if (!everywhere.empty()) comment += io::droppedLabelsLine(everywhere) + "\n";
  comment += text;
  io::saveCalibration(a.save, calibration,
                      TopologyTraitsOf<Topology>::isRuntime ? runtimeTopologyName : topologyName,
                      comment);
  std::printf("wrote %s (calibration)\n", a.save.c_str());
  if (a.report) {
    const InputFile& in = *files.at(trials[base_trial].path);
    const io::FileCoordinates coords = io::fileCoordinates(in.trajectories, in.axes);
    io::detail::writeTextFile(*a.report, io::encodeCalibrationReportJson(
                                             calibration, report, coords,
                                             std::span<const std::string>(names)));
    std::printf("wrote %s (report, %s)\n", a.report->c_str(), in.trajectories.units.c_str());
  }
  return 0;
}

}  // namespace

int runCalibrate(int argc, char** argv) {
  std::vector<Option> options{{"markerset"}, {"save-calibration"}, {"base-pose"}, {"report"},
                              {"up"}};
  const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
  const Option& markerset = option(options, "markerset");
  const Option& save = option(options, "save-calibration");
  const Option& base_pose = option(options, "base-pose");
  if (positional.empty()) throw UsageError("no TRIAL file given");
  if (!markerset.value) throw UsageError("--markerset FILE is required");
  if (!save.value) throw UsageError("--save-calibration FILE is required");
  CalibrateArgs a;
  for (const std::string& p : positional) a.trials.push_back(parseTrial(p));
  a.save = *save.value;
  a.report = option(options, "report").value;
  a.up = upOption(option(options, "up"));
  if (base_pose.value) {
    const std::string& v = *base_pose.value;
    const std::size_t colon = v.rfind(':');
    if (colon == std::string::npos || colon == 0)
      throw UsageError("--base-pose: expected TRIAL:SECONDS, found '" + v + "'");
    a.basePosePath = v.substr(0, colon);
    a.basePoseSeconds = parseNumber("--base-pose SECONDS", v.substr(colon + 1));
    if (a.basePoseSeconds < 0.0) throw UsageError("--base-pose: SECONDS must not be negative");
    if (!isMarkerFile(*a.basePosePath))
      throw UsageError("--base-pose: '" + *a.basePosePath + "' must be a .c3d or .trc file");
  }
  // From here on, failures are failed runs (exit 1).
  const std::string text = io::detail::readTextFile(*markerset.value);
  if (io::definesSkeleton(text))
    return calibrateTakes(a, io::parseMarkerSet<RuntimeSkeleton>(text, *markerset.value));
  return calibrateTakes(a, io::parseMarkerSet<Topology>(text, *markerset.value));
}

}  // namespace kiip::cli
