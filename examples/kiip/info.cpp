// SPDX-License-Identifier: MIT
// `kiip info FILE`: what a C3D or TRC file holds, as Kiip reads it: format, rate, frames,
// units, axes (and how Kiip maps them), and every marker with its gaps; for a BVH file, the
// character Kiip would retarget onto: its joints and roles, as a role mapping file.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <kiip/io/c3d.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/retarget/role_detection.hpp>
#include <kiip/retarget/role_map.hpp>

#include "character.hpp"
#include "cli.hpp"

namespace kiip::cli {

const char* const infoHelp =
    "usage: kiip info FILE.(c3d|trc) [--up y|z]\n"
    "       kiip info CHAR.bvh [--roles FILE]\n"
    "\n"
    "Describes a marker file: format, frame rate, frames and duration, units, axes (and\n"
    "how Kiip maps them into its y-up frame), then every marker with its label, the frames\n"
    "it is missing in, its number of gaps and its longest gap.\n"
    "\n"
    "For a BVH file: the character `kiip solve --character` would retarget onto: joints,\n"
    "frames, the roles found from the joint names, and those roles as a role mapping file\n"
    "(lines after 'mapping file:'), ready to edit and give back with --roles.\n"
    "\n"
    "options:\n"
    "  --up y|z   the file's up axis (default: C3D from POINT:Y_SCREEN, z-up without it;\n"
    "             TRC y-up)\n"
    "  --roles FILE  (BVH) the roles from this mapping file instead of from the names\n"
    "  --help     this text\n";

namespace {

int describeCharacter(const std::string& path, const std::optional<std::string>& roles) {
  const io::BvhFile file = io::readBvh(path);
  retarget::Character character =
      retarget::characterFromBvh(file, {.restFrame = -1, .detectRoles = !roles});
  if (roles) retarget::readRoleMap(character, *roles);
  std::printf("file: %s\n", path.c_str());
  std::printf("format: BVH (%zu joints, %zu frames at %g Hz)\n", file.joints.size(), file.frames,
              file.frameTime > 0.0 ? 1.0 / file.frameTime : 0.0);
  const std::string mapping = retarget::formatRoleMap(character);
  std::fputs(retarget::describeRoles(character).c_str(), stdout);
  std::printf("mapping file:\n%s", mapping.c_str());
  return 0;
}

/// Per marker: frames missing, gaps and the longest gap; and frames with every marker,
/// counted frame by frame (a frame: 3 coordinates per marker, NaN where missing).
class MarkerGaps {
 public:
  explicit MarkerGaps(std::size_t markers) : markers_(markers) {}
  /// One frame: valid[m] whether marker m is present.
  void add(const bool* valid) {
    bool every = true;
    for (Marker& m : markers_) {
      if (*valid++) {
        m.run = 0;
        continue;
      }
      every = false;
      ++m.missing;
      if (m.run++ == 0) ++m.gaps;
      m.longest = std::max(m.longest, m.run);
    }
    ++frames_;
    allVisible_ += every ? 1 : 0;
  }
  struct Marker {
    std::size_t missing = 0, gaps = 0, longest = 0, run = 0;
  };
  [[nodiscard]] const std::vector<Marker>& markers() const noexcept { return markers_; }
  [[nodiscard]] std::size_t frames() const noexcept { return frames_; }
  [[nodiscard]] std::size_t allVisible() const noexcept { return allVisible_; }

