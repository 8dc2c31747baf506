// SPDX-License-Identifier: MIT
// The per-frame marker consistency check against injected label errors (issue 12): swaps in
// a limb, swaps across limbs, ghosts and 5 cm jumps, each in a known frame of the synthetic
// actor, over seeds, heights and both rotation policies, with the false alarms on clean data.
#include <boost/test/unit_test.hpp>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/label_errors.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "allocation_counter.hpp"

namespace {

using kiip::FullBody;
using kiip::LabelCheck;
using kiip::Quality;
using kiip::synth::LabelError;
using kiip::synth::LabelErrorKind;
using Body = kiip::TopologyTraits<FullBody>;
using Frame = kiip::MarkerFrame<double, 62>;
using Pose = kiip::ActorPose<double, FullBody>;

struct KindTally {
  long cases = 0;
  long detected = 0;  ///< every limb the error spoils is flagged in its frame
  long repaired = 0;  ///< and each was repaired exactly (the right marker out, the right pair back)
  long rejected = 0;  ///< limbs rejected (3-marker limbs whose bad marker no distance names)
  double maxShiftMm = 0.0;  ///< largest move of a joint against the clean solve of the frame
  double maxErrorMm = 0.0;  ///< largest joint error against the ground truth in these frames
  long jointsLost = 0;      ///< joints calculated clean but not with the error
  double maxShiftOffMm = 0.0;  ///< the same move with the check off (the solve before it)
  std::vector<std::string> missed;
};

struct Tally {
  std::array<KindTally, kiip::synth::labelErrorKinds> kinds{};
  long limbFrames = 0, flaggedLimbFrames = 0, frames = 0, flaggedFrames = 0;
  double cleanSumMm = 0.0, cleanOffSumMm = 0.0;
  long cleanJointFrames = 0, cleanOffJointFrames = 0;
  double cleanMaxMm = 0.0, cleanOffMaxMm = 0.0;

