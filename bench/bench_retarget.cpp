// SPDX-License-Identifier: MIT
// Per-frame retargeting (Retargeter::retarget) onto a 20- and a 58-joint synthetic character,
// with foot planting on and off, beside the actor solve of the same frames and a
// straightforward reference implementation of the same mathematics (name maps, AngleAxis
// conversions, allocation per frame), checked against the Retargeter at set-up.
#include <benchmark/benchmark.h>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/character.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace {

using kiip::FullBody;
using kiip::SkeletonRole;
using Traits = kiip::TopologyTraits<FullBody>;
namespace rt = kiip::retarget;

// One actor walking over planted feet (so that planting has contacts to act on), 1 mm of
// marker noise, calibrated once; its performance solved once for the retargeting benchmarks.
template <class S>
struct Scene {
  kiip::synth::Actor actor;
  kiip::Calibration<S, FullBody> calibration;
  std::vector<kiip::MarkerFrame<S, 62>> frames;
  std::vector<kiip::ActorPose<S, FullBody>> poses;

  Scene()
      : actor(kiip::synth::ActorOptions{.seed = 7, .gymSeconds = 20.0, .performanceSeconds = 10.0,
                                        .noiseMm = 1.0, .plantedFeet = true}) {
    kiip::MarkerFrame<S, 62> base;
    actor.frame(actor.basePoseFrame(), base);
    const auto gym = kiip::synth::gymFrames<S>(actor);
    kiip::CalibrationReport<FullBody> report;
    if (!kiip::calibrate<kiip::SvdRotation>(base, std::span<const kiip::MarkerFrame<S, 62>>(gym),
                                            calibration, report)
             .isOk()) {
      std::fprintf(stderr, "bench_retarget: calibration failed\n");
      std::abort();
    }
    const kiip::ActorSolver<S, FullBody, kiip::SvdRotation> solver(calibration);
    frames.resize(actor.frameCount() - actor.performanceBegin());
    poses.resize(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      actor.frame(actor.performanceBegin() + k, frames[k]);
      (void)solver.solve(frames[k], poses[k]);
    }
  }
};

template <class S>
const Scene<S>& scene() {
  static const Scene<S> s;
  return s;
}

// The two characters: other proportions than the actor's, arms in an A-pose, rest rotations
// that are not the identity. Small: one spine joint (hips, spine, chest, head, clavicles,
// arms, legs, toes). Large: three spine and two neck joints, upper-arm and forearm roll
// joints and five three-joint fingers per hand.
kiip::synth::CharacterSpec smallSpec() {
  return {.scale = 1.1, .armScale = 0.95, .legScale = 1.05, .aPoseDegrees = 40.0,
          .spineJoints = 1, .randomRestRotations = true, .seed = 2};
}
kiip::synth::CharacterSpec largeSpec() {
  return {.scale = 0.9, .armScale = 1.1, .legScale = 0.9, .aPoseDegrees = 40.0,
          .spineJoints = 3, .neckJoints = 2, .upperArmRoll = true, .forearmRoll = true,
          .fingerJoints = 3, .randomRestRotations = true, .seed = 5};
}

const rt::Character& character(bool large) {
  static const rt::Character small_c = kiip::synth::makeCharacter(scene<double>().actor.body(), smallSpec()).character;
  static const rt::Character large_c = kiip::synth::makeCharacter(scene<double>().actor.body(), largeSpec()).character;
  return large ? large_c : small_c;
}

rt::RetargetOptions options(bool planting) {
  rt::RetargetOptions o;
  o.footPlanting.enabled = planting;
  return o;
}