 private:
  std::vector<Marker> markers_;
  std::size_t frames_ = 0, allVisible_ = 0;
};

void describeMarkers(const InputFile& in, double rate, std::int64_t first_frame,
                     const std::string& units, const std::vector<std::string>& labels,
                     const MarkerGaps& gaps) {
  const std::size_t frames = gaps.frames();
  std::printf("file: %s\n", in.path.c_str());
  if (in.c3d) {
    const io::C3dInfo& c = *in.c3d;
    std::printf("format: C3D (%s processor, %s points, %zu analog channels)\n",
                c.processor.c_str(), c.isFloat ? "float" : "scaled integer", c.analogChannels);
  } else {
    std::printf("format: TRC\n");
  }
  std::printf("rate: %g Hz\n", rate);
  std::printf("frames: %zu (file frame numbers %lld to %lld), %.3f s\n", frames,
              static_cast<long long>(first_frame),
              static_cast<long long>(first_frame + static_cast<std::int64_t>(frames) - 1),
              rate > 0.0 ? static_cast<double>(frames) / rate : 0.0);
  std::printf("units: %s%s\n", units.empty() ? "(none)" : units.c_str(),
              io::MarkerTrajectories::metresPerUnitOf(units) > 0.0
                  ? ""
                  : " (not known to Kiip: solve needs mm, cm or m)");
  if (in.c3d)
    std::printf("screen axes: X_SCREEN %s, Y_SCREEN %s\n",
                in.c3d->xScreen.empty() ? "(none)" : in.c3d->xScreen.c_str(),
                in.c3d->yScreen.empty() ? "(none)" : in.c3d->yScreen.c_str());
  std::printf("axes: %s-up (%s); Kiip reads file (x, y, z) as %s\n",
              std::string(io::toString(in.axes.up)).c_str(), in.axesSource.c_str(),
              in.axes.up == io::UpAxis::Y ? "(x, y, z)" : "(x, z, -y)");
  if (!in.axesNote.empty()) std::printf("warning: %s\n", in.axesNote.c_str());
  if (in.c3d)
    for (const std::string& w : in.c3d->warnings) std::printf("warning: %s\n", w.c_str());

  std::size_t label_width = 5;
  for (const std::string& label : labels) label_width = std::max(label_width, label.size());
  label_width = std::min<std::size_t>(label_width, 40);
  std::printf("markers: %zu\n", labels.size());
  std::printf("  %5s  %-*s %8s %6s %8s\n", "#", static_cast<int>(label_width), "label",
              "missing", "gaps", "longest");
  std::size_t complete = 0;
  for (std::size_t m = 0; m < labels.size(); ++m) {
    const MarkerGaps::Marker& g = gaps.markers()[m];
    if (g.missing == 0) ++complete;
    std::printf("  %5zu  %-*s %8zu %6zu %8zu\n", m + 1, static_cast<int>(label_width),
                labels[m].c_str(), g.missing, g.gaps, g.longest);
  }
  std::printf("markers without gaps: %zu of %zu; frames with every marker: %zu of %zu\n",
              complete, labels.size(), gaps.allVisible(), frames);
}

}  // namespace

int runInfo(int argc, char** argv) {
  std::vector<Option> options{{"up"}, {"roles"}};
  const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
  if (positional.empty()) throw UsageError("no FILE given");
  if (positional.size() > 1) throw UsageError("one FILE only, found '" + positional[1] + "'");
  const Option& roles = option(options, "roles");
  if (extensionOf(positional[0]) == "bvh") {
    if (option(options, "up").given) throw UsageError("--up is for marker files, not BVH");
    return describeCharacter(positional[0], roles.value);
  }
  if (roles.given) throw UsageError("--roles is for a BVH file");
  const std::optional<io::UpAxis> up = upOption(option(options, "up"));
  const std::string ext = extensionOf(positional[0]);
  if (ext == "c3d") {
    // Streamed: the header and parameters, then one pass over the frames in blocks, so
    // the file is never held whole (kiip info on a 14 MB take is a few milliseconds).
    io::C3dStreamReader reader(positional[0]);
    InputFile in;
    in.path = positional[0];
    in.format = "C3D";
    in.c3d = reader.info();
    chooseAxes(in, up);
    const io::C3dInfo& c = reader.info();
    MarkerGaps gaps(c.points);
    // Only which markers are present: the coordinates are never decoded.
    const std::unique_ptr<bool[]> valid = std::make_unique<bool[]>(c.points);
    if (c.points > 0)  // no points: no frames to describe (as readInput's trajectories)
      while (reader.nextValid(std::span<bool>(valid.get(), c.points))) gaps.add(valid.get());
    describeMarkers(in, c.rate, c.firstFrame, c.units, c.labels, gaps);
    return 0;
  }
  const InputFile in = readInput(positional[0], up);
  const io::MarkerTrajectories& t = in.trajectories;
  MarkerGaps gaps(t.markerCount());
  const std::unique_ptr<bool[]> valid = std::make_unique<bool[]>(t.markerCount());
  for (std::size_t f = 0; f < t.frameCount(); ++f) {
    for (std::size_t m = 0; m < t.markerCount(); ++m) valid[m] = t.valid(f, m);
    gaps.add(valid.get());
  }
  describeMarkers(in, t.rate, t.firstFrame, t.units, t.labels, gaps);
  return 0;
}

}  // namespace kiip::cli
