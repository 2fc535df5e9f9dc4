// Front-end time per frame (A-KAZE detection and description in both images, stereo matching, temporal
// matching) on the real KITTI 00 pair, and renderer time per stereo frame at 1241 x 376.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "sim/simulator.h"
#include "tools/frontend/renderer.h"
#include "tools/frontend/stereo_frontend.h"

namespace noisevo {
namespace {

const std::string kData = NOISEVO_SHARED_DATA;

void BM_FrontendFrame(benchmark::State& state) {
  const std::string dir = kData + "/kitti/seq00_stereo_pair/";
  const cv::Mat left = cv::imread(dir + "left.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "right.png", cv::IMREAD_GRAYSCALE);
  if (left.empty()) {
    state.SkipWithError("../shared/data is absent");
    return;
  }
  const frontend::FrontendOptions o;
  const frontend::StereoFrame previous = frontend::DetectStereo(left, right, o);
  size_t matches = 0;
  for (auto _ : state) {
    const frontend::StereoFrame frame = frontend::DetectStereo(left, right, o);
    matches = frontend::MatchTemporal(previous, frame, o).size();
  }
  state.counters["temporal_matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_FrontendFrame)
    ->Name("frontend/akaze_stereo_and_temporal_1241x376")
    ->Unit(benchmark::kMillisecond);

void BM_RenderFrame(benchmark::State& state) {
  sim::Scenario s;
  s.trajectory.frames = 5;
  const sim::SequenceSimulator simulator(s);
  frontend::RenderOptions o;
  const std::string texture = kData + "/kitti/seq07_left/image_0/000000.png";
  if (std::filesystem::exists(texture)) o.texture_path = texture;
  const frontend::StreetRenderer renderer(s, simulator.world_from_cam(), o);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(2));
}
BENCHMARK(BM_RenderFrame)->Name("render/stereo_frame_1241x376")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace noisevo
