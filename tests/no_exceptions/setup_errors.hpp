// SPDX-License-Identifier: MIT
// The set-up errors of Kiip, listed once and compiled twice: by the exception build
// (setup_errors_test.cpp, Boost.Test) and by the -fno-exceptions build (no_exceptions_main.cpp).
//
// Two kinds of case:
// - statusCases(): set-up calls that return a Status. In both builds each must return a
//   non-Ok Status whose reason contains `expected`, and must neither throw nor abort.
// - failCases(): set-up calls that report through kiip::fail (the parsers and the look-ups
//   that return a value, not a Status). With exceptions each must throw kiip::Error whose
//   what() contains `expected`; without, each must call the fail handler with a message
//   containing `expected` (the handler is all a build without exceptions has there).
#pragma once

#include <kiip/calibration/calibrate.hpp>
#include <kiip/io/bvh.hpp>
#include <kiip/io/c3d.hpp>
#include <kiip/io/calibration_file.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/io/memory_reader.hpp>
#include <kiip/io/trc.hpp>
#include <kiip/log/null_log.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/topology/runtime.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace kiip::test {

struct StatusCase {
  const char* name;
  const char* expected;  ///< a substring of the Status reason
  Status (*run)();
};

struct FailCase {
  const char* name;
  const char* expected;  ///< a substring of the message given to kiip::fail
  void (*run)();
};

namespace setup_errors {

using Frame = MarkerFrame<double, TopologyTraits<FullBody>::markerCount>;
using Pipeline = Kiip<UseReader<MemoryReader<Frame>>, UseLog<NullLog>>;
using SmallPipeline = Kiip<UseReader<MemoryReader<Frame>>, UseLog<NullLog>, UseSkeletonCapacity<2>>;
using Skeleton = RuntimeTopology<24, 96, 6>;
using SkeletonFrame = MarkerFrame<double, Skeleton::markerCapacity>;
using SkeletonPipeline =
    Kiip<UseTopology<Skeleton>, UseReader<MemoryReader<SkeletonFrame>>, UseLog<NullLog>>;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A pipeline on the heap (it holds the gym storage and the outputs).
template <class P = Pipeline>
std::unique_ptr<P> pipeline() {
  return std::make_unique<P>(MemoryReader<typename P::Frame>(std::vector<typename P::Frame>{}));
}

/// hips <- spine, a valid two-joint character.
inline retarget::Character twoJoints() {
  retarget::Character c;
  c.joints.resize(2);
  c.joints[0].name = "hips";
  c.joints[0].role = SkeletonRole::Hips;
  c.joints[1].name = "spine";
  c.joints[1].role = SkeletonRole::Spine;
  c.joints[1].parent = 0;
  c.joints[1].offset = Vec3d(0.0, 0.1, 0.0);
  return c;
}

inline Status setCharacter(const retarget::Character& c) { return pipeline()->setCharacter(c); }

/// A pipeline whose calibration has been requested (useCalibration), so set-up is over.
inline std::unique_ptr<Pipeline> calibrating() {
  auto p = pipeline();
  (void)p->useCalibration(Calibration<double, FullBody>{});
  return p;
}

/// Every FullBody limb with its markers named l<limb>m<marker>.
inline io::MarkerSet<FullBody> fullMarkerSet() {
  io::MarkerSet<FullBody> set;
  const TopologyTraits<FullBody> t;
  for (std::size_t l = 0; l < t.limbCount; ++l)
    for (int m = 0; m < t.limbMarkers[l]; ++m) {
      char label[32];  // not "l" + std::to_string(l) + ...: g++ 12's -Wrestrict at -O3
      std::snprintf(label, sizeof label, "l%zum%d", l, m);
      set.labels[l].push_back(label);
    }
  return set;
}

/// The marker-set file text of fullMarkerSet().
inline std::string fullMarkerSetText() { return io::encodeMarkerSet(fullMarkerSet()); }

inline std::string calibrationText() {
  return io::encodeCalibration(Calibration<double, FullBody>{}, "FullBody");
}

inline io::MarkerTrajectories threeMarkers() {
  io::MarkerTrajectories t;
  t.rate = 100.0;
  t.labels = {"a", "b", "c"};
  t.resize(4);
  for (std::size_t f = 0; f < 4; ++f)
    for (std::size_t m = 0; m < 3; ++m)
      t.setPoint(f, m, Vec3d(double(f), double(m), 1.0));
  return t;
}

inline constexpr std::string_view kBvh =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 10 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 1\n"
    "Frame Time: 0.01\n"
    "0 0 0 0 0 0 0 0 0\n";

}  // namespace setup_errors

