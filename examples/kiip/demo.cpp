// SPDX-License-Identifier: MIT
// `kiip demo`, the README's main job: a synthetic actor streamed through the Kiip<>
// pipeline end to end (base pose, gym capture, calibration, per-frame solve), the solved
// actor written as BVH, the error of every joint against the actor's ground truth, and the
// actor retargeted onto a character of other proportions (or a character BVH) as BVH.
#include "demo.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <string>
#include <vector>

#include <span>  // before actor_bvh.hpp, which uses it

#include <kiip/io/actor_bvh.hpp>
#include <kiip/io/bvh.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/retarget/character_bvh_writer.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/synth/character.hpp>
#include <kiip/synth/synthetic_reader.hpp>

#include "character.hpp"
#include "cli.hpp"

namespace kiip::cli {

const char* const demoSummary =
    "the main job: synthetic actor -> Kiip<> pipeline -> BVH, error per joint vs the truth,\n"
    "          retargeted onto a character of other proportions";

namespace {

const char* const demoHelp =
    "usage: kiip demo [--seed N] [--height M] [--noise MM] [--dropout P] [--occlusions N]\n"
    "                 [--gym S] [--performance S] [--bvh OUT.bvh] [--async]\n"
    "                 [--character CHAR.bvh [--roles FILE]] [--no-foot-planting]\n"
    "\n"
    "Runs Kiip's synthetic actor (FullBody, 62 markers) through the Kiip<> pipeline as a\n"
    "host would: find the base pose, capture the gym motion, calibrate (the report is\n"
    "printed), solve every frame of the performance, write the solved actor as BVH, and\n"
    "print each joint's error against the actor's ground truth. Then the solved actor is\n"
    "retargeted onto a character of other proportions (0.85x, arms 1.15x, legs 0.9x, an\n"
    "A-pose, three spine joints, forearm roll joints, fingers) or the --character file, and\n"
    "written as kiip_demo_character.bvh next to the actor's BVH, with a summary: joints,\n"
    "roles, root scale, foot contacts, the deepest a foot went below the floor and the\n"
    "furthest a planted foot slid. The actor walks over planted feet, so foot planting has\n"
    "real contacts. No hardware, no files in.\n"
    "\n"
    "options:\n"
    "  --seed N          random seed of the actor (default 1)\n"
    "  --height M        actor height in metres (default 1.75)\n"
    "  --noise MM        Gaussian marker noise, sigma per coordinate (default 1)\n"
    "  --dropout P       probability that a marker is missing in a frame (default 0.02)\n"
    "  --occlusions N    whole-limb occlusions (0.3 s) in the performance (default 2)\n"
    "  --gym S           gym length in seconds (default 20)\n"
    "  --performance S   performance length in seconds (default 10)\n"
    "  --bvh FILE        where to write the solved actor (default kiip_demo.bvh)\n"
    "  --async           run the pipeline on its own thread (the host polls the getters)\n"
    "  --character FILE  retarget onto the character of this BVH file instead (roles found\n"
    "                    from the joint names; the summary's lengths in its units)\n"
    "  --roles FILE      the character's roles from this mapping file (role: bone name)\n"
    "  --no-foot-planting  retarget without foot planting\n"
    "  --help            this text\n"
    "\n"
    "The pipeline logs to kiip.log in the working directory.\n";

using Pipeline = Kiip<>;
using Clock = std::chrono::steady_clock;

struct JointError {
  double sum = 0.0;
  double max = 0.0;
  long calculated = 0;
  long frames = 0;
};

}  // namespace

int runDemo(int argc, char** argv) {
  std::vector<Option> options{{"seed"},        {"height"}, {"noise"}, {"dropout"},
                              {"occlusions"},  {"gym"},    {"performance"}, {"bvh"},
                              {"async", false}, {"character"}, {"roles"},
                              {"no-foot-planting", false}};
  try {
    const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
    if (!positional.empty()) throw UsageError("unexpected argument '" + positional[0] + "'");
  } catch (const HelpRequested&) {
    std::fputs(demoHelp, stdout);
    return 0;
  }
  synth::ActorOptions actor_options;
  actor_options.noiseMm = 1.0;
  actor_options.dropout = 0.02;
  actor_options.occlusions = 2;
  auto number = [&](std::string_view name, double& to, double min, double max) {
    const Option& o = option(options, name);
    if (!o.value) return;
    to = parseNumber("--" + std::string(name), *o.value);
    if (!(to >= min && to <= max))
      throw UsageError("--" + std::string(name) + " must be in [" + std::to_string(min) + ", " +
                       std::to_string(max) + "]");
  };
  if (const Option& seed = option(options, "seed"); seed.value)
    actor_options.seed = parseUnsigned("--seed", *seed.value);
  number("height", actor_options.height, 1.0, 2.5);
  number("noise", actor_options.noiseMm, 0.0, 20.0);
  number("dropout", actor_options.dropout, 0.0, 0.5);
  number("gym", actor_options.gymSeconds, 1.0, 600.0);
  number("performance", actor_options.performanceSeconds, 1.0, 600.0);
  if (const Option& n = option(options, "occlusions"); n.value)
    actor_options.occlusions = static_cast<int>(parseUnsigned("--occlusions", *n.value));
  const std::string bvh_path =
      option(options, "bvh").value.value_or(std::string("kiip_demo.bvh"));
  const bool async = option(options, "async").given;
  const Option& character_file = option(options, "character");
  const Option& roles_file = option(options, "roles");
  const bool foot_planting = !option(options, "no-foot-planting").given;
  if (roles_file.given && !character_file.given)
    throw UsageError("--roles needs --character CHAR.bvh");
  if (character_file.value && extensionOf(*character_file.value) != "bvh")
    throw UsageError("--character: '" + *character_file.value + "' must be a .bvh file");
  // Next to the actor's BVH.
  const std::size_t slash = bvh_path.find_last_of('/');
  const std::string character_bvh_path =
      (slash == std::string::npos ? std::string() : bvh_path.substr(0, slash + 1)) +
      "kiip_demo_character.bvh";
  // A walk over planted feet, so that foot planting has real contacts to hold.
  actor_options.plantedFeet = true;

  // The host's side: one pipeline with every default policy (synthetic actor, FullBody,
  // double, SVD fits, y-up column-vector host, kiip.log).
  // The character first: a bad file fails before the work starts.
  retarget::Character character;
  std::string character_name;
  const bool synthetic_character = !character_file.value;
  if (character_file.value) {
    character = loadCharacter(*character_file.value, roles_file.value);
    character_name = "'" + *character_file.value + "'";
  }
  auto kiip = std::make_unique<Pipeline>(synth::ActorReader<double>(actor_options));
  const synth::Actor& actor = kiip->reader().actor();
  if (synthetic_character) {
    // Visibly other proportions and another rest pose and hierarchy than the actor's.
    character = synth::makeCharacter(actor.body(), synth::unlikeActorSpec()).character;
    character_name = "synthetic (0.85x, arms 1.15x, legs 0.9x, A-pose 40 deg, 3 spine joints, "
                     "forearm rolls, fingers)";
  }
  std::printf("kiip demo: synthetic actor, %.2f m, seed %llu, %.1f mm noise, %.0f %% dropout, "
              "%d occlusions\n",
              actor_options.height, static_cast<unsigned long long>(actor_options.seed),
              actor_options.noiseMm, actor_options.dropout * 100, actor_options.occlusions);
  std::printf("  %zu frames at %.0f Hz: gym %.1f s, performance %.1f s; pipeline %s\n\n",
              actor.frameCount(), actor.rate(), actor_options.gymSeconds,
              actor_options.performanceSeconds, async ? "asynchronous" : "synchronous");

  auto wait = [&](auto done) {
    while (!done()) {
      if (async) {
        if (!kiip->status().isOk()) return false;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      } else if (!kiip->update().isOk()) {
        return false;
      }
    }
    return true;
  };
  auto fail = [&](const char* step) {
    const Status status = kiip->status();
    std::fprintf(stderr, "kiip demo: %s failed: %.*s\n", step,
                 static_cast<int>(status.reason().size()), status.reason().data());
    return 1;
  };

  if (async) kiip->start();
  kiip->findBasePose();
  if (!wait([&] { return kiip->hasBasePose(); })) return fail("the base-pose search");
  const double fps = actor.rate();
  const int gym_frames = static_cast<int>(actor.gymEnd() - actor.gymBegin());
  if (const Status s = kiip->captureGymMotion(gym_frames / fps, fps); !s)
    return fail("the gym capture");
  if (!wait([&] { return kiip->getCaptureLength() == gym_frames && kiip->task() == Task::None; }))
    return fail("the gym capture");
  const auto calibration_start = Clock::now();
  if (const Status s = kiip->processGymMotion(); !s) return fail("calibration");
  if (!wait([&] { return kiip->isGymMotionProcessed(); })) return fail("calibration");
  const double calibration_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - calibration_start).count();
  std::printf("%s", formatReport(kiip->calibrationReport()).c_str());
  std::printf("  (%d frames, %.1f ms)\n\n", gym_frames, calibration_ms);

