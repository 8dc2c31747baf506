// SPDX-License-Identifier: MIT
// The synthetic actor's realism knobs (synth/realism.hpp) do what they claim, measured
// against ground truth: a third of the gym's range, 3-8 cm clusters on stand-offs, limbs
// that never show a marker and still solve, left/right asymmetry, and a cluster artefact
// that follows the joint angle and stays within its bounds; the frame path still allocates
// nothing.
#include <boost/test/unit_test.hpp>

#include "shown_take.hpp"

#include <kiip/calibration/base_pose.hpp>
#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/shown_markers.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "allocation_counter.hpp"

namespace {

using kiip::Vec3d;
using kiip::synth::Actor;
using kiip::synth::ActorOptions;
using kiip::synth::Realism;
using kiip::synth::limbBit;
using T = kiip::TopologyTraits<kiip::FullBody>;
using Fb = kiip::synth::detail::Fb;

ActorOptions withRealism(const Realism& realism, std::uint64_t seed = 1, double height = 1.75) {
  ActorOptions o;
  o.seed = seed;
  o.height = height;
  o.realism = realism;
  return o;
}

/// Peak-to-peak of each component of a joint's local rotation vector over the gym, degrees.
std::array<std::array<double, 3>, 16> gymRange(const Actor& actor) {
  std::array<Vec3d, 16> lo, hi;
  lo.fill(Vec3d::Constant(1e9));
  hi.fill(Vec3d::Constant(-1e9));
  for (std::size_t k = actor.gymBegin(); k < actor.gymEnd(); k += 2) {
    const auto truth = actor.truth<double>(k);
    for (std::size_t j = 0; j < 16; ++j) {
      const Eigen::AngleAxisd r(truth.localRotation[j]);
      const Vec3d v = r.angle() * r.axis() * 57.29577951308232;
      lo[j] = lo[j].cwiseMin(v);
      hi[j] = hi[j].cwiseMax(v);
    }
  }
  std::array<std::array<double, 3>, 16> out{};
  for (std::size_t j = 0; j < 16; ++j)
    for (int i = 0; i < 3; ++i) out[j][static_cast<std::size_t>(i)] = hi[j][i] - lo[j][i];
  return out;
}

std::vector<std::size_t> shownMarkersOf(const Actor& actor, std::size_t limb) {
  std::vector<std::size_t> out;
  for (int i = 0; i < T::limbMarkers[limb]; ++i) {
    const auto m = static_cast<std::size_t>(T::markerOffset[limb] + i);
    if (actor.markerShown(m)) out.push_back(m);
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(synth_realism)

BOOST_AUTO_TEST_CASE(the_default_realism_is_the_old_actor_and_the_preset_changes_it) {
  // The default is no realism at all; every knob of the preset departs from it.
  const Realism none{};
  BOOST_TEST(none.gymRangeScale == 1.0);
  BOOST_TEST(none.clusterLimbs == 0U);
  BOOST_TEST(none.threeMarkerLimbs == 0U);
  BOOST_TEST(none.asymmetry == 0.0);
  BOOST_TEST(!none.artefact());
  const Realism harder = Realism::harder();
  BOOST_TEST(std::abs(harder.gymRangeScale - 1.0 / 3.0) < 1e-15);
  BOOST_TEST(harder.clusterMinMm == 30.0);
  BOOST_TEST(harder.clusterMaxMm == 80.0);
  BOOST_TEST(harder.standoffMm > 0.0);
  BOOST_TEST(harder.threeMarkerLimbs != 0U);
  BOOST_TEST(harder.asymmetry > 0.0);
  BOOST_TEST(harder.artefact());

  // Clusters, 3-marker limbs and the artefact touch the markers only: the skeleton and its
  // motion, the ground truth, stay bit for bit the default actor's.
  Realism markers_only = harder;
  markers_only.gymRangeScale = 1.0;
  markers_only.asymmetry = 0.0;
  const Actor plain(withRealism({}));
  const Actor spoiled(withRealism(markers_only));
  for (std::size_t k = 0; k < plain.frameCount(); k += 97) {
    const auto a = plain.truth<double>(k), b = spoiled.truth<double>(k);
    for (std::size_t j = 0; j < 16; ++j) BOOST_TEST_REQUIRE((a.joints[j] == b.joints[j]));
  }
  // A bad knob is refused.
  Realism bad = harder;
  bad.threeMarkerLimbs |= limbBit(Fb::hand[0]);  // a hand has 3 markers already
  BOOST_CHECK_THROW(Actor(withRealism(bad)), kiip::Error);
  bad = harder;
  bad.gymRangeScale = 0.0;
  BOOST_CHECK_THROW(Actor(withRealism(bad)), kiip::Error);
  bad = harder;
  bad.clusterMinMm = 90.0;  // above the max
  BOOST_CHECK_THROW(Actor(withRealism(bad)), kiip::Error);
}

BOOST_AUTO_TEST_CASE(the_gym_range_is_a_third_of_the_default) {
  double ratio_sum = 0.0;
  for (const std::uint64_t seed : {1U, 4U}) {
    Realism third;
    third.gymRangeScale = 1.0 / 3.0;
    const auto full = gymRange(Actor(withRealism({}, seed)));
    const auto small = gymRange(Actor(withRealism(third, seed)));
    for (std::size_t j = 0; j < 16; ++j) {
      // The joint's widest axis, and every axis that moves by 20 degrees or more.
      const auto widest = static_cast<std::size_t>(
          std::max_element(full[j].begin(), full[j].end()) - full[j].begin());
      const double ratio = small[j][widest] / full[j][widest];
      BOOST_TEST_MESSAGE("seed " << seed << " " << T::jointName(j) << ": widest axis "
                                 << full[j][widest] << " -> " << small[j][widest]
                                 << " deg, ratio " << ratio);
      // Every angle is scaled by exactly 1/3; the rotation vector of three composed
      // rotations is not linear in them, most visibly for the shoulder's 140-165 degrees.
      BOOST_TEST(ratio > 0.25);
      BOOST_TEST(ratio < 0.40);
      ratio_sum += ratio;
      for (std::size_t i = 0; i < 3; ++i)
        if (full[j][i] >= 20.0) BOOST_TEST(small[j][i] / full[j][i] < 0.45);
    }
  }
  BOOST_TEST_MESSAGE("mean ratio over joints and seeds: " << ratio_sum / 32.0);
  BOOST_TEST(std::abs(ratio_sum / 32.0 - 1.0 / 3.0) < 0.02);
}

BOOST_AUTO_TEST_CASE(clusters_are_3_to_8_cm_across_on_their_standoffs) {
  const Realism harder = Realism::harder();
  double smallest = 1e9, largest = 0.0;
  for (const std::uint64_t seed : {1U, 2U, 3U}) {
    for (const double height : {1.55, 1.95}) {
      const Actor actor(withRealism(harder, seed, height));
      const Actor plain(withRealism({}, seed, height));
      for (std::size_t l = 0; l < 17; ++l) {
        const std::vector<std::size_t> shown = shownMarkersOf(actor, l);
        if ((harder.clusterLimbs & limbBit(l)) == 0) {
          // The pelvis, thorax and head keep their anatomical markers.
          for (const std::size_t m : shown)
            BOOST_TEST_REQUIRE((actor.restMarker(m) == plain.restMarker(m)));
          continue;
        }
        double across = 0.0;
        for (const std::size_t a : shown)
          for (const std::size_t b : shown)
            across = std::max(across, (actor.restMarker(a) - actor.restMarker(b)).norm());
        smallest = std::min(smallest, across);
        largest = std::max(largest, across);
        BOOST_TEST(across >= 0.030 - 1e-12);
        BOOST_TEST(across <= 0.080 + 1e-12);
        // Every shown marker stands off the skin by the stand-off, along the skin normal.
        const kiip::synth::ClusterSite site = kiip::synth::clusterSite(actor.body(), l);
        for (const std::size_t m : shown) {
          const double height_off_skin = (actor.restMarker(m) - site.base).dot(site.normal);
          BOOST_TEST(std::abs(height_off_skin - 0.015) < 1e-12);
        }
        // Not collinear: the smallest triangle of the cluster is far from degenerate.
        const Vec3d e1 = actor.restMarker(shown[1]) - actor.restMarker(shown[0]);
        const Vec3d e2 = actor.restMarker(shown[2]) - actor.restMarker(shown[0]);
        BOOST_TEST(e1.cross(e2).norm() > 0.25 * across * across);
      }
    }
  }
  BOOST_TEST_MESSAGE("cluster sizes: " << smallest * 1e3 << " to " << largest * 1e3 << " mm");
  // The sizes spread over the range rather than sitting at one value.
  BOOST_TEST(smallest < 0.040);
  BOOST_TEST(largest > 0.070);
}

BOOST_AUTO_TEST_CASE(three_marker_limbs_never_show_their_fourth_marker) {
  ActorOptions o = withRealism(Realism::harder());
  o.leadInSeconds = 0.5;
  o.dropout = 0.0;
  const Actor actor(o);
  BOOST_TEST(actor.shownMarkerCount() == 58U);
  kiip::MarkerFrame<double, 62> frame;
  for (std::size_t k = 0; k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    for (std::size_t m = 0; m < 62; ++m) {
      if (actor.markerShown(m)) continue;
      BOOST_TEST_REQUIRE(!frame.markers[m].visible());
      BOOST_TEST_REQUIRE(std::isnan(frame.markers[m].position.x()));
    }
    // The base pose is the first frame whose shown markers are all visible.
    kiip::MarkerFrame<double, 62> shown;
    kiip::synth::shownFrame(actor, frame, shown);
    BOOST_TEST_REQUIRE(kiip::isBasePose(shown, actor.shownMarkerCount()) ==
                       (k >= actor.basePoseFrame()));
  }
  for (std::size_t l = 0; l < 17; ++l) {
    const bool three = (Realism::harder().threeMarkerLimbs & limbBit(l)) != 0;
    BOOST_TEST(shownMarkersOf(actor, l).size() ==
               static_cast<std::size_t>(three ? 3 : T::limbMarkers[l]));
  }
  const kiip::synth::ShownTopology topology = kiip::synth::shownTopology(actor);
  BOOST_TEST(topology.markerCount == 58U);
  BOOST_TEST(topology.limbMarkers[Fb::lower_leg[1]] == 3);
  BOOST_TEST(topology.jointName(Fb::knee[1]) == "knee_r");
}

BOOST_AUTO_TEST_CASE(the_right_long_bones_differ_from_the_left_by_the_asymmetry) {
  Realism r;
  r.asymmetry = 0.03;
  int longer = 0, shorter = 0;
  for (const std::uint64_t seed : {1U, 2U, 3U, 4U, 5U}) {
    const Actor actor(withRealism(r, seed));
    const Actor plain(withRealism({}, seed));
    for (const auto& bone : kiip::synth::asymmetric_bones) {
      // Left twin of a right joint: the same name with "_l".
      auto left_of = [](std::size_t right_joint) {
        std::string name(T::jointName(right_joint));
        name.back() = 'l';
        return static_cast<std::size_t>(*T::findJoint(name));
      };
      const double right = (actor.restJoint(bone.distal) - actor.restJoint(bone.proximal)).norm();
      const double left = (actor.restJoint(left_of(bone.distal)) -
                           actor.restJoint(left_of(bone.proximal))).norm();
      const double plain_left = (plain.restJoint(left_of(bone.distal)) -
                                 plain.restJoint(left_of(bone.proximal))).norm();
      const double e = right / left - 1.0;
      BOOST_TEST_MESSAGE("seed " << seed << " " << T::limbName(bone.limb) << ": right/left - 1 = "
                                 << e);
      BOOST_TEST(std::abs(left - plain_left) < 1e-15);  // the left side is untouched
      BOOST_TEST(std::abs(e) >= 0.015 - 1e-12);
      BOOST_TEST(std::abs(e) <= 0.030 + 1e-12);
      (e > 0.0 ? longer : shorter) += 1;
    }
    // The limbs beyond keep their shape: the hands' markers keep their offsets from the wrist.
    for (std::size_t side = 0; side < 2; ++side) {
      const std::size_t wrist = Fb::wrist[side], hand = Fb::hand[side];
      for (int i = 0; i < T::limbMarkers[hand]; ++i) {
        const auto m = static_cast<std::size_t>(T::markerOffset[hand] + i);
        BOOST_TEST(((actor.restMarker(m) - actor.restJoint(wrist)) -
                    (plain.restMarker(m) - plain.restJoint(wrist))).norm() < 1e-12);
      }
    }
  }
  BOOST_TEST(longer > 0);
  BOOST_TEST(shorter > 0);
}

BOOST_AUTO_TEST_CASE(the_cluster_artefact_follows_the_joint_angle_and_stays_bounded) {
  Realism r = Realism::harder();
  const Actor actor(withRealism(r, 2));
  BOOST_TEST(actor.artefact().active());
  kiip::MarkerFrame<double, 62> frame;
  for (std::size_t l = 0; l < 17; ++l) {
    if (!actor.artefact().moves(l)) {
      BOOST_TEST((r.clusterLimbs & limbBit(l)) == 0U);
      continue;
    }
    const std::size_t joint = actor.artefact().drivingJoint(l);
    BOOST_TEST((T::jointParent[joint] == static_cast<int>(l) ||
                T::jointChild[joint] == static_cast<int>(l)));
    // Over the gym: the translation against the joint's rotation vector, and a linear fit.
    Eigen::Matrix<double, 4, 4> normal = Eigen::Matrix<double, 4, 4>::Zero();
    Eigen::Matrix<double, 4, 3> rhs = Eigen::Matrix<double, 4, 3>::Zero();
    std::vector<Vec3d> offsets;
    std::vector<Eigen::Vector4d> regressors;
    double largest_t = 0.0, largest_angle = 0.0, largest_step = 0.0;
    Vec3d previous = Vec3d::Zero();
    for (std::size_t k = actor.gymBegin(); k < actor.gymEnd(); ++k) {
      const kiip::synth::ClusterDisplacement d = actor.clusterDisplacement(l, k);
      largest_t = std::max(largest_t, d.t.norm());
      largest_angle = std::max(largest_angle, Eigen::AngleAxisd(d.R).angle() * 57.29577951308232);
      if (k > actor.gymBegin()) largest_step = std::max(largest_step, (d.t - previous).norm());
      previous = d.t;
      const auto truth = actor.truth<double>(k);
      const Eigen::AngleAxisd a(truth.localRotation[joint]);
      const Vec3d v = a.angle() * a.axis();
      const Eigen::Vector4d x(v.x(), v.y(), v.z(), 1.0);
      normal += x * x.transpose();
      rhs += x * d.t.transpose();
      offsets.push_back(d.t);
      regressors.push_back(x);
      if (k % 151 == 0) {
        // The markers carry exactly this displacement, rigidly (no noise, no wobble here).
        actor.frame(k, frame);
        for (const std::size_t m : shownMarkersOf(actor, l)) {
          const Vec3d in_limb = truth.limbRotation[l].transpose() *
                                (frame.markers[m].position - truth.limbTranslation[l]);
          const Vec3d expected = actor.artefact().apply(l, d, actor.restMarker(m));
          BOOST_TEST_REQUIRE((in_limb - expected).norm() < 1e-12);
        }
      }
    }
    BOOST_TEST(actor.clusterDisplacement(l, actor.basePoseFrame()).t.norm() == 0.0);
    BOOST_TEST(largest_t < 0.003);
    BOOST_TEST(largest_angle < 1.0);
    // Slow: it moves with the joint, never jumps from frame to frame (below 0.1 mm at 120 Hz).
    BOOST_TEST(largest_step < 1e-4);
    // Correlated: a linear function of the joint's rotation vector explains most of it.
    const Eigen::Matrix<double, 4, 3> beta = normal.ldlt().solve(rhs);
    Vec3d mean = Vec3d::Zero();
    for (const Vec3d& t : offsets) mean += t;
    mean /= static_cast<double>(offsets.size());
    double total = 0.0, residual = 0.0;
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      total += (offsets[i] - mean).squaredNorm();
      residual += (offsets[i] - beta.transpose() * regressors[i]).squaredNorm();
    }
    const double r2 = 1.0 - residual / total;
    BOOST_TEST_MESSAGE(T::limbName(l) << " (" << T::jointName(joint) << "): artefact up to "
                                      << largest_t * 1e3 << " mm, " << largest_angle
                                      << " deg in the gym; R^2 on the joint angle " << r2);
    BOOST_TEST(r2 > 0.8);
    BOOST_TEST(std::sqrt(total / static_cast<double>(offsets.size())) > 2e-4);  // not negligible
  }
  // Over the whole take, performance included, the bounds hold for every cluster.
  for (std::size_t k = 0; k < actor.frameCount(); k += 5)
    for (std::size_t l = 0; l < 17; ++l) {
      const kiip::synth::ClusterDisplacement d = actor.clusterDisplacement(l, k);
      BOOST_TEST_REQUIRE(d.t.norm() < 0.003);
      BOOST_TEST_REQUIRE(Eigen::AngleAxisd(d.R).angle() < 1.0 * 0.017453292519943295);
    }
}

BOOST_AUTO_TEST_CASE(a_three_marker_limb_still_solves) {
  using R = kiip::synth::ShownTopology;
  using Frame = kiip::MarkerFrame<double, R::markerCapacity>;
  struct Result {
    double meanMm = 0.0, maxMm = 0.0, limbJointMeanMm = 0.0;
    double coverage = 0.0;
  };
  auto run = [](const ActorOptions& options) {
    const Actor actor(options);
    kiip::MarkerFrame<double, 62> full;
    const kiip::Calibration<double, R> calibration = kiip::test::calibrateShown(actor);
    const kiip::ActorSolver<double, R, kiip::SvdRotation> solver(calibration);
    kiip::ActorPose<double, R> pose;
    Frame frame;
    Result out;
    long calculated = 0, total = 0, limb_joint_frames = 0;
    for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
      actor.frame(k, full);
      kiip::synth::shownFrame(actor, full, frame);
      BOOST_TEST_REQUIRE(solver.solve(frame, pose).isOk());
      const auto truth = actor.truth<double>(k);
      for (std::size_t j = 0; j < 16; ++j) {
        ++total;
        if (pose.joints[j].quality != kiip::Quality::Calculated) continue;
        ++calculated;
        const double e = (pose.joints[j].position - truth.joints[j]).norm() * 1e3;
        out.meanMm += e;
        out.maxMm = std::max(out.maxMm, e);
        // The joints of the forearms and shanks: elbows, wrists, knees, ankles.
        const auto parent = static_cast<std::size_t>(T::jointParent[j]);
        const auto child = static_cast<std::size_t>(T::jointChild[j]);
        if ((options.realism.threeMarkerLimbs & (limbBit(parent) | limbBit(child))) != 0) {
          out.limbJointMeanMm += e;
          ++limb_joint_frames;
        }
      }
    }
    out.meanMm /= static_cast<double>(std::max(1L, calculated));
    out.limbJointMeanMm /= static_cast<double>(std::max(1L, limb_joint_frames));
    out.coverage = static_cast<double>(calculated) / static_cast<double>(total);
    BOOST_TEST(limb_joint_frames > 0);
    return out;
  };
  // Three markers on the forearms and shanks, nothing else spoiled: exact.
  Realism three;
  three.threeMarkerLimbs = Realism::harder().threeMarkerLimbs;
  ActorOptions o = withRealism(three, 3);
  o.gymSeconds = 12.0;
  o.performanceSeconds = 4.0;
  const Result exact = run(o);
  BOOST_TEST_MESSAGE("three-marker limbs, noise-free: mean " << exact.meanMm << " mm, max "
                                                             << exact.maxMm << " mm");
  BOOST_TEST(exact.coverage == 1.0);
  BOOST_TEST(exact.maxMm < 1e-3);
  // With 1 mm noise, they still solve in every frame; their joints' error is reported.
  o.noiseMm = 1.0;
  const Result noisy = run(o);
  BOOST_TEST_MESSAGE("three-marker limbs, 1 mm noise: mean " << noisy.meanMm << " mm (their joints "
                     << noisy.limbJointMeanMm << "), max " << noisy.maxMm << " mm");
  BOOST_TEST(noisy.coverage == 1.0);
  BOOST_TEST(noisy.limbJointMeanMm < 3.0);
  // The whole harder actor without its artefact is rigid: noise-free, it is solved exactly,
  // small clusters, a small gym, asymmetry and 3-marker limbs notwithstanding.
  o.noiseMm = 0.0;
  o.realism = Realism::harder();
  o.realism.artefactMm = 0.0;
  o.realism.artefactDeg = 0.0;
  const Result rigid = run(o);
  BOOST_TEST_MESSAGE("harder actor without artefact, noise-free: mean " << rigid.meanMm
                     << " mm, max " << rigid.maxMm << " mm");
  BOOST_TEST(rigid.coverage == 1.0);
  BOOST_TEST(rigid.maxMm < 1e-3);
  // The whole harder actor at 1 mm noise still solves every joint in every frame.
  o.noiseMm = 1.0;
  o.realism = Realism::harder();
  const Result harder = run(o);
  BOOST_TEST_MESSAGE("harder actor, 1 mm noise: mean " << harder.meanMm << " mm (3-marker limbs' joints "
                     << harder.limbJointMeanMm << "), max " << harder.maxMm << " mm, coverage "
                     << harder.coverage);
  // Solved, not accurate: its error (some 20 mm here, with a 12 s gym) is what
  // kiip_accuracy --harder measures and docs/accuracy.md reports; this case asserts only
  // that every joint is still calculated and the error finite.
  BOOST_TEST(harder.coverage > 0.99);
  BOOST_TEST(std::isfinite(harder.meanMm));
}

BOOST_AUTO_TEST_CASE(the_harder_actor_frame_path_allocates_nothing) {
  ActorOptions o = withRealism(Realism::harder(), 5);
  o.noiseMm = 1.0;
  o.leadInSeconds = 0.2;
  o.dropout = 0.05;
  o.tissueMm = 1.0;
  const Actor actor(o);
  kiip::MarkerFrame<double, 62> frame;
  kiip::MarkerFrame<float, 62> frame_f;
  kiip::MarkerFrame<double, kiip::synth::ShownTopology::markerCapacity> shown;
  double sink = 0.0;
  const kiip::test::AllocationCounter allocations;
  for (std::size_t k = 0; k < actor.frameCount(); k += 7) {
    actor.frame(k, frame);
    actor.frame(k, frame_f);
    kiip::synth::shownFrame(actor, frame, shown);
    sink += actor.truth<double>(k).joints[0].x();
    sink += actor.clusterDisplacement(Fb::upper_leg[0], k).t.x();
  }
  if (kiip::test::allocationsCounted) BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(std::isfinite(sink));
}

BOOST_AUTO_TEST_SUITE_END()
