// SPDX-License-Identifier: MIT
// An embedded build of Kiip: float, the ArmJig topology, gym storage inside the pipeline
// object (UseGymCapacity), no log, built with -fno-exceptions -fno-rtti. The pipeline lives
// in static storage; after start-up nothing is allocated (tests/unit/runtime proves it).
#include <kiip/pipeline.hpp>
#include <kiip/synth/synthetic_reader.hpp>

#include <algorithm>
#include <cstdio>

namespace {

using Pipeline = kiip::Kiip<kiip::UseScalar<float>, kiip::UseTopology<kiip::ArmJig>,
                            kiip::UseLog<kiip::NullLog>, kiip::UseGymCapacity<900>>;

// Static storage: the gym frames are part of the object (about 900 x 200 bytes).
Pipeline pipeline{kiip::synth::ArmJigReader<float>(/*test=*/1)};

}  // namespace

int main() {
  pipeline.findBasePose();
  while (!pipeline.hasBasePose())
    if (!pipeline.update().isOk()) return 1;
  if (!pipeline.captureGymMotion(12.0, 60.0).isOk()) return 1;
  while (pipeline.getCaptureLength() < 720)
    if (!pipeline.update().isOk()) return 1;
  if (!pipeline.processGymMotion().isOk()) return 1;
  while (!pipeline.isGymMotionProcessed())
    if (!pipeline.update().isOk()) return 1;

  std::array<kiip::UserJoint, 3> joints{};
  const auto& jig = pipeline.reader().test();
  int frames = 0;
  float worst_mm = 0.0f;
  while (pipeline.update().isOk()) {
    if (!pipeline.getActorJoints(joints)) continue;
    ++frames;
    // The reader has just delivered the frame that was solved: compare with its truth.
    const auto truth = jig.truth<float>(pipeline.reader().position() - 1);
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].quality != 0) return 1;
      const kiip::Vec3f solved(joints[j].position[0], joints[j].position[1], joints[j].position[2]);
      worst_mm = std::max(worst_mm, (solved - truth.joints[j]).norm() * 1000.0f);
    }
  }
  std::printf("kiip embedded: ArmJig solved in %d frames, worst joint error %.4f mm\n", frames,
              static_cast<double>(worst_mm));
  return frames > 100 && worst_mm < 0.1f && pipeline.status().code() == kiip::StatusCode::EndOfStream ? 0 : 1;
}
