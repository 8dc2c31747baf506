// SPDX-License-Identifier: MIT
// kiip live's solve thread (examples/kiip/live_solve.hpp): its frame path, SolveLoop::process
// (solve, retarget onto a character, marker residuals, hand-over to the publisher's queue),
// allocates nothing once set up, also when the publisher has stopped taking frames (then
// frames are counted as dropped, never waited for), and it solves what the solver solves.
#include <boost/test/unit_test.hpp>

#include <kiip/synth/actor.hpp>
#include <kiip/synth/character.hpp>

#include <memory>
#include <span>

#include "allocation_counter.hpp"
#include "../../../examples/kiip/live_solve.hpp"

namespace live = kiip::cli::live;

BOOST_AUTO_TEST_CASE(the_solve_thread_frame_path_never_allocates_and_never_waits) {
  kiip::synth::Actor actor(kiip::synth::ActorOptions{});
  const auto gym = kiip::synth::gymFrames<double>(actor);
  live::Frame base;
  actor.frame(actor.basePoseFrame(), base);
  auto engine = std::make_unique<live::Engine>();
  BOOST_TEST_REQUIRE(kiip::calibrate<kiip::SvdRotation>(base, std::span<const live::Frame>(gym),
                                                        engine->calibration, engine->report)
                         .isOk());
  engine->generation = 1;
  engine->solver.emplace(engine->calibration);
  const kiip::retarget::Character character =
      kiip::synth::makeCharacter(actor.body(), kiip::synth::unlikeActorSpec()).character;
  engine->retargeter.emplace(character, engine->calibration, kiip::retarget::RetargetOptions{});
  engine->characterPose = engine->retargeter->makePose();
  const kiip::ActorSolver<double, kiip::FullBody, kiip::SvdRotation> reference(engine->calibration);

  live::Shared shared;
  auto queue = std::make_unique<live::PublishQueue>();
  queue->forEachSlot([&](live::LiveFrame& f) { f.character = kiip::retarget::CharacterPose<double>(character.size()); });
  live::SolveLoop loop(shared, *queue, &character, kiip::retarget::RetargetOptions{}, 16);
  loop.useEngine(std::move(engine));

  live::InputFrame in;
  kiip::ActorPose<double, kiip::FullBody> expected;
  std::size_t k = actor.performanceBegin();
  const auto step = [&](bool consume) {
    actor.frame(k, in.frame);
    in.index = static_cast<std::int64_t>(k);
    loop.process(in);
    if (++k >= actor.frameCount()) k = actor.performanceBegin();
    if (!consume) return true;
    live::LiveFrame* out = queue->front();
    if (out == nullptr) return false;
    (void)reference.solve(in.frame, expected);
    bool same = out->solved && out->hasCharacter;
    for (std::size_t j = 0; j < live::J; ++j)
      same = same && out->pose.joints[j].quality == expected.joints[j].quality &&
             (expected.joints[j].quality != kiip::Quality::Calculated ||
              out->pose.joints[j].position == expected.joints[j].position);
    queue->pop();
    return same;
  };
  for (int w = 0; w < 10; ++w) BOOST_TEST(step(true));  // warm-up

  int same = 0;
  const kiip::test::AllocationCounter counter;
  for (int f = 0; f < 1000; ++f) same += step(true) ? 1 : 0;
  // The publisher stops taking frames: the queue fills, then frames are dropped, counted.
  for (int f = 0; f < 400; ++f) step(false);
  const long long allocations = counter.count();
  BOOST_TEST(same == 1000);
  if (kiip::test::allocationsCounted) BOOST_TEST(allocations == 0);
  BOOST_TEST(shared.framesSolved.load() == 1410u);
  BOOST_TEST(shared.framesDropped.load() == 400u - live::publishQueueSize);
  BOOST_TEST(queue->size() == live::publishQueueSize);
}

BOOST_AUTO_TEST_CASE(with_the_causal_filter_the_solve_thread_publishes_filtered_joints_without_allocating) {
  kiip::synth::Actor actor(kiip::synth::ActorOptions{.gymSeconds = 6, .performanceSeconds = 4, .noiseMm = 1.0});
  const auto gym = kiip::synth::gymFrames<double>(actor);
  live::Frame base;
  actor.frame(actor.basePoseFrame(), base);
  auto engine = std::make_unique<live::Engine>();
  BOOST_TEST_REQUIRE(kiip::calibrate<kiip::SvdRotation>(base, std::span<const live::Frame>(gym),
                                                        engine->calibration, engine->report)
                         .isOk());
  engine->generation = 1;
  engine->solver.emplace(engine->calibration);
  const kiip::ActorSolver<double, kiip::FullBody, kiip::SvdRotation> reference(engine->calibration);
  kiip::filter::CausalFilter<double, kiip::FullBody> reference_filter;

  live::Shared shared;
  auto queue = std::make_unique<live::PublishQueue>();
  live::SolveLoop loop(shared, *queue, nullptr, kiip::retarget::RetargetOptions{}, 16);
  loop.useCausalFilter(true);
  loop.useEngine(std::move(engine));

  live::InputFrame in;
  kiip::ActorPose<double, kiip::FullBody> expected, raw;
  int same = 0, filtered = 0, frames = 0;
  long long allocations = 0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k, ++frames) {
    actor.frame(k, in.frame);
    in.index = static_cast<std::int64_t>(k);
    const kiip::test::AllocationCounter counter;
    loop.process(in);
    if (frames >= 10) allocations += counter.count();  // after a warm-up, as above
    live::LiveFrame* out = queue->front();
    BOOST_TEST_REQUIRE(out != nullptr);
    (void)reference.solve(in.frame, expected);
    raw = expected;
    reference_filter.apply(expected);
    bool equal = out->solved;
    bool differs = false;
    for (std::size_t j = 0; j < live::J; ++j) {
      equal = equal && out->pose.joints[j].quality == expected.joints[j].quality &&
              out->pose.joints[j].position == expected.joints[j].position;
      differs = differs || out->pose.joints[j].position != raw.joints[j].position;
    }
    same += equal ? 1 : 0;
    filtered += differs ? 1 : 0;
    queue->pop();
  }
  BOOST_TEST(same == frames);
  BOOST_TEST(filtered == frames - 1);  // the first frame seeds the filter: the raw solve
  if (kiip::test::allocationsCounted) BOOST_TEST(allocations == 0);
}
