// Which point of the stereo camera New Tsukuba's camera_track.txt locates, and what its disparity maps store,
// decided by the images themselves (issue: "the track is the left camera's"). No feature is detected: every
// number here is photometric, so it is a reference independent of the front end it is used to judge.
//
// 1. The track: warp the demo's left frame k into frame k + g by the exact disparity map's depth and the track's
//    motion, the translation scaled by s, and find the s with the least photometric error. Under the right
//    reading of the track s is the same (about 1) on every pair; under a wrong lever arm the missing rotation x
//    lever term is absorbed into s, which then drifts from pair to pair with the pair's rotation.
// 2. The maps: on the daylight stereo pairs of frames 1-5 (the demo's frames 1-5), the disparity that aligns
//    each smooth pixel's left patch with the right image, against the map's stored value.
// Both are skipped without ../shared/data (and failed in CI, by NOISEVO_REQUIRE_SHARED_FILE).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "estimators/geometry/stereo_rig.h"
#include "tests/shared_data.h"
#include "tools/frontend/kitti_dataset.h"

namespace noisevo::frontend {
namespace {
namespace fs = std::filesystem;
const fs::path kShared = NOISEVO_SHARED_DATA;
const fs::path kDemo = kShared / "tsukuba/demo200";

cv::Mat ReadFloatGray(const fs::path& path) {
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(image.empty()) << path;
  cv::Mat out;
  image.convertTo(out, CV_32F);
  return out;
}

cv::Mat ReadDisparityMap(int frame) {
  const fs::path path = kDemo / "groundtruth/disparity_maps/left" / ("frame_" + std::to_string(frame) + ".png");
  return ReadFloatGray(path);
}

// Bilinear sample; false outside the image.
bool Sample(const cv::Mat& image, double u, double v, double* value) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= image.cols || v0 + 1 >= image.rows) return false;
  const double a = u - u0, b = v - v0;
  const float* r0 = image.ptr<float>(v0);
  const float* r1 = image.ptr<float>(v0 + 1);
  *value = (1 - b) * ((1 - a) * r0[u0] + a * r0[u0 + 1]) + b * ((1 - a) * r1[u0] + a * r1[u0 + 1]);
  return true;
}

// Pixels whose depth the map gives well: textured (the warp has something to align), 10 px inside the image,
// and at least 4 px from any disparity jump of more than 1 (a stored value is one depth only away from edges).
struct DepthPixel {
  double u, v, disparity;
  float intensity;
};
std::vector<DepthPixel> SmoothTexturedPixels(const cv::Mat& image, const cv::Mat& map) {
  cv::Mat gx, gy, high, low;
  cv::Sobel(image, gx, CV_32F, 1, 0);
  cv::Sobel(image, gy, CV_32F, 0, 1);
  const cv::Mat window = cv::Mat::ones(9, 9, CV_8U);
  cv::dilate(map, high, window);
  cv::erode(map, low, window);
  std::vector<DepthPixel> pixels;
  for (int v = 10; v < image.rows - 10; ++v)
    for (int u = 10; u < image.cols - 10; ++u) {
      const float d = map.at<float>(v, u);
      if (d < 1 || high.at<float>(v, u) - low.at<float>(v, u) > 1) continue;
      if (std::hypot(gx.at<float>(v, u), gy.at<float>(v, u)) < 20) continue;
      pixels.push_back({double(u), double(v), double(d), image.at<float>(v, u)});
    }
  return pixels;
}

// Mean truncated squared photometric error (truncated at 20 grey levels: occlusions and the image border)
// of warping `pixels` (depth f B / (d + d_offset)) by curr_from_prev with its translation scaled by s.
double WarpCost(const std::vector<DepthPixel>& pixels, double d_offset, const Rigid3& curr_from_prev, double s,
                const cv::Mat& curr, const StereoRig& rig) {
  double sum = 0;
  for (const DepthPixel& p : pixels) {
    const double z = rig.f * rig.baseline / (p.disparity + d_offset);
    const Eigen::Vector3d x((p.u - rig.cx) * z / rig.f, (p.v - rig.cy) * z / rig.f, z);
    const Eigen::Vector3d y = curr_from_prev.R() * x + s * curr_from_prev.translation;
    double value = 0;
    double e2 = 400;
    if (y.z() > 0 && Sample(curr, rig.f * y.x() / y.z() + rig.cx, rig.f * y.y() / y.z() + rig.cy, &value))
      e2 = std::min(400.0, (value - p.intensity) * (value - p.intensity));
    sum += e2;
  }
  return sum / static_cast<double>(pixels.size());
}