/// Set-up calls that return a Status: the same reason with or without exceptions.
inline std::vector<StatusCase> statusCases() {
  using namespace setup_errors;
  using retarget::Character;
  return {
      {"setCharacter: an empty character", "character: no joints",
       [] { return setCharacter(Character{}); }},
      {"setCharacter: a parent after its child", "its parent must be an earlier joint",
       [] {
         Character c = twoJoints();
         c.joints[1].parent = 1;
         return setCharacter(c);
       }},
      {"setCharacter: a first joint that is not the root", "the first joint must be the root",
       [] {
         Character c = twoJoints();
         c.joints[0].parent = 1;
         return setCharacter(c);
       }},
      {"setCharacter: a rest rotation that is not a rotation",
       "its rest rotation is not a rotation matrix",
       [] {
         Character c = twoJoints();
         c.joints[1].rotation = 2.0 * Mat3d::Identity();
         return setCharacter(c);
       }},
      {"setCharacter: a mirror as rest rotation", "its rest rotation is not a rotation matrix",
       [] {
         Character c = twoJoints();
         c.joints[1].rotation = Mat3d(Vec3d(-1.0, 1.0, 1.0).asDiagonal());
         return setCharacter(c);
       }},
      {"setCharacter: a non-finite offset", "character joint 'spine': a non-finite rest transform",
       [] {
         Character c = twoJoints();
         c.joints[1].offset.x() = kNaN;
         return setCharacter(c);
       }},
      {"setCharacter: a role given twice", "role 'hips' is already given to another joint",
       [] {
         Character c = twoJoints();
         c.joints[1].role = SkeletonRole::Hips;
         return setCharacter(c);
       }},
      {"setCharacter: more joints than the capacity", "more joints than UseSkeletonCapacity<>",
       [] {
         Character c = twoJoints();
         c.joints.push_back(c.joints[1]);
         c.joints[2].name = "chest";
         c.joints[2].role = SkeletonRole::Chest;
         c.joints[2].parent = 1;
         return pipeline<SmallPipeline>()->setCharacter(c);
       }},
      {"setCharacter: after calibration started", "set the character before calibrating",
       [] { return calibrating()->setCharacter(twoJoints()); }},
      {"addSkeletonJoint: a character without hips", "the character has no hips",
       [] {
         auto p = pipeline();
         if (!p->addSkeletonJoint(SkeletonRole::Head, Mat4<double>::Identity()))
           return Status(StatusCode::Ok, "addSkeletonJoint refused the head");
         return p->useCalibration(Calibration<double, FullBody>{});
       }},
      {"setSolveOptions: a NaN outlier factor", "SolveOptions: outlierFactor",
       [] {
         SolveOptions o;
         o.outlierFactor = kNaN;
         return pipeline()->setSolveOptions(o);
       }},
      {"setSolveOptions: a zero variance ratio", "SolveOptions: maxJointVarianceRatio",
       [] {
         SolveOptions o;
         o.maxJointVarianceRatio = 0.0;
         return pipeline()->setSolveOptions(o);
       }},
      {"setSolveOptions: after calibration started", "setSolveOptions: set the options before",
       [] { return calibrating()->setSolveOptions(SolveOptions{}); }},
      {"setCalibrationOptions: no median samples", "CalibrationOptions: medianSamples",
       [] {
         CalibrationOptions o;
         o.medianSamples = 0;
         return pipeline()->setCalibrationOptions(o);
       }},
      {"setCalibrationOptions: a negative angle", "CalibrationOptions: minAxisMotionDeg",
       [] {
         CalibrationOptions o;
         o.unmovedDeg = -1.0;
         return pipeline()->setCalibrationOptions(o);
       }},
      {"setCalibrationOptions: after calibration started", "setCalibrationOptions: set the options",
       [] { return calibrating()->setCalibrationOptions(CalibrationOptions{}); }},
      {"calibrate: bad options", "CalibrationOptions: outlierFactor",
       [] {
         CalibrationOptions o;
         o.outlierFactor = 0.0;
         Calibration<double, FullBody> out;
         CalibrationReport<FullBody> report;
         const Frame base{};
         return calibrate<SvdRotation, FullBody>(base, std::span<const Frame>(), out, report, o);
       }},
      {"setRetargetOptions: a roll share above 1", "RetargetOptions: the roll shares",
       [] {
         retarget::RetargetOptions o;
         o.upperArmRollShare = 1.5;
         return pipeline()->setRetargetOptions(o);
       }},
      {"setRetargetOptions: a negative blend time", "footPlanting's blend times",
       [] {
         retarget::RetargetOptions o;
         o.footPlanting.blendInSeconds = -1.0;
         return pipeline()->setRetargetOptions(o);
       }},
      {"setRetargetOptions: an infinite floor", "RetargetOptions: the floor heights",
       [] {
         retarget::RetargetOptions o;
         o.actorFloorHeight = std::numeric_limits<double>::infinity();
         return pipeline()->setRetargetOptions(o);
       }},
      {"setRetargetOptions: after calibration started", "setRetargetOptions: set the options",
       [] { return calibrating()->setRetargetOptions(retarget::RetargetOptions{}); }},
      {"MarkerSet::check: a limb short of labels",
       "marker set: limb 'lower_torso' has 2 labels, the topology 4",
       [] {
         io::MarkerSet<FullBody> set = fullMarkerSet();
         set.labels[0].resize(2);
         return set.check();
       }},
      {"MarkerSet::check: a label given twice", "marker set: the label 'l0m0' is given twice",
       [] {
         io::MarkerSet<FullBody> set = fullMarkerSet();
         set.labels[1][0] = "l0m0";
         return set.check();
       }},
      {"MarkerSet::check: an empty label", "marker set: label 2 of limb",
       [] {
         io::MarkerSet<FullBody> set = fullMarkerSet();
         set.labels[0][1].clear();
         return set.check();
       }},
      {"RuntimeTopology::make: a limb with two markers",
       "limb 'thigh' has 2 marker(s); a rigid fit needs at least 3",
       [] {
         const std::array<LimbSpec, 2> limbs{{{"thigh", 2}, {"shin", 3}}};
         const std::array<JointSpec, 1> joints{{{"knee", "thigh", "shin"}}};
         Skeleton out;
         return Skeleton::make(limbs, joints, out);
       }},
      {"RuntimeTopology::make: a joint naming no limb", "foot",
       [] {
         const std::array<LimbSpec, 2> limbs{{{"thigh", 3}, {"shin", 3}}};
         const std::array<JointSpec, 1> joints{{{"ankle", "shin", "foot"}}};
         Skeleton out;
         return Skeleton::make(limbs, joints, out);
       }},
      {"Kiip(topology): a run-time topology without limbs", "the run-time topology has no limbs",
       [] {
         SkeletonPipeline p(Skeleton{}, MemoryReader<SkeletonFrame>(std::vector<SkeletonFrame>{}));
         return p.status();
       }},
      {"useCalibration: a calibration of another topology", "for another topology",
       [] {
         auto p = std::make_unique<SkeletonPipeline>(
             Skeleton::of<FullBody>(), MemoryReader<SkeletonFrame>(std::vector<SkeletonFrame>{}));
         return p->useCalibration(Calibration<double, Skeleton>(Skeleton::of<ArmJig>()));
       }},
      {"captureGymMotion: no seconds", "seconds and fps must be positive",
       [] { return pipeline()->captureGymMotion(0.0, 60.0); }},
      {"captureGymMotion: a NaN rate", "seconds and fps must be positive",
       [] { return pipeline()->captureGymMotion(10.0, kNaN); }},
      {"captureGymMotion: no base pose", "find a base pose first",
       [] { return pipeline()->captureGymMotion(10.0, 60.0); }},
      {"processGymMotion: no base pose", "processGymMotion: no base pose",
       [] { return pipeline()->processGymMotion(); }},
  };
}

