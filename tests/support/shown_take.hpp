// SPDX-License-Identifier: MIT
// The synthetic actor as a host sees it (synth::shownTopology): a calibration from its base
// pose and gym through the markers it shows, for the tests that calibrate the harder actor.
#pragma once

#include <boost/test/unit_test.hpp>

#include <span>
#include <vector>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/shown_markers.hpp>

namespace kiip::test {

using ShownFrame = MarkerFrame<double, synth::ShownTopology::markerCapacity>;

/// `actor` calibrated on its base pose and gym through the markers it shows; a calibration
/// that fails fails the test.
template <class Rotation = SvdRotation>
Calibration<double, synth::ShownTopology> calibrateShown(const synth::Actor& actor,
                                                         const CalibrationOptions& options = {}) {
  MarkerFrame<double, 62> full;
  ShownFrame base;
  actor.frame(actor.basePoseFrame(), full);
  synth::shownFrame(actor, full, base);
  std::vector<ShownFrame> gym(actor.gymEnd() - actor.gymBegin());
  for (std::size_t k = 0; k < gym.size(); ++k) {
    actor.frame(actor.gymBegin() + k, full);
    synth::shownFrame(actor, full, gym[k]);
  }
  Calibration<double, synth::ShownTopology> calibration(synth::shownTopology(actor));
  CalibrationReport<synth::ShownTopology> report;
  const Status status = calibrate<Rotation>(base, std::span<const ShownFrame>(gym), calibration,
                                            report, options);
  BOOST_TEST_REQUIRE(status.isOk(), status.reason());
  return calibration;
}

}  // namespace kiip::test
