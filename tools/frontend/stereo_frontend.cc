#include "tools/frontend/stereo_frontend.h"

#include <algorithm>
#include <opencv2/core/utils/logger.hpp>
#include <cmath>
#include <future>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/io/input_error.h"

namespace noisevo::frontend {

cv::Mat ReadGrayImage(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw io::InputError(path + ": not a readable image");
  return m;
}
namespace {

void Detect(const cv::Mat& image, const FrontendOptions& o, std::vector<cv::KeyPoint>* keypoints,
            cv::Mat* descriptors) {
  cv::Ptr<cv::AKAZE> akaze = cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, o.akaze_threshold);
  akaze->detect(image, *keypoints);
  if (o.max_features > 0 && static_cast<int>(keypoints->size()) > o.max_features) {
    std::stable_sort(keypoints->begin(), keypoints->end(),
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    keypoints->resize(o.max_features);
  }
  akaze->compute(image, *keypoints, *descriptors);
}

std::vector<cv::DMatch> MutualMatches(const cv::Mat& query, const cv::Mat& train) {
  std::vector<cv::DMatch> matches;
  if (query.empty() || train.empty()) return matches;
  cv::BFMatcher matcher(cv::NORM_HAMMING, /*crossCheck=*/true);  // mutual nearest neighbours
  matcher.match(query, train, matches);
  return matches;
}

// The normalised cross-correlation of the (2 kNccHalf + 1)^2 patches centred at (ul, v) in `left` and (ur, v) in
// `right`, bilinear; NaN when a patch leaves its image or has no texture (it cannot be judged: refused).
constexpr int kNccHalf = 5;
double StereoPatchNcc(const cv::Mat& left, const cv::Mat& right, double ul, double ur, double v) {
  const int side = 2 * kNccHalf + 1;
  auto inside = [&](const cv::Mat& image, double u) {
    return u - kNccHalf >= 0 && v - kNccHalf >= 0 && u + kNccHalf + 1 < image.cols && v + kNccHalf + 1 < image.rows;
  };
  if (!inside(left, ul) || !inside(right, ur)) return std::nan("");
  cv::Mat a, b;
  cv::getRectSubPix(left, cv::Size(side, side), cv::Point2f(static_cast<float>(ul), static_cast<float>(v)), a, CV_32F);
  cv::getRectSubPix(right, cv::Size(side, side), cv::Point2f(static_cast<float>(ur), static_cast<float>(v)), b,
                    CV_32F);
  // A patch without texture has no correlation to judge (OpenCV would answer 1 or 0 for it).
  cv::Scalar mean, sd_a, sd_b;
  cv::meanStdDev(a, mean, sd_a);
  cv::meanStdDev(b, mean, sd_b);
  if (!(sd_a[0] > 0 && sd_b[0] > 0)) return std::nan("");
  cv::Mat ncc;
  cv::matchTemplate(a, b, ncc, cv::TM_CCOEFF_NORMED);  // same-size patches: one value
  return ncc.at<float>(0, 0);
}

}  // namespace

// The documented ranges (docs/command-line.md#ranges); NaN fails every comparison, so it is refused too.
std::string FrontendOptions::Check() const {
  if (!(akaze_threshold > 0 && akaze_threshold <= 1)) return "--akaze-threshold: must be in (0, 1]";
  if (max_features < 0 || max_features > 10000000) return "--max-features: must be in [0, 10000000] (0: all)";
  if (!(max_row_diff_px >= 0 && max_row_diff_px <= 100)) return "--max-row-diff: must be in [0, 100] px";
  if (!(min_disparity_px >= 0) || !(max_disparity_px > min_disparity_px) || !(max_disparity_px <= 100000))
    return "--min-disparity, --max-disparity: need 0 <= min < max <= 100000 px";
  if (bucket_size_px < 0 || bucket_size_px > 100000)
    return "--bucket-size: must be in [0, 100000] px (0: none)";
  if (bucket_max < 1 || bucket_max > 1000000) return "--bucket-max: must be in [1, 1000000]";
  if (!(min_stereo_ncc >= 0 && min_stereo_ncc <= 1)) return "--min-stereo-ncc: must be in [0, 1] (0: off)";
  return "";
}

StereoFrame DetectStereo(const cv::Mat& left, const cv::Mat& right, const FrontendOptions& o,
                         std::vector<StereoFeature>* all_mutual) {
  StereoFrame frame;
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  // The two images are detected at once, on two threads: each detection depends on its image alone (its own
  // A-KAZE object), so the features are the same as one after the other, in about half the time on 2 cores.
  // get() rethrows the right image's error here; if the left one throws, the future's destructor waits first.
  std::future<void> right_detection = std::async(std::launch::async, [&] { Detect(right, o, &kr, &dr); });
  Detect(left, o, &kl, &dl);
  right_detection.get();
  frame.left_keypoints = static_cast<int>(kl.size());
  frame.right_keypoints = static_cast<int>(kr.size());
  const std::vector<cv::DMatch> matches = MutualMatches(dl, dr);
  frame.mutual_matches = static_cast<int>(matches.size());
  std::vector<int> rows;
  for (const cv::DMatch& m : matches) {
    const cv::KeyPoint& a = kl[m.queryIdx];
    const cv::KeyPoint& b = kr[m.trainIdx];
    const StereoFeature f{a.pt.x, b.pt.x, a.pt.y, b.pt.y, a.response, a.octave};
    if (all_mutual) all_mutual->push_back(f);
    const double disparity = f.ul - f.ur;
    if (std::abs(f.vl - f.vr) > o.max_row_diff_px || !(disparity > o.min_disparity_px) ||
        disparity > o.max_disparity_px)
      continue;
    // NaN (a patch off the image or without texture) fails the comparison: refused when the test is on.
    if (o.min_stereo_ncc > 0 && !(StereoPatchNcc(left, right, f.ul, f.ur, f.vl) >= o.min_stereo_ncc)) continue;
    frame.features.push_back(f);
    rows.push_back(m.queryIdx);
  }
  frame.descriptors = cv::Mat(static_cast<int>(rows.size()), dl.cols, dl.type());
  for (size_t i = 0; i < rows.size(); ++i) dl.row(rows[i]).copyTo(frame.descriptors.row(static_cast<int>(i)));
  return frame;
}

std::vector<StereoMatch> MatchTemporal(const StereoFrame& prev, const StereoFrame& curr,
                                       const FrontendOptions& o, std::vector<int>* curr_index,
                                       std::vector<int>* prev_index) {
  std::vector<cv::DMatch> matches = MutualMatches(prev.descriptors, curr.descriptors);
  if (o.bucket_size_px > 0) {
    // Keep the best (lowest distance; ties by index, so the result is deterministic) bucket_max per cell of
    // frame k.
    std::stable_sort(matches.begin(), matches.end(),
                     [](const cv::DMatch& a, const cv::DMatch& b) { return a.distance < b.distance; });
    std::map<std::pair<int, int>, int> used;
    std::vector<cv::DMatch> kept;
    for (const cv::DMatch& m : matches) {
      const StereoFeature& f = curr.features[m.trainIdx];
      const auto cell = std::make_pair(static_cast<int>(f.ul) / o.bucket_size_px,
                                       static_cast<int>(f.vl) / o.bucket_size_px);
      if (used[cell]++ < o.bucket_max) kept.push_back(m);
    }
    std::sort(kept.begin(), kept.end(),
              [](const cv::DMatch& a, const cv::DMatch& b) { return a.queryIdx < b.queryIdx; });
    matches.swap(kept);
  }
  std::vector<StereoMatch> out;
  out.reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    const StereoFeature& p = prev.features[m.queryIdx];
    const StereoFeature& c = curr.features[m.trainIdx];
    StereoMatch match;
    match.prev = Eigen::Vector3d(p.ul, p.ur, p.vl);
    match.curr = Eigen::Vector3d(c.ul, c.ur, c.vl);
    match.distance = m.distance;  // Hamming distance of the two MLDB descriptors, bits
    out.push_back(match);
    if (curr_index) curr_index->push_back(m.trainIdx);
    if (prev_index) prev_index->push_back(m.queryIdx);
  }
  return out;
}

LeftFrame DetectLeft(const cv::Mat& image, const FrontendOptions& o) {
  LeftFrame f;
  Detect(image, o, &f.keypoints, &f.descriptors);
  return f;
}

std::vector<std::pair<int, int>> MatchLeft(const LeftFrame& prev, const LeftFrame& curr) {
  std::vector<std::pair<int, int>> out;
  for (const cv::DMatch& m : MutualMatches(prev.descriptors, curr.descriptors))
    out.emplace_back(m.queryIdx, m.trainIdx);
  return out;
}

void SilenceOpenCvLog() { cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); }

}  // namespace noisevo::frontend
