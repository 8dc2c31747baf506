// SPDX-License-Identifier: MIT
// The set-up errors of Kiip, listed once and compiled twice: by the exception build
// (setup_errors_test.cpp, Boost.Test) and by the -fno-exceptions build (no_exceptions_main.cpp).
//
// Two kinds of case:
// - statusCases(): set-up calls that return a Status. In both builds each must return a
//   non-Ok Status whose reason contains `expected`, and must neither throw nor abort.
// - failCases(): set-up calls that report through kiip::fail (the throwing forms of the
//   parsers and the look-ups that return a value, not a Status). With exceptions each must
//   throw kiip::Error whose what() contains `expected`; without, each must call the fail
//   handler with a message containing `expected`.
// - loaderCases(): the parsers and loaders on bad input, in both forms. The noexcept try*
//   form must return a Status of `code` whose reason contains `expected`, in both builds,
//   without throwing or aborting; the throwing form on the same input must report a
//   message that the reason is the start of (all of it when it fits in a Status).
// - okCases() also holds the loaders on good input: both forms give the same result.
#pragma once

#include <kiip/calibration/calibrate.hpp>
#include <kiip/io/bvh.hpp>
#include <kiip/io/c3d.hpp>
#include <kiip/io/calibration_file.hpp>
#include <kiip/io/file_reader.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/io/memory_reader.hpp>
#include <kiip/io/trc.hpp>
#include <kiip/log/null_log.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/retarget/role_map.hpp>
#include <kiip/topology/runtime.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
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

struct LoaderCase {
  const char* name;
  const char* expected;  ///< a substring of the Status reason (and so of the message)
  StatusCode code;       ///< the Status code the try* form returns
  Status (*tryRun)();    ///< the noexcept form
  void (*run)();         ///< the throwing form, on the same input
};

/// True when `message` (from kiip::fail) is what `status` holds: the same text, or, for a
/// message longer than a Status holds, its first Status::kCapacity - 1 characters.
inline bool sameMessage(const Status& status, std::string_view message) {
  const std::string_view reason = status.reason();
  if (message.size() < Status::kCapacity) return message == reason;
  return reason.size() == Status::kCapacity - 1 && message.substr(0, reason.size()) == reason;
}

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

/// `text` with its first `from` replaced by `to` (`from` must be there).
inline std::string replaced(std::string_view text, std::string_view from, std::string_view to) {
  std::string out(text);
  const std::size_t at = out.find(from);
  if (at != std::string::npos) out.replace(at, from.size(), to);
  return out;
}

/// The BVH with the brace that opens joint spine missing.
inline std::string bvhWithoutBrace() { return replaced(kBvh, "JOINT spine\n  {\n", "JOINT spine\n"); }
/// The BVH with spine's channel count one more than its channel names.
inline std::string bvhWithBadChannelCount() {
  return replaced(kBvh, "CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation");
}
/// The BVH with a NaN in its motion table (value 6).
inline std::string bvhWithNaN() {
  return replaced(kBvh, "0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 nan 0 0 0\n");
}
/// The BVH with a NaN in spine's OFFSET.
inline std::string bvhWithNaNOffset() { return replaced(kBvh, "OFFSET 0 10 0", "OFFSET 0 nan 0"); }

inline std::vector<std::uint8_t> c3dBytes() { return io::encodeC3d(threeMarkers()); }
/// The C3D with header byte 2 (the key, 0x50) wrong.
inline std::vector<std::uint8_t> c3dWithBadKey() {
  std::vector<std::uint8_t> bytes = c3dBytes();
  bytes[1] = 0x51;
  return bytes;
}
/// The C3D with an unknown processor type in the parameter section's header.
inline std::vector<std::uint8_t> c3dWithBadProcessor() {
  std::vector<std::uint8_t> bytes = c3dBytes();
  bytes[(std::size_t{bytes[0]} - 1) * 512 + 3] = 99;
  return bytes;
}
/// The C3D cut inside its 3D data (the last 512-byte block holds them).
inline std::span<const std::uint8_t> truncatedData(const std::vector<std::uint8_t>& bytes) {
  return {bytes.data(), bytes.size() - 500};
}