// --- the reference: the same per-frame mathematics, written the first way that comes to
// mind: joints and limbs by name in std::map, quaternions through AngleAxis, textbook
// slerp and swing-twist, world positions by walking each joint's path to the root, a new
// output every frame. No foot planting, no holding of lost limbs (every limb of this take
// is solved in every frame; the set-up checks it).
namespace reference {

struct Drive {
  std::string kind = "rest";  // "rest", "limb", "chain"
  std::string limb, other;    // limb: twist measured relative to `other`; chain: slerp ends
  double fraction = 0.0;
  double twistShare = 0.0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

struct Joint {
  std::string name;
  Eigen::Matrix3d worldRotation, localRotation;
  Eigen::Vector3d worldPosition, localTranslation;
};

class Retargeter {
 public:
  // Rest alignment G and the root scale are taken from the library's set-up (they are set-up,
  // not frame path); the bone alignments, drives and targets are derived again here.
  Retargeter(const rt::Character& c, const kiip::Calibration<double, FullBody>& calibration,
             const rt::Retargeter<double>& library)
      : scale_(library.scale()) {
    std::map<std::string, Eigen::Vector3d> base;
    for (std::size_t j = 0; j < Traits::jointCount; ++j)
      base[std::string(Traits::jointName(j))] = calibration.jointInParent[j];
    std::map<SkeletonRole, std::string> by_role;
    std::map<std::string, Eigen::Matrix3d> rest_rot;
    std::map<std::string, Eigen::Vector3d> rest_pos;
    std::vector<std::string> spine, neck;
    for (std::size_t j = 0; j < c.size(); ++j) {
      const rt::CharacterJoint& joint = c.joints[j];
      order_.push_back(joint.name);
      parent_[joint.name] = joint.parent < 0 ? "" : c.joints[static_cast<std::size_t>(joint.parent)].name;
      restLocal_[joint.name] = joint.rotation;
      drive_[joint.name] = Drive{};
      offset_[joint.name] = joint.offset;
      if (joint.role == SkeletonRole::Spine) spine.push_back(joint.name);
      else if (joint.role == SkeletonRole::Neck) neck.push_back(joint.name);
      else if (joint.role != SkeletonRole::None) by_role[joint.role] = joint.name;
      const Eigen::Matrix3d g = library.restAlignment();
      if (joint.parent < 0) {
        rest_rot[joint.name] = g * joint.rotation;
        rest_pos[joint.name] = g * joint.offset;
      } else {
        const std::string& p = parent_[joint.name];
        rest_rot[joint.name] = rest_rot[p] * joint.rotation;
        rest_pos[joint.name] = rest_pos[p] + rest_rot[p] * joint.offset;
      }
    }
    root_ = order_.front();
    rootRestRot_ = rest_rot[root_];
    rootRestPos_ = rest_pos[root_];
    auto has = [&](SkeletonRole r) { return by_role.count(r) > 0; };
    // The minimal rotation from the character's rest bone onto the actor's base-pose bone.
    auto bone = [&](SkeletonRole from, SkeletonRole to, const std::string& actor_from,
                    const std::string& actor_to) -> Eigen::Matrix3d {
      if (!has(from) || !has(to)) return Eigen::Matrix3d::Identity();
      const Eigen::Vector3d mine = rest_pos[by_role[to]] - rest_pos[by_role[from]];
      const Eigen::Vector3d theirs = base[actor_to] - base[actor_from];
      const Eigen::Vector3d axis = mine.cross(theirs);
      if (axis.norm() < 1e-15) return Eigen::Matrix3d::Identity();
      return Eigen::AngleAxisd(std::atan2(axis.norm(), mine.dot(theirs)), axis.normalized())
          .toRotationMatrix();
    };
    std::map<std::string, Eigen::Matrix3d> align;
    for (const auto& name : order_) align[name] = Eigen::Matrix3d::Identity();
    auto drive = [&](SkeletonRole r, const std::string& limb, const Eigen::Matrix3d& a) {
      if (!has(r)) return;
      drive_[by_role[r]].kind = "limb";
      drive_[by_role[r]].limb = limb;
      align[by_role[r]] = a;
    };
    drive(SkeletonRole::Hips, "lower_torso", Eigen::Matrix3d::Identity());
    using R = kiip::SidedRoles;
    for (std::size_t s = 0; s < 2; ++s) {
      const std::string x = s == 0 ? "_l" : "_r";
      const Eigen::Matrix3d clavicle = bone(R::clavicle[s], R::shoulder[s], "sternoclavicular" + x, "shoulder" + x);
      const Eigen::Matrix3d upper_arm = bone(R::shoulder[s], R::elbow[s], "shoulder" + x, "elbow" + x);
      const Eigen::Matrix3d forearm = bone(R::elbow[s], R::wrist[s], "elbow" + x, "wrist" + x);
      const Eigen::Matrix3d thigh = bone(R::hip[s], R::knee[s], "hip" + x, "knee" + x);
      const Eigen::Matrix3d shin = bone(R::knee[s], R::ankle[s], "knee" + x, "ankle" + x);
      drive(R::clavicle[s], "clavicle" + x, clavicle);
      drive(R::shoulder[s], "upper_arm" + x, upper_arm);
      drive(R::elbow[s], "lower_arm" + x, forearm);
      drive(R::wrist[s], "hand" + x, forearm);
      drive(R::hip[s], "upper_leg" + x, thigh);
      drive(R::knee[s], "lower_leg" + x, shin);
      drive(R::ankle[s], "foot" + x, shin);
      // Roll joints (all on the chain in these characters): the bone keeps 1 - share of its
      // twist relative to the parent limb, the roll joint takes the whole limb rotation.
      auto roll = [&](SkeletonRole bone_role, SkeletonRole roll_role, const std::string& limb,
                      const std::string& parent_limb, const Eigen::Vector3d& actor_axis,
                      double share, const Eigen::Matrix3d& a) {
        if (!has(bone_role) || !has(roll_role)) return;
        Drive& owner = drive_[by_role[bone_role]];
        owner.twistShare = share;
        owner.other = parent_limb;
        owner.axis = actor_axis.normalized();
        Drive& r = drive_[by_role[roll_role]];
        r.kind = "limb";
        r.limb = limb;
        align[by_role[roll_role]] = a;
      };
      roll(R::shoulder[s], R::upperArmRoll[s], "upper_arm" + x, "clavicle" + x,
           base["elbow" + x] - base["shoulder" + x], 0.5, upper_arm);
      roll(R::elbow[s], R::forearmRoll[s], "lower_arm" + x, "upper_arm" + x,
           base["wrist" + x] - base["elbow" + x], 0.5, forearm);
    }
    auto chain = [&](const std::vector<std::string>& links, SkeletonRole end,
                     const std::string& from, const std::string& to) {
      const double m = static_cast<double>(links.size() + (has(end) ? 1 : 0));
      for (std::size_t k = 0; k < links.size(); ++k) {
        Drive& d = drive_[links[k]];
        d.kind = "chain";
        d.limb = from;
        d.other = to;
        d.fraction = static_cast<double>(k + 1) / m;
      }
      if (has(end)) {
        drive_[by_role[end]].kind = "limb";
        drive_[by_role[end]].limb = to;
      }
    };
    chain(spine, SkeletonRole::Chest, "lower_torso", "upper_torso");
    chain(neck, SkeletonRole::Head, "upper_torso", "head");
    for (const auto& name : order_) target_[name] = align[name] * rest_rot[name];
    hips_ = by_role[SkeletonRole::Hips];
    const Eigen::Vector3d pelvis_c =
        0.5 * (rest_pos[by_role[SkeletonRole::HipLeft]] + rest_pos[by_role[SkeletonRole::HipRight]]);
    hipsOffset_ = rest_pos[hips_] - pelvis_c;
  }

