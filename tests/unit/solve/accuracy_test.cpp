// SPDX-License-Identifier: MIT
// The accuracy table of the actor-solver issue, asserted against the synthetic actor's
// ground truth on the performance segment, for both rotation policies and both scalars.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>

#include <cstdio>
#include <tuple>

#include "actor_run.hpp"

namespace {

using kiip::SvdRotation;
using kiip::TriangleRotation;
using kiip::synth::ActorOptions;

template <class S, class R>
struct Case {
  using Scalar = S;
  using Rotation = R;
};
using AllCases = std::tuple<Case<double, SvdRotation>, Case<float, SvdRotation>,
                            Case<double, TriangleRotation>, Case<float, TriangleRotation>>;
using DoubleCases = std::tuple<Case<double, SvdRotation>, Case<double, TriangleRotation>>;

template <class C>
const char* caseName() {
  const bool svd = std::is_same_v<typename C::Rotation, SvdRotation>;
  const bool dbl = std::is_same_v<typename C::Scalar, double>;
  return svd ? (dbl ? "svd/double" : "svd/float") : (dbl ? "triangle/double" : "triangle/float");
}

template <class C>
kiip::test::ActorRun<typename C::Scalar> run(const ActorOptions& options) {
  auto result = kiip::test::runActor<typename C::Scalar, typename C::Rotation>(options);
  BOOST_TEST_REQUIRE(result.status.isOk(), result.status.reason());
  BOOST_TEST_MESSAGE(caseName<C>() << ": mean " << result.meanMm << " mm, max "
                                   << result.maxMm << " mm, coverage "
                                   << result.coverage * 100 << " %");
  return result;
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(noise_free_is_exact, C, AllCases) {
  ActorOptions options;
  options.seed = 11;
  options.gymSeconds = 12;
  options.performanceSeconds = 6;
  const auto result = run<C>(options);
  const double limit = std::is_same_v<typename C::Scalar, double> ? 0.001 : 0.1;
  for (std::size_t j = 0; j < 16; ++j)
    BOOST_TEST(result.joints[j].maxMm <= limit,
               kiip::FullBody::joints[j].name << ": max " << result.joints[j].maxMm << " mm");
  BOOST_TEST(result.coverage == 1.0);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(noise_free_across_seeds_heights_and_base_poses, C, DoubleCases) {
  for (const double height : {1.5, 1.75, 2.0}) {
    for (const std::uint64_t seed : {2u, 3u}) {
      ActorOptions options;
      options.seed = seed;
      options.height = height;
      options.leadInSeconds = 0.5;  // the base pose is not the first frame
      options.gymSeconds = 10;
      options.performanceSeconds = 4;
      const auto result = run<C>(options);
      BOOST_TEST(result.worstJointMaxMm() <= 0.001, "height " << height << " seed " << seed
                                                              << ": max "
                                                              << result.worstJointMaxMm());
    }
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(one_millimetre_noise, C, AllCases) {
  ActorOptions options;
  options.seed = 5;
  options.noiseMm = 1.0;
  const auto result = run<C>(options);
  BOOST_TEST(result.meanMm <= 1.5);
  for (std::size_t j = 0; j < 16; ++j)
    BOOST_TEST(result.joints[j].maxMm <= 5.0,
               kiip::FullBody::joints[j].name << ": max " << result.joints[j].maxMm << " mm");
}

// Seed 4 at 1.75 m is where the triangle policy once reached 5.12 mm at a shoulder with every
// marker visible (before each joint estimate could leave one marker out of the triangle).
BOOST_AUTO_TEST_CASE_TEMPLATE(one_millimetre_noise_across_seeds, C, DoubleCases) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    ActorOptions options;
    options.seed = seed;
    options.noiseMm = 1.0;
    const auto result = run<C>(options);
    BOOST_TEST(result.meanMm <= 1.5, "seed " << seed);
    BOOST_TEST(result.worstJointMaxMm() <= 5.0, "seed " << seed);
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(noise_dropout_and_occlusions, C, AllCases) {
  ActorOptions options;
  options.seed = 6;
  options.noiseMm = 1.0;
  options.dropout = 0.10;
  options.occlusions = 6;
  options.occlusionSeconds = 0.3;
  const auto result = run<C>(options);
  BOOST_TEST(result.coverage >= 0.995);
  BOOST_TEST(result.meanMm <= 1.8);
  for (std::size_t j = 0; j < 16; ++j)
    BOOST_TEST(result.joints[j].maxMm <= 10.0,
               kiip::FullBody::joints[j].name << ": max " << result.joints[j].maxMm << " mm");
}

// The same row on more dropout patterns (the pattern depends on the seed): the worst
// joint-frame is a shoulder or hip whose limbs both lost markers, which the rescue's variance
// gate must keep under 10 mm without dropping coverage below 99.5 %, or (seed 4, frame 3579)
// the waist while the lower torso (pelvis) is occluded, from three of the upper torso's four
// markers alone: 9.8 mm (SVD) and 10.02 mm (triangle) until the joint's own variance gate
// (SolveOptions::maxJointVarianceRatio) left such a lone, poor estimate out.
BOOST_AUTO_TEST_CASE_TEMPLATE(noise_dropout_and_occlusions_across_seeds, C, DoubleCases) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    ActorOptions options;
    options.seed = seed;
    options.noiseMm = 1.0;
    options.dropout = 0.10;
    options.occlusions = 6;
    const auto result = run<C>(options);
    BOOST_TEST(result.coverage >= 0.995, "seed " << seed);
    BOOST_TEST(result.meanMm <= 1.8, "seed " << seed);
    BOOST_TEST(result.maxMm <= 10.0, "seed " << seed);
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(soft_tissue_wobble, C, AllCases) {
  ActorOptions options;
  options.seed = 7;
  options.tissueMm = 3.0;
  options.noiseMm = 0.5;
  const auto result = run<C>(options);
  BOOST_TEST(result.meanMm <= 6.0);
}
