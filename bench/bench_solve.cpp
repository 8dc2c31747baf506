// SPDX-License-Identifier: MIT
// The per-frame full-body solve and the calibration, each beside a straightforward
// reference implementation of the same mathematics (dynamic Eigen matrices, allocation per
// frame, JacobiSVD), so the speed-up is a ratio read from one run; and the solve without its
// marker consistency check (the solve before it) beside the solve with it, on clean frames
// and on frames that each carry a label error; and the solve with its joint-constrained
// refinement (issue 12) beside the plain one; and the solve with occlusion prediction
// (SolveOptions::predictOccludedSeconds) beside it, on whole frames and on frames with two
// neighbouring limbs hidden half of the time.
#include <benchmark/benchmark.h>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/label_errors.hpp>

#include <Eigen/SVD>

#include <map>
#include <memory>
#include <span>
#include <vector>

namespace {

using Body = kiip::TopologyTraits<kiip::FullBody>;

template <class S>
using Frames = std::vector<kiip::MarkerFrame<S, 62>>;

// One actor, calibrated once; the benchmarks cycle through its performance frames.
template <class S>
struct Scene {
  kiip::synth::Actor actor;
  kiip::MarkerFrame<S, 62> base;
  Frames<S> gym;
  Frames<S> performance;
  kiip::Calibration<S, kiip::FullBody> calibration;
  kiip::CalibrationReport<kiip::FullBody> report;

