// SPDX-License-Identifier: MIT
// Kiip<Policies...>: policy assembly, the task states end to end on the synthetic actor,
// host conventions, plain-array outputs, reader failures, and the hasNew contract.
#include <boost/test/unit_test.hpp>

#include <kiip/convention/z_up_row.hpp>
#include <kiip/io/memory_reader.hpp>
#include <kiip/pipeline.hpp>
#include <kiip/synth/character.hpp>
#include <kiip/synth/synthetic_reader.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "print.hpp"

namespace {

using kiip::Task;
using ActorReader = kiip::synth::ActorReader<double>;

kiip::synth::ActorOptions shortActor() {
  kiip::synth::ActorOptions options;
  options.seed = 4;
  options.leadInSeconds = 0.25;
  options.gymSeconds = 8;
  options.performanceSeconds = 3;
  return options;
}

template <class Pipeline>
void updateUntil(Pipeline& kiip, auto done, int limit = 100000) {
  for (int i = 0; i < limit && !done(); ++i) BOOST_TEST_REQUIRE(kiip.update().isOk());
  BOOST_TEST_REQUIRE(done());
}

/// Base pose, gym capture and calibration, synchronously.
template <class Pipeline>
void calibratePipeline(Pipeline& kiip, double gym_seconds, double fps) {
  BOOST_TEST(kiip.task() == Task::None);
  BOOST_TEST(kiip.getCaptureLength() == -1);
  kiip.findBasePose();
  updateUntil(kiip, [&] { return kiip.hasBasePose(); });
  BOOST_TEST(kiip.task() == Task::None);
  BOOST_TEST_REQUIRE(kiip.captureGymMotion(gym_seconds, fps).isOk());
  kiip.update();
  BOOST_TEST(kiip.task() == Task::CaptureGymMotion);
  const int frames = static_cast<int>(std::lround(gym_seconds * fps));
  updateUntil(kiip, [&] { return kiip.getCaptureLength() == frames; });
  BOOST_TEST(kiip.task() == Task::None);
  BOOST_TEST_REQUIRE(kiip.processGymMotion().isOk());
  BOOST_TEST(!kiip.isGymMotionProcessed());
  kiip.update();
  BOOST_TEST_REQUIRE(kiip.isGymMotionProcessed(), kiip.status().reason());
  BOOST_TEST(kiip.task() == Task::ProcessMotion);
}

}  // namespace

BOOST_AUTO_TEST_CASE(policies_are_named_and_default) {
  using Default = kiip::Kiip<kiip::UseLog<kiip::NullLog>>;
  static_assert(std::is_same_v<Default::Scalar, double>);
  static_assert(std::is_same_v<Default::Topology, kiip::FullBody>);
  static_assert(std::is_same_v<Default::Rotation, kiip::SvdRotation>);
  static_assert(std::is_same_v<Default::Convention, kiip::YUpColumn>);
  static_assert(std::is_same_v<Default::Reader, ActorReader>);
  static_assert(std::is_same_v<kiip::Kiip<>::Log, kiip::FileLog>);
  using Custom = kiip::Kiip<kiip::UseConvention<kiip::ZUpRow>, kiip::UseScalar<float>,
                            kiip::UseTopology<kiip::ArmJig>, kiip::UseGymCapacity<100>,
                            kiip::UseRotation<kiip::TriangleRotation>>;
  static_assert(std::is_same_v<Custom::Scalar, float>);
  static_assert(std::is_same_v<Custom::Reader, kiip::synth::ArmJigReader<float>>);
  static_assert(Custom::gymCapacity == 100 && Custom::markerCount == 12);
  BOOST_TEST(true);  // compile-time checks above; compile_fail/ covers wrong policies
}

BOOST_AUTO_TEST_CASE(the_synthetic_actor_runs_end_to_end) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> kiip{ActorReader(shortActor())};
  calibratePipeline(kiip, 6.0, 60.0);
  const auto& actor = kiip.reader().actor();
  std::array<kiip::JointState<double>, 16> joints;
  std::array<kiip::LimbState<double>, 17> limbs;
  int solved = 0;
  double worst = 0.0;
  while (kiip.update().isOk()) {
    if (!kiip.hasNewActorJoints()) continue;
    BOOST_TEST(kiip.hasNewLimbs());
    BOOST_TEST(kiip.getActorJoints(joints));
    BOOST_TEST(!kiip.hasNewActorJoints());  // reading clears the flag
    BOOST_TEST(kiip.getLimbs(limbs));
    const auto truth = actor.truth<double>(kiip.reader().position() - 1);
    for (std::size_t j = 0; j < 16; ++j) {
      BOOST_TEST_REQUIRE(joints[j].quality == kiip::Quality::Calculated);
      worst = std::max(worst, (joints[j].position - truth.joints[j]).norm());
    }
    ++solved;
  }
  BOOST_TEST(kiip.status().code() == kiip::StatusCode::EndOfStream);
  BOOST_TEST(solved > 300);
  BOOST_TEST(worst < 1e-6, "worst joint error " << worst << " m");
  BOOST_TEST(!kiip.calibrationReport().hasWarnings());
  BOOST_TEST(kiip.framesRejected() == 0U);
}