  io::ActorBvhWriter<double, FullBody> bvh(kiip->calibration(), 1.0 / fps);
  retarget::RetargetOptions retarget_options;
  retarget_options.footPlanting.enabled = foot_planting;
  retarget::Retargeter<double> retargeter(character, kiip->calibration(), retarget_options);
  retarget::CharacterPose<double> character_pose = retargeter.makePose();
  retarget::CharacterBvhWriter character_bvh(character, 1.0 / fps);
  FootFigures feet(character, retarget_options.characterFloorHeight, ankleClearances(retargeter));
  double retarget_seconds = 0.0;
  std::array<JointError, 16> errors{};
  std::array<JointState<double>, 16> joints;
  ActorPose<double, FullBody> pose;
  double solve_seconds = 0.0;
  long solved = 0;
  for (;;) {
    bool fresh = false;
    if (async) {
      if (!kiip->status().isOk() && !kiip->hasNewActorJoints()) break;
      fresh = kiip->hasNewActorJoints();
      if (!fresh) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        continue;
      }
    } else {
      const auto start = Clock::now();
      const Status s = kiip->update();
      solve_seconds += std::chrono::duration<double>(Clock::now() - start).count();
      if (!s) break;
      fresh = kiip->hasNewActorJoints();
    }
    if (!fresh) continue;
    kiip->getActorJoints(joints);
    kiip->getLimbs(pose.limbs);
    pose.joints = joints;
    // The retargeter's foot contacts need the frame's time: in synchronous mode the frame
    // just solved is the one the reader delivered last; asynchronously, the frames the host
    // sees, at the actor's rate.
    pose.time = async ? static_cast<double>(solved) / fps
                      : static_cast<double>(kiip->reader().position() - 1) / fps;
    bvh.addFrame(pose);
    const auto retarget_start = Clock::now();
    retargeter.retarget(pose, character_pose);
    retarget_seconds += std::chrono::duration<double>(Clock::now() - retarget_start).count();
    character_bvh.addFrame(character_pose);
    feet.add(character_pose);
    ++solved;
    // In synchronous mode the frame just solved is the one the reader delivered last.
    if (async) continue;
    const auto truth = actor.truth<double>(kiip->reader().position() - 1);
    for (std::size_t j = 0; j < 16; ++j) {
      JointError& e = errors[j];
      ++e.frames;
      if (joints[j].quality != Quality::Calculated) continue;
      const double mm = (joints[j].position - truth.joints[j]).norm() * 1e3;
      e.sum += mm;
      e.max = std::max(e.max, mm);
      ++e.calculated;
    }
  }
  if (kiip->status().code() != StatusCode::EndOfStream) return fail("the solve");
  kiip->stop();
  io::writeBvh(bvh_path, bvh.take());
  io::writeBvh(character_bvh_path, character_bvh.take());

  std::printf("solved %ld frames", solved);
  if (!async) std::printf(" (%.2f us per frame, reading + solving)", solve_seconds / static_cast<double>(std::max(solved, 1L)) * 1e6);
  std::printf("; BVH written to %s\n\n", bvh_path.c_str());

  printCharacter(character, character_name, retargeter.scale(),
                 synthetic_character ? "m" : "character units");
  std::printf("  retargeted %ld frames (%.2f us per frame); BVH written to %s\n", solved,
              retarget_seconds / static_cast<double>(std::max(solved, 1L)) * 1e6,
              character_bvh_path.c_str());
  if (synthetic_character)
    printFootFigures(feet, foot_planting, 1e3, "mm");
  else
    printFootFigures(feet, foot_planting, 1.0, "character units");
  std::printf("\n");
  if (async) return solved > 0 ? 0 : 1;

  std::printf("  %-20s %10s %10s %10s\n", "joint", "mean mm", "max mm", "solved %");
  double all_sum = 0.0;
  long all_calculated = 0;
  long all_frames = 0;
  for (std::size_t j = 0; j < 16; ++j) {
    const JointError& e = errors[j];
    const std::string_view name = TopologyTraits<FullBody>::jointName(j);
    std::printf("  %-20.*s %10.3f %10.3f %10.1f\n", static_cast<int>(name.size()), name.data(),
                e.calculated ? e.sum / static_cast<double>(e.calculated) : 0.0, e.max,
                e.frames ? 100.0 * static_cast<double>(e.calculated) / static_cast<double>(e.frames) : 0.0);
    all_sum += e.sum;
    all_calculated += e.calculated;
    all_frames += e.frames;
  }
  const double mean = all_calculated ? all_sum / static_cast<double>(all_calculated) : 0.0;
  std::printf("  %-20s %10.3f %10s %10.1f\n", "all joints", mean, "",
              all_frames ? 100.0 * static_cast<double>(all_calculated) / static_cast<double>(all_frames) : 0.0);
  return solved > 0 ? 0 : 1;
}

}  // namespace kiip::cli
