// The image front end (paper, "Feature Detection, Description and Matching"), the only part of noisevo that
// uses OpenCV: A-KAZE detection and binary description; stereo matches by brute-force Hamming matching with a
// mutual (left <-> right) consistency check, then the rectified-epipolar test |vL - vR| <= max_row_diff_px
// and a disparity in (min_disparity_px, max_disparity_px]; optionally a photometric test of each stereo match
// (min_stereo_ncc: the left and right 11 x 11 patches must correlate); temporal matches left(k-1) <-> left(k) among the
// stereo features, again brute force with the mutual check; optional bucketing (LIBVISO2 keeps 2 per 50 x 50
// cell). The output is the same StereoMatch the simulator produces (v is the left image row).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "estimators/geometry/stereo_rig.h"

namespace noisevo::frontend {

struct FrontendOptions {
  float akaze_threshold = 0.001f;  // OpenCV's default detector response threshold
  int max_features = 0;            // per image, strongest first; 0: all
  double max_row_diff_px = 2.0;    // rectified-epipolar test
  double min_disparity_px = 0.5;
  double max_disparity_px = 400.0;
  int bucket_size_px = 50;  // 0: no bucketing
  int bucket_max = 2;       // temporal matches kept per bucket (lowest Hamming distance first)
  // 0: off. Else a stereo match is kept only when the normalised cross-correlation of its left 11 x 11 patch at
  // (uL, vL) and its right one at (uR, vL), sampled bilinearly, is at least this. A keypoint at a depth
  // discontinuity sees foreground in one image and background in the other: it correlates worse, and its
  // disparity and motion are no single point's (docs/real-data.md#new-tsukuba: 0.9 on CG images).
  double min_stereo_ncc = 0.0;

  std::string Check() const;  // empty when usable, else what is wrong, naming the option
};

// One stereo feature of a frame: its left and right image points and its left descriptor.
struct StereoFeature {
  double ul, ur, vl, vr;
  float response;
  int octave;
};

struct StereoFrame {
  std::vector<StereoFeature> features;
  cv::Mat descriptors;                                              // one row per feature (left image)
  int left_keypoints = 0, right_keypoints = 0, mutual_matches = 0;  // for statistics
};

// An 8-bit gray image from a file; io::InputError naming the file when it cannot be read.
cv::Mat ReadGrayImage(const std::string& path);

// Detects and stereo-matches one rectified pair (8-bit gray images of the same size). `all_mutual`, if given,
// receives every mutual match before the epipolar and disparity tests (for measuring the real row difference
// vL - vR).
StereoFrame DetectStereo(const cv::Mat& left, const cv::Mat& right, const FrontendOptions& options,
                         std::vector<StereoFeature>* all_mutual = nullptr);

// Temporal matches between two stereo frames; `curr_index` and `prev_index`, if given, receive each match's
// feature index in `curr` and in `prev`.
std::vector<StereoMatch> MatchTemporal(const StereoFrame& prev, const StereoFrame& curr,
                                       const FrontendOptions& options, std::vector<int>* curr_index = nullptr,
                                       std::vector<int>* prev_index = nullptr);

// Left-image-only temporal matching for monocular statistics (temporal-stats): A-KAZE keypoints of one image,
// and the mutual brute-force matches of two, as (prev keypoint, curr keypoint) index pairs.
struct LeftFrame {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};
LeftFrame DetectLeft(const cv::Mat& image, const FrontendOptions& options);
std::vector<std::pair<int, int>> MatchLeft(const LeftFrame& prev, const LeftFrame& curr);

// OpenCV's own log lines ("[ WARN:0@...] ...") off: a command prints its one line of error or result, and a
// failed read is reported by the reader that named the file.
void SilenceOpenCvLog();

}  // namespace noisevo::frontend