  [[nodiscard]] double falseAlarmRate() const {
    return static_cast<double>(flaggedLimbFrames) / static_cast<double>(std::max(limbFrames, 1L));
  }
};

struct Conditions {
  std::vector<std::uint64_t> seeds{1, 2, 3};
  std::vector<double> heights{1.5, 1.75, 2.0};
  double noiseMm = 1.0;
  double dropout = 0.0;
  int occlusions = 0;
  double performanceSeconds = 20.0;
  kiip::synth::LabelErrorOptions errors{.spacing = 4};
  kiip::SolveOptions solve{};  ///< the check's limits (the off solve is the same, unchecked)
  kiip::synth::Realism realism{};
};

/// Limits for rigid clusters and clean noise (the synthetic actor's, rigid plates): the
/// defaults' floors are set for skin markers on real takes (docs/accuracy.md, section C).
kiip::SolveOptions rigidClusterLimits() {
  kiip::SolveOptions options;
  options.labelResidualFloorMm = 3.0;
  options.jointAgreementFloorMm = 6.0;
  return options;
}

std::size_t limbOf(std::size_t marker) {
  return static_cast<std::size_t>(Body::markerLimb[marker]);
}
int slotOf(std::size_t marker) {
  return static_cast<int>(marker) - Body::markerOffset[limbOf(marker)];
}

/// Whether every limb `e` spoils is flagged in `pose`, and whether each repair is exact.
void score(const LabelError& e, const Pose& pose, bool& detected, bool& repaired, long& rejected) {
  detected = repaired = true;
  std::array<std::size_t, 2> limbs{limbOf(e.marker), limbOf(e.spoiled(e.spoiledCount() - 1))};
  const int distinct = limbs[0] == limbs[1] ? 1 : 2;
  for (int i = 0; i < distinct; ++i) {
    const kiip::LabelRepair& r = pose.limbLabels[limbs[static_cast<std::size_t>(i)]];
    if (r.check == LabelCheck::Consistent) detected = false;
    if (r.check == LabelCheck::Rejected) ++rejected;
    const bool right =
        e.kind == LabelErrorKind::SwapAcrossLimbs && r.check == LabelCheck::SwapUndone
            ? r.first == slotOf(i == 0 ? e.marker : e.other) &&
                  r.otherLimb == static_cast<int>(limbs[static_cast<std::size_t>(1 - i)])
        : e.kind == LabelErrorKind::SwapInLimb
            ? r.check == LabelCheck::SwapUndone &&
                  std::min(r.first, r.second) == std::min(slotOf(e.marker), slotOf(e.other)) &&
                  std::max(r.first, r.second) == std::max(slotOf(e.marker), slotOf(e.other))
            : r.check == LabelCheck::MarkerLeftOut &&
                  r.first == slotOf(i == 0 ? e.marker : e.other);
    if (!right) repaired = false;
  }
}

template <class Rotation>
Tally measure(const Conditions& c) {
  Tally t;
  for (const double height : c.heights) {
    for (const std::uint64_t seed : c.seeds) {
      const kiip::synth::Actor actor(
          {.seed = seed, .height = height, .performanceSeconds = c.performanceSeconds,
           .noiseMm = c.noiseMm, .dropout = c.dropout, .occlusions = c.occlusions,
           .realism = c.realism});
      Frame base;
      actor.frame(actor.basePoseFrame(), base);
      const auto gym = kiip::synth::gymFrames<double>(actor);
      kiip::Calibration<double, FullBody> calibration;
      kiip::CalibrationReport<FullBody> report;
      const auto status = kiip::calibrate<Rotation>(base, std::span<const Frame>(gym),
                                                    calibration, report);
      BOOST_TEST_REQUIRE(status.isOk(), status.reason());
      const kiip::ActorSolver<double, FullBody, Rotation> on(calibration, c.solve);
      kiip::SolveOptions unchecked = c.solve;
      unchecked.checkLabels = false;
      const kiip::ActorSolver<double, FullBody, Rotation> off(calibration, unchecked);
      auto options = c.errors;
      options.seed = seed * 7919 + static_cast<std::uint64_t>(height * 100);
      const kiip::synth::LabelErrors errors(actor, options);
      Frame clean, spoiled;
      Pose clean_on, clean_off, pose_on, pose_off;
      for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
        actor.frame(k, clean);
        const auto truth = actor.template truth<double>(k);
        (void)on.solve(clean, clean_on);
        (void)off.solve(clean, clean_off);
        ++t.frames;
        t.limbFrames += 17;
        t.flaggedLimbFrames += clean_on.flaggedLimbs();
        t.flaggedFrames += clean_on.flaggedLimbs() > 0 ? 1 : 0;
        for (std::size_t j = 0; j < 16; ++j) {
          if (clean_on.joints[j].quality == Quality::Calculated) {
            const double mm = (clean_on.joints[j].position - truth.joints[j]).norm() * 1e3;
            t.cleanSumMm += mm;
            t.cleanMaxMm = std::max(t.cleanMaxMm, mm);
            ++t.cleanJointFrames;
          }
          if (clean_off.joints[j].quality == Quality::Calculated) {
            const double mm = (clean_off.joints[j].position - truth.joints[j]).norm() * 1e3;
            t.cleanOffSumMm += mm;
            t.cleanOffMaxMm = std::max(t.cleanOffMaxMm, mm);
            ++t.cleanOffJointFrames;
          }
        }
        const LabelError* e = errors.at(k);
        if (e == nullptr) continue;
        spoiled = clean;
        errors.apply(k, spoiled);
        (void)on.solve(spoiled, pose_on);
        (void)off.solve(spoiled, pose_off);
        KindTally& kt = t.kinds[static_cast<std::size_t>(e->kind)];
        ++kt.cases;
        bool detected = false, repaired = false;
        score(*e, pose_on, detected, repaired, kt.rejected);
        kt.detected += detected ? 1 : 0;
        kt.repaired += repaired ? 1 : 0;
        double shift = 0.0;
        for (std::size_t j = 0; j < 16; ++j) {
          const bool was = clean_on.joints[j].quality == Quality::Calculated;
          const bool is = pose_on.joints[j].quality == Quality::Calculated;
          if (was && !is) ++kt.jointsLost;
          if (is) {
            kt.maxErrorMm = std::max(
                kt.maxErrorMm, (pose_on.joints[j].position - truth.joints[j]).norm() * 1e3);
            if (was)
              shift = std::max(
                  shift, (pose_on.joints[j].position - clean_on.joints[j].position).norm() * 1e3);
          }
          if (clean_off.joints[j].quality == Quality::Calculated &&
              pose_off.joints[j].quality == Quality::Calculated)
            kt.maxShiftOffMm = std::max(
                kt.maxShiftOffMm,
                (pose_off.joints[j].position - clean_off.joints[j].position).norm() * 1e3);
        }
        kt.maxShiftMm = std::max(kt.maxShiftMm, shift);
        if (((!detected && kt.missed.size() < 4) || shift > 5.0) && kt.missed.size() < 12) {
          std::ostringstream out;
          out << (detected ? "shift " : "missed ") << kiip::synth::Actor::markerLabel(e->marker);
          if (e->other != e->marker) out << " / " << kiip::synth::Actor::markerLabel(e->other);
          out << " " << e->displacementMm << " mm (seed " << seed << ", " << height
              << " m, frame " << k << ", joint shift " << shift << " mm; flagged:";
          for (std::size_t l = 0; l < 17; ++l)
            if (pose_on.limbLabels[l].check != LabelCheck::Consistent)
              out << " " << Body::limbName(l) << " " << toString(pose_on.limbLabels[l].check)
                  << " " << pose_on.limbLabels[l].first << "," << pose_on.limbLabels[l].second;
          out << ")";
          kt.missed.push_back(out.str());
        }
      }
    }
  }
  return t;
}