// The s in [0.7, 1.4] of least WarpCost: a 0.01 grid, then golden section in the grid's best cell.
double BestTranslationScale(const std::vector<DepthPixel>& pixels, double d_offset, const Rigid3& curr_from_prev,
                            const cv::Mat& curr, const StereoRig& rig) {
  auto cost = [&](double s) { return WarpCost(pixels, d_offset, curr_from_prev, s, curr, rig); };
  double best = 0.7, best_cost = cost(best);
  for (double s = 0.71; s <= 1.4; s += 0.01)
    if (const double c = cost(s); c < best_cost) best = s, best_cost = c;
  double lo = best - 0.01, hi = best + 0.01;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo), ca = cost(a), cb = cost(b);
  while (hi - lo > 1e-4) {
    if (ca < cb) {
      hi = b, b = a, cb = ca, a = hi - g * (hi - lo), ca = cost(a);
    } else {
      lo = a, a = b, ca = cb, b = lo + g * (hi - lo), cb = cost(b);
    }
  }
  return (lo + hi) / 2;
}

struct Spread {
  double mean, sd;
};
Spread MeanSd(const std::vector<double>& x) {
  double m = 0, q = 0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  for (double v : x) q += (v - m) * (v - m);
  return {m, std::sqrt(q / static_cast<double>(x.size() - 1))};
}

// The map's stored value d_map against the images' own disparity (in the same units): the median over smooth
// pixels of d_images - d_map, where d_images aligns the pixel's 7 x 7 left patch with the right image (the
// least SSD on a 0.05 px grid within d_map - 1 .. d_map + 2).
double MedianDisparityBeyondMap(int frame) {
  const fs::path images = kShared / "tsukuba/stereo_00001-00005/NewTsukubaStereoDataset/illumination/daylight";
  char name[64];
  std::snprintf(name, sizeof name, "left/tsukuba_daylight_L_%05d.png", frame);
  const cv::Mat left = ReadFloatGray(images / name);
  std::snprintf(name, sizeof name, "right/tsukuba_daylight_R_%05d.png", frame);
  const cv::Mat right = ReadFloatGray(images / name);
  const cv::Mat map = ReadDisparityMap(frame);
  std::vector<DepthPixel> pixels = SmoothTexturedPixels(left, map);
  std::vector<double> beyond;
  for (size_t i = 0; i < pixels.size(); i += 7) {  // every 7th: enough, and the test stays at seconds
    const DepthPixel& p = pixels[i];
    double best = 0, best_ssd = 1e300;
    for (double delta = -1; delta <= 2.0001; delta += 0.05) {
      double ssd = 0;
      bool inside = true;
      for (int dv = -3; dv <= 3 && inside; ++dv)
        for (int du = -3; du <= 3 && inside; ++du) {
          double r = 0;
          inside = Sample(right, p.u + du - p.disparity - delta, p.v + dv, &r);
          const double l = left.at<float>(static_cast<int>(p.v) + dv, static_cast<int>(p.u) + du);
          ssd += (l - r) * (l - r);
        }
      if (inside && ssd < best_ssd) best_ssd = ssd, best = delta;
    }
    if (best_ssd < 1e300) beyond.push_back(best);
  }
  EXPECT_GT(beyond.size(), 500u);
  std::nth_element(beyond.begin(), beyond.begin() + beyond.size() / 2, beyond.end());
  return beyond[beyond.size() / 2];
}

