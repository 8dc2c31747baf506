// SPDX-License-Identifier: MIT
// Occlusion prediction (SolveOptions::predictOccludedSeconds): through long occlusions of one
// limb and of two neighbouring limbs, the held limbs and the joints placed from them are
// Predicted, coverage goes up, their error stays within measured bounds, they expire after
// the limit, nothing measured changes, and the frame path does not allocate.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>

#include <cstdio>
#include <limits>
#include <tuple>

#include "occlusion_run.hpp"

namespace {

using kiip::Quality;
using kiip::SvdRotation;
using kiip::TriangleRotation;
using kiip::synth::ActorOptions;
using kiip::test::Occlusion;
using kiip::test::OcclusionRun;
using Policies = std::tuple<SvdRotation, TriangleRotation>;

template <class R>
const char* policyName() {
  return std::is_same_v<R, SvdRotation> ? "SVD" : "triangle";
}

/// Two neighbouring limbs (forearm + hand, shank + foot), one limb (a hand), and two
/// neighbouring limbs between measured joints (upper arm + forearm: the shoulder from the
/// clavicle, the wrist from the hand), 1.5 s each.
std::vector<Occlusion> testOcclusions() {
  return {{{"lower_arm_l", "hand_l"}, 0.5, 1.5},
          {{"lower_leg_r", "foot_r"}, 2.5, 1.5},
          {{"hand_r"}, 4.3, 1.5},
          {{"upper_arm_r", "lower_arm_r"}, 6.2, 1.5}};
}

/// One occlusion's error bounds: the figures measured on the test's actor (both policies,
/// printed by the test) with a margin. The error grows with the time held, and how fast
/// depends on the motion (a shank held through the swing phase of a step is off by a
/// forearm's length), so the first half second has its own bound.
struct Bound {
  double maxMm;            ///< any predicted joint-frame
  double firstHalfMeanMm;  ///< predicted joint-frames within 0.5 s of the last good frame
  double firstTenthMaxMm;  ///< any predicted joint-frame within 0.1 s of it
  double limbMaxDeg;       ///< any predicted limb-frame's rotation
};
using Bounds = std::array<Bound, 4>;

template <class R>
void checkRun(const OcclusionRun& run, const Bounds& bounds, const char* actor) {
  BOOST_TEST_REQUIRE(run.failure.empty(), run.failure);
  BOOST_TEST(run.measuredUnchanged);
  BOOST_TEST(run.predictedFromPredictedLimb);
  BOOST_TEST(run.allocations == 0);
  for (std::size_t i = 0; i < run.occlusions.size(); ++i) {
    const auto& f = run.occlusions[i];
    BOOST_TEST_MESSAGE(actor << ", " << policyName<R>() << ", occlusion " << i << ": "
                             << f.jointFrames << " joint-frames, calculated " << f.calculatedPlain
                             << " plain / " << f.calculated << " with prediction, predicted "
                             << f.predicted << " (mean " << f.predictedMm.mean() << " mm, max "
                             << f.predictedMm.max << " mm; in the first 0.5 s mean "
                             << f.predictedMmBySecond[0].mean() << ", max " << f.predictedMmBySecond[0].max
                             << " mm; first 0.1 s max " << f.predictedMmFirstTenth.max
                             << " mm; 0.5-1 s mean " << f.predictedMmBySecond[1].mean() << "), past the limit " << f.limitedJointFrames
                             << "; limbs predicted " << f.limbsPredicted << " of " << f.limbFrames
                             << " (mean " << f.limbDeg.mean() << " deg, max " << f.limbDeg.max
                             << " deg)");
    BOOST_TEST(f.calculated == f.calculatedPlain);
    // Every joint-frame the plain solve missed is predicted up to the limit, none after it.
    BOOST_TEST(f.predictedPastLimit == 0);
    BOOST_TEST(f.predicted == f.jointFrames - f.calculatedPlain - f.limitedJointFrames);
    BOOST_TEST(f.predictedMm.max <= bounds[i].maxMm);
    BOOST_TEST(f.predictedMmBySecond[0].mean() <= bounds[i].firstHalfMeanMm);
    BOOST_TEST(f.predictedMmFirstTenth.max <= bounds[i].firstTenthMaxMm);
    BOOST_TEST(f.limbsPredicted > 0);
    BOOST_TEST(f.limbDeg.max <= bounds[i].limbMaxDeg);
  }
  // The two-limb occlusions leave their middle joint (wrist, ankle, elbow) to prediction:
  // coverage goes up, and stops at the limit.
  for (const std::size_t i : {0u, 1u, 3u}) {
    const auto& f = run.occlusions[i];
    BOOST_TEST(f.calculatedPlain < f.jointFrames);
    BOOST_TEST(f.predicted > 0);
    BOOST_TEST(f.limitedJointFrames > 0);
  }
  BOOST_TEST(run.predicted > 0);
}

}  // namespace