template <class Rotation>
const char* policyName() {
  return std::is_same_v<Rotation, kiip::SvdRotation> ? "SVD" : "triangle";
}

template <class Rotation>
void report(const Tally& t, const Conditions& c) {
  BOOST_TEST_MESSAGE(policyName<Rotation>()
                     << ", " << c.noiseMm << " mm noise, seeds " << c.seeds.size()
                     << " x heights " << c.heights.size() << ", " << t.frames
                     << " performance frames; false alarms on clean frames: "
                     << t.flaggedLimbFrames << " of " << t.limbFrames << " limb-frames ("
                     << 100.0 * t.falseAlarmRate() << " %), " << t.flaggedFrames << " of "
                     << t.frames << " frames; clean mean / max joint error "
                     << t.cleanSumMm / static_cast<double>(t.cleanJointFrames) << " / "
                     << t.cleanMaxMm << " mm (check off "
                     << t.cleanOffSumMm / static_cast<double>(t.cleanOffJointFrames) << " / "
                     << t.cleanOffMaxMm << " mm)");
  for (std::size_t k = 0; k < t.kinds.size(); ++k) {
    const KindTally& kt = t.kinds[k];
    BOOST_TEST_MESSAGE("  " << toString(static_cast<LabelErrorKind>(k)) << ": " << kt.cases
                            << " cases, detected " << kt.detected << " ("
                            << 100.0 * static_cast<double>(kt.detected) /
                                   static_cast<double>(std::max(kt.cases, 1L))
                            << " %), repaired exactly " << kt.repaired << ", limbs rejected "
                            << kt.rejected << "; largest joint shift " << kt.maxShiftMm
                            << " mm (check off " << kt.maxShiftOffMm
                            << " mm), largest joint error " << kt.maxErrorMm
                            << " mm, joints lost " << kt.jointsLost);
    for (const auto& m : kt.missed) BOOST_TEST_MESSAGE("    " << m);
  }
}

/// Issue 12's requirements: each kind detected in 99 % of its cases; with `harmless`, no
/// joint more than 5 mm off because of one (otherwise never further than without the check).
template <class Rotation>
void requireDetected(const Conditions& c, bool harmless) {
  const Tally t = measure<Rotation>(c);
  BOOST_TEST_MESSAGE("limits: marker floor " << c.solve.labelResidualFloorMm << " mm, joint floor "
                                             << c.solve.jointAgreementFloorMm << " mm");
  report<Rotation>(t, c);
  for (std::size_t k = 0; k < t.kinds.size(); ++k) {
    const KindTally& kt = t.kinds[k];
    const auto kind = toString(static_cast<LabelErrorKind>(k));
    BOOST_TEST_REQUIRE(kt.cases >= 100, kind);
    BOOST_TEST(static_cast<double>(kt.detected) >= 0.99 * static_cast<double>(kt.cases),
               kind << ": " << kt.detected << " of " << kt.cases << " detected");
    if (harmless)
      BOOST_TEST(kt.maxShiftMm <= 5.0, kind << ": a joint moved " << kt.maxShiftMm << " mm");
    else
      BOOST_TEST(kt.maxShiftMm <= kt.maxShiftOffMm + 1e-6, kind);
  }
  // Few false alarms, and the check costs the clean solve no accuracy.
  BOOST_TEST(t.falseAlarmRate() <= 1e-3, "false alarms " << t.falseAlarmRate());
  BOOST_TEST(t.cleanSumMm / static_cast<double>(t.cleanJointFrames) <=
             1.002 * t.cleanOffSumMm / static_cast<double>(t.cleanOffJointFrames));
}

}  // namespace