BOOST_AUTO_TEST_CASE(occlusion_prediction_runs_through_the_pipeline) {
  // setSolveOptions' predictOccludedSeconds reaches the pipeline's solve (it keeps the
  // history): whole-limb occlusions give Predicted limbs, 3 to a host, and every joint the
  // plain pipeline calculates is the same.
  kiip::synth::ActorOptions options = shortActor();
  options.occlusions = 3;
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> plain{ActorReader(options)};
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> predicting{ActorReader(options)};
  BOOST_TEST_REQUIRE(predicting.setSolveOptions({.predictOccludedSeconds = 1.0}).isOk());
  calibratePipeline(plain, 6.0, 60.0);
  calibratePipeline(predicting, 6.0, 60.0);
  std::array<kiip::JointState<double>, 16> a, b;
  std::array<kiip::LimbState<double>, 17> la, lb;
  std::array<kiip::UserLimb, 17> user_limbs;
  int held = 0, user_held = 0, compared = 0;
  while (plain.update().isOk() && predicting.update().isOk()) {
    if (!plain.hasNewActorJoints()) continue;
    plain.getActorJoints(a);
    predicting.getActorJoints(b);
    plain.getLimbs(la);
    predicting.getLimbs(lb);
    predicting.getLimbs(user_limbs);
    for (std::size_t j = 0; j < 16; ++j) {
      BOOST_TEST_REQUIRE(((a[j].quality == kiip::Quality::Calculated) ==
                          (b[j].quality == kiip::Quality::Calculated)));
      if (a[j].quality == kiip::Quality::Calculated) BOOST_TEST_REQUIRE((a[j].position == b[j].position));
    }
    for (std::size_t l = 0; l < 17; ++l) {
      BOOST_TEST_REQUIRE((la[l].quality != kiip::Quality::Predicted));
      if (lb[l].quality != kiip::Quality::Predicted) continue;
      BOOST_TEST((la[l].quality == kiip::Quality::NotCalculated));
      ++held;
      user_held += user_limbs[l].quality == 3 ? 1 : 0;
    }
    ++compared;
  }
  BOOST_TEST(compared > 300);
  BOOST_TEST(held > 0);
  BOOST_TEST(user_held == held);
}

BOOST_AUTO_TEST_CASE(a_z_up_row_vector_host_sees_the_same_motion) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> maya{ActorReader(shortActor())};
  kiip::Kiip<kiip::UseLog<kiip::NullLog>, kiip::UseConvention<kiip::ZUpRow>> c4{
      ActorReader(shortActor())};
  calibratePipeline(maya, 6.0, 60.0);
  calibratePipeline(c4, 6.0, 60.0);
  using C4 = kiip::Convert<kiip::ZUpRow>;
  std::array<kiip::JointState<double>, 16> a, b;
  std::array<kiip::LimbState<double>, 17> la, lb;
  int compared = 0;
  while (maya.update().isOk() && c4.update().isOk()) {
    if (!maya.hasNewActorJoints()) continue;
    maya.getActorJoints(a);
    c4.getActorJoints(b);
    maya.getLimbs(la);
    c4.getLimbs(lb);
    for (std::size_t j = 0; j < 16; ++j) {
      BOOST_TEST((C4::pointFromHost(b[j].position) - a[j].position).norm() < 1e-12);
      // z is up in the C4 host: the head is high in z there, high in y here.
      BOOST_TEST(std::abs(b[j].position.z() - a[j].position.y()) < 1e-12);
    }
    // The host multiplies row vectors by its own matrices: p_host * R_host.
    const kiip::Vec3d p(0.1, 0.2, 0.3);
    const kiip::Vec3d host = (C4::pointToHost(p).transpose() * lb[4].deltaRotation).transpose();
    BOOST_TEST((C4::pointFromHost(host) - la[4].deltaRotation * p).norm() < 1e-12);
    ++compared;
  }
  BOOST_TEST(compared > 300);
}

