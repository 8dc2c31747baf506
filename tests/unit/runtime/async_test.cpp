// SPDX-License-Identifier: MIT
// The asynchronous runner: getters never block and never see a torn frame while a reader
// hammers at full speed (run under ThreadSanitizer in CI); start/stop/destruction; and the
// embedded configuration's whole synchronous loop without a heap allocation.
#include <boost/test/unit_test.hpp>

#include <kiip/io/memory_reader.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/synthetic_reader.hpp>

#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <thread>

#include "allocation_counter.hpp"
#include "print.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <class Done>
bool waitFor(Done done, std::chrono::seconds limit = std::chrono::seconds(120)) {
  const auto until = Clock::now() + limit;
  while (!done()) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return true;
}

kiip::synth::ActorOptions actorOptions() {
  kiip::synth::ActorOptions options;
  options.seed = 9;
  options.gymSeconds = 6;
  options.performanceSeconds = 120;
  return options;
}

/// The synthetic actor at full speed, but held at a frame until the host lets it go on, so
/// the set-up requests land on the frames they are meant for however the threads are
/// scheduled. Once released, it hammers as fast as it is polled.
class GatedActorReader {
 public:
  using Frame = kiip::MarkerFrame<double, 62>;
  explicit GatedActorReader(const kiip::synth::ActorOptions& options) : actor_(options) {}
  kiip::ReadResult poll(Frame& frame) noexcept {
    if (next_ >= actor_.frameCount()) return kiip::ReadResult::End;
    if (next_ >= open_until_.load(std::memory_order_acquire)) return kiip::ReadResult::NoData;
    actor_.frame(next_++, frame);
    return kiip::ReadResult::Frame;
  }
  [[nodiscard]] std::string_view error() const noexcept { return {}; }
  void openUntil(std::size_t frame) noexcept { open_until_.store(frame, std::memory_order_release); }
  [[nodiscard]] const kiip::synth::Actor& actor() const noexcept { return actor_; }

 private:
  kiip::synth::Actor actor_;
  std::size_t next_ = 0;
  std::atomic<std::size_t> open_until_{0};
};

}  // namespace

BOOST_AUTO_TEST_CASE(the_asynchronous_runner_never_tears_a_frame) {
  // Frames as fast as the reader can give them; the host checks that every joint array it
  // reads is the solution of one single frame (all 16 joints against one frame's truth).
  using Pipeline = kiip::Kiip<kiip::UseReader<GatedActorReader>, kiip::UseLog<kiip::NullLog>>;
  auto kiip = std::make_unique<Pipeline>(std::in_place, actorOptions());
  GatedActorReader& reader = kiip->reader();
  const std::size_t gym_begin = reader.actor().gymBegin();
  const kiip::synth::Actor truth_actor(actorOptions());
  std::vector<std::array<kiip::Vec3d, 16>> truth(truth_actor.frameCount());
  for (std::size_t k = 0; k < truth.size(); ++k) truth[k] = truth_actor.truth<double>(k).joints;

  kiip->start();
  BOOST_TEST(kiip->running());
  BOOST_TEST(kiip->update().code() == kiip::StatusCode::Busy);  // one driver at a time
  kiip->findBasePose();
  reader.openUntil(gym_begin + 1);  // up to the base pose
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip->hasBasePose(); }));
  BOOST_TEST_REQUIRE(kiip->captureGymMotion(4.0, 60.0).isOk());
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip->task() == kiip::Task::CaptureGymMotion; }));
  reader.openUntil(reader.actor().gymEnd());  // the gym: 6 s at 120 Hz, 4 s of it sampled
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip->getCaptureLength() == 240; }));
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip->task() == kiip::Task::None; }));
  BOOST_TEST_REQUIRE(kiip->processGymMotion().isOk());
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip->isGymMotionProcessed(); }));
  BOOST_TEST(kiip->task() == kiip::Task::ProcessMotion);
  reader.openUntil(std::numeric_limits<std::size_t>::max());  // now as fast as polled

  std::array<kiip::JointState<double>, 16> joints;
  std::array<kiip::LimbState<double>, 17> limbs;
  kiip::MarkerFrame<double, 62> markers;
  long reads = 0;
  long torn = 0;
  std::size_t last_frame = 0;
  bool monotonic = true;
  while (kiip->status().isOk()) {
    if (!kiip->hasNewActorJoints()) continue;
    kiip->getActorJoints(joints);
    kiip->getLimbs(limbs);
    kiip->getMarkers(markers);
    // Which frame is this? The first one, from the last frame read on, whose truth matches
    // all 16 joints (one joint alone is ambiguous: the waist stands still in parts of the
    // gym). A torn set matches no frame; a stale one only a frame before the last.
    auto matches = [&](std::size_t k) {
      for (std::size_t j = 0; j < 16; ++j)
        if ((truth[k][j] - joints[j].position).norm() > 1e-7) return false;
      return true;
    };
    std::size_t k = last_frame;
    while (k < truth.size() && !matches(k)) ++k;
    if (k == truth.size()) {
      std::size_t earlier = 0;
      while (earlier < last_frame && !matches(earlier)) ++earlier;
      if (earlier < last_frame)
        monotonic = false;
      else
        ++torn;
      continue;
    }
    last_frame = k;
    ++reads;
  }
  BOOST_TEST(kiip->status().code() == kiip::StatusCode::EndOfStream);
  BOOST_TEST(torn == 0);
  BOOST_TEST(monotonic);
  BOOST_TEST(reads > 10);
  BOOST_TEST_MESSAGE("host read " << reads << " consistent joint sets");
  kiip.reset();  // the destructor stops and joins
}

