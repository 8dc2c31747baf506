// SPDX-License-Identifier: MIT
// Kiip<>::setCausalFilter: off by default; on, the published joints are the filtered ones
// (closer to the truth than the raw pipeline's on the same noisy actor, none filled in or
// lost), and it is set-up only.
#include <boost/test/unit_test.hpp>

#include <kiip/kiip.hpp>

#include <array>
#include <cmath>

#include "print.hpp"

namespace {

using ActorReader = kiip::synth::ActorReader<double>;
using Pipeline = kiip::Kiip<kiip::UseLog<kiip::NullLog>>;

kiip::synth::ActorOptions noisyActor() {
  return {.seed = 3, .gymSeconds = 8, .performanceSeconds = 4, .noiseMm = 1.0};
}

void calibrate(Pipeline& kiip) {
  kiip.findBasePose();
  for (int i = 0; i < 1000 && !kiip.hasBasePose(); ++i) BOOST_TEST_REQUIRE(kiip.update().isOk());
  BOOST_TEST_REQUIRE(kiip.captureGymMotion(6.0, 60.0).isOk());
  for (int i = 0; i < 2000 && kiip.getCaptureLength() < 360; ++i) BOOST_TEST_REQUIRE(kiip.update().isOk());
  BOOST_TEST_REQUIRE(kiip.processGymMotion().isOk());
  for (int i = 0; i < 10 && !kiip.isGymMotionProcessed(); ++i) BOOST_TEST_REQUIRE(kiip.update().isOk());
  BOOST_TEST_REQUIRE(kiip.isGymMotionProcessed());
}

struct WalkError {
  double meanMm = 0;
  long calculated = 0;
};

WalkError runWalk(Pipeline& kiip) {
  const auto& actor = kiip.reader().actor();
  std::array<kiip::JointState<double>, 16> joints;
  WalkError e;
  double sum = 0;
  while (kiip.update().isOk()) {
    if (!kiip.getActorJoints(joints)) continue;
    const auto truth = actor.truth<double>(kiip.reader().position() - 1);
    if (truth.segment != kiip::synth::Segment::Performance) continue;
    for (std::size_t j = 0; j < 16; ++j) {
      if (joints[j].quality != kiip::Quality::Calculated) continue;
      sum += (joints[j].position - truth.joints[j]).norm() * 1e3;
      ++e.calculated;
    }
  }
  e.meanMm = e.calculated > 0 ? sum / static_cast<double>(e.calculated) : 0.0;
  return e;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_pipeline_publishes_filtered_joints_when_asked) {
  Pipeline raw{ActorReader(noisyActor())};
  Pipeline filtered{ActorReader(noisyActor())};
  BOOST_TEST_REQUIRE(filtered.setCausalFilter(true).isOk());
  const kiip::Status refused = filtered.setCausalFilter(true, {.relative = {.measurementMm = -1.0}});
  BOOST_TEST(refused.code() == kiip::StatusCode::InvalidInput);  // and the filter stays on
  calibrate(raw);
  calibrate(filtered);
  BOOST_TEST(filtered.setCausalFilter(false).code() == kiip::StatusCode::Busy);
  const WalkError r = runWalk(raw);
  const WalkError f = runWalk(filtered);
  BOOST_TEST_MESSAGE("Kiip<> on the walk (seed 3, 1.75 m, 1 mm noise, 120 Hz, 4 s): raw "
                     << r.meanMm << " mm, setCausalFilter(true) " << f.meanMm << " mm mean");
  BOOST_TEST(f.calculated == r.calculated);
  BOOST_TEST(r.calculated == 16L * 480L);
  BOOST_TEST(f.meanMm < 0.9 * r.meanMm);
}
