// SPDX-License-Identifier: MIT
// `kiip synth OUT.(c3d|trc)`: the synthetic actor (kiip/synth/actor.hpp) written as a marker
// file, with its marker set and its ground-truth joint centres, so that every other command
// can be tried, and tested, without capture hardware.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include <kiip/io/c3d.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/io/trc.hpp>
#include <kiip/synth/actor.hpp>

#include "cli.hpp"

namespace kiip::cli {

const char* const synthHelp =
    "usage: kiip synth OUT.(c3d|trc) [--markerset OUT.markers] [--truth OUT.csv]\n"
    "                  [--seed N] [--height M] [--noise MM] [--dropout P] [--occlusions N]\n"
    "                  [--tissue MM] [--gym S] [--performance S] [--rate HZ] [--lead-in S]\n"
    "                  [--realism none|harder]\n"
    "\n"
    "Writes Kiip's synthetic actor (FullBody topology, 62 markers labelled\n"
    "<limb>_<n>, e.g. upper_arm_l_1): a base pose (T-pose, every marker visible), a gym\n"
    "motion that moves every joint, then a walking performance. C3D files are written\n"
    "z-up, TRC files y-up, both in millimetres. The base pose is at --lead-in seconds,\n"
    "the gym runs from there for --gym seconds, the performance follows.\n"
    "\n"
    "options:\n"
    "  --markerset FILE  write the marker set (limb: label label ...) for kiip solve\n"
    "  --truth FILE      write the true joint centres, in the joints CSV layout of\n"
    "                    kiip solve --joints (the output file's axes and millimetres)\n"
    "  --seed N          random seed of the motion and the spoilers (default 1)\n"
    "  --height M        actor height in metres (default 1.75)\n"
    "  --noise MM        Gaussian marker noise, sigma per coordinate (default 0)\n"
    "  --dropout P       probability that a marker is missing in a frame (default 0)\n"
    "  --occlusions N    whole-limb occlusions (0.3 s each) in the performance (default 0)\n"
    "  --tissue MM       soft-tissue wobble of the marker clusters (default 0)\n"
    "  --gym S           gym length in seconds (default 20)\n"
    "  --performance S   performance length in seconds (default 10)\n"
    "  --rate HZ         frame rate (default 120)\n"
    "  --lead-in S       frames before the base pose with a marker hidden (default 0)\n"
    "  --realism R       none (default): the generous actor; harder: issue 12's actor, a\n"
    "                    third of the gym's range, 3-8 cm clusters on 15 mm stand-offs,\n"
    "                    3-marker forearms and shanks (their second marker is in the file\n"
    "                    but missing in every frame; the marker set then carries joint\n"
    "                    lines so that solve drops it), 1.5-3 % left/right asymmetry and a\n"
    "                    3 mm, 1 degree cluster artefact that follows the joints\n"
    "  --help            this text\n";

int runSynth(int argc, char** argv) {
  std::vector<Option> options{{"markerset"}, {"truth"},       {"seed"},  {"height"},
                              {"noise"},     {"dropout"},     {"occlusions"}, {"tissue"},
                              {"gym"},       {"performance"}, {"rate"},  {"lead-in"},
                              {"realism"}};
  const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
  if (positional.empty()) throw UsageError("no output file given");
  if (positional.size() > 1) throw UsageError("one output file only, found '" + positional[1] + "'");
  const std::string out_path = positional[0];
  const std::string ext = extensionOf(out_path);
  if (ext != "c3d" && ext != "trc")
    throw UsageError("'" + out_path + "': the output must be a .c3d or .trc file");

  synth::ActorOptions o;
  auto number = [&](std::string_view name, double& to, double min, bool min_open, double max) {
    const Option& opt = option(options, name);
    if (!opt.value) return;
    const double v = parseNumber("--" + std::string(name), *opt.value);
    if (v < min || (min_open && v == min) || v > max)
      throw UsageError("--" + std::string(name) + ": " + *opt.value + " is out of range");
    to = v;
  };
  if (const Option& seed = option(options, "seed"); seed.value)
    o.seed = parseUnsigned("--seed", *seed.value);
  number("height", o.height, 0.5, false, 3.0);
  number("noise", o.noiseMm, 0.0, false, 1000.0);
  number("dropout", o.dropout, 0.0, false, 0.99);
  number("tissue", o.tissueMm, 0.0, false, 1000.0);
  number("gym", o.gymSeconds, 0.0, true, 36000.0);
  number("performance", o.performanceSeconds, 0.0, false, 36000.0);
  number("rate", o.rate, 0.0, true, 100000.0);
  number("lead-in", o.leadInSeconds, 0.0, false, 36000.0);
  if (const Option& n = option(options, "occlusions"); n.value) {
    const std::uint64_t v = parseUnsigned("--occlusions", *n.value);
    if (v > 100000) throw UsageError("--occlusions: " + *n.value + " is out of range");
    o.occlusions = static_cast<int>(v);
  }

  if (const Option& r = option(options, "realism"); r.value) {
    if (*r.value == "harder")
      o.realism = synth::Realism::harder();
    else if (*r.value != "none")
      throw UsageError("--realism: '" + *r.value + "' is not one of none, harder");
  }

  const synth::Actor actor(o);  // kiip::Error (exit 1) when the knobs do not fit together
  constexpr std::size_t M = synth::Actor::markerCount;
  const io::FileCoordinates coords{{ext == "c3d" ? io::UpAxis::Z : io::UpAxis::Y}, 0.001};
  std::vector<std::string> labels;
  for (std::size_t m = 0; m < M; ++m) labels.emplace_back(synth::Actor::markerLabel(m));

  const std::size_t frames = actor.frameCount();
  std::vector<MarkerFrame<double, M>> marker_frames(frames);
  {
    Progress progress("synth", frames);
    for (std::size_t k = 0; k < frames; ++k) {
      actor.frame(k, marker_frames[k]);
      progress.update(k + 1);
    }
  }
  const io::MarkerTrajectories t = io::trajectoriesFromFrames(
      std::span<const MarkerFrame<double, M>>(marker_frames), labels, coords, actor.rate());
  if (ext == "c3d")
    io::writeC3d(out_path, t);
  else
    io::writeTrc(out_path, t);

  const Option& markerset = option(options, "markerset");
  if (markerset.value) {
    // With markers the actor never shows, the set names its skeleton too (joint lines), so
    // that calibrate and solve drop those labels, as they do for a host's own marker set.
    auto fill = [](auto& set) {
      for (std::size_t l = 0; l < Traits::limbCount; ++l)
        for (int i = 0; i < Traits::limbMarkers[l]; ++i)
          set.labels[l].emplace_back(
              synth::Actor::markerLabel(static_cast<std::size_t>(Traits::markerOffset[l] + i)));
    };
    if (actor.shownMarkerCount() == M) {
      io::MarkerSet<Topology> set;
      fill(set);
      io::writeMarkerSet(*markerset.value, set);
    } else {
      io::MarkerSet<RuntimeSkeleton> set;
      set.topology = RuntimeSkeleton::of<Topology>();
      fill(set);
      io::writeMarkerSet(*markerset.value, set);
    }
  }
  const Option& truth = option(options, "truth");
  if (truth.value) {
    JointsCsv csv(*truth.value);
    for (std::size_t k = 0; k < frames; ++k) {
      const auto state = actor.truth<double>(k);
      csv.beginRow(k, static_cast<double>(k) / actor.rate());
      for (std::size_t j = 0; j < Traits::jointCount; ++j) {
        const Vec3d p = coords.toFile(state.joints[j]);
        csv.joint(&p);
      }
      csv.endRow();
    }
    csv.close();
  }

  const double rate = actor.rate();
  std::printf("wrote %s: %s, %s-up, mm, %zu frames at %g Hz (%.3f s), %zu markers\n",
              out_path.c_str(), ext == "c3d" ? "C3D" : "TRC",
              ext == "c3d" ? "z" : "y", frames, rate, static_cast<double>(frames) / rate, M);
  std::printf("  base pose: frame %zu (%g s)\n", actor.basePoseFrame(),
              static_cast<double>(actor.basePoseFrame()) / rate);
  std::printf("  gym: %g s to %g s (frames %zu to %zu)\n",
              static_cast<double>(actor.gymBegin()) / rate,
              static_cast<double>(actor.gymEnd()) / rate, actor.gymBegin(), actor.gymEnd());
  std::printf("  performance: %g s to %g s (frames %zu to %zu)\n",
              static_cast<double>(actor.performanceBegin()) / rate,
              static_cast<double>(frames) / rate, actor.performanceBegin(), frames);
  std::printf("  seed %llu, height %g m, noise %g mm, dropout %g, occlusions %d, tissue %g mm\n",
              static_cast<unsigned long long>(o.seed), o.height, o.noiseMm, o.dropout,
              o.occlusions, o.tissueMm);
  if (o.realism.gymRangeScale != 1.0 || o.realism.clusters() || o.realism.threeMarkerLimbs != 0 ||
      o.realism.asymmetry != 0.0)
    std::printf("  realism harder: gym range x%.3f, %g-%g mm clusters on %g mm stand-offs, %zu "
                "markers never shown, asymmetry %g, artefact %g mm / %g deg\n",
                o.realism.gymRangeScale, o.realism.clusterMinMm, o.realism.clusterMaxMm,
                o.realism.standoffMm, M - actor.shownMarkerCount(), o.realism.asymmetry,
                o.realism.artefactMm, o.realism.artefactDeg);
  if (markerset.value) std::printf("wrote %s (marker set)\n", markerset.value->c_str());
  if (truth.value) std::printf("wrote %s (true joint centres)\n", truth.value->c_str());
  std::printf("next: kiip solve %s --markerset %s --gym %g:%g --joints joints.csv --bvh take.bvh\n",
              out_path.c_str(), markerset.value ? markerset.value->c_str() : "MARKERS",
              static_cast<double>(actor.gymBegin()) / rate,
              static_cast<double>(actor.gymEnd()) / rate);
  return 0;
}

}  // namespace kiip::cli
