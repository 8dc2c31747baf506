// SPDX-License-Identifier: MIT
// The information limit of a per-frame solve (analysis/precision_bound.hpp): the Cramér–Rao
// bound equals the closed form of two limbs at a ball joint and the Fisher information of the
// forward model differentiated numerically; a limb its markers leave free is refused; the
// solver's per-limb error model (solve/estimate_weight.hpp) is that closed form, and its
// covariance-weighted combination the two-limb bound's estimator, and its move of an estimate
// onto the spheres of a limb short of markers the constrained minimum; and on the harder actor the
// solver neither beats the bound (it is a bound) nor sits far above it.
#include <boost/test/unit_test.hpp>

#include "shown_take.hpp"

#include <kiip/analysis/precision_bound.hpp>
#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/estimate_weight.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/shown_markers.hpp>
#include <kiip/topology/presets.hpp>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <span>
#include <vector>

namespace {

using kiip::Mat3d;
using kiip::Vec3d;

struct TwoLimbs {
  static constexpr std::array limbs{kiip::LimbSpec{"thigh", 4}, kiip::LimbSpec{"shank", 3}};
  static constexpr std::array joints{kiip::JointSpec{"knee", "thigh", "shank"}};
};

Mat3d crossMatrix(const Vec3d& v) {
  Mat3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// One rigid cluster's estimate of a point fixed to it, by the textbook small-angle argument:
/// centroid error σ²/n, rotation error σ² (Σ |r|² I − r rᵀ)⁻¹, carried to the point by its
/// offset from the centroid.
Mat3d pointCovariance(const std::vector<Vec3d>& cluster, const Vec3d& point, double sigma) {
  Vec3d centroid = Vec3d::Zero();
  for (const Vec3d& x : cluster) centroid += x;
  centroid /= static_cast<double>(cluster.size());
  Mat3d inertia = Mat3d::Zero();
  for (const Vec3d& x : cluster) {
    const Vec3d r = x - centroid;
    inertia += r.squaredNorm() * Mat3d::Identity() - r * r.transpose();
  }
  const Mat3d d = crossMatrix(point - centroid);
  return sigma * sigma *
         (Mat3d::Identity() / static_cast<double>(cluster.size()) + d * inertia.inverse() * d.transpose());
}

template <std::size_t M>
void setMarkers(kiip::MarkerFrame<double, M>& frame, const std::vector<Vec3d>& points) {
  frame.count = points.size();
  for (std::size_t i = 0; i < points.size(); ++i) {
    frame.markers[i].position = points[i];
    frame.markers[i].quality = kiip::MarkerQuality::Good;
  }
}

Vec3d jitter(std::mt19937_64& random, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(random), u(random), u(random)};
}

/// exp([ω]×) as a matrix.
Mat3d rotationOf(const Vec3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Mat3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

BOOST_AUTO_TEST_SUITE(precision_bound)

BOOST_AUTO_TEST_CASE(two_limbs_at_a_ball_joint_combine_their_information) {
  std::mt19937_64 random(3);
  const Vec3d knee(0.1, 0.5, -0.2);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vec3d> thigh, shank;
    for (int i = 0; i < 4; ++i) thigh.push_back(knee + Vec3d(0.0, 0.25, 0.0) + jitter(random, 0.04));
    for (int i = 0; i < 3; ++i) shank.push_back(knee + Vec3d(0.0, -0.2, 0.0) + jitter(random, 0.03));
    std::vector<Vec3d> all = thigh;
    all.insert(all.end(), shank.begin(), shank.end());
    kiip::MarkerFrame<double, 7> frame;
    setMarkers(frame, all);
    const std::array<Vec3d, 1> joints{knee};
    std::array<Mat3d, 1> bound;
    const double sigma = 1e-3;
    BOOST_TEST_REQUIRE(kiip::analysis::jointCovarianceBound<TwoLimbs>(
        kiip::TopologyTraits<TwoLimbs>{}, frame, joints, sigma, bound));
    const Mat3d expected = (pointCovariance(thigh, knee, sigma).inverse() +
                            pointCovariance(shank, knee, sigma).inverse())
                               .inverse();
    BOOST_TEST((bound[0] - expected).norm() <= 1e-9 * expected.norm(),
               "trial " << trial << ": bound\n" << bound[0] << "\nclosed form\n" << expected);
  }
}

// estimateCovariance is the closed form above (in units of the marker variance), its trace
// estimateVariance; for a least-squares fit (SvdRotation) the propagated covariance of the fit
// itself agrees; and combineByInformation, working in the first limb's axes, gives the world
// frame's (W_a + W_b)⁻¹ (W_a x_a + W_b x_b) with W = R W_local Rᵀ, and refuses no information.
BOOST_AUTO_TEST_CASE(the_estimate_covariance_and_its_combination_are_the_closed_forms) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3d joint = jitter(random, 0.3);
    std::array<Mat3d, 2> local, rotation;
    std::array<Vec3d, 2> estimate;
    for (int side = 0; side < 2; ++side) {
      kiip::LimbPoints<double, 4> points;
      std::vector<Vec3d> cluster;
      points.size = 4;
      for (int i = 0; i < 4; ++i) {
        cluster.push_back(Vec3d(0.0, side == 0 ? 0.2 : -0.2, 0.0) + jitter(random, 0.05));
        points.reference[static_cast<std::size_t>(i)] = cluster.back();
        points.visible[static_cast<std::size_t>(i)] = true;
      }
      std::array<double, 4> unit;
      unit.fill(1.0);
      Mat3d covariance;
      BOOST_TEST_REQUIRE(kiip::estimateCovariance(points, unit, joint, covariance));
      const Mat3d expected = pointCovariance(cluster, joint, 1.0);
      BOOST_TEST((covariance - expected).norm() <= 1e-9 * expected.norm());
      BOOST_TEST(kiip::estimateVariance(points, unit, joint) ==
                 expected.trace(), boost::test_tools::tolerance(1e-9));
      Mat3d fitted;
      BOOST_TEST_REQUIRE(kiip::fittedEstimateCovariance<kiip::SvdRotation>(points, joint, fitted));
      BOOST_TEST((fitted - expected).norm() <= 1e-4 * expected.norm(),
                 "fitted\n" << fitted << "\nmodel\n" << expected);
      local[static_cast<std::size_t>(side)] = covariance.inverse();
      rotation[static_cast<std::size_t>(side)] =
          rotationOf(Vec3d(angle(random), angle(random), angle(random)) / std::sqrt(3.0));
      estimate[static_cast<std::size_t>(side)] = jitter(random, 1.0);
    }
    const Mat3d world_a = rotation[0] * local[0] * rotation[0].transpose();
    const Mat3d world_b = rotation[1] * local[1] * rotation[1].transpose();
    const Vec3d expected =
        (world_a + world_b).inverse() * (world_a * estimate[0] + world_b * estimate[1]);
    Vec3d combined;
    BOOST_TEST_REQUIRE(kiip::combineByInformation(local[0], rotation[0], estimate[0], local[1],
                                                  rotation[1], estimate[1], combined));
    BOOST_TEST((combined - expected).norm() <= 1e-9 * (1.0 + expected.norm()),
               "trial " << trial << ": " << combined.transpose() << " vs " << expected.transpose());
    Vec3d untouched = Vec3d::Constant(7.0);
    BOOST_TEST(!kiip::combineByInformation(Mat3d::Zero().eval(), rotation[0], estimate[0],
                                           Mat3d::Zero().eval(), rotation[1], estimate[1],
                                           untouched));
    BOOST_TEST(untouched == Vec3d::Constant(7.0));
  }
}