BOOST_AUTO_TEST_CASE(predicted_is_its_own_quality) {
  BOOST_TEST(kiip::toString(Quality::Predicted) == "predicted");
  // Appended: the integer values hosts read (pipeline/host_outputs.hpp) stay as they were.
  BOOST_TEST(static_cast<int>(Quality::Calculated) == 0);
  BOOST_TEST(static_cast<int>(Quality::NotCalculated) == 1);
  BOOST_TEST(static_cast<int>(Quality::Impossible) == 2);
  BOOST_TEST(static_cast<int>(Quality::Predicted) == 3);
  BOOST_TEST(kiip::SolveOptions{}.predictOccludedSeconds == 0.0);  // off by default
  BOOST_TEST(kiip::SolveOptions{}.check().isOk());
  BOOST_TEST(kiip::SolveOptions{.predictOccludedSeconds = 1.0}.check().isOk());
  BOOST_TEST(!kiip::SolveOptions{.predictOccludedSeconds = -1.0}.check().isOk());
  BOOST_TEST(!kiip::SolveOptions{.predictOccludedSeconds = std::numeric_limits<double>::quiet_NaN()}
                  .check()
                  .isOk());
  BOOST_TEST(!kiip::SolveOptions{.predictOccludedSeconds = std::numeric_limits<double>::infinity()}
                  .check()
                  .isOk());
}

// The generous actor (seed 1, 1.75 m, 1 mm noise, 12 s gym, 8 s performance), prediction
// held for at most 1 s through 1.5 s occlusions.
BOOST_AUTO_TEST_CASE_TEMPLATE(generous_actor_through_long_occlusions, R, Policies) {
  ActorOptions o;
  o.seed = 1;
  o.noiseMm = 1.0;
  o.gymSeconds = 12;
  o.performanceSeconds = 8;
  const OcclusionRun run = kiip::test::runOcclusions<R>(o, testOcclusions(), {.predictOccludedSeconds = 1.0});
  // Measured (SVD / triangle): wrist max 108.3 / 109.6 mm, first 0.5 s mean 18.1 / 17.8 mm,
  // first 0.1 s max 9.2 / 8.3 mm, limbs 24.3 / 24.9 deg; ankle 394.9 / 396.3 mm, 15.9 /
  // 15.7 mm, 7.7 / 7.6 mm, 65.6 / 65.5 deg; the hand alone 16.9 / 16.2 deg; the elbow between
  // a held upper arm and forearm 15.3 / 17.0 mm, 6.7 / 6.8 mm, 6.7 / 7.1 mm, 23.0 / 23.6 deg.
  checkRun<R>(run,
              {{{150.0, 30.0, 15.0, 35.0}, {500.0, 30.0, 15.0, 85.0}, {0.0, 0.0, 0.0, 25.0},
                {30.0, 15.0, 15.0, 35.0}}},
              "generous");
}

// The harder actor of issue 12 (Realism::harder(), seed 2, 1.55 m, 1 mm noise, 20 s gym, 8 s
// performance), the same occlusions and limit.
BOOST_AUTO_TEST_CASE_TEMPLATE(harder_actor_through_long_occlusions, R, Policies) {
  ActorOptions o;
  o.seed = 2;
  o.height = 1.55;
  o.noiseMm = 1.0;
  o.gymSeconds = 20;
  o.performanceSeconds = 8;
  o.realism = kiip::synth::Realism::harder();
  const OcclusionRun run = kiip::test::runOcclusions<R>(o, testOcclusions(), {.predictOccludedSeconds = 1.0});
  // Measured (SVD / triangle): wrist max 129.4 / 132.8 mm, first 0.5 s mean 32.4 / 26.8 mm,
  // first 0.1 s max 26.3 / 21.6 mm, limbs 37.0 / 36.3 deg; ankle 377.6 / 385.3 mm, 206.5 /
  // 213.3 mm (this shank is held through a swing phase), 49.8 / 52.4 mm, 63.8 / 65.6 deg; the
  // hand alone 13.1 / 13.0 deg; the elbow between a held upper arm and forearm 49.9 / 44.5 mm,
  // 27.3 / 23.2 mm, 36.9 / 34.0 mm, 25.8 / 26.4 deg.
  checkRun<R>(run,
              {{{170.0, 45.0, 40.0, 50.0}, {500.0, 280.0, 75.0, 85.0}, {0.0, 0.0, 0.0, 20.0},
                {75.0, 45.0, 55.0, 40.0}}},
              "harder");
}