BOOST_AUTO_TEST_CASE(plain_array_outputs_for_hosts_without_eigen) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> kiip{ActorReader(shortActor())};
  calibratePipeline(kiip, 6.0, 60.0);
  updateUntil(kiip, [&] { return kiip.hasNewActorJoints(); });
  std::array<kiip::JointState<double>, 16> joints;
  std::array<kiip::UserJoint, 16> user_joints;
  std::array<kiip::UserLimb, 17> user_limbs;
  std::array<kiip::UserMarker, 62> user_markers;
  kiip::MarkerFrame<double, 62> markers;
  BOOST_TEST(kiip.getActorJoints(user_joints));
  BOOST_TEST(!kiip.getActorJoints(joints));  // not new any more, still the latest value
  BOOST_TEST(kiip.getLimbs(user_limbs));
  BOOST_TEST(kiip.getMarkers(user_markers));
  BOOST_TEST(!kiip.getMarkers(markers));
  for (std::size_t j = 0; j < 16; ++j)
    for (int i = 0; i < 3; ++i)
      BOOST_TEST(user_joints[j].position[i] == static_cast<float>(joints[j].position[i]));
  BOOST_TEST(user_markers[5].position[1] == static_cast<float>(markers.markers[5].position.y()));
  BOOST_TEST(user_limbs[0].quality == 0);
  float det = 0;  // the rotation, row by row, is a rotation
  const float* r = user_limbs[3].deltaRotation;
  det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
        r[2] * (r[3] * r[7] - r[4] * r[6]);
  BOOST_TEST(std::abs(det - 1.0f) < 1e-4f);
}

namespace {
/// A reader that delivers a few frames and then fails, like a vendor SDK losing its server.
struct DyingReader {
  using Frame = kiip::MarkerFrame<double, 62>;
  kiip::synth::Actor actor{shortActor()};
  std::size_t next = 0;
  std::size_t dies_at = 40;
  kiip::ReadResult poll(Frame& frame) noexcept {
    if (next == dies_at) return kiip::ReadResult::Error;
    actor.frame(next++, frame);
    return kiip::ReadResult::Frame;
  }
  [[nodiscard]] std::string_view error() const noexcept { return "server connection lost"; }
};
}  // namespace

BOOST_AUTO_TEST_CASE(a_reader_that_dies_sets_the_status_and_a_new_pipeline_restarts) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>, kiip::UseReader<DyingReader>> kiip;
  kiip.findBasePose();
  kiip::Status status;
  for (int i = 0; i < 100; ++i) status = kiip.update();
  BOOST_TEST(status.code() == kiip::StatusCode::ReaderFailed);
  BOOST_TEST(std::string(status.reason()) == "server connection lost");
  BOOST_TEST(kiip.framesRead() == 40U);
  BOOST_TEST(kiip.hasBasePose());  // what was found before the failure stays
  // A wrong marker count from a reader is a rejected frame, not a crash.
  kiip::synth::Actor actor(shortActor());
  std::vector<kiip::MarkerFrame<double, 62>> frames(10);
  for (std::size_t k = 0; k < frames.size(); ++k) actor.frame(k, frames[k]);
  frames[3].count = 20;
  kiip::Kiip<kiip::UseLog<kiip::NullLog>, kiip::UseReader<kiip::MemoryReader<kiip::MarkerFrame<double, 62>>>>
      fresh{kiip::MemoryReader<kiip::MarkerFrame<double, 62>>(frames)};
  while (fresh.update().isOk()) {
  }
  BOOST_TEST(fresh.status().code() == kiip::StatusCode::EndOfStream);
  BOOST_TEST(fresh.framesRead() == 10U);
  BOOST_TEST(fresh.framesRejected() == 1U);
}

BOOST_AUTO_TEST_CASE(requests_out_of_order_are_refused_clearly) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> kiip{ActorReader(shortActor())};
  BOOST_TEST(kiip.captureGymMotion(1.0, 60.0).code() == kiip::StatusCode::NotCalibrated);
  BOOST_TEST(kiip.processGymMotion().code() == kiip::StatusCode::NotCalibrated);
  kiip.findBasePose();
  updateUntil(kiip, [&] { return kiip.hasBasePose(); });
  BOOST_TEST(kiip.captureGymMotion(-1.0, 60.0).code() == kiip::StatusCode::InvalidInput);
  BOOST_TEST(kiip.processGymMotion().code() == kiip::StatusCode::Busy);
  BOOST_TEST(kiip.captureGymMotion(1.0, 60.0).isOk());
  kiip.update();
  BOOST_TEST(kiip.captureGymMotion(1.0, 60.0).code() == kiip::StatusCode::Busy);
}