// A limb with too few markers to fit (SolveOptions::maxConstrainedVarianceRatio): the other
// limb's estimate moved onto the spheres the markers put the joint on. Two markers fix a circle;
// with nearly no information of its own the estimate goes to the circle's nearest point (a
// closed form), with some it stops where its pull and the spheres' balance, and three markers
// bring it to the joint itself.
BOOST_AUTO_TEST_CASE(a_limb_short_of_markers_moves_an_estimate_onto_their_spheres) {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3d joint = jitter(random, 0.1);
    const Mat3d rotation =
        rotationOf(Vec3d(angle(random), angle(random), angle(random)) / std::sqrt(3.0));
    const Vec3d translation = jitter(random, 1.0);
    kiip::LimbPoints<double, 3> points;
    points.size = 3;
    for (int i = 0; i < 3; ++i) {
      const auto slot = static_cast<std::size_t>(i);
      // Across the limb, 8 cm from the joint: the joint far from the markers' plane.
      points.reference[slot] =
          joint + Vec3d(0.08, 0.0, 0.0) + jitter(random, 0.05).cwiseProduct(Vec3d(0.2, 1.0, 1.0));
      points.observed[slot] = rotation * points.reference[slot] + translation;
      points.visible[slot] = i < 2;
    }
    const Vec3d truth = rotation * joint + translation;
    const Vec3d estimate = truth + jitter(random, 0.01);
    auto distance = [&](const Vec3d& a, int i) {
      return (a - points.observed[static_cast<std::size_t>(i)]).norm() -
             (joint - points.reference[static_cast<std::size_t>(i)]).norm();
    };

    // Nearly no information: the nearest point of the circle.
    Vec3d constrained;
    Mat3d covariance;
    double misfit = 0.0;
    BOOST_TEST_REQUIRE(kiip::constrainToMarkerDistances(points, joint, (1e-8 * Mat3d::Identity()).eval(),
                                                        estimate, constrained, covariance, misfit));
    const Vec3d o1 = points.observed[0], o2 = points.observed[1];
    const double d1 = (joint - points.reference[0]).norm(), d2 = (joint - points.reference[1]).norm();
    const Vec3d axis = (o2 - o1).normalized();
    const double base = (o2 - o1).norm();
    const double along = (base * base + d1 * d1 - d2 * d2) / (2.0 * base);
    const Vec3d centre = o1 + along * axis;
    const double radius = std::sqrt(d1 * d1 - along * along);
    Vec3d radial = estimate - centre;
    radial -= radial.dot(axis) * axis;
    const Vec3d nearest = centre + radius * radial.normalized();
    BOOST_TEST((constrained - nearest).norm() < 1e-8, "trial " << trial);
    BOOST_TEST(std::abs(distance(constrained, 0)) < 1e-9);
    BOOST_TEST(std::abs(distance(constrained, 1)) < 1e-9);

    // Some information: the minimum, where the estimate's pull and the spheres' balance; the
    // covariance is the inverse of the summed information there.
    const Mat3d w = [&] {
      const Mat3d m = Mat3d::Identity() + jitter(random, 0.5) * jitter(random, 0.5).transpose();
      return Mat3d(m * m.transpose());
    }();
    BOOST_TEST_REQUIRE(
        kiip::constrainToMarkerDistances(points, joint, w, estimate, constrained, covariance, misfit));
    Vec3d gradient = w * (constrained - estimate);
    Mat3d information = w;
    double expected_misfit = (constrained - estimate).dot(w * (constrained - estimate));
    for (int i = 0; i < 2; ++i) {
      const Vec3d u = (constrained - points.observed[static_cast<std::size_t>(i)]).normalized();
      gradient += distance(constrained, i) * u;
      information += u * u.transpose();
      expected_misfit += distance(constrained, i) * distance(constrained, i);
    }
    BOOST_TEST(gradient.norm() < 1e-10, "trial " << trial << ": gradient " << gradient.transpose());
    BOOST_TEST((covariance - information.inverse()).norm() < 1e-6 * information.inverse().norm());
    BOOST_TEST(misfit == expected_misfit, boost::test_tools::tolerance(1e-6));

    // A third marker: the spheres meet at the joint (and its mirror, far from the estimate).
    points.visible[2] = true;
    BOOST_TEST_REQUIRE(kiip::constrainToMarkerDistances(points, joint, (1e-8 * Mat3d::Identity()).eval(),
                                                        estimate, constrained, covariance, misfit));
    // (To within the 1e-8 information's pull, from a start about 1 cm away.)
    BOOST_TEST((constrained - truth).norm() < 1e-7,
               "trial " << trial << ": " << (constrained - truth).norm() << " m");

    // No marker: nothing to constrain by, and nothing written.
    for (auto& visible : points.visible) visible = false;
    Vec3d untouched = Vec3d::Constant(7.0);
    BOOST_TEST(!kiip::constrainToMarkerDistances(points, joint, w, estimate, untouched, covariance,
                                                 misfit));
    BOOST_TEST(untouched == Vec3d::Constant(7.0));
  }
}