  explicit Scene(double gym_seconds)
      : actor(kiip::synth::ActorOptions{.seed = 3, .gymSeconds = gym_seconds,
                                        .performanceSeconds = 10, .noiseMm = 0.5}) {
    actor.frame(actor.basePoseFrame(), base);
    gym = kiip::synth::gymFrames<S>(actor);
    performance.resize(actor.frameCount() - actor.performanceBegin());
    for (std::size_t k = 0; k < performance.size(); ++k)
      actor.frame(actor.performanceBegin() + k, performance[k]);
    (void)kiip::calibrate<kiip::SvdRotation>(base, std::span<const kiip::MarkerFrame<S, 62>>(gym),
                                             calibration, report);
  }
};

template <class S>
const Scene<S>& scene(double gym_seconds = 20) {
  static std::map<double, std::unique_ptr<Scene<S>>> scenes;
  auto& slot = scenes[gym_seconds];
  if (!slot) slot = std::make_unique<Scene<S>>(gym_seconds);
  return *slot;
}

// --- the reference: the same mathematics, written the first way that comes to mind -------
namespace reference {

struct Fit {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  bool ok = false;
};

Fit kabsch(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  Fit fit;
  const auto n = static_cast<Eigen::Index>(from.size());
  if (n < 3) return fit;
  Eigen::MatrixXd a(3, n), b(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.col(i) = from[static_cast<std::size_t>(i)];
    b.col(i) = to[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd ca = a.rowwise().mean();
  const Eigen::VectorXd cb = b.rowwise().mean();
  const Eigen::MatrixXd h = (a.colwise() - ca) * (b.colwise() - cb).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::MatrixXd d = Eigen::MatrixXd::Identity(3, 3);
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  fit.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  fit.translation = cb - fit.rotation * ca;
  fit.ok = true;
  return fit;
}

std::vector<Fit> fitLimbs(const std::vector<Eigen::Vector3d>& templates,
                          const kiip::MarkerFrame<double, 62>& frame) {
  std::vector<Fit> fits;
  for (std::size_t l = 0; l < Body::limbCount; ++l) {
    std::vector<Eigen::Vector3d> from, to;
    for (int i = 0; i < Body::limbMarkers[l]; ++i) {
      const auto m = static_cast<std::size_t>(Body::markerOffset[l] + i);
      if (!frame.markers[m].visible()) continue;
      from.push_back(templates[m]);
      to.push_back(frame.markers[m].position);
    }
    fits.push_back(kabsch(from, to));
  }
  return fits;
}

std::vector<Eigen::Vector3d> solve(const kiip::Calibration<double, kiip::FullBody>& c,
                                   const kiip::MarkerFrame<double, 62>& frame) {
  const std::vector<Eigen::Vector3d> templates(c.markerTemplate.begin(), c.markerTemplate.end());
  const std::vector<Fit> fits = fitLimbs(templates, frame);
  std::vector<Eigen::Vector3d> joints(Body::jointCount, Eigen::Vector3d::Zero());
  std::vector<bool> solved(Body::jointCount, false);
  for (const int jj : Body::jointOrder) {
    const auto j = static_cast<std::size_t>(jj);
    const auto a = static_cast<std::size_t>(Body::jointParent[j]);
    const auto b = static_cast<std::size_t>(Body::jointChild[j]);
    std::vector<Eigen::Vector3d> estimates;
    if (fits[a].ok) estimates.push_back(fits[a].rotation * c.jointInParent[j] + fits[a].translation);
    if (fits[b].ok) estimates.push_back(fits[b].rotation * c.jointInChild[j] + fits[b].translation);
    if (estimates.empty()) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& e : estimates) mean += e;
    mean /= static_cast<double>(estimates.size());
    const int grand = Body::proximalJoint[a];
    if (grand >= 0 && solved[static_cast<std::size_t>(grand)]) {
      const Eigen::Vector3d from = joints[static_cast<std::size_t>(grand)];
      mean = from + (mean - from).normalized() * c.boneLength[j];
    }
    joints[j] = mean;
    solved[j] = true;
  }
  return joints;
}

// Calibration by stacking every gym frame into one big least-squares problem per joint.
kiip::Calibration<double, kiip::FullBody> calibrate(const kiip::MarkerFrame<double, 62>& base,
                                                    const Frames<double>& gym) {
  kiip::Calibration<double, kiip::FullBody> c;
  std::vector<Eigen::Vector3d> templates;
  for (const auto& m : base.markers) templates.push_back(m.position);
  for (int pass = 0; pass < 2; ++pass) {  // Procrustes: mean of each marker in its limb
    std::vector<Eigen::Vector3d> sum(62, Eigen::Vector3d::Zero());
    std::vector<int> seen(62, 0);
    for (const auto& frame : gym) {
      const auto fits = fitLimbs(templates, frame);
      for (std::size_t m = 0; m < 62; ++m) {
        const auto& fit = fits[static_cast<std::size_t>(Body::markerLimb[m])];
        if (!fit.ok || !frame.markers[m].visible()) continue;
        sum[m] += fit.rotation.transpose() * (frame.markers[m].position - fit.translation);
        ++seen[m];
      }
    }
    for (std::size_t m = 0; m < 62; ++m)
      if (seen[m] > 0) templates[m] = sum[m] / seen[m];
  }
  std::vector<std::vector<Fit>> all_fits;
  for (const auto& frame : gym) all_fits.push_back(fitLimbs(templates, frame));
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    const auto a = static_cast<std::size_t>(Body::jointParent[j]);
    const auto b = static_cast<std::size_t>(Body::jointChild[j]);
    Eigen::MatrixXd m(3 * static_cast<Eigen::Index>(gym.size()), 6);
    Eigen::VectorXd r(3 * static_cast<Eigen::Index>(gym.size()));
    Eigen::Index rows = 0;
    for (const auto& fits : all_fits) {
      if (!fits[a].ok || !fits[b].ok) continue;
      m.block(rows, 0, 3, 3) = fits[a].rotation;
      m.block(rows, 3, 3, 3) = -fits[b].rotation;
      r.segment(rows, 3) = fits[b].translation - fits[a].translation;
      rows += 3;
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(m.topRows(rows), Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-3);
    const Eigen::VectorXd x = svd.solve(r.head(rows));
    c.jointInParent[j] = x.head<3>();
    c.jointInChild[j] = x.tail<3>();
  }
  for (std::size_t m = 0; m < 62; ++m) c.markerTemplate[m] = templates[m];
  return c;
}

}  // namespace reference

/// The timed loop of every solve benchmark: `solver` over `frames`, cycled.
template <class Solver, class FrameList>
void solveFrames(benchmark::State& state, const Solver& solver, const FrameList& frames) {
  typename Solver::Pose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(frames[k], pose));
    benchmark::DoNotOptimize(pose);
    if (++k == frames.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

template <class S, class Rotation, bool CheckLabels = true>
void BM_Solve(benchmark::State& state) {
  const auto& s = scene<S>();
  const kiip::ActorSolver<S, kiip::FullBody, Rotation> solver(
      s.calibration, kiip::SolveOptions{.checkLabels = CheckLabels});
  solveFrames(state, solver, s.performance);
}

// The joint-constrained refinement (SolveOptions::refineSkeleton, issue 12) on top of the
// solve above, with its default steps and joint sigma: its cost is the difference.
template <class S, class Rotation>
void BM_SolveRefined(benchmark::State& state) {
  const auto& s = scene<S>();
  kiip::SolveOptions options;
  options.refineSkeleton = true;
  options.refineIterations = static_cast<int>(state.range(0));
  const kiip::ActorSolver<S, kiip::FullBody, Rotation> solver(s.calibration, options);
  solveFrames(state, solver, s.performance);
}

// Joints combined by their estimates' 3 x 3 information matrices (SolveOptions::
// covarianceWeights) instead of scalar weights: its cost is the difference from BM_Solve.
template <class S, class Rotation>
void BM_SolveCovarianceWeighted(benchmark::State& state) {
  const auto& s = scene<S>();
  const kiip::ActorSolver<S, kiip::FullBody, Rotation> solver(
      s.calibration, kiip::SolveOptions{.covarianceWeights = true});
  solveFrames(state, solver, s.performance);
}

// Occlusion prediction on (1 s), through solve(frame, pose, history). `Occluded`: the left
// forearm and hand hidden for 0.5 s of every 1 s, so that half of the frames hold both and
// place the wrist from them; otherwise every limb is seen and the cost is the history's update.
template <class S, class Rotation, bool Occluded>
void BM_SolvePredicting(benchmark::State& state) {
  const auto& s = scene<S>();
  static const Frames<S> frames = [&] {
    Frames<S> out = s.performance;
    if (!Occluded) return out;
    const int first = Body::markerOffset[static_cast<std::size_t>(Body::limbIndex("lower_arm_l"))];
    const int end = Body::markerOffset[static_cast<std::size_t>(Body::limbIndex("hand_l"))] +
                    Body::limbMarkers[static_cast<std::size_t>(Body::limbIndex("hand_l"))];
    for (std::size_t k = 0; k < out.size(); ++k)
      if (k % 120 >= 60)
        for (int m = first; m < end; ++m) out[k].markers[static_cast<std::size_t>(m)].quality = kiip::MarkerQuality::Unknown;
    return out;
  }();
  const kiip::ActorSolver<S, kiip::FullBody, Rotation> solver(
      s.calibration, kiip::SolveOptions{.predictOccludedSeconds = 1.0});
  typename decltype(solver)::History history;
  typename decltype(solver)::Pose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(frames[k], pose, history));
    benchmark::DoNotOptimize(pose);
    if (++k == frames.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// Both hands and both feet one marker short in every frame (a different one each frame):
// their joints from the forearm or shank, constrained by the two markers left
// (SolveOptions::maxConstrainedVarianceRatio) or, with Constrained false, the estimate alone.
template <class S, class Rotation, bool Constrained>
void BM_SolveShortLimbs(benchmark::State& state) {
  const auto& s = scene<S>();
  static const Frames<S> frames = [&] {
    Frames<S> out = s.performance;
    for (std::size_t k = 0; k < out.size(); ++k)
      for (const char* limb : {"hand_l", "hand_r", "foot_l", "foot_r"}) {
        const auto l = static_cast<std::size_t>(Body::limbIndex(limb));
        const auto m = static_cast<std::size_t>(Body::markerOffset[l]) +
                       k % static_cast<std::size_t>(Body::limbMarkers[l]);
        out[k].markers[m].quality = kiip::MarkerQuality::Unknown;
      }
    return out;
  }();
  const kiip::ActorSolver<S, kiip::FullBody, Rotation> solver(
      s.calibration, kiip::SolveOptions{.maxConstrainedVarianceRatio = Constrained ? 8.0 : 0.0});
  solveFrames(state, solver, frames);
}

// Every frame spoiled by one label error (the four kinds in turn, 50 mm jumps): the check's
// repairs at their most frequent, far above any real take's rate.
template <class S, class Rotation>
void BM_SolveLabelErrors(benchmark::State& state) {
  const auto& s = scene<S>();
  static const Frames<S> spoiled = [&] {
    const kiip::synth::LabelErrors errors(s.actor, {.spacing = 1});
    Frames<S> frames = s.performance;
    for (std::size_t k = 0; k < frames.size(); ++k)
      errors.apply(s.actor.performanceBegin() + k, frames[k]);
    return frames;
  }();
  const kiip::ActorSolver<S, kiip::FullBody, Rotation> solver(s.calibration);
  solveFrames(state, solver, spoiled);
}

void BM_SolveReference(benchmark::State& state) {
  const auto& s = scene<double>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto joints = reference::solve(s.calibration, s.performance[k]);
    benchmark::DoNotOptimize(joints.data());
    if (++k == s.performance.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

/// `Correct`: CalibrationOptions::correctRotationNoise (its per-frame measurement; for the
/// triangle policy a least-squares fit of every frame as well).
template <class Rotation = kiip::SvdRotation, bool Correct = true>
void BM_Calibrate(benchmark::State& state) {
  const auto& s = scene<double>(static_cast<double>(state.range(0)) / 120.0);
  kiip::Calibration<double, kiip::FullBody> calibration;
  kiip::CalibrationReport<kiip::FullBody> report;
  kiip::CalibrationOptions options;
  options.correctRotationNoise = Correct;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kiip::calibrate<Rotation>(
        s.base, std::span<const kiip::MarkerFrame<double, 62>>(s.gym), calibration, report,
        options));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}

void BM_CalibrateReference(benchmark::State& state) {
  const auto& s = scene<double>(static_cast<double>(state.range(0)) / 120.0);
  for (auto _ : state) {
    auto calibration = reference::calibrate(s.base, s.gym);
    benchmark::DoNotOptimize(calibration.jointInChild.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK(BM_Solve<double, kiip::SvdRotation>)->Name("solve/full_body/double/svd");
BENCHMARK(BM_Solve<float, kiip::SvdRotation>)->Name("solve/full_body/float/svd");
BENCHMARK(BM_Solve<double, kiip::TriangleRotation>)->Name("solve/full_body/double/triangle");
BENCHMARK(BM_Solve<float, kiip::TriangleRotation>)->Name("solve/full_body/float/triangle");
BENCHMARK(BM_Solve<double, kiip::SvdRotation, false>)->Name("solve/full_body/double/svd/no_label_check");
BENCHMARK(BM_Solve<float, kiip::SvdRotation, false>)->Name("solve/full_body/float/svd/no_label_check");
BENCHMARK(BM_Solve<double, kiip::TriangleRotation, false>)
    ->Name("solve/full_body/double/triangle/no_label_check");
BENCHMARK(BM_Solve<float, kiip::TriangleRotation, false>)
    ->Name("solve/full_body/float/triangle/no_label_check");
BENCHMARK(BM_SolveCovarianceWeighted<double, kiip::SvdRotation>)
    ->Name("solve/full_body/double/svd/covariance_weighted");
BENCHMARK(BM_SolveCovarianceWeighted<float, kiip::SvdRotation>)
    ->Name("solve/full_body/float/svd/covariance_weighted");
BENCHMARK(BM_SolveCovarianceWeighted<double, kiip::TriangleRotation>)
    ->Name("solve/full_body/double/triangle/covariance_weighted");
BENCHMARK(BM_SolveRefined<double, kiip::SvdRotation>)->Name("solve/full_body/double/svd/refined")
    ->Arg(1)->Arg(3);
BENCHMARK(BM_SolveRefined<float, kiip::SvdRotation>)->Name("solve/full_body/float/svd/refined")
    ->Arg(3);
BENCHMARK(BM_SolveRefined<double, kiip::TriangleRotation>)
    ->Name("solve/full_body/double/triangle/refined")->Arg(1)->Arg(3);
BENCHMARK(BM_SolvePredicting<double, kiip::SvdRotation, false>)
    ->Name("solve/full_body/double/svd/predicting");
BENCHMARK(BM_SolvePredicting<double, kiip::SvdRotation, true>)
    ->Name("solve/full_body/double/svd/predicting/forearm_and_hand_hidden_half_the_time");
BENCHMARK(BM_SolvePredicting<double, kiip::TriangleRotation, false>)
    ->Name("solve/full_body/double/triangle/predicting");
BENCHMARK(BM_SolveShortLimbs<double, kiip::SvdRotation, true>)
    ->Name("solve/full_body/double/svd/hands_and_feet_one_marker_short");
BENCHMARK(BM_SolveShortLimbs<double, kiip::SvdRotation, false>)
    ->Name("solve/full_body/double/svd/hands_and_feet_one_marker_short/unconstrained");
BENCHMARK(BM_SolveLabelErrors<double, kiip::SvdRotation>)
    ->Name("solve/full_body/double/svd/label_error_every_frame");
BENCHMARK(BM_SolveLabelErrors<double, kiip::TriangleRotation>)
    ->Name("solve/full_body/double/triangle/label_error_every_frame");
BENCHMARK(BM_SolveReference)->Name("solve/full_body/double/reference");
BENCHMARK(BM_Calibrate)->Name("calibrate/full_body/double")->Arg(1200)->Arg(12000)->Arg(60000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Calibrate<kiip::SvdRotation, false>)
    ->Name("calibrate/full_body/double/no_rotation_noise_correction")->Arg(12000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Calibrate<kiip::TriangleRotation>)->Name("calibrate/full_body/double/triangle")
    ->Arg(12000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Calibrate<kiip::TriangleRotation, false>)
    ->Name("calibrate/full_body/double/triangle/no_rotation_noise_correction")->Arg(12000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CalibrateReference)->Name("calibrate/full_body/double/reference")->Arg(1200)
    ->Arg(12000)->Arg(60000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