TEST(TsukubaConvention, DisparityMapsStoreTheFloorOfTheImagesDisparity) {
  NOISEVO_REQUIRE_SHARED_FILE(kDemo / "groundtruth/disparity_maps/left/frame_1.png");
  NOISEVO_REQUIRE_SHARED_FILE(kShared / "tsukuba/stereo_00001-00005/NewTsukubaStereoDataset");
  // A floor leaves 0 to 1 px (0.5 on average) between the images' disparity and the stored integer; a rounded
  // map would leave -0.5 to 0.5 (0 on average). Measured 0.70-0.85 px at the 28 px of these frames: 0.5 from
  // the floor plus about 0.7% of the disparity (docs/real-data.md).
  for (int frame = 1; frame <= 5; frame += 2) {
    const double beyond = MedianDisparityBeyondMap(frame);
    std::printf("frame %d: images' disparity - map: median %.2f px\n", frame, beyond);
    EXPECT_GT(beyond, 0.4) << frame;
    EXPECT_LT(beyond, 1.0) << frame;
  }
}

TEST(TsukubaConvention, TheTrackLocatesTheLeftCamera) {
  const fs::path track = kDemo / "groundtruth/camera_track.txt";
  NOISEVO_REQUIRE_SHARED_FILE(track);
  const StereoRig rig = TsukubaRig();
  const std::vector<Rigid3> left = ReadTsukubaCameraTrack(track.string(), TsukubaTrackOrigin::kLeftCamera);
  const std::vector<Rigid3> midpoint =
      ReadTsukubaCameraTrack(track.string(), TsukubaTrackOrigin::kBaselineMidpoint);
  std::vector<double> s_left, s_midpoint;
  int left_fits_better = 0, pairs = 0;
  for (int gap : {10, 20, 30})
    for (int k = 1; k + gap <= 60; k += 8) {
      const fs::path images = kDemo / "illumination/fluorescent/left";
      const cv::Mat prev = ReadFloatGray(images / ("frame_" + std::to_string(k) + ".png"));
      const cv::Mat curr = ReadFloatGray(images / ("frame_" + std::to_string(k + gap) + ".png"));
      const std::vector<DepthPixel> pixels = SmoothTexturedPixels(prev, ReadDisparityMap(k));
      ASSERT_GT(pixels.size(), 10000u);
      // Depth from the map's floor plus half a pixel: its unbiased reading (the test above).
      const Rigid3 a = left[k - 1 + gap].Inverse() * left[k - 1];
      const Rigid3 b = midpoint[k - 1 + gap].Inverse() * midpoint[k - 1];
      s_left.push_back(BestTranslationScale(pixels, 0.5, a, curr, rig));
      s_midpoint.push_back(BestTranslationScale(pixels, 0.5, b, curr, rig));
      const double cost_left = WarpCost(pixels, 0.5, a, s_left.back(), curr, rig);
      const double cost_midpoint = WarpCost(pixels, 0.5, b, s_midpoint.back(), curr, rig);
      left_fits_better += cost_left < cost_midpoint;
      ++pairs;
      std::printf("frames %d -> %d: s = %.4f (left camera), %.4f (midpoint); cost %.2f, %.2f\n", k, k + gap,
                  s_left.back(), s_midpoint.back(), cost_left, cost_midpoint);
    }
  const Spread l = MeanSd(s_left), m = MeanSd(s_midpoint);
  std::printf("left camera: s = %.4f +- %.4f; midpoint: s = %.4f +- %.4f; left fits better on %d of %d pairs\n",
              l.mean, l.sd, m.mean, m.sd, left_fits_better, pairs);
  // The track as the left camera: one scale for every pair, within 3% of 1.
  EXPECT_NEAR(l.mean, 1.0, 0.03);
  EXPECT_LT(l.sd, 0.02);
  // The midpoint: a scale that drifts with the pair's rotation, and a worse fit on most pairs.
  EXPECT_GT(m.sd, 2 * l.sd);
  EXPECT_GE(left_fits_better, pairs * 3 / 4);
}

}  // namespace
}  // namespace noisevo::frontend
