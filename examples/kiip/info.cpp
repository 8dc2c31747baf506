// SPDX-License-Identifier: MIT
// `kiip info FILE`: what a C3D or TRC file holds, as Kiip reads it: format, rate, frames,
// units, axes (and how Kiip maps them), and every marker with its gaps; for a BVH file, the
// character Kiip would retarget onto: its joints and roles, as a role mapping file.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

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
  const InputFile in = readInput(positional[0], upOption(option(options, "up")));
  const io::MarkerTrajectories& t = in.trajectories;
  const std::size_t frames = t.frameCount();

  std::printf("file: %s\n", in.path.c_str());
  if (in.c3d) {
    const io::C3dInfo& c = *in.c3d;
    std::printf("format: C3D (%s processor, %s points, %zu analog channels)\n",
                c.processor.c_str(), c.isFloat ? "float" : "scaled integer", c.analogChannels);
  } else {
    std::printf("format: TRC\n");
  }
  std::printf("rate: %g Hz\n", t.rate);
  std::printf("frames: %zu (file frame numbers %lld to %lld), %.3f s\n", frames,
              static_cast<long long>(t.firstFrame),
              static_cast<long long>(t.firstFrame + static_cast<std::int64_t>(frames) - 1),
              t.rate > 0.0 ? static_cast<double>(frames) / t.rate : 0.0);
  std::printf("units: %s%s\n", t.units.empty() ? "(none)" : t.units.c_str(),
              t.metresPerUnit() > 0.0 ? "" : " (not known to Kiip: solve needs mm, cm or m)");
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
  for (const std::string& label : t.labels) label_width = std::max(label_width, label.size());
  label_width = std::min<std::size_t>(label_width, 40);
  std::printf("markers: %zu\n", t.markerCount());
  std::printf("  %5s  %-*s %8s %6s %8s\n", "#", static_cast<int>(label_width), "label",
              "missing", "gaps", "longest");
  std::size_t complete = 0;
  for (std::size_t m = 0; m < t.markerCount(); ++m) {
    std::size_t missing = 0, gaps = 0, longest = 0, run = 0;
    for (std::size_t f = 0; f < frames; ++f) {
      if (t.valid(f, m)) {
        run = 0;
        continue;
      }
      ++missing;
      if (run++ == 0) ++gaps;
      longest = std::max(longest, run);
    }
    if (missing == 0) ++complete;
    std::printf("  %5zu  %-*s %8zu %6zu %8zu\n", m + 1, static_cast<int>(label_width),
                t.labels[m].c_str(), missing, gaps, longest);
  }
  std::size_t all_visible = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    bool every = true;
    for (std::size_t m = 0; m < t.markerCount() && every; ++m) every = t.valid(f, m);
    all_visible += every ? 1 : 0;
  }
  std::printf("markers without gaps: %zu of %zu; frames with every marker: %zu of %zu\n",
              complete, t.markerCount(), all_visible, frames);
  return 0;
}

}  // namespace kiip::cli