  std::vector<Joint> retarget(const kiip::ActorPose<double, FullBody>& pose) const {
    std::map<std::string, Eigen::Matrix3d> delta;
    std::map<std::string, Eigen::Quaterniond> quat;
    for (std::size_t l = 0; l < Traits::limbCount; ++l) {
      const std::string name(Traits::limbName(l));
      delta[name] = pose.limbs[l].deltaRotation;
      quat[name] = Eigen::Quaterniond(Eigen::AngleAxisd(pose.limbs[l].deltaRotation));
    }
    std::map<std::string, Eigen::Matrix3d> world;
    for (const auto& name : order_) {
      const Drive& d = drive_.at(name);
      if (d.kind == "limb") {
        Eigen::Matrix3d r = delta[d.limb];
        if (d.twistShare != 0.0) {
          const double theta = twistAngle(quat[d.other].conjugate() * quat[d.limb], d.axis);
          r = r * Eigen::AngleAxisd(-d.twistShare * theta, d.axis).toRotationMatrix();
        }
        world[name] = r * target_.at(name);
      } else if (d.kind == "chain") {
        world[name] = slerp(quat[d.limb], quat[d.other], d.fraction).toRotationMatrix() * target_.at(name);
      } else {
        const std::string& p = parent_.at(name);
        world[name] = p.empty() ? rootRestRot_ : Eigen::Matrix3d(world[p] * restLocal_.at(name));
      }
    }
    const auto hip = [&](const char* n) {
      return pose.joints[static_cast<std::size_t>(Traits::findJoint(n).value())].position;
    };
    Eigen::Vector3d pelvis = 0.5 * (hip("hip_l") + hip("hip_r"));
    pelvis *= scale_;  // both floors at y = 0
    std::vector<Joint> out;
    for (const auto& name : order_) {
      Joint joint;
      joint.name = name;
      joint.worldRotation = world[name];
      joint.worldPosition = position(name, world, pelvis, delta["lower_torso"]);
      const std::string& p = parent_.at(name);
      if (p.empty()) {
        joint.localRotation = joint.worldRotation;
        joint.localTranslation = joint.worldPosition;
      } else {
        const Eigen::Vector3d parent_position = position(p, world, pelvis, delta["lower_torso"]);
        joint.localRotation = world[p].transpose() * joint.worldRotation;
        joint.localTranslation = world[p].transpose() * (joint.worldPosition - parent_position);
      }
      out.push_back(joint);
    }
    return out;
  }

