// SPDX-License-Identifier: MIT
// The synthetic actor as a host sees it (synth::shownTopology): a calibration from its base
// pose and gym through the markers it shows, for the tests that calibrate the harder actor.
#pragma once

#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <span>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/shown_markers.hpp>

namespace kiip::test {

using ShownFrame = MarkerFrame<double, synth::ShownTopology::markerCapacity>;

/// The harder actor (synth::Realism::harder()) at 1 mm noise without its soft-tissue
/// artefact: the tests that compare against a noise-only model (the information limit) or
/// against the true centres use it.
inline synth::ActorOptions harderWithoutArtefact(std::uint64_t seed, double gym_seconds,
                                                 double performance_seconds) {
  synth::ActorOptions o;
  o.seed = seed;
  o.noiseMm = 1.0;
  o.gymSeconds = gym_seconds;
  o.performanceSeconds = performance_seconds;
  o.realism = synth::Realism::harder();
  o.realism.artefactMm = 0.0;
  o.realism.artefactDeg = 0.0;
  return o;
}

/// `actor`'s base pose and gym through the markers it shows.
inline void shownBaseAndGym(const synth::Actor& actor, ShownFrame& base, std::vector<ShownFrame>& gym) {
  MarkerFrame<double, 62> full;
  actor.frame(actor.basePoseFrame(), full);
  synth::shownFrame(actor, full, base);
  gym.resize(actor.gymEnd() - actor.gymBegin());
  for (std::size_t k = 0; k < gym.size(); ++k) {
    actor.frame(actor.gymBegin() + k, full);
    synth::shownFrame(actor, full, gym[k]);
  }
}

/// `actor` calibrated on its base pose and gym through the markers it shows; a calibration
/// that fails fails the test.
template <class Rotation = SvdRotation>
Calibration<double, synth::ShownTopology> calibrateShown(const synth::Actor& actor,
                                                         const CalibrationOptions& options = {}) {
  ShownFrame base;
  std::vector<ShownFrame> gym;
  shownBaseAndGym(actor, base, gym);
  Calibration<double, synth::ShownTopology> calibration(synth::shownTopology(actor));
  CalibrationReport<synth::ShownTopology> report;
  const Status status = calibrate<Rotation>(base, std::span<const ShownFrame>(gym), calibration,
                                            report, options);
  BOOST_TEST_REQUIRE(status.isOk(), status.reason());
  return calibration;
}

}  // namespace kiip::test