BOOST_AUTO_TEST_CASE(stop_and_start_again) {
  using Frame = kiip::MarkerFrame<double, 62>;
  const kiip::synth::Actor actor(actorOptions());
  std::vector<Frame> frames(600);
  for (std::size_t k = 0; k < frames.size(); ++k) actor.frame(k, frames[k]);
  kiip::Kiip<kiip::UseLog<kiip::NullLog>, kiip::UseReader<kiip::MemoryReader<Frame>>> kiip{
      kiip::MemoryReader<Frame>(frames, 600.0)};  // paced: one second of frames
  kiip.start();
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip.framesRead() > 10; }));
  kiip.stop();
  BOOST_TEST(!kiip.running());
  const auto read = kiip.framesRead();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  BOOST_TEST(kiip.framesRead() == read);  // really stopped
  kiip.start();
  BOOST_TEST_REQUIRE(waitFor([&] { return kiip.status().code() == kiip::StatusCode::EndOfStream; }));
  BOOST_TEST(kiip.framesRead() == 600U);
}

BOOST_AUTO_TEST_CASE(the_embedded_loop_never_allocates_after_construction) {
  // The embedded configuration: float, ArmJig, null log, gym storage inside the object.
  using Embedded = kiip::Kiip<kiip::UseScalar<float>, kiip::UseTopology<kiip::ArmJig>,
                              kiip::UseLog<kiip::NullLog>, kiip::UseGymCapacity<1200>>;
  auto kiip = std::make_unique<Embedded>(kiip::synth::ArmJigReader<float>(1));
  std::array<kiip::UserJoint, 3> joints{};
  const kiip::test::AllocationCounter allocations;
  kiip->findBasePose();
  while (!kiip->hasBasePose()) kiip->update();
  BOOST_TEST_REQUIRE(kiip->captureGymMotion(10.0, 60.0).isOk());
  while (kiip->getCaptureLength() < 600) BOOST_TEST_REQUIRE(kiip->update().isOk());
  BOOST_TEST_REQUIRE(kiip->processGymMotion().isOk());
  while (!kiip->isGymMotionProcessed()) BOOST_TEST_REQUIRE(kiip->update().isOk());
  int solved = 0;
  while (kiip->update().isOk())
    if (kiip->getActorJoints(joints)) ++solved;
  BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(solved > 100);
  BOOST_TEST(joints[1].quality == 0);
  BOOST_TEST(kiip->status().code() == kiip::StatusCode::EndOfStream);
}