 private:
  // The signed angle of q's twist about `axis`: the twist is q's part along the axis.
  static double twistAngle(const Eigen::Quaterniond& q, const Eigen::Vector3d& axis) {
    const Eigen::Vector3d along = q.vec().dot(axis) * axis;
    Eigen::Quaterniond twist(q.w(), along.x(), along.y(), along.z());
    if (twist.norm() < 1e-12) return 0.0;
    twist.normalize();
    const Eigen::AngleAxisd aa(twist);
    return aa.axis().dot(axis) < 0.0 ? -aa.angle() : aa.angle();
  }
  // Textbook slerp: a's rotation, then t of the shortest rotation from a to b.
  static Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t) {
    Eigen::Quaterniond relative = a.conjugate() * b;
    if (relative.w() < 0.0) relative.coeffs() = -relative.coeffs();
    const Eigen::AngleAxisd aa(relative);
    return a * Eigen::Quaterniond(Eigen::AngleAxisd(t * aa.angle(), aa.axis()));
  }
  // The joint's world position, walking its path up to the hips (or the root).
  Eigen::Vector3d position(const std::string& name, std::map<std::string, Eigen::Matrix3d>& world,
                           const Eigen::Vector3d& pelvis, const Eigen::Matrix3d& hips_delta) const {
    std::vector<std::string> path;
    std::string at = name;
    while (at != hips_ && !at.empty()) {
      path.push_back(at);
      at = parent_.at(at);
    }
    Eigen::Vector3d p = at.empty() ? rootRestPos_ : Eigen::Vector3d(pelvis + hips_delta * hipsOffset_);
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const std::string& parent = parent_.at(*it);
      if (parent.empty()) p = rootRestPos_;
      else p += world[parent] * offset_.at(*it);
    }
    return p;
  }

  double scale_ = 1.0;
  std::vector<std::string> order_;
  std::map<std::string, std::string> parent_;
  std::map<std::string, Eigen::Matrix3d> restLocal_, target_;
  std::map<std::string, Eigen::Vector3d> offset_;
  std::map<std::string, Drive> drive_;
  std::string root_, hips_;
  Eigen::Matrix3d rootRestRot_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rootRestPos_ = Eigen::Vector3d::Zero(), hipsOffset_ = Eigen::Vector3d::Zero();
};

}  // namespace reference

// Checks once, over every frame, that the reference computes what the Retargeter does
// (without planting); aborts the binary otherwise, so a table is never read off a strawman.
void verifyReference(bool large) {
  static bool done[2] = {false, false};
  if (done[large ? 1 : 0]) return;
  done[large ? 1 : 0] = true;
  const auto& s = scene<double>();
  const rt::Character& c = character(large);
  rt::Retargeter<double> library(c, s.calibration, options(false));
  const reference::Retargeter ref(c, s.calibration, library);
  auto out = library.makePose();
  double rot = 0.0, pos = 0.0, local_rot = 0.0, local_pos = 0.0;
  for (const auto& pose : s.poses) {
    for (const auto& limb : pose.limbs)
      if (limb.quality != kiip::Quality::Calculated) {
        std::fprintf(stderr, "bench_retarget: a limb was not solved; the reference cannot hold\n");
        std::abort();
      }
    library.retarget(pose, out);
    const std::vector<reference::Joint> expected = ref.retarget(pose);
    for (std::size_t j = 0; j < c.size(); ++j) {
      rot = std::max(rot, (out.worldRotation[j] - expected[j].worldRotation).cwiseAbs().maxCoeff());
      pos = std::max(pos, (out.worldPosition[j] - expected[j].worldPosition).cwiseAbs().maxCoeff());
      local_rot = std::max(local_rot, (out.localRotation[j] - expected[j].localRotation).cwiseAbs().maxCoeff());
      local_pos = std::max(local_pos, (out.localTranslation[j] - expected[j].localTranslation).cwiseAbs().maxCoeff());
    }
  }
  std::fprintf(stderr,
               "bench_retarget: %zu joints, reference vs Retargeter over %zu frames: largest "
               "element difference world rotation %.2e, world position %.2e m, local rotation "
               "%.2e, local translation %.2e m\n",
               c.size(), s.poses.size(), rot, pos, local_rot, local_pos);
  if (!(rot <= 1e-9 && pos <= 1e-9 && local_rot <= 1e-9 && local_pos <= 1e-9)) {
    std::fprintf(stderr, "bench_retarget: the reference does not agree with the Retargeter\n");
    std::abort();
  }
}

