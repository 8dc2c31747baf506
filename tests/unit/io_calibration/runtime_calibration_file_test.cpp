// SPDX-License-Identifier: MIT
// The calibration file of a skeleton given at run time: it carries the tree (skeleton
// lines), round-trips bit for bit, and refuses a file of another skeleton with its line.
#include <boost/test/unit_test.hpp>

#include <kiip/io/calibration_file.hpp>
#include <kiip/topology/runtime.hpp>

#include <string>
#include <vector>

namespace {

using Skeleton = kiip::RuntimeTopology<8, 40, 6>;

Skeleton leg(bool knee_hinge = true, const char* knee_parent = "thigh_l") {
  const std::vector<kiip::LimbSpec> limbs{{"pelvis", 4}, {"thigh_l", 5}, {"shank_l", 3}};
  const std::vector<kiip::JointSpec> joints{{"hip_l", "pelvis", "thigh_l"},
                                            {"knee_l", knee_parent, "shank_l", knee_hinge}};
  return Skeleton::from(limbs, joints);
}

kiip::Calibration<double, Skeleton> sample(const Skeleton& topology) {
  kiip::Calibration<double, Skeleton> c(topology);
  for (std::size_t m = 0; m < topology.markerCount; ++m)
    c.markerTemplate[m] = kiip::Vec3d(0.1 * static_cast<double>(m), -0.25, 1.0 / 3.0);
  for (std::size_t j = 0; j < topology.jointCount; ++j) {
    c.jointInParent[j] = kiip::Vec3d(0.5, 0.25 * static_cast<double>(j), -1e-3);
    c.jointInChild[j] = kiip::Vec3d(0.5, 0.125, 2e-3);
    c.boneLength[j] = 0.4 + static_cast<double>(j);
  }
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    c.limbLength[l] = 0.3;
    c.typicalResidual[l] = 1e-4 * static_cast<double>(l + 1);
  }
  return c;
}

std::string errorOf(const std::string& text, const Skeleton& topology) {
  try {
    (void)kiip::io::decodeCalibration<double, Skeleton>(text, topology, "runtime", "hip.kcal");
  } catch (const kiip::Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

BOOST_AUTO_TEST_SUITE(runtime_calibration_file)

BOOST_AUTO_TEST_CASE(round_trips_with_its_skeleton) {
  const Skeleton topology = leg();
  const auto c = sample(topology);
  const std::string text = kiip::io::encodeCalibration(c, "runtime");
  BOOST_TEST(text.find("\nskeleton hip_l pelvis thigh_l\n") != std::string::npos);
  BOOST_TEST(text.find("\nskeleton knee_l thigh_l shank_l hinge\n") != std::string::npos);
  BOOST_TEST(text.find("\nlimbs 3 pelvis thigh_l shank_l\n") != std::string::npos);
  const auto back = kiip::io::decodeCalibration<double, Skeleton>(text, topology, "runtime");
  BOOST_TEST((back == c));
  BOOST_TEST((back.topology == topology));
}

BOOST_AUTO_TEST_CASE(a_file_of_another_skeleton_is_refused_on_its_line) {
  const Skeleton topology = leg();
  const std::string text = kiip::io::encodeCalibration(sample(topology), "runtime");
  // The same names and counts, but the knee is no hinge / hangs from the pelvis.
  BOOST_TEST(errorOf(text, leg(false)) ==
             "hip.kcal:7: joint 'knee_l' joins thigh_l to shank_l (hinge) in the file but "
             "thigh_l to shank_l in topology 'runtime'");
  BOOST_TEST(errorOf(text, leg(true, "pelvis")) ==
             "hip.kcal:7: joint 'knee_l' joins thigh_l to shank_l (hinge) in the file but "
             "pelvis to shank_l (hinge) in topology 'runtime'");
  // Other marker counts: the marker lines no longer fit.
  const Skeleton wider = Skeleton::from(
      std::vector<kiip::LimbSpec>{{"pelvis", 5}, {"thigh_l", 4}, {"shank_l", 3}},
      std::vector<kiip::JointSpec>{{"hip_l", "pelvis", "thigh_l"},
                                   {"knee_l", "thigh_l", "shank_l", true}});
  BOOST_TEST(errorOf(text, wider).find("hip.kcal:") == 0U);
  BOOST_TEST(errorOf(text, wider) != "no error");
  // A FullBody-style file (no skeleton lines) of other limbs fails on the limbs line.
  const Skeleton other = Skeleton::from(
      std::vector<kiip::LimbSpec>{{"pelvis", 4}, {"femur", 5}, {"shank_l", 3}},
      std::vector<kiip::JointSpec>{{"hip_l", "pelvis", "femur"},
                                   {"knee_l", "femur", "shank_l", true}});
  BOOST_TEST(errorOf(text, other) ==
             "hip.kcal:4: limb 2 is 'thigh_l' in the file but 'femur' in topology 'runtime'");
}

BOOST_AUTO_TEST_SUITE_END()
