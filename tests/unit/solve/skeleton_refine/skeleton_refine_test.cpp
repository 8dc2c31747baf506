// SPDX-License-Identifier: MIT
// The joint-constrained refinement (SolveOptions::refineSkeleton, issue 12) against the
// plain solve on the same calibration and the same frames: exact noise-free, never worse at
// 1 mm noise, allocation-free; and (run by name) the measurement grid of docs/accuracy.md.
#include <boost/test/unit_test.hpp>

#include <kiip/rotation/rotation.hpp>
#include <kiip/topology/runtime.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include "actor_run.hpp"
#include "allocation_counter.hpp"

namespace {

using kiip::FullBody;
using kiip::Quality;
using kiip::SvdRotation;
using kiip::TriangleRotation;
using kiip::synth::ActorOptions;
using Body = kiip::TopologyTraits<FullBody>;

struct Errors {
  std::array<double, 16> sum{};
  std::array<long, 16> count{};
  double total = 0.0;
  long calculated = 0;
  long frames = 0;
  double max = 0.0;
  [[nodiscard]] double mean() const { return calculated > 0 ? total / static_cast<double>(calculated) : 0.0; }
  [[nodiscard]] double jointMean(std::size_t j) const {
    return count[j] > 0 ? sum[j] / static_cast<double>(count[j]) : 0.0;
  }
  [[nodiscard]] double coverage() const {
    return frames > 0 ? static_cast<double>(calculated) / static_cast<double>(frames) : 0.0;
  }
  void add(const Errors& o) {
    for (std::size_t j = 0; j < 16; ++j) {
      sum[j] += o.sum[j];
      count[j] += o.count[j];
    }
    total += o.total;
    calculated += o.calculated;
    frames += o.frames;
    max = std::max(max, o.max);
  }
};

/// One actor: calibrated once, its performance solved by every solver of `options` on the
/// same frames. `perfect`: the calibration's templates and joint centres replaced by the
/// actor's exact ones (its typical residuals and anatomical frames kept), which isolates the
/// per-frame error.
struct Comparison {
  std::vector<Errors> runs;
  long differing = 0;  ///< joint-frames whose quality differs from the first solver's
  double largestShiftMm = 0.0;  ///< between the first solver's joints and any other's
};

template <class S, class Rotation>
Comparison compare(const ActorOptions& actor_options, const std::vector<kiip::SolveOptions>& options,
                   bool perfect = false) {
  const kiip::synth::Actor actor(actor_options);
  kiip::MarkerFrame<S, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = kiip::synth::gymFrames<S>(actor);
  kiip::Calibration<S, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
  const auto status = kiip::calibrate<Rotation>(
      base, std::span<const kiip::MarkerFrame<S, 62>>(gym), calibration, report);
  BOOST_TEST_REQUIRE(status.isOk(), status.reason());
  if (perfect) {
    for (std::size_t m = 0; m < 62; ++m) calibration.markerTemplate[m] = actor.restMarker(m).cast<S>();
    for (std::size_t j = 0; j < 16; ++j) {
      calibration.jointInParent[j] = actor.restJoint(j).cast<S>();
      calibration.jointInChild[j] = actor.restJoint(j).cast<S>();
    }
    for (std::size_t j = 0; j < 16; ++j) {
      const int grand = Body::proximalJoint[static_cast<std::size_t>(Body::jointParent[j])];
      calibration.boneLength[j] =
          grand < 0 ? S(0)
                    : static_cast<S>((actor.restJoint(j) -
                                      actor.restJoint(static_cast<std::size_t>(grand)))
                                         .norm());
    }
  }
  std::vector<kiip::ActorSolver<S, FullBody, Rotation>> solvers;
  for (const auto& o : options) solvers.emplace_back(calibration, o);
  Comparison out;
  out.runs.resize(options.size());
  std::vector<kiip::ActorPose<S, FullBody>> poses(options.size());
  kiip::MarkerFrame<S, 62> frame;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    const auto truth = actor.truth<double>(k);
    for (std::size_t s = 0; s < solvers.size(); ++s) {
      (void)solvers[s].solve(frame, poses[s]);
      Errors& e = out.runs[s];
      for (std::size_t j = 0; j < 16; ++j) {
        ++e.frames;
        if (s > 0) {
          if (poses[s].joints[j].quality != poses[0].joints[j].quality) ++out.differing;
          if (poses[s].joints[j].quality == Quality::Calculated &&
              poses[0].joints[j].quality == Quality::Calculated)
            out.largestShiftMm = std::max(
                out.largestShiftMm,
                (poses[s].joints[j].position - poses[0].joints[j].position).template cast<double>().norm() * 1e3);
        }
        if (poses[s].joints[j].quality != Quality::Calculated) continue;
        const double error =
            (poses[s].joints[j].position.template cast<double>() - truth.joints[j]).norm() * 1e3;
        e.sum[j] += error;
        ++e.count[j];
        e.total += error;
        ++e.calculated;
        e.max = std::max(e.max, error);
      }
    }
  }
  return out;
}