// The arm jig's chain (four limbs), one marker of the hand hidden: the bound is G F⁻¹ Gᵀ
// with F and G from central differences of the skeleton's forward model, parametrised as
// the bound says (root pose about the world origin, each limb's world rotation about its
// proximal joint).
BOOST_AUTO_TEST_CASE(a_chain_matches_the_numerically_differentiated_forward_model) {
  using Traits = kiip::TopologyTraits<kiip::ArmJig>;
  std::mt19937_64 random(11);
  const std::array<Vec3d, 3> joints{Vec3d(0.2, 1.4, 0.0), Vec3d(0.5, 1.4, 0.05),
                                    Vec3d(0.75, 1.42, 0.1)};
  const std::array<Vec3d, 4> centres{Vec3d(0.05, 1.45, 0.0), Vec3d(0.35, 1.45, 0.05),
                                     Vec3d(0.62, 1.45, 0.1), Vec3d(0.82, 1.42, 0.1)};
  std::vector<Vec3d> markers;
  for (std::size_t l = 0; l < 4; ++l)
    for (int i = 0; i < 3; ++i) markers.push_back(centres[l] + jitter(random, 0.04));
  kiip::MarkerFrame<double, 12> frame;
  setMarkers(frame, markers);
  frame.markers[11].quality = kiip::MarkerQuality::Bad;
  constexpr int P = 3 + 3 * 4;
  using Params = Eigen::Matrix<double, P, 1>;
  // Visible marker coordinates and joint centres after a parameter change θ.
  auto forward = [&](const Params& theta, Eigen::VectorXd& observed, std::array<Vec3d, 3>& moved) {
    std::array<Vec3d, 4> anchor{}, anchor_moved{};
    std::array<Mat3d, 4> rotation;
    for (std::size_t l = 0; l < 4; ++l) rotation[l] = rotationOf(theta.segment<3>(3 + 3 * static_cast<int>(l)));
    anchor[0].setZero();
    anchor_moved[0] = theta.head<3>();
    for (std::size_t l = 1; l < 4; ++l) {
      anchor[l] = joints[l - 1];
      anchor_moved[l] = anchor_moved[l - 1] + rotation[l - 1] * (joints[l - 1] - anchor[l - 1]);
      moved[l - 1] = anchor_moved[l];
    }
    observed.resize(3 * 11);
    for (std::size_t m = 0; m < 11; ++m) {
      const std::size_t l = m / 3;
      observed.segment<3>(3 * static_cast<int>(m)) =
          anchor_moved[l] + rotation[l] * (markers[m] - anchor[l]);
    }
  };
  const double h = 1e-6;
  Eigen::MatrixXd J(33, P);
  std::array<Eigen::Matrix<double, 3, P>, 3> G;
  for (int p = 0; p < P; ++p) {
    Params plus = Params::Zero(), minus = Params::Zero();
    plus[p] = h;
    minus[p] = -h;
    Eigen::VectorXd a, b;
    std::array<Vec3d, 3> ja, jb;
    forward(plus, a, ja);
    forward(minus, b, jb);
    J.col(p) = (a - b) / (2 * h);
    for (std::size_t j = 0; j < 3; ++j) G[j].col(p) = (ja[j] - jb[j]) / (2 * h);
  }
  const double sigma = 2e-3;
  const Eigen::MatrixXd information = J.transpose() * J / (sigma * sigma);
  std::array<Mat3d, 3> bound;
  BOOST_TEST_REQUIRE(
      kiip::analysis::jointCovarianceBound<kiip::ArmJig>(Traits{}, frame, joints, sigma, bound));
  for (std::size_t j = 0; j < 3; ++j) {
    const Mat3d expected = G[j] * information.ldlt().solve(G[j].transpose());
    BOOST_TEST((bound[j] - expected).norm() <= 1e-6 * expected.norm(),
               "joint " << j << ": bound\n" << bound[j] << "\nnumerical\n" << expected);
  }
}