// With the option at 0 the history overload is the plain solve: nothing Predicted, nothing
// moved.
BOOST_AUTO_TEST_CASE(off_predicts_nothing) {
  ActorOptions o;
  o.seed = 3;
  o.noiseMm = 1.0;
  o.gymSeconds = 8;
  o.performanceSeconds = 6;
  const OcclusionRun run = kiip::test::runOcclusions<SvdRotation>(o, testOcclusions(), {});
  BOOST_TEST_REQUIRE(run.failure.empty(), run.failure);
  BOOST_TEST(run.measuredUnchanged);
  BOOST_TEST(run.predicted == 0);
  BOOST_TEST(run.allocations == 0);
}

// The measurement grid behind docs/accuracy.md's "Occlusion" table (disabled: it prints a
// table, about 3 s). Run: kiip_test_occlusion --run_test=occlusion_table --log_level=message
BOOST_AUTO_TEST_CASE(occlusion_table, *boost::unit_test::disabled()) {
  const std::vector<Occlusion> occlusions{{{"hand_l"}, 0.5, 1.5},
                                          {{"lower_arm_l", "hand_l"}, 2.5, 1.5},
                                          {{"lower_leg_r", "foot_r"}, 4.5, 1.5},
                                          {{"upper_arm_r"}, 6.5, 1.5},
                                          {{"upper_leg_l", "lower_leg_l"}, 8.3, 1.5}};
  const char* names[] = {"hand_l", "lower_arm_l + hand_l", "lower_leg_r + foot_r", "upper_arm_r",
                         "upper_leg_l + lower_leg_l"};
  const kiip::SolveOptions options{.predictOccludedSeconds = 2.0};
  auto sweep = [&]<class R>(bool harder) {
    std::vector<kiip::test::OcclusionFigures> pooled(occlusions.size());
    kiip::test::Tally calculated_mm, limb_deg;
    int runs = 0;
    long long allocations = 0;
    for (const double height : {1.55, 1.75, 1.95})
      for (const std::uint64_t seed : {1u, 2u, 3u}) {
        ActorOptions o;
        o.seed = seed;
        o.height = height;
        o.noiseMm = 1.0;
        if (harder) o.realism = kiip::synth::Realism::harder();
        const OcclusionRun run = kiip::test::runOcclusions<R>(o, occlusions, options);
        BOOST_TEST_REQUIRE(run.failure.empty(), run.failure);
        BOOST_TEST(run.measuredUnchanged);
        ++runs;
        allocations += run.allocations;
        calculated_mm.add(run.calculatedMm);
        limb_deg.add(run.calculatedLimbDeg);
        for (std::size_t i = 0; i < occlusions.size(); ++i) pooled[i].add(run.occlusions[i]);
      }
    const char* actor = harder ? "harder" : "generous";
    std::printf("%s, %s: %d actors; every Calculated joint-frame: mean %.2f mm, max %.1f mm; "
                "Calculated limbs %.2f deg mean; allocations %lld\n",
                actor, policyName<R>(), runs, calculated_mm.mean(), calculated_mm.max,
                limb_deg.mean(), allocations);
    for (std::size_t i = 0; i < occlusions.size(); ++i) {
      const auto& f = pooled[i];
      const double n = static_cast<double>(f.jointFrames);
      std::printf("| %s | %s | %s | %.2f | %.2f | %ld | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | "
                  "%.1f | %.1f |\n",
                  actor, policyName<R>(), names[i], 100.0 * static_cast<double>(f.calculatedPlain) / n,
                  100.0 * static_cast<double>(f.calculated + f.predicted) / n, f.predicted,
                  f.predictedMm.mean(), f.predictedMmBySecond[0].mean(),
                  f.predictedMmBySecond[1].mean(), f.predictedMmBySecond[2].mean(),
                  f.predictedMm.max, f.measuredMm.mean(), f.limbDeg.mean(), f.limbDeg.max);
    }
    std::fflush(stdout);
  };
  std::printf("| actor | rotation | hidden 1.5 s | coverage %% plain | coverage %% with prediction "
              "| predicted joint-frames | predicted mean mm | 0-0.5 s | 0.5-1 s | 1-1.5 s | "
              "predicted max mm | measured joints of the window, mean mm | predicted limbs mean deg | max deg |\n");
  sweep.template operator()<SvdRotation>(false);
  sweep.template operator()<TriangleRotation>(false);
  sweep.template operator()<SvdRotation>(true);
  sweep.template operator()<TriangleRotation>(true);
}