inline std::string_view asText(const std::vector<std::uint8_t>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

/// The TRC cut after its first line.
inline std::string truncatedTrc() {
  const std::string text = io::encodeTrc(threeMarkers());
  return text.substr(0, text.find('\n') + 1);
}

/// The calibration file cut in the middle of a line's worth.
inline std::string truncatedCalibration() {
  const std::string text = calibrationText();
  return text.substr(0, text.find('\n', text.size() / 2) + 1);
}

inline constexpr const char* kMissingFile = "/nonexistent-kiip-dir/take.c3d";

/// A file of `text` under the temporary directory, named `<...>suffix`, removed by the
/// destructor; path() is empty when it could not be made.
class TempFile {
 public:
  TempFile(std::string_view text, const char* suffix) {
    const char* dir = std::getenv("TMPDIR");
    std::string pattern = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") +
                          "/kiip_setup_errors_XXXXXX" + suffix;
    const int fd = ::mkstemps(pattern.data(), static_cast<int>(std::string_view(suffix).size()));
    if (fd < 0) return;
    std::FILE* file = ::fdopen(fd, "wb");
    if (file == nullptr) return;
    const bool wrote = std::fwrite(text.data(), 1, text.size(), file) == text.size();
    if (std::fclose(file) == 0 && wrote) path_ = pattern;
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

/// The TRC of threeMarkers(), whose labels a, b, c fullMarkerSet() does not have.
inline std::string threeMarkerTrc() { return io::encodeTrc(threeMarkers(), "take.trc"); }

/// A TRC whose labels are fullMarkerSet()'s, so that it maps onto FullBody.
inline std::string fullBodyTrc() {
  io::MarkerTrajectories t;
  t.rate = 100.0;
  const io::MarkerSet<FullBody> set = fullMarkerSet();
  for (const auto& limb : set.labels)
    for (const std::string& label : limb) t.labels.push_back(label);
  t.resize(3);
  for (std::size_t f = 0; f < 3; ++f)
    for (std::size_t m = 0; m < t.labels.size(); ++m)
      t.setPoint(f, m, Vec3d(double(m), double(f), 1.0));
  return io::encodeTrc(t, "full.trc");
}

/// Files for the cases whose message names the path: made once per process (the parent,
/// before the no-exceptions build forks a case's child, which so sees the same path) and
/// removed when it ends.
inline const std::string& badKeyC3dFile() {
  static const TempFile file(asText(c3dWithBadKey()), ".c3d");
  return file.path();
}
inline const std::string& threeMarkerTrcFile() {
  static const TempFile file(threeMarkerTrc(), ".trc");
  return file.path();
}

using Reader = io::FileReader<double, FullBody>;

/// InvalidInput naming `what` unless `same`: how the good cases report a difference
/// between the two forms.
inline Status agree(bool same, const char* what) {
  return same ? Status::ok() : Status(StatusCode::InvalidInput, what);
}

inline bool sameTrajectories(const io::MarkerTrajectories& a, const io::MarkerTrajectories& b) {
  return a.labels == b.labels && a.rate == b.rate && a.units == b.units &&
         a.firstFrame == b.firstFrame && a.xyz == b.xyz;
}

inline bool sameBvh(const io::BvhFile& a, const io::BvhFile& b) {
  if (a.joints.size() != b.joints.size() || a.frames != b.frames || a.frameTime != b.frameTime ||
      a.values != b.values)
    return false;
  for (std::size_t j = 0; j < a.joints.size(); ++j)
    if (a.joints[j].name != b.joints[j].name || a.joints[j].parent != b.joints[j].parent ||
        a.joints[j].offset != b.joints[j].offset || a.joints[j].channels != b.joints[j].channels)
      return false;
  return true;
}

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
      {"setSolveOptions: a negative constrained-variance ratio",
       "SolveOptions: maxConstrainedVarianceRatio",
       [] {
         SolveOptions o;
         o.maxConstrainedVarianceRatio = -1.0;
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
      {"tryParseBvh: a valid file, as parseBvh", "",
       [] {
         io::BvhFile file;
         if (Status s = io::tryParseBvh(file, kBvh, "take.bvh"); !s) return s;
         return agree(file.joints.size() == 2 && sameBvh(file, io::parseBvh(kBvh, "take.bvh")),
                      "tryParseBvh and parseBvh differ");
       }},
      {"tryCharacterFromBvh: a valid file, as characterFromBvh", "",
       [] {
         const io::BvhFile file = io::parseBvh(kBvh, "take.bvh");
         retarget::Character c;
         if (Status s = retarget::tryCharacterFromBvh(c, file, {.restFrame = 0}); !s) return s;
         const retarget::Character expected = retarget::characterFromBvh(file, {.restFrame = 0});
         bool same = c.joints.size() == expected.joints.size();
         for (std::size_t j = 0; same && j < c.joints.size(); ++j)
           same = c.joints[j].name == expected.joints[j].name &&
                  c.joints[j].parent == expected.joints[j].parent &&
                  c.joints[j].offset == expected.joints[j].offset &&
                  c.joints[j].rotation == expected.joints[j].rotation &&
                  c.joints[j].role == expected.joints[j].role;
         return agree(same, "tryCharacterFromBvh and characterFromBvh differ");
       }},
      {"tryParseC3d: a valid file, as parseC3d", "",
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         io::C3dFile file;
         if (Status s = io::tryParseC3d(file, bytes, {}, "take.c3d"); !s) return s;
         return agree(sameTrajectories(file.trajectories, threeMarkers()) &&
                          sameTrajectories(file.trajectories,
                                           io::parseC3d(bytes, {}, "take.c3d").trajectories),
                      "tryParseC3d and parseC3d differ");
       }},
      {"C3dStreamReader::tryOpen: a valid file, as readC3d", "",
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         const TempFile file(asText(bytes), ".c3d");
         if (file.path().empty()) return Status(StatusCode::ReaderFailed, "no temporary file");
         std::optional<io::C3dStreamReader> reader;
         if (Status s = io::C3dStreamReader::tryOpen(reader, file.path()); !s) return s;
         const io::C3dFile whole = io::readC3d(file.path());
         std::vector<double> xyz(3 * reader->info().points);
         bool same = reader->info().frames == 4 && reader->info().labels == whole.info.labels;
         for (std::size_t f = 0; same && reader->next(std::span<double>(xyz)); ++f)
           for (std::size_t i = 0; i < xyz.size(); ++i)
             same = same && xyz[i] == whole.trajectories.xyz[f * xyz.size() + i];
         return agree(same && reader->frameIndex() == 4, "tryOpen and readC3d differ");
       }},
      {"tryParseTrc: a valid file, as parseTrc", "",
       [] {
         const std::string text = threeMarkerTrc();
         io::MarkerTrajectories t;
         io::TrcHeader header;
         if (Status s = io::tryParseTrc(t, text, "take.trc", &header); !s) return s;
         return agree(sameTrajectories(t, threeMarkers()) &&
                          sameTrajectories(t, io::parseTrc(text, "take.trc")) &&
                          header.fileName == "take.trc",
                      "tryParseTrc and parseTrc differ");
       }},
      {"tryParseMarkerSet and tryMapMarkers: a full set, as the throwing forms", "",
       [] {
         io::MarkerSet<FullBody> set;
         if (Status s = io::tryParseMarkerSet(set, fullMarkerSetText(), "set.txt"); !s) return s;
         std::vector<int> columns;
         const std::vector<std::string> labels = io::parseTrc(fullBodyTrc()).labels;
         if (Status s = io::tryMapMarkers(columns, set, labels); !s) return s;
         return agree(set.labels == fullMarkerSet().labels &&
                          set.labels == io::parseMarkerSet<FullBody>(fullMarkerSetText()).labels &&
                          columns.size() == TopologyTraits<FullBody>::markerCount &&
                          columns == io::mapMarkers(set, labels),
                      "the try forms and the throwing forms differ");
       }},
      {"tryDecodeCalibration: a valid file, as decodeCalibration", "",
       [] {
         Calibration<double, FullBody> c;
         c.limbLength[0] = 0.25;
         const std::string text = io::encodeCalibration(c, "FullBody");
         Calibration<double, FullBody> back;
         if (Status s = io::tryDecodeCalibration(back, text, "FullBody", "cal.kcal"); !s) return s;
         return agree(back == c && back == io::decodeCalibration<double, FullBody>(text),
                      "tryDecodeCalibration and decodeCalibration differ");
       }},
      {"tryApplyRoleMap: a valid map, as applyRoleMap", "",
       [] {
         retarget::Character a = twoJoints(), b = twoJoints();
         constexpr std::string_view text = "hips: spine\nspine: hips\n";  // swapped on purpose
         if (Status s = retarget::tryApplyRoleMap(a, text, "roles.txt"); !s) return s;
         retarget::applyRoleMap(b, text, "roles.txt");
         return agree(a.joints[0].role == SkeletonRole::Spine &&
                          a.joints[1].role == SkeletonRole::Hips &&
                          b.joints[0].role == a.joints[0].role && b.joints[1].role == a.joints[1].role,
                      "tryApplyRoleMap and applyRoleMap differ");
       }},
      {"FileReader::tryOpen: a TRC file that fits, as open", "",
       [] {
         const TempFile file(fullBodyTrc(), ".trc");
         if (file.path().empty()) return Status(StatusCode::ReaderFailed, "no temporary file");
         std::optional<Reader> reader;
         if (Status s = Reader::tryOpen(reader, file.path(), fullMarkerSet()); !s) return s;
         const Reader opened = Reader::open(file.path(), fullMarkerSet());
         Reader::Frame a, b;
         if (reader->poll(a) != ReadResult::Frame || opened.trajectories().frameCount() != 3)
           return Status(StatusCode::InvalidInput, "the readers do not play the file");
         Reader copy = opened;
         (void)copy.poll(b);
         return agree(sameTrajectories(reader->trajectories(), opened.trajectories()) &&
                          a.markers[5].position == b.markers[5].position,
                      "tryOpen and open differ");
       }},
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

/// The parsers and loaders on bad input, each in its noexcept try* form and its throwing
/// form: the same error either way, with or without exceptions.
inline std::vector<LoaderCase> loaderCases() {
  using namespace setup_errors;
  constexpr StatusCode bad = StatusCode::InvalidInput;
  constexpr StatusCode unreadable = StatusCode::ReaderFailed;
  return {
      // C3D
      {"parseC3d: a truncated header", "take.c3d: truncated header: the file has 100 bytes", bad,
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         io::C3dFile out;
         return io::tryParseC3d(out, std::span<const std::uint8_t>(bytes.data(), 100), {}, "take.c3d");
       },
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         (void)io::parseC3d(std::span<const std::uint8_t>(bytes.data(), 100), {}, "take.c3d");
       }},
      {"parseC3d: a header without the C3D key", "take.c3d: not a C3D file: header byte 2 is 81", bad,
       [] {
         io::C3dFile out;
         return io::tryParseC3d(out, c3dWithBadKey(), {}, "take.c3d");
       },
       [] { (void)io::parseC3d(c3dWithBadKey(), {}, "take.c3d"); }},
      {"parseC3d: an unknown processor type", "take.c3d: unknown processor type 99", bad,
       [] {
         io::C3dFile out;
         return io::tryParseC3d(out, c3dWithBadProcessor(), {}, "take.c3d");
       },
       [] { (void)io::parseC3d(c3dWithBadProcessor(), {}, "take.c3d"); }},
      {"parseC3d: truncated 3D data", "take.c3d: truncated 3D data", bad,
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         io::C3dFile out;
         return io::tryParseC3d(out, truncatedData(bytes), {}, "take.c3d");
       },
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         (void)io::parseC3d(truncatedData(bytes), {}, "take.c3d");
       }},
      {"parseC3d: a truncated parameter section", "take.c3d: truncated parameter section at byte",
       bad,
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         io::C3dFile out;
         return io::tryParseC3d(out, std::span<const std::uint8_t>(bytes.data(), 530), {}, "take.c3d");
       },
       [] {
         const std::vector<std::uint8_t> bytes = c3dBytes();
         (void)io::parseC3d(std::span<const std::uint8_t>(bytes.data(), 530), {}, "take.c3d");
       }},
      {"readC3d: a missing file", "/nonexistent-kiip-dir/take.c3d: cannot open file", unreadable,
       [] {
         io::C3dFile out;
         return io::tryReadC3d(out, kMissingFile);
       },
       [] { (void)io::readC3d(kMissingFile); }},
      {"C3dStreamReader: a missing file", "/nonexistent-kiip-dir/take.c3d: cannot open file",
       unreadable,
       [] {
         std::optional<io::C3dStreamReader> out;
         return io::C3dStreamReader::tryOpen(out, kMissingFile);
       },
       [] { io::C3dStreamReader reader(kMissingFile); }},
      {"C3dStreamReader: a header without the C3D key", ": not a C3D file: header byte 2 is 81",
       bad,
       [] {
         std::optional<io::C3dStreamReader> out;
         return io::C3dStreamReader::tryOpen(out, badKeyC3dFile());
       },
       [] { io::C3dStreamReader reader(badKeyC3dFile()); }},
      // BVH
      {"parseBvh: a missing brace", "take.bvh:7: expected '{', found 'OFFSET'", bad,
       [] {
         io::BvhFile out;
         return io::tryParseBvh(out, bvhWithoutBrace(), "take.bvh");
       },
       [] { (void)io::parseBvh(bvhWithoutBrace(), "take.bvh"); }},
      {"parseBvh: a channel count above the channels listed",
       "take.bvh:10: CHANNELS 4 lists only 3 channel names, then 'End'", bad,
       [] {
         io::BvhFile out;
         return io::tryParseBvh(out, bvhWithBadChannelCount(), "take.bvh");
       },
       [] { (void)io::parseBvh(bvhWithBadChannelCount(), "take.bvh"); }},
      {"parseBvh: a NaN in the motion table",
       "take.bvh:19: value 6: expected a finite number, found 'nan'", bad,
       [] {
         io::BvhFile out;
         return io::tryParseBvh(out, bvhWithNaN(), "take.bvh");
       },
       [] { (void)io::parseBvh(bvhWithNaN(), "take.bvh"); }},
      {"parseBvh: a NaN offset", "take.bvh:8: expected an OFFSET coordinate (a finite number)", bad,
       [] {
         io::BvhFile out;
         return io::tryParseBvh(out, bvhWithNaNOffset(), "take.bvh");
       },
       [] { (void)io::parseBvh(bvhWithNaNOffset(), "take.bvh"); }},
      {"parseBvh: a truncated hierarchy", "take.bvh:10: unexpected end of file inside joint 'spine'",
       bad,
       [] {
         io::BvhFile out;
         return io::tryParseBvh(out, kBvh.substr(0, kBvh.find("End Site")), "take.bvh");
       },
       [] { (void)io::parseBvh(kBvh.substr(0, kBvh.find("End Site")), "take.bvh"); }},
      {"readBvh: a missing file", "cannot open '/nonexistent-kiip-dir/take.bvh' for reading",
       unreadable,
       [] {
         io::BvhFile out;
         return io::tryReadBvh(out, "/nonexistent-kiip-dir/take.bvh");
       },
       [] { (void)io::readBvh("/nonexistent-kiip-dir/take.bvh"); }},
      // TRC
      {"parseTrc: a file cut after its first line",
       "take.trc:2: unexpected end of file: expected the header keys", bad,
       [] {
         io::MarkerTrajectories out;
         return io::tryParseTrc(out, truncatedTrc(), "take.trc");
       },
       [] { (void)io::parseTrc(truncatedTrc(), "take.trc"); }},
      {"parseTrc: unknown units", "take.trc:3: unknown Units 'inch'", bad,
       [] {
         io::MarkerTrajectories out;
         return io::tryParseTrc(out, replaced(threeMarkerTrc(), "\tmm\t", "\tinch\t"), "take.trc");
       },
       [] { (void)io::parseTrc(replaced(threeMarkerTrc(), "\tmm\t", "\tinch\t"), "take.trc"); }},
      // marker sets and mapMarkers
      {"parseMarkerSet: a limb the topology lacks",
       "set.txt:1: unknown limb 'no_such_limb'; known limbs: lower_torso", bad,
       [] {
         io::MarkerSet<FullBody> out;
         return io::tryParseMarkerSet(out, "no_such_limb: a b c\n", "set.txt");
       },
       [] { (void)io::parseMarkerSet<FullBody>("no_such_limb: a b c\n", "set.txt"); }},
      {"parseMarkerSet: a label given twice", "set.txt:2: label 'l0m0' is already used on this line",
       bad,
       [] {
         io::MarkerSet<FullBody> out;
         return io::tryParseMarkerSet(out, replaced(fullMarkerSetText(), "l0m1", "l0m0"), "set.txt");
       },
       [] {
         (void)io::parseMarkerSet<FullBody>(replaced(fullMarkerSetText(), "l0m1", "l0m0"), "set.txt");
       }},
      {"readMarkerSet: a missing file", "cannot open '/nonexistent-kiip-dir/set.txt'", unreadable,
       [] {
         io::MarkerSet<FullBody> out;
         return io::tryReadMarkerSet(out, "/nonexistent-kiip-dir/set.txt");
       },
       [] { (void)io::readMarkerSet<FullBody>("/nonexistent-kiip-dir/set.txt"); }},
      {"mapMarkers: labels the capture lacks",
       "<memory>: 62 label(s) of the marker set are not in the file: 'l0m0' (lower_torso)", bad,
       [] {
         std::vector<int> out;
         return io::tryMapMarkers(out, fullMarkerSet(), {"x", "y", "z"});
       },
       [] { (void)io::mapMarkers(fullMarkerSet(), {"x", "y", "z"}); }},
      {"mapMarkers: a label two columns match", "label(s) match more than one file column: 'l0m0'",
       bad,
       [] {
         std::vector<std::string> labels = io::parseTrc(fullBodyTrc()).labels;
         labels.push_back("Subject:l0m0");
         labels.push_back("Other:l0m0");
         labels.erase(labels.begin());
         std::vector<int> out;
         return io::tryMapMarkers(out, fullMarkerSet(), labels);
       },
       [] {
         std::vector<std::string> labels = io::parseTrc(fullBodyTrc()).labels;
         labels.push_back("Subject:l0m0");
         labels.push_back("Other:l0m0");
         labels.erase(labels.begin());
         (void)io::mapMarkers(fullMarkerSet(), labels);
       }},
      // calibration files
      {"decodeCalibration: a truncated file", "the file ends without 'end': it is truncated", bad,
       [] {
         Calibration<double, FullBody> out;
         return io::tryDecodeCalibration(out, truncatedCalibration(), "", "cal.kcal");
       },
       [] { (void)io::decodeCalibration<double, FullBody>(truncatedCalibration(), "", "cal.kcal"); }},
      {"decodeCalibration: another version", "cal.kcal:1: calibration file version 2 is not supported",
       bad,
       [] {
         Calibration<double, FullBody> out;
         return io::tryDecodeCalibration(
             out, replaced(calibrationText(), "kiip-calibration 1", "kiip-calibration 2"), "",
             "cal.kcal");
       },
       [] {
         (void)io::decodeCalibration<double, FullBody>(
             replaced(calibrationText(), "kiip-calibration 1", "kiip-calibration 2"), "", "cal.kcal");
       }},
      {"decodeCalibration: a FullBody file for an arm jig", "cal.kcal:", bad,
       [] {
         Calibration<double, Skeleton> out(Skeleton::of<ArmJig>());
         return io::tryDecodeCalibration(out, calibrationText(), out.topology, {}, "cal.kcal");
       },
       [] {
         (void)io::decodeCalibration<double, Skeleton>(calibrationText(), Skeleton::of<ArmJig>(),
                                                       {}, "cal.kcal");
       }},
      {"loadCalibration: a missing file", "cannot open '/nonexistent-kiip-dir/cal.kcal'", unreadable,
       [] {
         Calibration<double, FullBody> out;
         return io::tryLoadCalibration(out, "/nonexistent-kiip-dir/cal.kcal");
       },
       [] { (void)io::loadCalibration<double, FullBody>("/nonexistent-kiip-dir/cal.kcal"); }},
      // role maps
      {"applyRoleMap: a bone the character lacks",
       "roles.txt:1: the character has no bone named 'chest'", bad,
       [] {
         retarget::Character c = twoJoints();
         return retarget::tryApplyRoleMap(c, "chest: chest\n", "roles.txt");
       },
       [] {
         retarget::Character c = twoJoints();
         retarget::applyRoleMap(c, "chest: chest\n", "roles.txt");
       }},
      // characters from BVH
      {"characterFromBvh: a file without joints", "characterFromBvh: the BVH file has no joints",
       bad,
       [] {
         retarget::Character out;
         return retarget::tryCharacterFromBvh(out, io::BvhFile{});
       },
       [] { (void)retarget::characterFromBvh(io::BvhFile{}); }},
      {"characterFromBvh: a rest frame the file does not have", "rest frame 3 does not exist", bad,
       [] {
         retarget::Character out;
         return retarget::tryCharacterFromBvh(out, io::parseBvh(kBvh, "take.bvh"), {.restFrame = 3});
       },
       [] { (void)retarget::characterFromBvh(io::parseBvh(kBvh, "take.bvh"), {.restFrame = 3}); }},
      {"readCharacterBvh: a missing file", "cannot open '/nonexistent-kiip-dir/char.bvh' for reading",
       unreadable,
       [] {
         retarget::Character out;
         return retarget::tryReadCharacterBvh(out, "/nonexistent-kiip-dir/char.bvh");
       },
       [] { (void)retarget::readCharacterBvh("/nonexistent-kiip-dir/char.bvh"); }},
      // FileReader
      {"FileReader::open: a missing file", "/nonexistent-kiip-dir/take.c3d: cannot open file",
       unreadable,
       [] {
         std::optional<Reader> out;
         return Reader::tryOpen(out, kMissingFile, fullMarkerSet());
       },
       [] { (void)Reader::open(kMissingFile, fullMarkerSet()); }},
      {"FileReader::open: a file of another extension", "is neither .c3d nor .trc", bad,
       [] {
         std::optional<Reader> out;
         return Reader::tryOpen(out, "take.txt", fullMarkerSet());
       },
       [] { (void)Reader::open("take.txt", fullMarkerSet()); }},
      {"FileReader::open: a marker set that does not fit the file",
       "label(s) of the marker set are not in the file: 'l0m0' (lower_torso)", bad,
       [] {
         std::optional<Reader> out;
         return Reader::tryOpen(out, threeMarkerTrcFile(), fullMarkerSet());
       },
       [] { (void)Reader::open(threeMarkerTrcFile(), fullMarkerSet()); }},
      {"FileReader: a mapping of the wrong size", "file reader: the marker mapping has the wrong size",
       bad,
       [] {
         std::optional<Reader> out;
         return Reader::tryMake(out, threeMarkers(), {0, 1, 2}, io::trcAxisMapping());
       },
       [] { Reader reader(threeMarkers(), {0, 1, 2}, io::trcAxisMapping()); }},
  };
}

}  // namespace kiip::test
