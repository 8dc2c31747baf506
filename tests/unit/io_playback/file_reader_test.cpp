// SPDX-License-Identifier: MIT
// File playback through Kiip<>: the synthetic actor written to C3D and TRC (millimetres,
// z-up and y-up), played back through FileReader, calibrated and solved by the pipeline.
#include <boost/test/unit_test.hpp>

#include <kiip/io/file_reader.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/synth/actor.hpp>

#include <cstdio>
#include <string>

#include "print.hpp"

namespace {

using Reader = kiip::io::FileReader<double, kiip::FullBody>;
using Pipeline = kiip::Kiip<kiip::UseReader<Reader>, kiip::UseLog<kiip::NullLog>>;

struct Recording {
  kiip::synth::Actor actor{{.seed = 8, .gymSeconds = 6, .performanceSeconds = 2}};
  kiip::io::MarkerSet<kiip::FullBody> marker_set;
  std::string c3d = std::string(KIIP_TEST_BINARY_DIR) + "/playback.c3d";
  std::string trc = std::string(KIIP_TEST_BINARY_DIR) + "/playback.trc";

  Recording() {
    using Traits = kiip::TopologyTraits<kiip::FullBody>;
    std::vector<kiip::MarkerFrame<double, 62>> frames(actor.frameCount());
    for (std::size_t k = 0; k < frames.size(); ++k) actor.frame(k, frames[k]);
    std::vector<std::string> labels;
    for (std::size_t m = 0; m < 62; ++m) labels.emplace_back(kiip::synth::Actor::markerLabel(m));
    for (std::size_t l = 0; l < Traits::limbCount; ++l)
      for (int i = 0; i < Traits::limbMarkers[l]; ++i)
        marker_set.labels[l].push_back(labels[static_cast<std::size_t>(Traits::markerOffset[l] + i)]);
    auto write = [&](kiip::io::AxisMapping axes) {
      return kiip::io::trajectoriesFromFrames(std::span<const kiip::MarkerFrame<double, 62>>(frames),
                                              labels, kiip::io::FileCoordinates{axes, 0.001},
                                              actor.rate());
    };
    kiip::io::writeC3d(c3d, write({kiip::io::UpAxis::Z}));
    kiip::io::writeTrc(trc, write({kiip::io::UpAxis::Y}));
  }
};

double playAndMeasure(Pipeline& kiip, const kiip::synth::Actor& actor) {
  kiip.findBasePose();
  while (!kiip.hasBasePose()) BOOST_TEST_REQUIRE(kiip.update().isOk());
  BOOST_TEST_REQUIRE(kiip.captureGymMotion(5.0, 120.0).isOk());
  while (kiip.getCaptureLength() < 600) BOOST_TEST_REQUIRE(kiip.update().isOk());
  BOOST_TEST_REQUIRE(kiip.processGymMotion().isOk());
  kiip.update();
  BOOST_TEST_REQUIRE(kiip.isGymMotionProcessed());
  std::array<kiip::JointState<double>, 16> joints;
  double worst = 0.0;
  int solved = 0;
  while (kiip.update().isOk()) {
    if (!kiip.getActorJoints(joints)) continue;
    const auto truth = actor.truth<double>(kiip.reader().position() - 1);
    for (std::size_t j = 0; j < 16; ++j)
      worst = std::max(worst, (joints[j].position - truth.joints[j]).norm());
    ++solved;
  }
  BOOST_TEST(kiip.status().code() == kiip::StatusCode::EndOfStream);
  BOOST_TEST(solved > 200);
  return worst;
}

}  // namespace

BOOST_AUTO_TEST_CASE(c3d_and_trc_files_play_through_the_pipeline) {
  const Recording recording;
  Pipeline from_c3d{Reader::open(recording.c3d, recording.marker_set)};
  // C3D stores float32 millimetres: a few hundredths of a micrometre of rounding.
  BOOST_TEST(playAndMeasure(from_c3d, recording.actor) < 1e-6);
  Pipeline from_trc{Reader::open(recording.trc, recording.marker_set)};
  BOOST_TEST(playAndMeasure(from_trc, recording.actor) < 1e-9);
}

BOOST_AUTO_TEST_CASE(a_file_that_does_not_fit_the_marker_set_is_a_clear_error) {
  const Recording recording;
  auto wrong = recording.marker_set;
  wrong.labels[3][1] = "no_such_marker";
  try {
    (void)Reader::open(recording.trc, wrong);
    BOOST_FAIL("a missing label must be an error");
  } catch (const kiip::Error& e) {
    BOOST_TEST(std::string(e.what()).find("no_such_marker") != std::string::npos, e.what());
  }
  BOOST_CHECK_THROW((void)Reader::open(recording.trc + ".txt", recording.marker_set), kiip::Error);
  BOOST_CHECK_THROW((void)Reader::open(std::string(KIIP_TEST_BINARY_DIR) + "/absent.c3d",
                                       recording.marker_set),
                    kiip::Error);
}