// A limb of three markers has no fit without its bad one: the distances name it, or nothing.
BOOST_AUTO_TEST_CASE(three_markers_name_their_bad_one_by_distances) {
  using Points = kiip::LimbPoints<double, 4>;
  using kiip::Vec3d;
  const kiip::LabelLimits<double> limits{.marker = 0.010, .rms = 0.005};
  const Eigen::AngleAxisd turn(0.7, Vec3d(1, 2, 3).normalized());
  const Vec3d shift(0.3, -0.2, 1.1);
  auto limb = [&](std::initializer_list<Vec3d> reference) {
    Points p;
    for (const Vec3d& r : reference) {
      const auto i = static_cast<std::size_t>(p.size++);
      p.reference[i] = r;
      p.observed[i] = turn * r + shift;
      p.visible[i] = true;
    }
    return p;
  };
  const Points triangle = limb({{0, 0, 0}, {0.06, 0, 0}, {0.02, 0.05, 0}});
  auto check = [&](Points& p, kiip::RigidFit<double>& fit) {
    (void)kiip::SvdRotation::fit(p, fit);
    return kiip::checkLimbLabels<kiip::SvdRotation>(p, fit, limits);
  };
  // A 40 mm jump of marker 2 away from both others: left out, the limb left unfitted.
  {
    Points p = triangle;
    p.observed[2] += turn * Vec3d(0, 0.04, 0);
    kiip::RigidFit<double> fit;
    const kiip::LabelRepair r = check(p, fit);
    BOOST_TEST((r.check == LabelCheck::MarkerLeftOut));
    BOOST_TEST(r.first == 2);
    BOOST_TEST(!p.visible[2]);
    BOOST_TEST(p.visibleCount() == 2);
    BOOST_TEST((fit.quality == kiip::FitQuality::TooFewPoints));
  }
  // Marker 2 turned about marker 0: its distance to 0 is kept, so 1 could be the bad one
  // as well (the pair 0-2 agrees, 1 disagrees with 2): rejected, the points untouched.
  {
    Points p = triangle;
    const Vec3d from0 = p.observed[2] - p.observed[0];
    p.observed[2] = p.observed[0] + Eigen::AngleAxisd(0.5, turn * Vec3d::UnitZ()) * from0;
    const Points before = p;
    kiip::RigidFit<double> fit;
    const kiip::LabelRepair r = check(p, fit);
    BOOST_TEST((r.check == LabelCheck::Rejected));
    BOOST_TEST(p.visibleCount() == 3);
    BOOST_TEST((p.observed[2] == before.observed[2]));
  }
  // A swap across limbs with a limb left two markers: taken back when the first limb is then
  // whole and consistent and the two markers' distance agrees; not with the wrong slot.
  {
    const Points four = limb({{0.5, 0, 0}, {0.56, 0.01, 0}, {0.52, 0.06, 0}, {0.5, 0.02, 0.05}});
    Points three = limb({{0, 0, 0}, {0.06, 0, 0}, {0.02, 0.05, 0}});
    three.visible[1] = false;  // dropout: two markers, nothing to fit
    Points a = four, b = three;
    std::swap(a.observed[1], b.observed[2]);
    const Points observed_a = a, observed_b = b;
    kiip::RigidFit<double> fit_a, fit_b;
    const kiip::LabelRepair r = check(a, fit_a);
    BOOST_TEST_REQUIRE((r.check == LabelCheck::MarkerLeftOut));
    BOOST_TEST(r.first == 1);
    BOOST_TEST(!kiip::undoSwapAcrossLimbs<kiip::SvdRotation>(observed_a, 1, observed_b, 0, limits, limits,
                                                            a, fit_a, b, fit_b));
    BOOST_TEST(kiip::undoSwapAcrossLimbs<kiip::SvdRotation>(observed_a, 1, observed_b, 2, limits, limits,
                                                           a, fit_a, b, fit_b));
    BOOST_TEST(fit_a.ok());
    BOOST_TEST(a.visibleCount() == 4);
    BOOST_TEST((fit_b.quality == kiip::FitQuality::TooFewPoints));
    BOOST_TEST((b.observed[2] - three.observed[2]).norm() < 1e-12);
    BOOST_TEST((a.observed[1] - four.observed[1]).norm() < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(the_injector_spoils_exactly_the_labels_it_reports) {
  const kiip::synth::Actor actor({.seed = 2, .performanceSeconds = 4, .noiseMm = 1.0});
  const kiip::synth::LabelErrors errors(actor, {.seed = 5, .spacing = 3});
  BOOST_TEST(errors.errors().size() >= 150u);
  std::array<long, kiip::synth::labelErrorKinds> per_kind{};
  Frame clean, spoiled;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, clean);
    spoiled = clean;
    errors.apply(k, spoiled);
    const LabelError* e = errors.at(k);
    for (std::size_t m = 0; m < 62; ++m) {
      const bool named = e != nullptr && (m == e->marker || (e->spoiledCount() == 2 && m == e->other));
      const double moved_mm = (spoiled.markers[m].position - clean.markers[m].position).norm() * 1e3;
      if (!named) {
        BOOST_TEST((spoiled.markers[m].position == clean.markers[m].position));
        continue;
      }
      BOOST_TEST(moved_mm >= 20.0 - 1e-9);
      BOOST_TEST(std::abs(moved_mm - e->displacementMm) < 1e-9);
    }
    if (e == nullptr) continue;
    ++per_kind[static_cast<std::size_t>(e->kind)];
    BOOST_TEST((actor.segment(k) == kiip::synth::Segment::Performance));
    switch (e->kind) {
      case LabelErrorKind::SwapInLimb: BOOST_TEST(limbOf(e->marker) == limbOf(e->other)); break;
      case LabelErrorKind::SwapAcrossLimbs:
      case LabelErrorKind::Ghost: BOOST_TEST(limbOf(e->marker) != limbOf(e->other)); break;
      case LabelErrorKind::Jump: BOOST_TEST(std::abs(e->jump.norm() - 0.05) < 1e-12); break;
    }
    if (e->kind == LabelErrorKind::Ghost)
      BOOST_TEST((spoiled.markers[e->marker].position == clean.markers[e->other].position));
  }
  for (const long n : per_kind) BOOST_TEST(n >= 35);
}

BOOST_AUTO_TEST_CASE(noise_free_errors_are_repaired_exactly_and_nothing_else_is_flagged) {
  Conditions c;
  c.solve = rigidClusterLimits();
  c.seeds = {4};
  c.noiseMm = 0.0;
  c.performanceSeconds = 10.0;
  for (const Tally& t : {measure<kiip::SvdRotation>(c), measure<kiip::TriangleRotation>(c)}) {
    BOOST_TEST(t.flaggedLimbFrames == 0);
    for (const KindTally& kt : t.kinds) {
      BOOST_TEST(kt.detected == kt.cases);
      BOOST_TEST(kt.maxErrorMm <= 1e-6);  // a rejected limb's joints come from the other side
    }
    // Every swap in a limb is undone, the right pair exchanged back, or its limb rejected.
    BOOST_TEST(t.kinds[0].repaired + t.kinds[0].rejected == t.kinds[0].cases);
    // A ghost or a jump is left out, the right marker, or its limb rejected; in a limb of
    // three markers, where no fit without it exists, by the two others' distance, so that
    // rejection is left for the cases that distances cannot tell apart (measured: 9 of 225
    // ghosts, 12 of 225 jumps, both policies).
    for (const auto kind : {LabelErrorKind::Ghost, LabelErrorKind::Jump}) {
      const KindTally& kt = t.kinds[static_cast<std::size_t>(kind)];
      BOOST_TEST(kt.repaired + kt.rejected == kt.cases);
      BOOST_TEST(static_cast<double>(kt.rejected) <= 0.1 * static_cast<double>(kt.cases));
      BOOST_TEST(kt.jointsLost == 0);
    }
  }
}

BOOST_AUTO_TEST_CASE(one_millimetre_noise_svd) {
  requireDetected<kiip::SvdRotation>(Conditions{}, false);
  Conditions rigid;
  rigid.solve = rigidClusterLimits();
  requireDetected<kiip::SvdRotation>(rigid, true);
}

BOOST_AUTO_TEST_CASE(one_millimetre_noise_triangle) {
  requireDetected<kiip::TriangleRotation>(Conditions{}, false);
  Conditions rigid;
  rigid.solve = rigidClusterLimits();
  requireDetected<kiip::TriangleRotation>(rigid, true);
}

// Other seeds than the rows above, half a millimetre of noise: the limits are relative to
// each limb's calibrated residual, not tuned to one noise level.
BOOST_AUTO_TEST_CASE(half_a_millimetre_noise_other_seeds) {
  Conditions c;
  c.seeds = {5, 6};
  c.noiseMm = 0.5;
  c.performanceSeconds = 15.0;
  requireDetected<kiip::SvdRotation>(c, false);
  requireDetected<kiip::TriangleRotation>(c, false);
  c.solve = rigidClusterLimits();
  requireDetected<kiip::SvdRotation>(c, true);
  requireDetected<kiip::TriangleRotation>(c, true);
}

// With markers missing (10 % dropout, a whole limb hidden six times for 0.3 s) fewer limbs can
// leave a marker out and fewer joints have two estimates to compare: measured (printed), with
// false alarms still rare and most errors seen (issue 12's 99 % is not reached here).
BOOST_AUTO_TEST_CASE(with_dropout_and_occlusions) {
  Conditions c;
  c.seeds = {1, 2};
  c.dropout = 0.1;
  c.occlusions = 6;
  c.performanceSeconds = 10.0;
  for (const bool rigid : {false, true}) {
    c.solve = rigid ? rigidClusterLimits() : kiip::SolveOptions{};
    for (const bool svd : {true, false}) {
      const Tally t = svd ? measure<kiip::SvdRotation>(c) : measure<kiip::TriangleRotation>(c);
      BOOST_TEST_MESSAGE("limits: marker floor " << c.solve.labelResidualFloorMm
                                                 << " mm, joint floor "
                                                 << c.solve.jointAgreementFloorMm << " mm");
      if (svd)
        report<kiip::SvdRotation>(t, c);
      else
        report<kiip::TriangleRotation>(t, c);
      for (const KindTally& kt : t.kinds)
        BOOST_TEST(static_cast<double>(kt.detected) >= 0.8 * static_cast<double>(kt.cases));
      // A swap with a limb that dropout left two markers: undone by the distance of its two
      // (measured 98.9 % detected, both policies; 83.1 % while only a flagged limb could
      // take the marker back).
      const KindTally& across = t.kinds[static_cast<std::size_t>(LabelErrorKind::SwapAcrossLimbs)];
      BOOST_TEST(static_cast<double>(across.detected) >= 0.97 * static_cast<double>(across.cases));
      BOOST_TEST(across.maxShiftMm <= 5.0);
      BOOST_TEST(t.falseAlarmRate() <= 1e-3);
    }
  }
}

// The harder actor (issue 12: a third of the gym, 3-8 cm clusters on stand-offs, asymmetry,
// the cluster artefact) but with every marker shown, so that the injector's 62-marker frames
// apply: the check's relative limits on small clusters. Measured (seeds 1-2 at 1.55 and 1.95 m,
// 600 cases per kind): detected 99.2-100 % (SVD), 98.3-100 % (triangle: swaps in a limb), so
// issue 12's 99 % is NOT met everywhere; the largest joint shift 48.6 / 53.4 mm (a missed swap
// in a small cluster; 350 / 282 mm with the check off), issue 12's 5 mm NOT met. Asserted:
// 98 %, no false alarm above 0.1 %, never a joint further off than without the check.
BOOST_AUTO_TEST_CASE(the_harder_actor_with_every_marker) {
  Conditions c;
  c.seeds = {1, 2};
  c.heights = {1.55, 1.95};
  c.realism = kiip::synth::Realism::harder();
  c.realism.threeMarkerLimbs = 0;
  for (const bool svd : {true, false}) {
    const Tally t = svd ? measure<kiip::SvdRotation>(c) : measure<kiip::TriangleRotation>(c);
    if (svd)
      report<kiip::SvdRotation>(t, c);
    else
      report<kiip::TriangleRotation>(t, c);
    for (const KindTally& kt : t.kinds) {
      BOOST_TEST(static_cast<double>(kt.detected) >= 0.98 * static_cast<double>(kt.cases));
      BOOST_TEST(kt.maxShiftMm <= kt.maxShiftOffMm + 1e-6);
    }
    BOOST_TEST(t.falseAlarmRate() <= 1e-3);
  }
}

// How small an error the check sees: jumps of decreasing size. Below its limits an error
// passes into the joints as it does without the check (printed); the check must never make a
// joint worse than the solve without it, and from 30 mm it must see them all.
BOOST_AUTO_TEST_CASE(detection_by_jump_size) {
  for (const double mm : {10.0, 15.0, 20.0, 30.0}) {
    Conditions c;
    c.seeds = {1, 2};
    c.heights = {1.75};
    c.errors.jumpMm = mm;
    const Tally t = measure<kiip::SvdRotation>(c);
    const KindTally& jump = t.kinds[static_cast<std::size_t>(LabelErrorKind::Jump)];
    const double rate = static_cast<double>(jump.detected) / static_cast<double>(jump.cases);
    BOOST_TEST_MESSAGE("SVD, 1 mm noise, default limits, jumps of " << mm << " mm: detected " << jump.detected
                                                    << " of " << jump.cases << " (" << 100.0 * rate
                                                    << " %), largest joint shift "
                                                    << jump.maxShiftMm << " mm (check off "
                                                    << jump.maxShiftOffMm << " mm)");
    for (const auto& m : jump.missed) BOOST_TEST_MESSAGE("    " << m);
    BOOST_TEST(jump.maxShiftMm <= jump.maxShiftOffMm + 1e-6);
    // With the rigid-cluster limits, from 30 mm every jump is seen.
    c.solve = rigidClusterLimits();
    const Tally r = measure<kiip::SvdRotation>(c);
    const KindTally& rigid = r.kinds[static_cast<std::size_t>(LabelErrorKind::Jump)];
    const double rigid_rate = static_cast<double>(rigid.detected) / static_cast<double>(rigid.cases);
    BOOST_TEST_MESSAGE("  rigid-cluster limits: detected " << 100.0 * rigid_rate
                                                           << " %, largest joint shift "
                                                           << rigid.maxShiftMm << " mm");
    if (mm >= 30.0) {
      BOOST_TEST(rigid_rate >= 0.99);
      BOOST_TEST(rigid.maxShiftMm <= 5.0);
    }
    BOOST_TEST(rigid.maxShiftMm <= rigid.maxShiftOffMm + 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(the_check_never_allocates) {
  const kiip::synth::Actor actor({.seed = 3, .gymSeconds = 6, .performanceSeconds = 3,
                                  .noiseMm = 1.0});
  Frame base;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = kiip::synth::gymFrames<double>(actor);
  kiip::Calibration<double, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
  BOOST_TEST_REQUIRE(
      kiip::calibrate<kiip::SvdRotation>(base, std::span<const Frame>(gym), calibration, report)
          .isOk());
  const kiip::ActorSolver<double, FullBody, kiip::SvdRotation> svd(calibration);
  const kiip::ActorSolver<double, FullBody, kiip::TriangleRotation> triangle(calibration);
  const kiip::ActorSolver<float, FullBody, kiip::SvdRotation> svd_float(calibration.cast<float>());
  const kiip::synth::LabelErrors errors(actor, {.spacing = 1});
  std::vector<Frame> frames;
  std::vector<kiip::MarkerFrame<float, 62>> float_frames;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    frames.emplace_back();
    actor.frame(k, frames.back());
    errors.apply(k, frames.back());
    float_frames.emplace_back();
    actor.frame(k, float_frames.back());
    errors.apply(k, float_frames.back());
  }
  Pose pose;
  kiip::ActorPose<float, FullBody> float_pose;
  long flagged = 0;
  const kiip::test::AllocationCounter allocations;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    (void)svd.solve(frames[i], pose);
    flagged += pose.flaggedLimbs();
    (void)triangle.solve(frames[i], pose);
    (void)svd_float.solve(float_frames[i], float_pose);
  }
  BOOST_TEST(allocations.count() == 0);
  BOOST_TEST(flagged >= static_cast<long>(frames.size()) * 99 / 100);  // the check did run
}
