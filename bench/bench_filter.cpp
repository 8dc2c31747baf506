// SPDX-License-Identifier: MIT
// The per-frame cost of the causal filter (kiip/filter/) beside the unfiltered full-body
// solve, its reference: the solve alone, the solve followed by the default causal filter,
// and each candidate estimator alone over solved poses.
#include <benchmark/benchmark.h>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/filter/causal.hpp>
#include <kiip/filter/joint_filter.hpp>
#include <kiip/filter/constant_velocity.hpp>
#include <kiip/filter/one_euro.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>

#include <span>
#include <vector>

namespace {

using Pose = kiip::ActorPose<double, kiip::FullBody>;

// One actor (seed 3, 1 mm noise, 120 Hz), calibrated once; its 10 s walk as marker frames
// and as solved poses. The benchmarks cycle through the walk (the filter re-seeds once per
// cycle, when the time goes back).
struct Scene {
  kiip::synth::Actor actor{kiip::synth::ActorOptions{.seed = 3, .noiseMm = 1.0}};
  std::vector<kiip::MarkerFrame<double, 62>> walk;
  std::vector<Pose> poses;
  kiip::Calibration<double, kiip::FullBody> calibration;

  Scene() {
    kiip::MarkerFrame<double, 62> base;
    actor.frame(actor.basePoseFrame(), base);
    const auto gym = kiip::synth::gymFrames<double>(actor);
    kiip::CalibrationReport<kiip::FullBody> report;
    (void)kiip::calibrate<kiip::SvdRotation>(
        base, std::span<const kiip::MarkerFrame<double, 62>>(gym), calibration, report);
    const kiip::ActorSolver<double, kiip::FullBody, kiip::SvdRotation> solver(calibration);
    walk.resize(actor.frameCount() - actor.performanceBegin());
    poses.resize(walk.size());
    for (std::size_t k = 0; k < walk.size(); ++k) {
      actor.frame(actor.performanceBegin() + k, walk[k]);
      (void)solver.solve(walk[k], poses[k]);
    }
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

template <bool Filtered>
void BM_Solve(benchmark::State& state) {
  const Scene& s = scene();
  const kiip::ActorSolver<double, kiip::FullBody, kiip::SvdRotation> solver(s.calibration);
  kiip::filter::CausalFilter<double, kiip::FullBody> filter;
  Pose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(s.walk[k], pose));
    if constexpr (Filtered) filter.apply(pose);
    benchmark::DoNotOptimize(pose.joints[5].position.data());
    if (++k == s.walk.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

template <class Filter>
void BM_Filter(benchmark::State& state) {
  const Scene& s = scene();
  Filter filter;
  Pose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    pose = s.poses[k];  // 16 joints and 17 limbs copied: counted, and small beside the filter
    filter.apply(pose);
    benchmark::DoNotOptimize(pose.joints[5].position.data());
    if (++k == s.poses.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_CopyPose(benchmark::State& state) {
  const Scene& s = scene();
  Pose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    pose = s.poses[k];
    benchmark::DoNotOptimize(pose.joints[5].position.data());
    if (++k == s.poses.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(BM_Solve<false>)->Name("solve/full_body/double/svd/unfiltered");
BENCHMARK(BM_Solve<true>)->Name("solve/full_body/double/svd/causal_filter");
BENCHMARK(BM_CopyPose)->Name("filter/full_body/double/copy_pose_only");
template <class Estimator>
using World = kiip::filter::JointFilter<double, kiip::FullBody, Estimator>;
BENCHMARK(BM_Filter<kiip::filter::CausalFilter<double, kiip::FullBody>>)
    ->Name("filter/full_body/double/causal_root_relative");
BENCHMARK(BM_Filter<World<kiip::filter::ConstantAcceleration<double>>>)
    ->Name("filter/full_body/double/constant_acceleration_world");
BENCHMARK(BM_Filter<World<kiip::filter::ConstantVelocity<double>>>)
    ->Name("filter/full_body/double/constant_velocity_world");
BENCHMARK(BM_Filter<World<kiip::filter::OneEuro<double>>>)->Name("filter/full_body/double/one_euro_world");

BENCHMARK_MAIN();
