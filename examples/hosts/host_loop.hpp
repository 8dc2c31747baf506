// SPDX-License-Identifier: MIT
// The loop every host example shares: calibrate the synthetic actor through Kiip<>, then
// hand each solved frame to the host's own callback.
#pragma once

#include <kiip/pipeline.hpp>
#include <kiip/synth/synthetic_reader.hpp>

#include <cstdio>

template <class Pipeline, class OnFrame>
int runHost(Pipeline& kiip, OnFrame on_frame) {
  kiip.findBasePose();
  while (!kiip.hasBasePose())
    if (!kiip.update().isOk()) return 1;
  if (!kiip.captureGymMotion(8.0, 60.0).isOk()) return 1;
  while (kiip.getCaptureLength() < 480)
    if (!kiip.update().isOk()) return 1;
  if (!kiip.processGymMotion().isOk()) return 1;
  while (!kiip.isGymMotionProcessed())
    if (!kiip.update().isOk()) return 1;
  int frames = 0;
  while (kiip.update().isOk())
    if (kiip.hasNewActorJoints() && !on_frame(frames++)) return 1;
  std::printf("%d frames solved; status: %.*s\n", frames,
              static_cast<int>(kiip.status().reason().size()), kiip.status().reason().data());
  return frames > 0 ? 0 : 1;
}

inline kiip::synth::ActorOptions exampleActor() {
  kiip::synth::ActorOptions options;
  options.gymSeconds = 10;
  options.performanceSeconds = 4;
  return options;
}
