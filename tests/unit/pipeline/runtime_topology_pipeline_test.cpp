// SPDX-License-Identifier: MIT
// Kiip<UseTopology<RuntimeTopology<...>>>: the whole pipeline on a skeleton given at run
// time, with no allocation from the base-pose search on, and calibrations checked against
// the pipeline's topology.
#include <boost/test/unit_test.hpp>

#include <kiip/io/memory_reader.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/synth/actor.hpp>

#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "print.hpp"

namespace {

using Skeleton = kiip::RuntimeTopology<24, 96, 6>;
using Frame = kiip::MarkerFrame<double, Skeleton::markerCapacity>;
using Pipeline = kiip::Kiip<kiip::UseTopology<Skeleton>, kiip::UseReader<kiip::MemoryReader<Frame>>,
                            kiip::UseLog<kiip::NullLog>, kiip::UseGymCapacity<480>>;

struct Take {
  std::vector<Frame> frames;
  kiip::synth::Actor actor;
  explicit Take(const kiip::synth::ActorOptions& options) : actor(options) {
    kiip::MarkerFrame<double, 62> f;
    for (std::size_t k = 0; k < actor.frameCount(); ++k) {
      actor.frame(k, f);
      Frame wide;
      for (std::size_t m = 0; m < 62; ++m) wide.markers[m] = f.markers[m];
      wide.count = 62;
      wide.time = f.time;
      frames.push_back(wide);
    }
  }
};

kiip::synth::ActorOptions shortActor() {
  kiip::synth::ActorOptions options;
  options.seed = 9;
  options.leadInSeconds = 0.25;
  options.gymSeconds = 8;
  options.performanceSeconds = 3;
  return options;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(runtime_topology_pipeline)

BOOST_AUTO_TEST_CASE(full_body_given_at_run_time_runs_end_to_end_without_allocating) {
  static_assert(Pipeline::runtimeTopology && !Pipeline::canRetarget);
  static_assert(Pipeline::jointCount == 23 && Pipeline::markerCount == 96);
  const Take take(shortActor());
  const Skeleton skeleton = Skeleton::of<kiip::FullBody>();
  auto kiip = std::make_unique<Pipeline>(skeleton, kiip::MemoryReader<Frame>(take.frames));
  BOOST_TEST(kiip->topology().jointCount == 16U);
  std::array<kiip::JointState<double>, Pipeline::jointCount> joints{};
  const kiip::test::AllocationCounter allocations;
  kiip->findBasePose();
  while (!kiip->hasBasePose()) BOOST_TEST_REQUIRE(kiip->update().isOk());
  BOOST_TEST_REQUIRE(kiip->captureGymMotion(6.0, 60.0).isOk());
  while (kiip->getCaptureLength() < 360) BOOST_TEST_REQUIRE(kiip->update().isOk());
  BOOST_TEST_REQUIRE(kiip->processGymMotion().isOk());
  while (!kiip->isGymMotionProcessed()) BOOST_TEST_REQUIRE(kiip->update().isOk());
  int solved = 0;
  double worst = 0.0;
  while (kiip->update().isOk()) {
    if (!kiip->getActorJoints(joints)) continue;
    const auto truth = take.actor.truth<double>(kiip->reader().position() - 1);
    for (std::size_t j = 0; j < 16; ++j) {
      BOOST_TEST_REQUIRE(joints[j].quality == kiip::Quality::Calculated);
      worst = std::max(worst, (joints[j].position - truth.joints[j]).norm());
    }
    for (std::size_t j = 16; j < Pipeline::jointCount; ++j)
      BOOST_TEST_REQUIRE(joints[j].quality == kiip::Quality::NotCalculated);
    ++solved;
  }
  if constexpr (kiip::test::allocationsCounted) BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(kiip->status().code() == kiip::StatusCode::EndOfStream);
  BOOST_TEST(solved > 300);
  BOOST_TEST(worst < 1e-6, "worst joint error " << worst << " m");
  BOOST_TEST(kiip->framesRejected() == 0U);
  BOOST_TEST((kiip->calibration().topology == skeleton));
}

BOOST_AUTO_TEST_CASE(a_calibration_of_another_skeleton_is_refused) {
  const Skeleton skeleton = Skeleton::of<kiip::FullBody>();
  auto kiip = std::make_unique<Pipeline>(skeleton, kiip::MemoryReader<Frame>(std::vector<Frame>{}));
  const kiip::Calibration<double, Skeleton> jig(Skeleton::of<kiip::ArmJig>());
  const kiip::Status s = kiip->useCalibration(jig);
  BOOST_TEST(s.code() == kiip::StatusCode::InvalidInput);
  BOOST_TEST(std::string(s.reason()) ==
             "useCalibration: the calibration is for another topology than the pipeline's");
}

BOOST_AUTO_TEST_CASE(frames_of_another_marker_count_are_rejected) {
  const Take take(shortActor());
  std::vector<Frame> frames(take.frames.begin(), take.frames.begin() + 10);
  for (auto& f : frames) f.count = 61;
  auto kiip = std::make_unique<Pipeline>(Skeleton::of<kiip::FullBody>(),
                                         kiip::MemoryReader<Frame>(frames));
  kiip->findBasePose();
  while (kiip->update().isOk()) {
  }
  BOOST_TEST(!kiip->hasBasePose());
  BOOST_TEST(kiip->framesRejected() == 10U);
}

BOOST_AUTO_TEST_SUITE_END()
