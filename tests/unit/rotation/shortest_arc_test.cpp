// SPDX-License-Identifier: MIT
// core/shortest_arc.hpp against Eigen's Quaternion::FromTwoVectors (bit-identical away from
// about 154 degrees) and against its definition (maps from onto to, unit, smallest angle)
// for opposite and nearly opposite directions, in float and double.
#include <boost/test/unit_test.hpp>

#include <kiip/core/shortest_arc.hpp>

#include <cmath>
#include <random>

namespace {

using kiip::Quat;
using kiip::Vec3;
using kiip::shortestArc;

template <class S>
void expectMapsOnto(const Vec3<S>& from, const Vec3<S>& to, S tolerance) {
  const Quat<S> q = shortestArc<S>(from, to);
  BOOST_TEST(std::abs(q.norm() - S(1)) <= tolerance);
  const Vec3<S> mapped = q * from.normalized();
  BOOST_TEST((mapped - to.normalized()).norm() <= tolerance);
  // The smallest angle: the rotation angle equals the angle between the two directions.
  const Vec3<S> a = from.normalized(), b = to.normalized();
  const S between = std::atan2(a.cross(b).norm(), a.dot(b));
  const S angle = S(2) * std::atan2(q.vec().norm(), std::abs(q.w()));
  BOOST_TEST(std::abs(angle - between) <= S(20) * tolerance);
}

}  // namespace

BOOST_AUTO_TEST_CASE(shortest_arc_is_eigens_from_two_vectors_up_to_154_degrees) {
  std::mt19937 rng(20261221);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d a(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d b(normal(rng), normal(rng), normal(rng));
    if (a.normalized().dot(b.normalized()) <= -0.9) continue;
    const Eigen::Quaterniond mine = shortestArc<double>(a, b);
    const Eigen::Quaterniond eigen = Eigen::Quaterniond::FromTwoVectors(a, b);
    BOOST_TEST(mine.coeffs() == eigen.coeffs());  // exact: the same arithmetic
    expectMapsOnto<double>(a, b, 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(shortest_arc_turns_opposite_and_nearly_opposite_directions) {
  const Vec3<double> axes[] = {Vec3<double>::UnitX(), Vec3<double>::UnitY(),
                               Vec3<double>::UnitZ(), Vec3<double>(1, 2, -3)};
  for (const auto& a : axes) {
    expectMapsOnto<double>(a, -a, 1e-12);
    expectMapsOnto<float>(a.cast<float>(), (-a).cast<float>(), 1e-5f);
    const Vec3<double> off = a.unitOrthogonal();
    for (const double tilt : {1e-14, 1e-9, 1e-7, 1e-4, 0.1, 0.4}) {
      expectMapsOnto<double>(a, -a + tilt * a.norm() * off, 1e-12);
    }
    for (const float tilt : {1e-6f, 1e-4f, 3e-3f, 0.1f, 0.4f}) {
      const Vec3<float> af = a.cast<float>();
      expectMapsOnto<float>(af, Vec3<float>(-af + tilt * af.norm() * off.cast<float>()), 2e-6f);
    }
  }
}

BOOST_AUTO_TEST_CASE(shortest_arc_of_equal_directions_is_the_identity) {
  const Vec3<double> a(0.3, -0.2, 0.9);
  const Quat<double> q = shortestArc<double>(a, 2.0 * a);
  BOOST_TEST(q.w() == 1.0);
  BOOST_TEST(q.vec().norm() == 0.0);
}
