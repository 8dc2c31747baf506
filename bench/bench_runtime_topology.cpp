// SPDX-License-Identifier: MIT
// The per-frame solve of FullBody loaded at run time (RuntimeTopology, with FullBody's own
// sizes and with the kiip tool's room to spare) beside the compile-time FullBody, on the
// same calibrated synthetic actor and frames, so the cost of run-time tables is a ratio
// read from one run.
#include <benchmark/benchmark.h>

#include <kiip/calibration/calibrate.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/topology/runtime.hpp>

#include <cstdlib>
#include <span>
#include <vector>

namespace {

using Tight = kiip::RuntimeTopology<17, 62, 4>;   // FullBody's own sizes
using Roomy = kiip::RuntimeTopology<32, 256, 8>;  // the kiip tool's RuntimeSkeleton

template <class T>
constexpr std::size_t capacityOf = kiip::TopologyTraitsOf<T>::markerCapacity;

template <class T>
kiip::TopologyTraitsOf<T> topologyOf() {
  if constexpr (kiip::TopologyTraitsOf<T>::isRuntime)
    return kiip::TopologyTraitsOf<T>::template of<kiip::FullBody>();
  else
    return {};
}

// One actor (seed 3, 0.5 mm noise, 2 % dropout), calibrated once for topology T; the
// benchmark cycles through its 10 s of performance frames.
template <class T>
struct Scene {
  using Frame = kiip::MarkerFrame<double, capacityOf<T>>;
  std::vector<Frame> performance;
  kiip::Calibration<double, T> calibration{topologyOf<T>()};

  Scene() {
    const kiip::synth::Actor actor(kiip::synth::ActorOptions{
        .seed = 3, .gymSeconds = 20, .performanceSeconds = 10, .noiseMm = 0.5, .dropout = 0.02});
    auto widen = [](const kiip::MarkerFrame<double, 62>& f) {
      Frame out;
      for (std::size_t m = 0; m < 62; ++m) out.markers[m] = f.markers[m];
      out.count = 62;
      out.time = f.time;
      return out;
    };
    kiip::MarkerFrame<double, 62> frame;
    actor.frame(actor.basePoseFrame(), frame);
    const Frame base = widen(frame);
    std::vector<Frame> gym;
    for (const auto& f : kiip::synth::gymFrames<double>(actor)) gym.push_back(widen(f));
    for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
      actor.frame(k, frame);
      performance.push_back(widen(frame));
    }
    kiip::CalibrationReport<T> report;
    if (!kiip::calibrate<kiip::SvdRotation>(base, std::span<const Frame>(gym), calibration, report))
      std::abort();
  }
};

template <class T, class Rotation>
void BM_SolveFrame(benchmark::State& state) {
  static const Scene<T> s;
  const kiip::ActorSolver<double, T, Rotation> solver(s.calibration);
  kiip::ActorPose<double, T> pose;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(s.performance[k], pose));
    benchmark::DoNotOptimize(pose);
    if (++k == s.performance.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(BM_SolveFrame<kiip::FullBody, kiip::SvdRotation>)->Name("solve/svd/FullBody");
BENCHMARK(BM_SolveFrame<Tight, kiip::SvdRotation>)->Name("solve/svd/RuntimeTopology<17,62,4>");
BENCHMARK(BM_SolveFrame<Roomy, kiip::SvdRotation>)->Name("solve/svd/RuntimeTopology<32,256,8>");
BENCHMARK(BM_SolveFrame<kiip::FullBody, kiip::TriangleRotation>)->Name("solve/triangle/FullBody");
BENCHMARK(BM_SolveFrame<Tight, kiip::TriangleRotation>)
    ->Name("solve/triangle/RuntimeTopology<17,62,4>");
BENCHMARK(BM_SolveFrame<Roomy, kiip::TriangleRotation>)
    ->Name("solve/triangle/RuntimeTopology<32,256,8>");

BENCHMARK_MAIN();