BOOST_AUTO_TEST_CASE(a_limb_its_markers_leave_free_is_refused) {
  using Traits = kiip::TopologyTraits<kiip::ArmJig>;
  std::mt19937_64 random(5);
  const std::array<Vec3d, 3> joints{Vec3d(0.2, 0, 0), Vec3d(0.5, 0, 0), Vec3d(0.75, 0, 0)};
  std::vector<Vec3d> markers;
  for (double x : {0.05, 0.35, 0.62, 0.85})
    for (int i = 0; i < 3; ++i) markers.push_back(Vec3d(x, 0, 0) + jitter(random, 0.04));
  kiip::MarkerFrame<double, 12> frame;
  setMarkers(frame, markers);
  std::array<Mat3d, 3> bound;
  bound.fill(Mat3d::Constant(7.0));
  BOOST_TEST(!kiip::analysis::jointCovarianceBound<kiip::ArmJig>(Traits{}, frame, joints, 0.0, bound));
  // The hand with one marker left turns freely about the line from the wrist to it.
  frame.markers[10].quality = kiip::MarkerQuality::Bad;
  frame.markers[11].position.x() = std::nan("");
  BOOST_TEST(!kiip::analysis::jointCovarianceBound<kiip::ArmJig>(Traits{}, frame, joints, 1e-3, bound));
  BOOST_TEST(bound[0](0, 0) == 7.0);
  // With two it is fixed (the wrist is its third point).
  frame.markers[10].quality = kiip::MarkerQuality::Good;
  BOOST_TEST(kiip::analysis::jointCovarianceBound<kiip::ArmJig>(Traits{}, frame, joints, 1e-3, bound));
}

