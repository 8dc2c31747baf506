// SPDX-License-Identifier: MIT
// The causal filter's contract, for every shipped estimator: no look-ahead, no allocation
// on the frame path, quality flags and NaN honoured, re-seeding after gaps, jumps and time
// going back, reset(), refused options, float.
#include <boost/test/unit_test.hpp>

#include <kiip/filter/causal.hpp>
#include <kiip/filter/joint_filter.hpp>
#include <kiip/filter/constant_velocity.hpp>
#include <kiip/filter/one_euro.hpp>
#include <kiip/filter/pose_filter.hpp>
#include <kiip/topology/runtime.hpp>

#include <cmath>
#include <limits>
#include <tuple>

#include "allocation_counter.hpp"
#include "print.hpp"
#include "solved_take.hpp"

namespace {

using kiip::FullBody;
using kiip::Quality;
using Pose = kiip::ActorPose<double, FullBody>;
namespace kf = kiip::filter;

template <class E>
using FilterOf = kf::JointFilter<double, FullBody, E>;
/// The default and every candidate it was measured against.
using Filters = std::tuple<kf::CausalFilter<double, FullBody>, FilterOf<kf::ConstantAcceleration<double>>,
                           FilterOf<kf::ConstantVelocity<double>>, FilterOf<kf::OneEuro<double>>>;

static_assert(kf::JointEstimator<kf::ConstantAcceleration<float>, float>);
static_assert(kf::JointEstimator<kf::ConstantVelocity<float>, float>);
static_assert(kf::JointEstimator<kf::OneEuro<float>, float>);
static_assert(kf::PoseFilter<kf::CausalFilter<double, FullBody>, double, FullBody>);
static_assert(kf::PoseFilter<kf::NoFilter, double, FullBody>);
using Runtime = kiip::RuntimeTopology<32, 256, 8>;
static_assert(kf::PoseFilter<kf::CausalFilter<double, Runtime>, double, Runtime>);

/// A short noisy walk, solved once for every test of this file.
const kiip::test::SolvedTake<double>& walk() {
  static const auto take = kiip::test::solveActor<double>(
      {.seed = 2, .gymSeconds = 6, .performanceSeconds = 3, .noiseMm = 1.0});
  return take;
}

std::vector<Pose> filtered(const std::vector<Pose>& poses, auto& filter) {
  std::vector<Pose> out = poses;
  for (Pose& p : out) filter.apply(p);
  return out;
}

bool samePose(const Pose& a, const Pose& b) {
  for (std::size_t j = 0; j < 16; ++j) {
    if (a.joints[j].quality != b.joints[j].quality) return false;
    const auto& pa = a.joints[j].position;
    const auto& pb = b.joints[j].position;
    for (int i = 0; i < 3; ++i)
      if (!(pa[i] == pb[i]) && !(std::isnan(pa[i]) && std::isnan(pb[i]))) return false;
  }
  return true;
}

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(output_at_a_frame_does_not_change_when_later_frames_change, F,
                              Filters) {
  const auto& take = walk();
  BOOST_TEST_REQUIRE(take.status.isOk());
  const std::size_t t = 150;
  std::vector<Pose> changed = take.poses;
  // After frame t: every joint moved 3 cm, one joint lost, one NaN.
  for (std::size_t k = t + 1; k < changed.size(); ++k)
    for (std::size_t j = 0; j < 16; ++j) changed[k].joints[j].position += kiip::Vec3d(0.03, -0.02, 0.01);
  changed[t + 1].joints[3].quality = Quality::NotCalculated;
  changed[t + 2].joints[5].position.x() = not_a_number;
  F a, b;
  const auto original = filtered(take.poses, a);
  const auto altered = filtered(changed, b);
  for (std::size_t k = 0; k <= t; ++k) BOOST_TEST_REQUIRE(samePose(original[k], altered[k]), "frame " << k);
  // The change does reach the output after t (so the comparison above could fail).
  BOOST_TEST(!samePose(original[t + 1], altered[t + 1]));
  BOOST_TEST(!samePose(original[t + 10], altered[t + 10]));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(the_frame_path_never_allocates, F, Filters) {
  const auto& take = walk();
  F filter;
  std::vector<Pose> poses = take.poses;  // allocated before counting
  poses[40].joints[2].quality = Quality::NotCalculated;
  const kiip::test::AllocationCounter counter;
  for (Pose& p : poses) filter.apply(p);
  filter.reset();
  for (Pose& p : poses) filter.apply(p);
  if constexpr (kiip::test::allocationsCounted) BOOST_TEST(counter.count() == 0);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(a_joint_not_calculated_passes_through_and_reseeds_after_the_gap, F,
                              Filters) {
  const auto& take = walk();
  std::vector<Pose> poses = take.poses;
  const std::size_t joint = 5;  // wrist_l
  const std::size_t gap_begin = 250, gap_end = 286;  // 0.3 s, walking
  for (std::size_t k = gap_begin; k < gap_end; ++k) {
    poses[k].joints[joint].quality = k % 2 == 0 ? Quality::NotCalculated : Quality::Impossible;
    poses[k].joints[joint].position.setConstant(not_a_number);
  }
  // The wrist moves on during the gap: a filter that carried its old state over would
  // land far from the measurement after it.
  BOOST_TEST_REQUIRE((take.truth[gap_end][joint] - take.truth[gap_begin - 1][joint]).norm() > 0.05);
  F filter({}, {.jumpMm = 1e6});  // no jump test: only the gap may re-seed it
  for (std::size_t k = 0; k < poses.size(); ++k) {
    Pose p = poses[k];
    filter.apply(p);
    if (k >= gap_begin && k < gap_end) {
      BOOST_TEST(p.joints[joint].quality == poses[k].joints[joint].quality);
      BOOST_TEST(!p.joints[joint].position.allFinite());  // never a made-up value
      BOOST_TEST(!filter.seeded(joint));
      BOOST_TEST(p.joints[4].position.allFinite());  // its neighbours are still filtered
    }
    if (k == gap_end) {
      // The first frame after the gap is the measurement (on the filtered root point, for a
      // root-relative filter): nothing stale pulls it.
      BOOST_TEST((p.joints[joint].position - poses[k].joints[joint].position).norm() < 2e-3);
      BOOST_TEST(filter.seeded(joint));
    }
    if (k == gap_end + 1) BOOST_TEST(p.joints[joint].position != poses[k].joints[joint].position);
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(a_calculated_joint_with_nan_is_left_alone_and_does_not_poison_later_frames,
                              F, Filters) {
  const auto& take = walk();
  std::vector<Pose> poses = take.poses;
  poses[60].joints[7].position.y() = not_a_number;  // flagged Calculated, but not a number
  F filter;
  const auto out = filtered(poses, filter);
  BOOST_TEST(std::isnan(out[60].joints[7].position.y()));
  BOOST_TEST((out[61].joints[7].position - poses[61].joints[7].position).norm() < 2e-3);  // re-seeded
  for (std::size_t k = 61; k < out.size(); ++k) BOOST_TEST_REQUIRE(out[k].joints[7].position.allFinite());
}

BOOST_AUTO_TEST_CASE_TEMPLATE(reset_time_going_back_and_long_steps_reseed_every_joint, F, Filters) {
  const auto& take = walk();
  const std::size_t k = 120;
  const auto reseeds_at = [&](auto mutate) {
    F filter;
    for (std::size_t i = 0; i < k; ++i) {
      Pose p = take.poses[i];
      filter.apply(p);
    }
    Pose p = take.poses[k];
    mutate(filter, p);
    filter.apply(p);
    return samePose(p, [&] {
      Pose raw = take.poses[k];
      raw.time = p.time;
      return raw;
    }());
  };
  BOOST_TEST(reseeds_at([](auto& f, Pose&) { f.reset(); }));
  BOOST_TEST(reseeds_at([](auto&, Pose& p) { p.time = 0.0; }));  // a looped file
  BOOST_TEST(reseeds_at([](auto&, Pose& p) { p.time += 0.2; }));  // frames lost
  BOOST_TEST(!reseeds_at([](auto&, Pose&) {}));                   // the control
}

BOOST_AUTO_TEST_CASE_TEMPLATE(a_joint_that_jumps_further_than_the_threshold_reseeds, F, Filters) {
  const auto& take = walk();
  std::vector<Pose> poses = take.poses;
  for (std::size_t k = 90; k < poses.size(); ++k) poses[k].joints[11].position.x() += 0.5;  // 50 cm
  for (std::size_t k = 90; k < poses.size(); ++k) poses[k].joints[12].position.x() += 0.05;  // 5 cm
  F filter;
  const auto out = filtered(poses, filter);
  BOOST_TEST(filter.jumpReseeds() == 1);
  BOOST_TEST((out[90].joints[11].position - poses[90].joints[11].position).norm() < 2e-3);
  BOOST_TEST(out[90].joints[12].position != poses[90].joints[12].position);  // followed, not re-seeded
}

BOOST_AUTO_TEST_CASE(options_out_of_range_are_refused_and_the_filter_passes_poses_through) {
  const auto& take = walk();
  const kf::CausalFilter<double, FullBody> bad_jerk({.relative = {.jerkNoise = -1.0}});
  BOOST_TEST(!bad_jerk.status().isOk());
  BOOST_TEST(std::string(bad_jerk.status().reason()).find("jerkNoise") != std::string::npos);
  const kf::CausalFilter<double, FullBody> bad_gap({}, {.maxGapSeconds = 0.0});
  BOOST_TEST(!bad_gap.status().isOk());
  const FilterOf<kf::OneEuro<double>> bad_cutoff({.minCutoffHz = not_a_number});
  BOOST_TEST(!bad_cutoff.status().isOk());
  const FilterOf<kf::ConstantVelocity<double>> bad_sigma({.measurementMm = 0.0});
  BOOST_TEST(!bad_sigma.status().isOk());
  const kf::CausalFilter<double, FullBody> defaults;
  BOOST_TEST(defaults.status().isOk());
  BOOST_TEST(defaults.rootJointCount() == 3U);  // waist and hips: the lower torso's joints
  kf::CausalFilter<double, FullBody> filter({.root = {.measurementMm = -1.0}});
  const auto out = filtered(take.poses, filter);
  for (std::size_t k = 0; k < out.size(); ++k) BOOST_TEST_REQUIRE(samePose(out[k], take.poses[k]));
}

BOOST_AUTO_TEST_CASE(the_float_filter_follows_the_double_one) {
  const auto& take = walk();
  kf::CausalFilter<double, FullBody> in_double;
  kf::CausalFilter<float, FullBody> in_float;
  double worst = 0.0;
  for (const Pose& raw : take.poses) {
    Pose d = raw;
    kiip::ActorPose<float, FullBody> f;
    f.time = raw.time;
    for (std::size_t j = 0; j < 16; ++j) {
      f.joints[j].position = raw.joints[j].position.cast<float>();
      f.joints[j].quality = raw.joints[j].quality;
    }
    in_double.apply(d);
    in_float.apply(f);
    for (std::size_t j = 0; j < 16; ++j)
      worst = std::max(worst, (f.joints[j].position.cast<double>() - d.joints[j].position).norm());
  }
  BOOST_TEST_MESSAGE("float vs double causal filter, 3 s walk: worst " << worst * 1e3 << " mm");
  BOOST_TEST(worst < 1e-5);  // 0.01 mm: float's resolution at a few metres
}