/// Set-up calls on good input, which must return Ok in both builds: the validators above do
/// not refuse what they should accept.
inline std::vector<StatusCase> okCases() {
  using namespace setup_errors;
  return {
      {"setCharacter: a valid character", "", [] { return setCharacter(twoJoints()); }},
      {"set*Options: the defaults", "",
       [] {
         auto p = pipeline();
         if (Status s = p->setSolveOptions(SolveOptions{}); !s) return s;
         if (Status s = p->setCalibrationOptions(CalibrationOptions{}); !s) return s;
         return p->setRetargetOptions(retarget::RetargetOptions{});
       }},
      {"addSkeletonJoint: rest rotations 2e-5 off a rotation", "",
       [] {
         // addSkeletonJoint accepts a rotation to 1e-4; the character made from the joints
         // must then pass Character::check() (1e-6) rather than fail in useCalibration.
         auto p = pipeline();
         Mat4<double> hips = Mat4<double>::Identity(), spine = Mat4<double>::Identity();
         hips.topLeftCorner<3, 3>() =
             Eigen::AngleAxisd(0.3, Vec3d::UnitY()).toRotationMatrix() * (1.0 + 2e-5);
         spine.topLeftCorner<3, 3>() =
             Eigen::AngleAxisd(-0.2, Vec3d::UnitX()).toRotationMatrix() * (1.0 - 2e-5);
         spine(1, 3) = 0.1;
         if (!p->addSkeletonJoint(SkeletonRole::Hips, hips) ||
             !p->addSkeletonJoint(SkeletonRole::Spine, spine))
           return Status(StatusCode::InvalidInput, "addSkeletonJoint refused a joint");
         return p->useCalibration(Calibration<double, FullBody>{});
       }},
      {"MarkerSet::check: a full set", "", [] { return fullMarkerSet().check(); }},
  };
}