BOOST_AUTO_TEST_CASE(a_saved_calibration_skips_the_gym) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> first{ActorReader(shortActor())};
  calibratePipeline(first, 6.0, 60.0);
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> second{ActorReader(shortActor())};
  BOOST_TEST(second.useCalibration(first.calibration()).isOk());
  second.update();
  BOOST_TEST(second.isGymMotionProcessed());
  BOOST_TEST(second.task() == Task::ProcessMotion);
  BOOST_TEST(second.hasNewActorJoints());
}

BOOST_AUTO_TEST_CASE(skeleton_joints_are_stored_in_kiip_frame) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>, kiip::UseConvention<kiip::ZUpRow>> kiip{
      ActorReader(shortActor())};
  kiip::Mat4<double> hips = kiip::Mat4<double>::Identity();
  hips(3, 2) = 1.0;  // row-vector host: translation in the bottom row, 1 m up (z)
  BOOST_TEST(kiip.addSkeletonJoint(kiip::SkeletonRole::Hips, hips));
  BOOST_TEST(kiip.skeletonJointCount() == 1U);
  BOOST_TEST(!kiip.hasNewSkeletonJoints());
}

BOOST_AUTO_TEST_CASE(the_default_log_writes_kiip_log) {
  const std::string path = std::string(KIIP_TEST_BINARY_DIR) + "/pipeline_test.log";
  std::remove(path.c_str());
  {
    kiip::Kiip<> kiip{ActorReader(shortActor())};
    BOOST_TEST(kiip.log().setPath(path));
    kiip.findBasePose();
    for (int i = 0; i < 50; ++i) kiip.update();
  }
  std::FILE* file = std::fopen(path.c_str(), "r");
  BOOST_TEST_REQUIRE(file != nullptr);
  char line[512] = {};
  std::string text;
  while (std::fgets(line, sizeof line, file)) text += line;
  std::fclose(file);
  BOOST_TEST(text.find("searching for a base pose") != std::string::npos, text);
  BOOST_TEST(text.find("base pose found") != std::string::npos, text);
}