// How many frames the planting path pins a foot in (so that its IK is part of the time).
void reportContacts(bool large) {
  static bool done[2] = {false, false};
  if (done[large ? 1 : 0]) return;
  done[large ? 1 : 0] = true;
  const auto& s = scene<double>();
  rt::Retargeter<double> r(character(large), s.calibration, options(true));
  auto out = r.makePose();
  std::size_t contacts = 0;
  for (const auto& pose : s.poses) {
    r.retarget(pose, out);
    contacts += (out.feet[0].planting > 0.0 ? 1U : 0U) + (out.feet[1].planting > 0.0 ? 1U : 0U);
  }
  std::fprintf(stderr, "bench_retarget: %zu joints, planting: a foot planted in %.0f %% of foot-frames\n",
               character(large).size(),
               100.0 * static_cast<double>(contacts) / (2.0 * static_cast<double>(s.poses.size())));
}

template <class S>
void BM_Retarget(benchmark::State& state, bool large, bool planting) {
  const auto& s = scene<S>();
  if (planting) reportContacts(large);
  rt::Retargeter<S> retargeter(character(large), s.calibration, options(planting));
  auto out = retargeter.makePose();
  std::size_t k = 0;
  for (auto _ : state) {
    retargeter.retarget(s.poses[k], out);
    benchmark::DoNotOptimize(out.localRotation.data());
    benchmark::ClobberMemory();
    if (++k == s.poses.size()) k = 0;
  }
  state.counters["joints"] = static_cast<double>(out.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_RetargetDouble(benchmark::State& state, bool large, bool planting) {
  BM_Retarget<double>(state, large, planting);
}
void BM_RetargetFloat(benchmark::State& state, bool large, bool planting) {
  BM_Retarget<float>(state, large, planting);
}

void BM_RetargetReference(benchmark::State& state, bool large) {
  verifyReference(large);
  const auto& s = scene<double>();
  const rt::Retargeter<double> library(character(large), s.calibration, options(false));
  const reference::Retargeter ref(character(large), s.calibration, library);
  std::size_t k = 0;
  for (auto _ : state) {
    auto out = ref.retarget(s.poses[k]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    if (++k == s.poses.size()) k = 0;
  }
  state.counters["joints"] = static_cast<double>(character(large).size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

template <class S>
void BM_Solve(benchmark::State& state) {
  const auto& s = scene<S>();
  const kiip::ActorSolver<S, FullBody, kiip::SvdRotation> solver(s.calibration);
  kiip::ActorPose<S, FullBody> pose;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(s.frames[k], pose));
    benchmark::DoNotOptimize(pose);
    if (++k == s.frames.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK_CAPTURE(BM_RetargetDouble, small_off, false, false)->Name("retarget/20_joints/planting_off/double");
BENCHMARK_CAPTURE(BM_RetargetDouble, small_on, false, true)->Name("retarget/20_joints/planting_on/double");
BENCHMARK_CAPTURE(BM_RetargetReference, small, false)->Name("retarget/20_joints/planting_off/reference");
BENCHMARK_CAPTURE(BM_RetargetDouble, large_off, true, false)->Name("retarget/58_joints/planting_off/double");
BENCHMARK_CAPTURE(BM_RetargetDouble, large_on, true, true)->Name("retarget/58_joints/planting_on/double");
BENCHMARK_CAPTURE(BM_RetargetReference, large, true)->Name("retarget/58_joints/planting_off/reference");
BENCHMARK_CAPTURE(BM_RetargetFloat, small_off_f, false, false)->Name("retarget/20_joints/planting_off/float");
BENCHMARK_CAPTURE(BM_RetargetFloat, small_on_f, false, true)->Name("retarget/20_joints/planting_on/float");
BENCHMARK_CAPTURE(BM_RetargetFloat, large_off_f, true, false)->Name("retarget/58_joints/planting_off/float");
BENCHMARK_CAPTURE(BM_RetargetFloat, large_on_f, true, true)->Name("retarget/58_joints/planting_on/float");
BENCHMARK(BM_Solve<double>)->Name("solve/full_body/double/svd");
BENCHMARK(BM_Solve<float>)->Name("solve/full_body/float/svd");

BENCHMARK_MAIN();
