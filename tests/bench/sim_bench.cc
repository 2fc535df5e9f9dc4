// Speed of the geometry primitives and of the simulator.
#include <benchmark/benchmark.h>

#include "estimators/geometry/random.h"
#include "estimators/geometry/stereo_rig.h"
#include "sim/simulator.h"

namespace noisevo {
namespace {

void BM_ProjectTriangulate(benchmark::State& state) {
  const StereoRig rig = KittiRig();
  Rng rng(1);
  std::vector<Eigen::Vector3d> points(1000);
  for (auto& p : points) p = {rng.Uniform(-10, 10), rng.Uniform(-2, 2), rng.Uniform(3, 60)};
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : points) {
      Eigen::Vector3d back;
      rig.Triangulate(rig.Project(p), &back);
      sum += back.z();
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}
BENCHMARK(BM_ProjectTriangulate);

// One simulated pair of the default scenario (1000 correspondences, street scene, 30% outliers).
void BM_SimulatePair(benchmark::State& state) {
  sim::Scenario s;
  s.trajectory.frames = 3;
  const sim::SequenceSimulator simulator(s);
  std::uint64_t trial = 0;
  for (auto _ : state) benchmark::DoNotOptimize(simulator.SimulatePair(1, trial++));
}
BENCHMARK(BM_SimulatePair)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace noisevo
