// `noisevo stereo-stats` and `noisevo temporal-stats`: what real feature noise looks like, measured on images
// (docs/real-data.md).
#include <algorithm>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "sim/eval/statistics.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/frontend_commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"

namespace noisevo::cli {
namespace fs = std::filesystem;

using frontend::ReadGrayImage;

int RunStereoStats(const std::string& left, const std::string& right, const std::string& out_csv,
                   const frontend::FrontendOptions& o) {
  CheckFrontend(o);
  std::vector<frontend::StereoFeature> all;
  const frontend::StereoFrame frame =
      frontend::DetectStereo(ReadGrayImage(left), ReadGrayImage(right), o, &all);
  std::vector<double> dv, adv;
  for (const auto& f : all) dv.push_back(f.vl - f.vr), adv.push_back(std::abs(f.vl - f.vr));
  // Robust sigma over the plausible matches (|dv| < 5 px): 1.4826 x the median absolute deviation.
  std::vector<double> core;
  for (double x : dv)
    if (std::abs(x) < 5) core.push_back(x);
  const double med = eval::Median(core);
  std::vector<double> dev;
  for (double x : core) dev.push_back(std::abs(x - med));
  const double sigma = 1.4826 * eval::Median(dev);
  auto frac = [&](double t) {
    return static_cast<double>(std::count_if(adv.begin(), adv.end(), [&](double x) { return x > t; })) /
           adv.size();
  };
  std::printf("stereo pair %s | %s\n", left.c_str(), right.c_str());
  std::printf(
      "  A-KAZE keypoints: %d left, %d right; mutual matches %d; kept by |vL - vR| <= %.1f px and disparity: "
      "%zu\n",
      frame.left_keypoints, frame.right_keypoints, frame.mutual_matches, o.max_row_diff_px,
      frame.features.size());
  std::printf(
      "  vL - vR over the mutual matches: median %.3f px, robust sigma %.3f px (1.4826 MAD, |dv| < 5 px)\n",
      med, sigma);
  std::printf("  tails: |dv| > 1 px %.1f%%, > 2 px %.1f%%, > 5 px %.1f%% (outliers: the truth is 0)\n",
              100 * frac(1), 100 * frac(2), 100 * frac(5));
  std::printf("  matches with |dv| < 1 px: %.0f\n", adv.size() * (1 - frac(1)));
  if (!out_csv.empty()) {
    std::string csv = "ul,ur,vl,vr,dv,response,octave\n";
    char buf[160];
    for (const auto& f : all) {
      std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f,%.4f,%.4f,%.6g,%d\n", f.ul, f.ur, f.vl, f.vr,
                    f.vl - f.vr, f.response, f.octave);
      csv += buf;
    }
    io::WriteFileAtomic(out_csv, csv);
    std::printf("  wrote %s\n", out_csv.c_str());
  }
  return 0;
}

// Left-image temporal matches between consecutive images, and the feature tracks they chain into: a match
// continues its frame k-1 keypoint's track when the keypoint moved at most track_max_px, else the keypoint
// starts a new one. The track lengths (frames seen) are those of the tracks born after the first image and
// ended before the last (neither cut by the sequence): the definition of tests/reference/opencv_tracks.py, whose
// number the simulator's tracks.mean_length takes (docs/simulator.md).
int RunTemporalStats(const std::vector<std::string>& images, const frontend::FrontendOptions& o,
                     double track_max_px) {
  CheckFrontend(o);
  if (images.size() < 2) throw io::InputError("temporal-stats: give at least two images");
  if (!(track_max_px > 0 && track_max_px <= 10000))
    throw io::InputError("--track-max-px: must be in (0, 10000] px");
  std::printf("%-40s %8s %12s %12s %12s\n", "pair", "matches", "median |d|", "p90 |d|", "median dv");
  frontend::LeftFrame prev = frontend::DetectLeft(ReadGrayImage(images[0]), o);
  TrackLinker linker(prev.keypoints.size());
  for (size_t k = 1; k < images.size(); ++k) {
    frontend::LeftFrame curr = frontend::DetectLeft(ReadGrayImage(images[k]), o);
    std::vector<double> mag, dv;
    std::vector<int> index, prev_index;  // the matches that continue a track
    for (const auto& [pi, ci] : frontend::MatchLeft(prev, curr)) {
      const cv::Point2f d = curr.keypoints[ci].pt - prev.keypoints[pi].pt;
      mag.push_back(std::hypot(d.x, d.y));
      dv.push_back(d.y);
      if (mag.back() <= track_max_px) index.push_back(ci), prev_index.push_back(pi);
    }
    linker.Link(index, prev_index, curr.keypoints.size());
    std::vector<double> sorted = mag;
    std::sort(sorted.begin(), sorted.end());
    const double p90 = sorted.empty() ? NAN : sorted[static_cast<size_t>(0.9 * (sorted.size() - 1))];
    std::printf(
        "%-40s %8zu %10.2f px %10.2f px %10.2f px\n",
        (fs::path(images[k - 1]).filename().string() + " -> " + fs::path(images[k]).filename().string())
            .c_str(),
        mag.size(), eval::Median(mag), p90, eval::Median(dv));
    prev = std::move(curr);
  }
  const std::vector<int>& ended = linker.ended_lengths;
  if (ended.empty()) {
    std::printf("tracks: none born and ended inside the %zu images\n", images.size());
    return 0;
  }
  double sum = 0, sum2 = 0;
  int two = 0;
  for (int l : ended) {
    sum += l;
    if (l >= 2) sum2 += l, ++two;
  }
  const std::vector<double> lengths(ended.begin(), ended.end());
  std::printf(
      "tracks: %zu born and ended inside the %zu images; length mean %.2f, median %.0f, share >= 2 frames "
      "%.2f, mean of those %.2f\n",
      ended.size(), images.size(), sum / ended.size(), eval::Median(lengths),
      static_cast<double>(two) / ended.size(), two ? sum2 / two : NAN);
  return 0;
}

Command AddStereoStatsCommand(CLI::App* app) {
  struct Flags {
    std::string left, right, csv;
    frontend::FrontendOptions options;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand(
      "stereo-stats", "real feature noise: vL - vR of the A-KAZE stereo matches of a rectified pair");
  cmd->add_option("--left", f->left, "left image")->required()->check(CLI::ExistingFile);
  cmd->add_option("--right", f->right, "right image")->required()->check(CLI::ExistingFile);
  cmd->add_option("--csv", f->csv, "write every mutual match here");
  AddFrontendFlags(cmd, &f->options);
  return {cmd, [f] { return RunStereoStats(f->left, f->right, f->csv, f->options); }};
}

Command AddTemporalStatsCommand(CLI::App* app) {
  struct Flags {
    std::vector<std::string> images;
    frontend::FrontendOptions options;
    double track_max_px = 60.0;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("temporal-stats", "A-KAZE left-image matches between consecutive images");
  cmd->add_option("images", f->images, "images in order")->required()->check(CLI::ExistingFile);
  AddFrontendFlags(cmd, &f->options);
  cmd->add_option("--track-max-px", f->track_max_px,
                  "largest image motion of a match that continues a track (px; tests/reference/opencv_tracks.py's "
                  "--max-px)")
      ->capture_default_str();
  return {cmd, [f] { return RunTemporalStats(f->images, f->options, f->track_max_px); }};
}

}  // namespace noisevo::cli