/// Set-up calls that report through kiip::fail: kiip::Error with exceptions, the fail
/// handler without.
inline std::vector<FailCase> failCases() {
  using namespace setup_errors;
  return {
      {"parseMarkerSet: an unknown limb", "set.txt:1: ",
       [] { (void)io::parseMarkerSet<FullBody>("no_such_limb a b c\n", "set.txt"); }},
      {"parseMarkerSet: a limb short of labels", "set.txt:",
       [] {
         std::string text = fullMarkerSetText();
         text.erase(text.find(" l0m2"), 5);
         (void)io::parseMarkerSet<FullBody>(text, "set.txt");
       }},
      {"parseMarkerSet: a missing limb", "set.txt",
       [] {
         std::string text = fullMarkerSetText();
         text.erase(text.rfind('\n', text.size() - 2) + 1);  // the last limb's line
         (void)io::parseMarkerSet<FullBody>(text, "set.txt");
       }},
      {"mapMarkers: labels the take does not have", "l0m0",
       [] { (void)io::mapMarkers(fullMarkerSet(), {"x", "y", "z"}); }},
      {"decodeCalibration: a truncated file", "truncated",
       [] {
         const std::string text = calibrationText();
         const std::size_t cut = text.find('\n', text.size() / 2) + 1;
         (void)io::decodeCalibration<double, FullBody>(std::string_view(text).substr(0, cut), "",
                                                      "cal.kcal");
       }},
      {"decodeCalibration: an empty file", "cal.kcal",
       [] { (void)io::decodeCalibration<double, FullBody>("", "", "cal.kcal"); }},
      {"decodeCalibration: a file of another topology name", "ArmJig",
       [] {
         (void)io::decodeCalibration<double, FullBody>(calibrationText(), "ArmJig", "cal.kcal");
       }},
      {"decodeCalibration: a FullBody file for an arm jig", "cal.kcal:",
       [] {
         (void)io::decodeCalibration<double, Skeleton>(calibrationText(), Skeleton::of<ArmJig>(),
                                                       {}, "cal.kcal");
       }},
      {"parseBvh: a truncated hierarchy", "take.bvh:",
       [] { (void)io::parseBvh(kBvh.substr(0, kBvh.find("End Site")), "take.bvh"); }},
      {"parseBvh: a truncated motion table", "take.bvh:",
       [] { (void)io::parseBvh(kBvh.substr(0, kBvh.size() - 6), "take.bvh"); }},
      {"characterFromBvh: a rest frame the file does not have", "rest frame 3 does not exist",
       [] { (void)retarget::characterFromBvh(io::parseBvh(kBvh, "take.bvh"), {.restFrame = 3}); }},
      {"parseC3d: a truncated header", "take.c3d: ",
       [] {
         const std::vector<std::uint8_t> bytes = io::encodeC3d(threeMarkers());
         (void)io::parseC3d(std::span<const std::uint8_t>(bytes.data(), 100), {}, "take.c3d");
       }},
      {"parseC3d: truncated 3D data", "truncated 3D data",
       [] {
         const std::vector<std::uint8_t> bytes = io::encodeC3d(threeMarkers());
         // the 3D data (4 frames of 3 float points) is in the last 512-byte block
         (void)io::parseC3d(std::span<const std::uint8_t>(bytes.data(), bytes.size() - 500), {},
                            "take.c3d");
       }},
      {"parseTrc: a truncated header", "take.trc:",
       [] {
         const std::string text = io::encodeTrc(threeMarkers());
         (void)io::parseTrc(std::string_view(text).substr(0, text.find('\n') + 1), "take.trc");
       }},
      {"parseTrc: a row cut after its frame number", "expected 'Frame# Time x y z ...'",
       [] {
         // (a row cut later is a frame whose last markers are missing, which TRC allows)
         const std::string text = io::encodeTrc(threeMarkers());
         const std::size_t last_row = text.rfind('\n', text.size() - 2) + 1;
         (void)io::parseTrc(std::string_view(text).substr(0, last_row + 1), "take.trc");
       }},
      {"RuntimeTopology::from: a limb with two markers", "topology: ",
       [] {
         const std::array<LimbSpec, 2> limbs{{{"thigh", 2}, {"shin", 3}}};
         const std::array<JointSpec, 1> joints{{{"knee", "thigh", "shin"}}};
         (void)Skeleton::from(limbs, joints);
       }},
  };
}

}  // namespace kiip::test