BOOST_AUTO_TEST_CASE(the_expected_distance_of_a_gaussian) {
  // |e| of an isotropic 3-D Gaussian has mean σ √(8/π); of a 1-D one σ √(2/π).
  const double sigma = 1.3;
  BOOST_TEST(kiip::analysis::expectedDistance(sigma * sigma * Mat3d::Identity()) ==
                 sigma * std::sqrt(8.0 / std::numbers::pi),
             boost::test_tools::tolerance(0.005));
  const Mat3d line = Vec3d(0.6, 0.0, 0.8) * Vec3d(0.6, 0.0, 0.8).transpose() * (sigma * sigma);
  BOOST_TEST(kiip::analysis::expectedDistance(line) == sigma * std::sqrt(2.0 / std::numbers::pi),
             boost::test_tools::tolerance(0.005));
}

// The solver on the harder actor without its soft-tissue artefact (the bound models noise
// only), with the true templates and joint centres (calibrated on the noise-free twin; the
// typical residuals, which size the solver's gates and weights, from the noisy take), against
// the bound of the same frames. Neither solve beats the bound (it is one); the plain solve's
// two independent estimates per joint sit well above it (measured 2.0-2.4x); weighting them
// by their 3 x 3 information (SolveOptions::covarianceWeights) closes part of that gap; the
// joint-constrained refinement, which is the bound's model, comes close to it (1.05-1.12x).
BOOST_AUTO_TEST_CASE(the_refinement_reaches_the_bound_on_the_harder_actor) {
  using Shown = kiip::synth::ShownTopology;
  using Frame = kiip::MarkerFrame<double, Shown::markerCapacity>;
  for (const std::uint64_t seed : {1U, 2U}) {
    const kiip::synth::ActorOptions o = kiip::test::harderWithoutArtefact(seed, 12.0, 4.0);
    const kiip::synth::Actor actor(o);
    kiip::synth::ActorOptions clean = o;
    clean.noiseMm = 0.0;
    const kiip::synth::Actor twin(clean);
    const Shown topology = kiip::synth::shownTopology(actor);
    kiip::Calibration<double, Shown> calibration = kiip::test::calibrateShown(twin);
    calibration.typicalResidual = kiip::test::calibrateShown(actor).typicalResidual;
    kiip::SolveOptions refined_options;
    refined_options.refineSkeleton = true;
    const kiip::ActorSolver<double, Shown, kiip::SvdRotation> plain(calibration);
    const kiip::ActorSolver<double, Shown, kiip::SvdRotation> refined(calibration, refined_options);
    const kiip::ActorSolver<double, Shown, kiip::SvdRotation> weighted(
        calibration, kiip::SolveOptions{.covarianceWeights = true});
    kiip::ActorPose<double, Shown> plain_pose, refined_pose, weighted_pose;
    kiip::MarkerFrame<double, 62> full;
    Frame frame, exact;
    std::array<Mat3d, 16> bound;
    double plain_mm = 0.0, refined_mm = 0.0, weighted_mm = 0.0, limit_mm = 0.0;
    long n = 0;
    for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); k += 2) {
      actor.frame(k, full);
      kiip::synth::shownFrame(actor, full, frame);
      twin.frame(k, full);
      kiip::synth::shownFrame(twin, full, exact);
      const auto truth = actor.truth<double>(k);
      (void)plain.solve(frame, plain_pose);
      (void)refined.solve(frame, refined_pose);
      (void)weighted.solve(frame, weighted_pose);
      BOOST_TEST_REQUIRE(
          kiip::analysis::jointCovarianceBound<Shown>(topology, exact, truth.joints, 1e-3, bound));
      for (std::size_t j = 0; j < 16; ++j) {
        BOOST_TEST_REQUIRE((plain_pose.joints[j].quality == kiip::Quality::Calculated &&
                            refined_pose.joints[j].quality == kiip::Quality::Calculated &&
                            weighted_pose.joints[j].quality == kiip::Quality::Calculated));
        weighted_mm += (weighted_pose.joints[j].position - truth.joints[j]).norm() * 1e3;
        plain_mm += (plain_pose.joints[j].position - truth.joints[j]).norm() * 1e3;
        refined_mm += (refined_pose.joints[j].position - truth.joints[j]).norm() * 1e3;
        limit_mm += kiip::analysis::expectedDistance(bound[j]) * 1e3;
        ++n;
      }
    }
    BOOST_TEST_REQUIRE(n > 3000);
    plain_mm /= static_cast<double>(n);
    refined_mm /= static_cast<double>(n);
    weighted_mm /= static_cast<double>(n);
    limit_mm /= static_cast<double>(n);
    BOOST_TEST_MESSAGE("harder actor without artefact, true templates, seed "
                       << seed << ": plain " << plain_mm << " mm, covariance-weighted "
                       << weighted_mm << " mm, refined " << refined_mm
                       << " mm, information limit " << limit_mm << " mm");
    BOOST_TEST(weighted_mm >= refined_mm);
    BOOST_TEST(weighted_mm <= 0.85 * plain_mm);
    BOOST_TEST(plain_mm >= limit_mm);
    BOOST_TEST(refined_mm >= 0.97 * limit_mm);  // the sample mean of 9,600 joint-frames
    BOOST_TEST(refined_mm <= 1.2 * limit_mm);
    BOOST_TEST(plain_mm >= 1.5 * refined_mm);
  }
}

BOOST_AUTO_TEST_SUITE_END()
