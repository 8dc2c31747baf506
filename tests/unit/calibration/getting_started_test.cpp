// SPDX-License-Identifier: MIT
// docs/getting_started.md's offline block, compiled and run: the block below is the doc's,
// verbatim (the second test checks that), so the page shows code that compiles.
#include <boost/test/unit_test.hpp>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "actor_run.hpp"

namespace {

int runGettingStarted(const std::vector<kiip::MarkerFrame<double, 62>>& gym_frames) {
int solved = 0;
  // --- begin getting_started_offline
using Frame = kiip::MarkerFrame<double, 62>;  // FullBody: 62 markers, metres, y-up
const Frame base_pose = gym_frames.front();   // every marker visible
kiip::Calibration<double, kiip::FullBody> calibration;
kiip::CalibrationReport<kiip::FullBody> report;
const kiip::Status status = kiip::calibrate<kiip::SvdRotation>(
    base_pose, std::span<const Frame>(gym_frames), calibration, report);
if (!status) std::printf("calibration failed: %s\n", std::string(status.reason()).c_str());
const kiip::ActorSolver<double, kiip::FullBody, kiip::SvdRotation> solver(calibration);
kiip::ActorPose<double, kiip::FullBody> pose;
for (const Frame& frame : gym_frames)
  if (solver.solve(frame, pose).isOk() && pose.joints[0].quality == kiip::Quality::Calculated)
    ++solved;
  // --- end getting_started_offline
return solved;  // (at the block's indentation: -Wmisleading-indentation)
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

BOOST_AUTO_TEST_CASE(getting_started_offline_block_compiles_and_solves) {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 6;
  options.performanceSeconds = 1;
  const kiip::synth::Actor actor(options);
  const std::vector<kiip::MarkerFrame<double, 62>> gym = kiip::test::gymFrames<double>(actor);
  BOOST_TEST(runGettingStarted(gym) == static_cast<int>(gym.size()));
}

BOOST_AUTO_TEST_CASE(getting_started_shows_exactly_the_compiled_block) {
  const std::string doc = readFile(std::string(KIIP_SOURCE_DIR) + "/docs/getting_started.md");
  const std::string self =
      readFile(std::string(KIIP_SOURCE_DIR) + "/tests/unit/calibration/getting_started_test.cpp");
  const std::size_t marker = doc.find("<!-- compiled: getting_started_offline -->");
  BOOST_TEST_REQUIRE(marker != std::string::npos);
  const std::size_t open = doc.find("```cpp\n", marker);
  const std::size_t close = doc.find("```\n", open + 7);
  BOOST_TEST_REQUIRE((open != std::string::npos && close != std::string::npos));
  const std::string block = doc.substr(open + 7, close - open - 7);
  const std::size_t begin = self.find("// --- begin getting_started_offline\n");
  const std::size_t end = self.find("  // --- end getting_started_offline");
  BOOST_TEST_REQUIRE((begin != std::string::npos && end != std::string::npos));
  const std::size_t from = begin + std::string("// --- begin getting_started_offline\n").size();
  BOOST_TEST(self.substr(from, end - from) == block);
}