kiip::SolveOptions refined(double sigma_mm = 0.1, int iterations = 1, int min_markers = 0,
                           bool keep_lengths = false) {
  kiip::SolveOptions o;
  o.refineSkeleton = true;
  o.refineJointSigmaMm = sigma_mm;
  o.refineIterations = iterations;
  o.refineMinMarkers = min_markers;
  o.refineKeepBoneLengths = keep_lengths;
  return o;
}

template <class R>
const char* policyName() {
  return std::is_same_v<R, SvdRotation> ? "svd" : "triangle";
}

using Policies = std::tuple<SvdRotation, TriangleRotation>;
using Scalars = std::tuple<float, double>;

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(noise_free_the_refinement_is_exact, R, Policies) {
  for (const double height : {1.55, 1.95}) {
    ActorOptions actor;
    actor.seed = 11;
    actor.height = height;
    actor.gymSeconds = 12;
    actor.performanceSeconds = 6;
    const auto c = compare<double, R>(actor, {kiip::SolveOptions{}, refined()});
    BOOST_TEST(c.runs[1].max <= 1e-6, policyName<R>() << " height " << height << ": refined max "
                                                      << c.runs[1].max << " mm");
    BOOST_TEST(c.largestShiftMm <= 1e-6, "shift from the plain solve " << c.largestShiftMm << " mm");
    BOOST_TEST(c.differing == 0);
    BOOST_TEST(c.runs[1].coverage() == 1.0);
    BOOST_TEST_MESSAGE(policyName<R>() << " noise-free, height " << height << ": plain max "
                                       << c.runs[0].max << " mm, refined max " << c.runs[1].max
                                       << " mm, largest shift " << c.largestShiftMm << " mm");
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(noise_free_float_stays_within_float_tolerance, R, Policies) {
  ActorOptions actor;
  actor.seed = 11;
  actor.gymSeconds = 12;
  actor.performanceSeconds = 6;
  const auto c = compare<float, R>(actor, {kiip::SolveOptions{}, refined()});
  BOOST_TEST(c.runs[1].max <= 0.1);
  BOOST_TEST(c.runs[1].max <= c.runs[0].max + 0.01);
  BOOST_TEST_MESSAGE(policyName<R>() << " float noise-free: plain max " << c.runs[0].max
                                     << " mm, refined max " << c.runs[1].max << " mm");
}

// The condition: 1 mm marker noise, the same calibration and frames for both.
BOOST_AUTO_TEST_CASE_TEMPLATE(one_millimetre_noise_the_refinement_is_not_worse, R, Policies) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    ActorOptions actor;
    actor.seed = seed;
    actor.noiseMm = 1.0;
    actor.performanceSeconds = 5;
    const auto c = compare<double, R>(actor, {kiip::SolveOptions{}, refined()});
    const double raw = c.runs[0].mean();
    const double ref = c.runs[1].mean();
    BOOST_TEST(ref <= raw, policyName<R>() << " seed " << seed << ": refined " << ref << " mm, raw "
                                           << raw << " mm");
    BOOST_TEST(c.differing == 0);
    BOOST_TEST_MESSAGE(policyName<R>() << " 1 mm noise, seed " << seed << ": raw mean " << raw
                                       << " mm, refined " << ref << " mm ("
                                       << 100.0 * (ref - raw) / raw << " %); max " << c.runs[0].max
                                       << " -> " << c.runs[1].max << " mm");
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(dropout_and_occlusions_keep_coverage_and_do_not_raise_the_mean, R,
                              Policies) {
  ActorOptions actor;
  actor.seed = 6;
  actor.noiseMm = 1.0;
  actor.dropout = 0.1;
  actor.occlusions = 6;
  const auto c = compare<double, R>(actor, {kiip::SolveOptions{}, refined()});
  BOOST_TEST(c.differing == 0);
  BOOST_TEST(c.runs[1].mean() <= c.runs[0].mean());
  BOOST_TEST(c.runs[1].max <= 10.0);
  BOOST_TEST_MESSAGE(policyName<R>() << " dropout + occlusions, seed 6: raw mean "
                                     << c.runs[0].mean() << " mm, refined " << c.runs[1].mean()
                                     << " mm; max " << c.runs[0].max << " -> " << c.runs[1].max
                                     << " mm; coverage " << 100 * c.runs[1].coverage() << " %");
}

BOOST_AUTO_TEST_CASE(options_out_of_range_are_refused) {
  kiip::SolveOptions o = refined();
  BOOST_TEST(o.check().isOk());
  o.refineIterations = 0;
  BOOST_TEST(!o.check().isOk());
  o = refined(0.0);
  BOOST_TEST(!o.check().isOk());
  o = refined(0.3, 3, -1);
  BOOST_TEST(!o.check().isOk());
}

BOOST_AUTO_TEST_CASE_TEMPLATE(the_refined_frame_path_never_allocates, S, Scalars) {
  const kiip::synth::Actor actor({.gymSeconds = 6, .performanceSeconds = 1, .noiseMm = 1.0,
                                  .dropout = 0.2, .occlusions = 1});
  const auto gym = kiip::synth::gymFrames<S>(actor);
  kiip::MarkerFrame<S, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  kiip::Calibration<S, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
  BOOST_TEST_REQUIRE(kiip::calibrate<SvdRotation>(base, std::span<const kiip::MarkerFrame<S, 62>>(gym),
                                                  calibration, report)
                         .isOk());
  const kiip::ActorSolver<S, FullBody, SvdRotation> svd(calibration, refined());
  const kiip::ActorSolver<S, FullBody, TriangleRotation> triangle(calibration, refined());
  std::vector<kiip::MarkerFrame<S, 62>> frames(actor.frameCount() - actor.performanceBegin());
  for (std::size_t k = 0; k < frames.size(); ++k) actor.frame(actor.performanceBegin() + k, frames[k]);
  frames[3].markers[7].quality = kiip::MarkerQuality::Bad;
  frames[4].markers[9].position.x() += S(0.1);
  kiip::ActorPose<S, FullBody> pose;
  const kiip::test::AllocationCounter allocations;
  for (const auto& frame : frames) {
    (void)svd.solve(frame, pose);
    (void)triangle.solve(frame, pose);
  }
  BOOST_TEST(allocations.count() == 0);
}

// The refinement reads the topology through its traits only, so FullBody loaded at run time
// (capacities above its counts) refines exactly as the compile-time FullBody does.
BOOST_AUTO_TEST_CASE(a_runtime_topology_refines_as_the_compile_time_one) {
  using Roomy = kiip::RuntimeTopology<32, 256, 8>;
  const kiip::synth::Actor actor({.gymSeconds = 8, .performanceSeconds = 2, .noiseMm = 1.0,
                                  .dropout = 0.1, .occlusions = 1});
  kiip::MarkerFrame<double, 62> base;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = kiip::synth::gymFrames<double>(actor);
  kiip::Calibration<double, FullBody> fixed;
  kiip::CalibrationReport<FullBody> report;
  BOOST_TEST_REQUIRE(kiip::calibrate<SvdRotation>(
      base, std::span<const kiip::MarkerFrame<double, 62>>(gym), fixed, report).isOk());
  // The same calibration, copied into the run-time topology's arrays.
  kiip::Calibration<double, Roomy> runtime(Roomy::of<FullBody>());
  for (std::size_t m = 0; m < 62; ++m) runtime.markerTemplate[m] = fixed.markerTemplate[m];
  for (std::size_t j = 0; j < 16; ++j) {
    runtime.jointInParent[j] = fixed.jointInParent[j];
    runtime.jointInChild[j] = fixed.jointInChild[j];
    runtime.boneLength[j] = fixed.boneLength[j];
    runtime.jointCalibrated[j] = fixed.jointCalibrated[j];
  }
  for (std::size_t l = 0; l < 17; ++l) {
    runtime.anatomicalFrame[l] = fixed.anatomicalFrame[l];
    runtime.limbLength[l] = fixed.limbLength[l];
    runtime.typicalResidual[l] = fixed.typicalResidual[l];
  }
  const kiip::ActorSolver<double, FullBody, SvdRotation> fixed_solver(fixed, refined());
  const kiip::ActorSolver<double, Roomy, SvdRotation> runtime_solver(runtime, refined());
  kiip::ActorPose<double, FullBody> fixed_pose;
  kiip::ActorPose<double, Roomy> runtime_pose;
  kiip::MarkerFrame<double, 62> frame;
  kiip::MarkerFrame<double, Roomy::markerCapacity> wide;
  double largest = 0.0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    for (std::size_t m = 0; m < 62; ++m) wide.markers[m] = frame.markers[m];
    wide.count = 62;
    wide.time = frame.time;
    (void)fixed_solver.solve(frame, fixed_pose);
    (void)runtime_solver.solve(wide, runtime_pose);
    for (std::size_t j = 0; j < 16; ++j) {
      BOOST_TEST((runtime_pose.joints[j].quality == fixed_pose.joints[j].quality));
      if (fixed_pose.joints[j].quality == Quality::Calculated)
        largest = std::max(largest,
                           (runtime_pose.joints[j].position - fixed_pose.joints[j].position).norm() * 1e3);
    }
  }
  BOOST_TEST(largest <= 1e-9, "largest difference " << largest << " mm");
}

// The grid of docs/accuracy.md, "Joint-constrained refinement": run by name, about a minute
// or more. KIIP_REFINE_SEEDS (default 5) seeds per height.
namespace {

struct Row {
  const char* name;
  ActorOptions actor;
  bool perfect = false;
};

template <class R>
void printGrid(const std::vector<Row>& rows, const std::vector<kiip::SolveOptions>& options,
               const std::vector<std::string>& labels) {
  const char* env = std::getenv("KIIP_REFINE_SEEDS");
  const int seeds = env != nullptr ? std::atoi(env) : 5;
  for (const Row& row : rows) {
    std::vector<Errors> all(options.size());
    std::vector<double> worst_mean(options.size(), 0.0);
    std::vector<double> worst_coverage(options.size(), 1.0);
    std::vector<int> wins(options.size(), 0);
    int runs = 0;
    for (const double height : {1.55, 1.75, 1.95}) {
      for (int seed = 1; seed <= seeds; ++seed) {
        ActorOptions actor = row.actor;
        actor.seed = static_cast<std::uint64_t>(seed);
        actor.height = height;
        const auto c = compare<double, R>(actor, options, row.perfect);
        ++runs;
        for (std::size_t s = 0; s < options.size(); ++s) {
          all[s].add(c.runs[s]);
          worst_mean[s] = std::max(worst_mean[s], c.runs[s].mean());
          worst_coverage[s] = std::min(worst_coverage[s], c.runs[s].coverage());
          if (c.runs[s].mean() < c.runs[0].mean()) ++wins[s];
        }
      }
    }
    for (std::size_t s = 0; s < options.size(); ++s) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "| %s | %s | %s | %.3f | %.3f | %.2f | %.2f | %d/%d |", row.name,
                    policyName<R>(), labels[s].c_str(), all[s].mean(), worst_mean[s], all[s].max,
                    100.0 * worst_coverage[s], wins[s], runs);
      BOOST_TEST_MESSAGE(line);
    }
    std::string per_joint = std::string("per-joint mean (") + row.name + ", " + policyName<R>() + "):";
    for (std::size_t j = 0; j < 16; ++j) {
      char cell[96];
      std::snprintf(cell, sizeof cell, " %s", std::string(Body::jointName(j)).c_str());
      per_joint += cell;
      for (std::size_t s = 0; s < options.size(); ++s) {
        std::snprintf(cell, sizeof cell, "%s%.3f", s == 0 ? " " : "/", all[s].jointMean(j));
        per_joint += cell;
      }
      per_joint += ";";
    }
    BOOST_TEST_MESSAGE(per_joint);
  }
}

