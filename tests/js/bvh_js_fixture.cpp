// SPDX-License-Identifier: MIT
// Writes BVH files with Kiip's encoder and, beside each, the joint and End Site world
// positions that Kiip's forward kinematics gives (frame,joint,x,y,z), for bvh_check.mjs to
// compare with what three.js's BVHLoader makes of the same file.
//   bvh_js_fixture OUT_DIR               synthetic hierarchies (raw channels and builder)
//   bvh_js_fixture OUT_DIR IN.bvh ...    real files: read, sanitised, re-encoded
//   bvh_js_fixture OUT_DIR --retarget    a character retargeted from the synthetic actor
//                                        (millimetres); the expected positions are the
//                                        retargeter's own CharacterPose world positions
#include <kiip/calibration/calibrate.hpp>
#include <kiip/io/bvh.hpp>
#include <kiip/retarget/character_bvh_writer.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/character.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <span>
#include <string>
#include <vector>

namespace {

using kiip::Vec3d;
using kiip::io::BvhChannel;
using kiip::io::BvhFile;

void writeCase(const std::string& out_dir, const std::string& name, const BvhFile& file,
               std::size_t frame_step) {
  kiip::io::writeBvh(out_dir + "/" + name + ".bvh", file);
  std::string csv = "frame,joint,x,y,z\n";
  std::vector<Eigen::Isometry3d> world;
  char line[256];
  for (std::size_t f = 0; f < file.frames; f += frame_step) {
    kiip::io::bvhWorldTransforms(file, f, world);
    for (std::size_t j = 0; j < file.joints.size(); ++j) {
      const auto& joint = file.joints[j];
      auto put = [&](const std::string& label, const Vec3d& p) {
        std::snprintf(line, sizeof line, "%zu,%s,%.17g,%.17g,%.17g\n", f, label.c_str(), p.x(),
                      p.y(), p.z());
        csv += line;
      };
      put(joint.name, world[j].translation());
      if (joint.endSite) put(joint.name + ".End", world[j] * joint.endOffset);
    }
  }
  kiip::io::detail::writeTextFile(out_dir + "/" + name + ".csv", csv);
  std::printf("wrote %s/%s.bvh and .csv (%zu joints, %zu frames)\n", out_dir.c_str(),
              name.c_str(), file.joints.size(), file.frames);
}

// Every feature the writer must normalise: a non-zero root offset, positions after
// rotations, each rotation order, a repeated axis, a joint without channels, a non-root
// joint with position channels, leaves with and without End Sites, joints not listed
// depth first.
BvhFile rawCase() {
  BvhFile f;
  auto joint = [&](const char* name, int parent, Vec3d offset, std::vector<BvhChannel> channels) {
    kiip::io::BvhJoint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = std::move(channels);
    f.joints.push_back(std::move(j));
  };
  using C = BvhChannel;
  joint("Hips", -1, {3, 95, -2},
        {C::Yrotation, C::Xrotation, C::Zrotation, C::Xposition, C::Yposition, C::Zposition});
  joint("Spine", 0, {0, 12, 1}, {C::Xrotation, C::Yrotation, C::Zrotation});
  joint("LeftUpLeg", 0, {9, -6, 0}, {C::Xrotation, C::Zrotation, C::Yrotation});
  joint("Neck", 1, {0, 30, -2}, {C::Yrotation, C::Xrotation, C::Yrotation});
  joint("LeftLeg", 2, {0, -41, 1}, {C::Yrotation, C::Zrotation, C::Xrotation});
  joint("Head", 3, {0, 9, 1}, {C::Zrotation, C::Yrotation, C::Xrotation});
  joint("LeftFoot", 4, {0, -40, -3}, {C::Xposition, C::Yposition, C::Zposition, C::Zrotation,
                                      C::Xrotation, C::Yrotation});
  joint("LeftToe", 6, {0, -5, 12}, {});
  joint("Prop", 1, {20, 0, 0}, {C::Zrotation});
  f.joints[5].endSite = true;
  f.joints[5].endOffset = {0, 15, 2};
  f.frameTime = 1.0 / 30.0;
  f.frames = 40;
  for (std::size_t frame = 0; frame < f.frames; ++frame) {
    const double t = static_cast<double>(frame) * f.frameTime;
    std::size_t c = 0;
    for (const auto& j : f.joints)
      for (std::size_t k = 0; k < j.channels.size(); ++k, ++c) {
        const double phase = 0.7 * static_cast<double>(c);
        const double amplitude = kiip::io::isBvhRotation(j.channels[k]) ? 170.0 : 20.0;
        f.values.push_back(amplitude * std::sin(2.1 * t + phase) + 5.0 * static_cast<double>(k));
      }
  }
  return f;
}

BvhFile builderCase() {
  using kiip::io::BvhRotationOrder;
  kiip::io::BvhBuilder b(1.0 / 60.0);
  const int hips = b.addJoint("Hips", -1, {0, 1, 0}, BvhRotationOrder::ZXY);
  const int thigh = b.addJoint("Thigh_R", hips, {-0.1, -0.05, 0}, BvhRotationOrder::ZYX);
  const int shin = b.addJoint("Shin_R", thigh, {0, -0.42, 0}, BvhRotationOrder::XYZ);
  const int arm = b.addJoint("Arm-L", hips, {0.2, 0.5, 0}, BvhRotationOrder::YZX);
  b.setEndSite(shin, {0, -0.4, 0.02});
  (void)arm;
  for (int f = 0; f < 30; ++f) {
    const double t = f / 60.0;
    std::vector<Eigen::Quaterniond> q;
    for (int j = 0; j < 4; ++j)
      q.emplace_back(Eigen::AngleAxisd(3.0 * t + j, Vec3d(1, j, 2 - j).normalized()));
    b.addFrame({0.3 * t, 0.02 * std::sin(9 * t), -0.1 * t}, q);
  }
  return b.take();
}

/// A short synthetic take (walking over planted feet, so foot planting's IK acts) solved and
/// retargeted onto a character of other proportions with three spine and two neck joints,
/// roll joints, fingers and random rest rotations, in millimetres, turned z-up at rest. The
/// CSV holds what Kiip's retargeter says (CharacterPose world positions, End Sites from the
/// world rotations), not the BVH's forward kinematics: three.js must reach the same points
/// from the written channels.
void retargetCase(const std::string& out_dir) {
  using kiip::FullBody;
  const kiip::synth::Actor actor({.seed = 4, .gymSeconds = 6.0, .performanceSeconds = 2.0,
                                  .plantedFeet = true});
  kiip::MarkerFrame<double, 62> base, frame;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = kiip::synth::gymFrames<double>(actor);
  kiip::Calibration<double, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
  if (!kiip::calibrate<kiip::SvdRotation>(
           base, std::span<const kiip::MarkerFrame<double, 62>>(gym), calibration, report))
    kiip::fail("bvh_js_fixture: the synthetic actor's calibration failed");
  const kiip::Mat3d z_up = Eigen::AngleAxisd(-0.5 * 3.14159265358979323846, Vec3d::UnitX()).toRotationMatrix();
  const kiip::retarget::Character character =
      kiip::synth::makeCharacter(actor.body(), {.scale = 900.0,  // mm, 0.9x
                                                .armScale = 1.2,
                                                .legScale = 0.85,
                                                .aPoseDegrees = 35.0,
                                                .spineJoints = 3,
                                                .neckJoints = 2,
                                                .upperArmRoll = true,
                                                .forearmRoll = true,
                                                .fingerJoints = 3,
                                                .randomRestRotations = true,
                                                .orientation = z_up})
          .character;
  kiip::retarget::Retargeter<double> retargeter(character, calibration);
  kiip::retarget::CharacterPose<double> pose = retargeter.makePose();
  kiip::retarget::CharacterBvhWriter writer(character, 1.0 / actor.rate());
  const kiip::ActorSolver<double, FullBody, kiip::SvdRotation> solver(calibration);
  kiip::ActorPose<double, FullBody> actor_pose;
  std::string csv = "frame,joint,x,y,z\n";
  char line[256];
  std::size_t frames = 0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k, ++frames) {
    actor.frame(k, frame);
    (void)solver.solve(frame, actor_pose);
    retargeter.retarget(actor_pose, pose);
    writer.addFrame(pose);
    if (frames % 3 != 0) continue;
    for (std::size_t j = 0; j < character.size(); ++j) {
      // The written file's (sanitised) names; the builder keeps the character's order.
      const std::string& name = writer.file().joints[j].name;
      auto put = [&](const std::string& label, const Vec3d& p) {
        std::snprintf(line, sizeof line, "%zu,%s,%.17g,%.17g,%.17g\n", frames, label.c_str(),
                      p.x(), p.y(), p.z());
        csv += line;
      };
      put(name, pose.worldPosition[j]);
      if (character.joints[j].hasEnd)
        put(name + ".End", pose.worldPosition[j] + pose.worldRotation[j] * character.joints[j].endOffset);
    }
  }
  const std::string name = "retargeted_character";
  kiip::io::writeBvh(out_dir + "/" + name + ".bvh", writer.file());
  kiip::io::detail::writeTextFile(out_dir + "/" + name + ".csv", csv);
  std::printf("wrote %s/%s.bvh and .csv (%zu joints, %zu frames, root scale %.6g mm per metre)\n",
              out_dir.c_str(), name.c_str(), character.size(), frames, retargeter.scale());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [IN.bvh ...]\n", argv[0]);
    return 2;
  }
  try {
    const std::string out = argv[1];
    if (argc == 3 && std::string(argv[2]) == "--retarget") {
      retargetCase(out);
      return 0;
    }
    if (argc == 2) {
      writeCase(out, "synthetic_raw", rawCase(), 1);
      writeCase(out, "synthetic_builder", builderCase(), 1);
    }
    for (int i = 2; i < argc; ++i) {
      BvhFile file = kiip::io::readBvh(argv[i]);
      kiip::io::sanitizeBvhNames(file);
      std::string name = kiip::io::detail::fileNameOf(argv[i]).data();
      name = name.substr(0, name.rfind('.'));
      writeCase(out, name, file, file.frames > 40 ? file.frames / 40 : 1);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bvh_js_fixture: %s\n", e.what());
    return 1;
  }
  return 0;
}
