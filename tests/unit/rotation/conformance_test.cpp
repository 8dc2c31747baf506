// SPDX-License-Identifier: MIT
// The rotation-method conformance suite (kiip/testing/rotation_conformance.hpp) on the
// shipped methods and a user-written one, in float and double, and on four broken
// methods, each of which it must catch with the check that names the fault.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>
#include <kiip/testing/rotation_conformance.hpp>

#include <allocation_counter.hpp>

#include <memory>
#include <string>
#include <vector>

namespace {

long long allocations() noexcept { return kiip::test::allocationCount().load(); }

kiip::testing::RotationConformanceOptions counted() {
  kiip::testing::RotationConformanceOptions options;
  if (kiip::test::allocationsCounted) options.allocations = &allocations;
  return options;
}

bool mentions(const kiip::testing::ConformanceReport& report, const std::string& check) {
  for (const std::string& f : report.failures)
    if (f.find(check) != std::string::npos) return true;
  return false;
}

// A user's method: least squares, but a fit whose residual exceeds 5 mm counts as failed
// (as docs/testing_policies.md writes it).
struct StrictSvd {
  template <class S, int N>
  static bool fit(const kiip::LimbPoints<S, N>& points, kiip::RigidFit<S>& out) noexcept {
    if (!kiip::SvdRotation::fit(points, out)) return false;
    if (out.rms <= S(0.005)) return true;
    out = kiip::RigidFit<S>{};
    out.quality = kiip::FitQuality::Degenerate;
    return false;
  }
};

// A plausible user method that breaks the contract subtly: it fits the first three visible
// markers and never looks at the others, so a NaN in a fourth visible marker goes unseen.
struct FirstThreeVisible {
  template <class S, int N>
  static bool fit(const kiip::LimbPoints<S, N>& points, kiip::RigidFit<S>& out) noexcept {
    kiip::LimbPoints<S, 3> three;
    for (int i = 0; i < points.size && three.size < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!points.visible[k]) continue;
      const auto j = static_cast<std::size_t>(three.size++);
      three.reference[j] = points.reference[k];
      three.observed[j] = points.observed[k];
      three.visible[j] = true;
    }
    return kiip::TriangleRotation::fit(three, out);
  }
};

// Broken: fits every slot up to `size`, visible or not (hidden NaN leaks in).
struct IgnoresVisibility {
  template <class S, int N>
  static bool fit(const kiip::LimbPoints<S, N>& points, kiip::RigidFit<S>& out) noexcept {
    kiip::LimbPoints<S, N> all = points;
    for (int i = 0; i < all.size; ++i) all.visible[static_cast<std::size_t>(i)] = true;
    return kiip::SvdRotation::fit(all, out);
  }
};

// Broken: reports success with the identity on degenerate input instead of flagging it.
struct NeverDegenerate {
  template <class S, int N>
  static bool fit(const kiip::LimbPoints<S, N>& points, kiip::RigidFit<S>& out) noexcept {
    if (kiip::SvdRotation::fit(points, out) || out.quality != kiip::FitQuality::Degenerate)
      return out.ok();
    out.quality = kiip::FitQuality::Ok;
    out.used = 3;
    return true;
  }
};

// Broken: allocates a scratch buffer on every fit.
struct AllocatesScratch {
  template <class S, int N>
  static bool fit(const kiip::LimbPoints<S, N>& points, kiip::RigidFit<S>& out) noexcept {
    std::unique_ptr<kiip::LimbPoints<S, N>> copy;
    try {
      copy = std::make_unique<kiip::LimbPoints<S, N>>(points);
    } catch (...) {
      return false;
    }
    return kiip::SvdRotation::fit(*copy, out);
  }
};

}  // namespace

BOOST_AUTO_TEST_SUITE(rotation_conformance)

BOOST_AUTO_TEST_CASE(the_shipped_methods_and_a_user_method_conform) {
  using kiip::testing::checkRotationMethod;
  const kiip::testing::ConformanceReport reports[] = {
      checkRotationMethod<kiip::SvdRotation, double>("SvdRotation", counted()),
      checkRotationMethod<kiip::SvdRotation, float>("SvdRotation", counted()),
      checkRotationMethod<kiip::TriangleRotation, double>("TriangleRotation", counted()),
      checkRotationMethod<kiip::TriangleRotation, float>("TriangleRotation", counted()),
      checkRotationMethod<StrictSvd, double>("StrictSvd", counted()),
      checkRotationMethod<StrictSvd, float>("StrictSvd", counted()),
  };
  for (const auto& report : reports) {
    BOOST_TEST(report.ok(), report.summary());
    BOOST_TEST(report.checks > 2500u, report.summary());
    BOOST_TEST_MESSAGE(report.summary());
  }
}

BOOST_AUTO_TEST_CASE(a_broken_method_is_caught_by_the_check_that_names_its_fault) {
  using kiip::testing::checkRotationMethod;
  const auto leaks = checkRotationMethod<IgnoresVisibility, double>("IgnoresVisibility");
  BOOST_TEST(!leaks.ok());
  BOOST_TEST(mentions(leaks, "occlusion mask"), leaks.summary());
  BOOST_TEST(!mentions(leaks, "exact rigid transform"), leaks.summary());

  const auto first_three = checkRotationMethod<FirstThreeVisible, double>("FirstThreeVisible");
  BOOST_TEST(!first_three.ok());
  BOOST_TEST(mentions(first_three, "degenerate: a non-finite visible point"), first_three.summary());
  BOOST_TEST(!mentions(first_three, "occlusion mask"), first_three.summary());
  BOOST_TEST(!mentions(first_three, "exact rigid transform"), first_three.summary());

  const auto blind = checkRotationMethod<NeverDegenerate, float>("NeverDegenerate");
  BOOST_TEST(!blind.ok());
  BOOST_TEST(mentions(blind, "degenerate: collinear"), blind.summary());
  BOOST_TEST(!mentions(blind, "exact rigid transform"), blind.summary());

  if (kiip::test::allocationsCounted) {
    const auto allocating =
        checkRotationMethod<AllocatesScratch, double>("AllocatesScratch", counted());
    BOOST_TEST(!allocating.ok());
    BOOST_TEST(mentions(allocating, "no allocation: 22 allocations"), allocating.summary());
    BOOST_TEST(allocating.failures.size() == 1u, allocating.summary());
  }
  // Without a counter the allocation check says it was skipped rather than passing.
  const auto uncounted = checkRotationMethod<kiip::SvdRotation, double>("SvdRotation");
  BOOST_TEST(uncounted.ok());
  BOOST_TEST_REQUIRE(uncounted.skipped.size() == 1u);
  BOOST_TEST(uncounted.skipped[0].find("no allocation") == 0u);
}

BOOST_AUTO_TEST_SUITE_END()
