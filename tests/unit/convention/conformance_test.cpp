// SPDX-License-Identifier: MIT
// The convention conformance suite (kiip/testing/convention_conformance.hpp) on both
// shipped conventions, the engine adapters and a user-written one, in float and double,
// and on a convention with a squashed basis, which it must reject.
#include <boost/test/unit_test.hpp>

#include <kiip/convention/adapt/maya.hpp>
#include <kiip/convention/adapt/unity.hpp>
#include <kiip/convention/adapt/unreal.hpp>
#include <kiip/convention/convention.hpp>
#include <kiip/testing/convention_conformance.hpp>

#include <allocation_counter.hpp>

#include <string>

namespace {

long long allocations() noexcept { return kiip::test::allocationCount().load(); }

kiip::testing::ConventionConformanceOptions counted() {
  kiip::testing::ConventionConformanceOptions options;
  if (kiip::test::allocationsCounted) options.allocations = &allocations;
  return options;
}

// A user's convention: left-handed, y up, centimetres, column vectors
// (docs/conventions.md, "Writing one for your engine").
struct LeftHandedCm {
  template <class S>
  static kiip::Mat3<S> basis() noexcept {
    return kiip::Vec3<S>(S(1), S(1), S(-1)).asDiagonal().toDenseMatrix();
  }
  static constexpr bool row_vectors = false;
  static constexpr double units_per_metre = 100.0;
};

// Broken: a basis that scales y by 0.5 (not orthonormal).
struct Squashed {
  template <class S>
  static kiip::Mat3<S> basis() noexcept {
    return kiip::Vec3<S>(S(1), S(0.5), S(1)).asDiagonal().toDenseMatrix();
  }
  static constexpr bool row_vectors = true;
  static constexpr double units_per_metre = 1.0;
};

template <class C>
void expectConforms(const char* name) {
  using kiip::testing::checkConvention;
  for (const auto& report : {checkConvention<C, double>(name, counted()),
                             checkConvention<C, float>(name, counted())}) {
    BOOST_TEST(report.ok(), report.summary());
    BOOST_TEST(report.checks > 1000u, report.summary());
    BOOST_TEST_MESSAGE(report.summary());
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(convention_conformance)

BOOST_AUTO_TEST_CASE(the_shipped_conventions_and_a_user_convention_conform) {
  expectConforms<kiip::YUpColumn>("YUpColumn");
  expectConforms<kiip::ZUpRow>("ZUpRow");
  expectConforms<kiip::YUpColumnCm>("YUpColumnCm");
  expectConforms<kiip::MayaApi>("MayaApi");
  expectConforms<kiip::Unreal>("Unreal");
  expectConforms<kiip::Unity>("Unity");
  expectConforms<LeftHandedCm>("LeftHandedCm");
}

BOOST_AUTO_TEST_CASE(a_squashed_basis_is_rejected) {
  const auto report = kiip::testing::checkConvention<Squashed, double>("Squashed");
  BOOST_TEST(!report.ok());
  BOOST_TEST(report.summary().find("orthonormal basis") != std::string::npos, report.summary());
  BOOST_TEST(report.summary().find("round trip: point") != std::string::npos, report.summary());
}

BOOST_AUTO_TEST_SUITE_END()