namespace {

/// The synthetic actor's skeleton as a host would add it: role by role, world rest
/// transforms in the host's convention.
template <class Pipeline>
void addActorSkeleton(Pipeline& kiip, const kiip::synth::Body& body, double scale) {
  using Host = typename Pipeline::Host;
  const auto made = kiip::synth::makeCharacter(body, {.scale = scale});
  const auto world = made.character.restWorld();
  for (std::size_t j = 0; j < world.size(); ++j) {
    kiip::Mat4<double> m = world[j].matrix();
    BOOST_TEST_REQUIRE(kiip.addSkeletonJoint(made.character.joints[j].role, Host::transformToHost(m)));
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(skeleton_joints_are_retargeted_in_the_host_convention) {
  using Pipeline = kiip::Kiip<kiip::UseLog<kiip::NullLog>, kiip::UseConvention<kiip::ZUpRow>>;
  using Host = Pipeline::Host;
  Pipeline kiip{ActorReader(shortActor())};
  const auto& body = kiip.reader().actor().body();
  addActorSkeleton(kiip, body, 1.0);
  // Set-up rules: no role, a duplicate role, or a shear are refused.
  BOOST_TEST(!kiip.addSkeletonJoint(kiip::SkeletonRole::None, kiip::Mat4<double>::Identity()));
  BOOST_TEST(!kiip.addSkeletonJoint(kiip::SkeletonRole::Hips, kiip::Mat4<double>::Identity()));
  kiip::Mat4<double> shear = kiip::Mat4<double>::Identity();
  shear(0, 1) = 0.5;
  BOOST_TEST(!kiip.addSkeletonJoint(kiip::SkeletonRole::Spine, shear));
  const std::size_t n = kiip.skeletonJointCount();
  BOOST_TEST_REQUIRE(n == 19U);
  BOOST_TEST(!kiip.hasNewSkeletonJoints());
  kiip::retarget::RetargetOptions options;
  options.footPlanting.enabled = false;  // the actor skates: planting would bend the legs
  kiip.setRetargetOptions(options);
  calibratePipeline(kiip, 6.0, 60.0);
  BOOST_TEST(!kiip.addSkeletonJoint(kiip::SkeletonRole::Spine, kiip::Mat4<double>::Identity()));
  updateUntil(kiip, [&] { return kiip.hasNewSkeletonJoints(); });
  // Frame by frame: the pipeline's output, back in Kiip's frame, is what a Retargeter of the
  // same character gives for the actor the pipeline solved (read through the host getters
  // too), joint by joint in the order added; local transforms compose to the world ones.
  auto made = kiip::synth::makeCharacter(body, {});
  for (auto& joint : made.character.joints) joint.hasEnd = false;  // joints added carry none
  kiip::retarget::Retargeter<double> reference(made.character, kiip.calibration(), options);
  auto expected = reference.makePose();
  std::vector<kiip::Mat4<double>> world(n), local(n);
  std::vector<kiip::Quality> quality(n);
  Pipeline::Joints joints;
  Pipeline::Limbs limbs;
  kiip::ActorPose<double, kiip::FullBody> pose;
  double worst = 0.0, worst_compose = 0.0, travelled = 0.0;
  for (int frame = 0; frame < 100; ++frame) {
    updateUntil(kiip, [&] { return kiip.hasNewSkeletonJoints(); });
    BOOST_TEST(kiip.getSkeletonJoints(world) == n);
    BOOST_TEST(!kiip.hasNewSkeletonJoints());  // reading cleared it
    BOOST_TEST(kiip.getSkeletonJoints(local, kiip::SkeletonSpace::Local) == n);
    BOOST_TEST(kiip.getSkeletonQuality(quality) == n);
    kiip.getActorJoints(joints);
    kiip.getLimbs(limbs);
    for (std::size_t j = 0; j < 16; ++j) {
      pose.joints[j].position = Host::pointFromHost(joints[j].position);
      pose.joints[j].quality = joints[j].quality;
    }
    for (std::size_t l = 0; l < 17; ++l) {
      pose.limbs[l].deltaRotation = Host::rotationFromHost(limbs[l].deltaRotation);
      pose.limbs[l].quality = limbs[l].quality;
    }
    reference.retarget(pose, expected);
    for (std::size_t j = 0; j < n; ++j) {
      const kiip::Mat4<double> w = Host::transformFromHost(world[j]);
      worst = std::max(worst, (w.topRightCorner<3, 1>() - expected.worldPosition[j]).norm());
      worst = std::max(worst, (w.topLeftCorner<3, 3>() - expected.worldRotation[j]).norm());
      BOOST_TEST((quality[j] == expected.quality[j]));
      const int p = made.character.joints[j].parent;
      if (p >= 0) {
        const kiip::Mat4<double> composed =
            Host::transformFromHost(world[static_cast<std::size_t>(p)]) * Host::transformFromHost(local[j]);
        worst_compose = std::max(worst_compose, (composed - w).norm());
      }
    }
    travelled = std::max(travelled, (expected.worldPosition[0] - made.character.joints[0].offset).norm());
  }
  BOOST_TEST_MESSAGE("pipeline retargeting: worst difference " << worst << " from a Retargeter");
  BOOST_TEST(travelled > 0.01);  // the character moved: the comparison means something
  BOOST_TEST(worst <= 1e-9);
  BOOST_TEST(worst_compose <= 1e-9);
}

BOOST_AUTO_TEST_CASE(a_whole_character_can_be_set_instead) {
  kiip::Kiip<kiip::UseLog<kiip::NullLog>> kiip{ActorReader(shortActor())};
  const auto made = kiip::synth::makeCharacter(kiip.reader().actor().body(),
                                               {.scale = 0.7, .fingerJoints = 3});
  kiip::retarget::Character broken = made.character;
  broken.joints[3].parent = 7;  // after itself
  BOOST_TEST(!kiip.setCharacter(broken).isOk());
  BOOST_TEST_REQUIRE(kiip.setCharacter(made.character).isOk());
  BOOST_TEST(!kiip.addSkeletonJoint(kiip::SkeletonRole::Hips, kiip::Mat4<double>::Identity()));
  calibratePipeline(kiip, 6.0, 60.0);
  updateUntil(kiip, [&] { return kiip.hasNewSkeletonJoints(); });
  std::vector<kiip::Mat4<double>> world(made.character.size());
  BOOST_TEST(kiip.getSkeletonJoints(world) == made.character.size());
  for (const auto& m : world) BOOST_TEST(m.allFinite());
}
