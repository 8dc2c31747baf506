// SPDX-License-Identifier: MIT
// An embedded-style host with its own reader (frames pushed by an acquisition interrupt into
// a single-slot mailbox), built from kiip/pipeline.hpp alone: it must compile without the
// synthetic actor, which the pipeline only declares. Part of the header checks
// (KIIP_HEADER_TESTS); docs/performance.md times its compilation.
#include <kiip/pipeline.hpp>

#include <array>
#include <atomic>
#include <cstdio>
#include <string_view>

namespace {

using Frame = kiip::MarkerFrame<float, kiip::TopologyTraits<kiip::ArmJig>::markerCount>;

/// The interrupt writes `slot` and raises `full`; poll() takes the frame when there is one.
class MailboxReader {
 public:
  kiip::ReadResult poll(Frame& frame) noexcept {
    if (!full.load(std::memory_order_acquire)) return kiip::ReadResult::NoData;
    frame = slot;
    full.store(false, std::memory_order_release);
    return kiip::ReadResult::Frame;
  }
  [[nodiscard]] std::string_view error() const noexcept { return {}; }

  Frame slot{};
  std::atomic<bool> full{false};
};

using Pipeline = kiip::Kiip<kiip::UseReader<MailboxReader>, kiip::UseScalar<float>,
                            kiip::UseTopology<kiip::ArmJig>, kiip::UseLog<kiip::NullLog>,
                            kiip::UseGymCapacity<900>>;

// The pipeline compiled here without the actor: its definition must not have come along.
static_assert(!kiip::detail::CompleteType<kiip::synth::ActorReader<float>>,
              "kiip/pipeline.hpp must not define the synthetic actor");

Pipeline pipeline;

}  // namespace

int pipelineOwnReaderMain() {
  pipeline.findBasePose();
  while (!pipeline.hasBasePose())
    if (!pipeline.update().isOk()) return 1;
  if (!pipeline.captureGymMotion(12.0, 60.0).isOk()) return 1;
  while (pipeline.getCaptureLength() < 720)
    if (!pipeline.update().isOk()) return 1;
  if (!pipeline.processGymMotion().isOk()) return 1;
  while (!pipeline.isGymMotionProcessed())
    if (!pipeline.update().isOk()) return 1;
  std::array<kiip::UserJoint, Pipeline::jointCount> joints{};
  int frames = 0;
  while (pipeline.update().isOk())
    if (pipeline.getActorJoints(joints)) ++frames;
  std::printf("%d frames solved\n", frames);
  return frames > 0 ? 0 : 1;
}