std::vector<Row> gridRows() {
  std::vector<Row> rows;
  rows.push_back({"1 mm noise", {.noiseMm = 1.0}, false});
  rows.push_back({"1 mm noise, perfect calibration", {.noiseMm = 1.0}, true});
  rows.push_back({"1 mm + 10 % dropout + 6 x 0.3 s occlusions",
                  {.noiseMm = 1.0, .dropout = 0.1, .occlusions = 6}, false});
  rows.push_back({"3 mm wobble + 0.5 mm noise", {.noiseMm = 0.5, .tissueMm = 3.0}, false});
  rows.push_back({"hinge knees, 1 mm noise", {.noiseMm = 1.0, .hingeKnees = true}, false});
  return rows;
}

}  // namespace

BOOST_AUTO_TEST_CASE(refinement_grid, *boost::unit_test::disabled()) {
  const std::vector<kiip::SolveOptions> options = {kiip::SolveOptions{}, refined(),
                                                    refined(0.1, 3), refined(0.3)};
  const std::vector<std::string> labels = {"raw", "refined", "refined, 3 steps",
                                           "refined, sigma 0.3"};
  BOOST_TEST_MESSAGE("| case | rotation | solve | mean, all runs | mean, worst run | max | coverage %, worst run | runs below raw |");
  printGrid<SvdRotation>(gridRows(), options, labels);
  printGrid<TriangleRotation>(gridRows(), options, labels);
}

// The alternatives measured (docs/accuracy.md): the joint sigma, near-hard constraints,
// steps, limbs with few markers left out, the bone-length walk after the refinement.
BOOST_AUTO_TEST_CASE(refinement_alternatives, *boost::unit_test::disabled()) {
  const std::vector<kiip::SolveOptions> options = {
      kiip::SolveOptions{}, refined(0.3, 3),      refined(0.01, 3), refined(0.1, 3),
      refined(1.0, 3),      refined(3.0, 3),      refined(0.3, 1), refined(0.3, 3, 2),
      refined(0.3, 3, 3),   refined(0.3, 3, 0, true), refined(0.1, 1)};
  const std::vector<std::string> labels = {"raw",        "sigma 0.3",      "sigma 0.01",
                                           "sigma 0.1",  "sigma 1",        "sigma 3",
                                           "sigma 0.3, 1 step", "min 2 markers", "min 3 markers",
                                           "bone walk",  "sigma 0.1, 1 step (default)"};
  std::vector<Row> rows = gridRows();
  rows.erase(rows.begin() + 3, rows.end());
  printGrid<SvdRotation>(rows, options, labels);
  printGrid<TriangleRotation>(rows, options, labels);
}
