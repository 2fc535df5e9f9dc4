#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/kitti_metric.h"
#include "tools/commands.h"
#include "tools/frontend/kitti_dataset.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

using frontend::ReadGrayImage;

void CheckFrontend(const frontend::FrontendOptions& o) {
  const std::string why = o.Check();
  if (!why.empty()) throw io::InputError(why);
}

std::string MatchesCsv(const std::vector<StereoMatch>& matches, const std::vector<std::int64_t>& tracks) {
  std::string s = "id,ul_prev,ur_prev,v_prev,ul,ur,v,distance,track\n";
  char buf[256];
  for (size_t i = 0; i < matches.size(); ++i) {
    const auto& m = matches[i];
    std::snprintf(buf, sizeof buf, "%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.0f,%lld\n", i, m.prev.x(), m.prev.y(),
                  m.prev.z(), m.curr.x(), m.curr.y(), m.curr.z(), m.distance,
                  static_cast<long long>(tracks[i]));
    s += buf;
  }
  return s;
}

// Frames [first, last] of a KITTI sequence (last < 0: to the end).
void Range(const frontend::KittiSequence& s, int first, int last, int* a, int* b) {
  const int n = static_cast<int>(s.left.size());
  *a = first;
  *b = last < 0 ? n - 1 : last;
  // Each way the range can be wrong, said as it is (a reversed range is not "outside").
  if (last < -1) throw io::InputError("--last: " + std::to_string(last) + " is not a frame (-1: the last)");
  if (*a < 0 || *a >= n)
    throw io::InputError("--first: " + std::to_string(*a) + " is outside the frames 0.." + std::to_string(n - 1) +
                         " of " + s.directory);
  if (*b >= n)
    throw io::InputError("--last: " + std::to_string(*b) + " is outside the frames 0.." + std::to_string(n - 1) +
                         " of " + s.directory);
  if (*b <= *a)
    throw io::InputError("--first/--last: " + std::to_string(*a) + ".." + std::to_string(*b) +
                         " holds no pair (--last must be after --first)");
}

// Feature tracks over frames. A track links a feature's temporal matches: a match whose frame k-1 feature was
// the frame-k feature of a match of the pair before continues that match's track; any other match starts a
// new one (ids 0, 1, ... in order of birth). Link takes one pair's MatchTemporal feature indices (frame k and
// k-1) and returns its matches' tracks, keeping frame k's for the next pair.
struct TrackLinker {
  std::vector<std::int64_t> prev_track;  // the track of each frame k-1 feature (-1: none yet)
  std::int64_t next_track = 0;
  std::vector<std::int64_t> Link(const std::vector<int>& index, const std::vector<int>& prev_index,
                                 size_t curr_features) {
    std::vector<std::int64_t> tracks(index.size()), curr_track(curr_features, -1);
    for (size_t j = 0; j < index.size(); ++j) {
      const std::int64_t t = prev_track[prev_index[j]];
      tracks[j] = t >= 0 ? t : next_track++;
      curr_track[index[j]] = tracks[j];
    }
    prev_track = std::move(curr_track);
    return tracks;
  }
};

// Runs the front end over the frame range: pair k (k = 1 .. b - a) in `on_pair(k, matches, octaves, tracks)`
// (the A-KAZE octave of each match's frame-k left feature, and its feature track).
template <typename F>
void ForEachPair(const frontend::KittiSequence& s, int a, int b, const frontend::FrontendOptions& o,
                 F on_pair) {
  frontend::StereoFrame prev = frontend::DetectStereo(ReadGrayImage(s.left[a]), ReadGrayImage(s.right[a]), o);
  TrackLinker linker{std::vector<std::int64_t>(prev.features.size(), -1)};
  Progress progress("front end", b - a);
  for (int k = a + 1; k <= b; ++k) {
    frontend::StereoFrame curr =
        frontend::DetectStereo(ReadGrayImage(s.left[k]), ReadGrayImage(s.right[k]), o);
    std::vector<int> index, prev_index;
    const std::vector<StereoMatch> matches = frontend::MatchTemporal(prev, curr, o, &index, &prev_index);
    std::vector<int> octaves;
    for (int i : index) octaves.push_back(curr.features[i].octave);
    const std::vector<std::int64_t> tracks = linker.Link(index, prev_index, curr.features.size());
    on_pair(k - a, matches, octaves, tracks);
    prev = std::move(curr);
    progress.Update(k - a);
  }
  progress.Finish();
}

// The ground truth of frames [a, b], rebased so that frame a is the identity.
std::vector<Rigid3> RebasedTruth(const frontend::KittiSequence& s, int a, int b) {
  std::vector<Rigid3> gt(s.ground_truth.begin() + a, s.ground_truth.begin() + b + 1);
  const Rigid3 inv = gt.front().Inverse();
  for (Rigid3& p : gt) p = inv * p;
  return gt;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

frontend::KittiSequence Open(const FrontendFlags& f) {
  if (!f.tsukuba_root.empty()) return frontend::OpenTsukubaSequence(f.tsukuba_root, f.illumination);
  if (f.kitti_root.empty())
    throw io::InputError("give --kitti ROOT --seq NN or --tsukuba ROOT [--illumination NAME]");
  if (f.seq.empty()) throw io::InputError("--kitti: give --seq NN too (the sequence, e.g. 06)");
  return frontend::OpenKittiSequence(f.kitti_root, f.seq);
}

}  // namespace

int RunMatches(const FrontendFlags& f) {
  CheckFrontend(f.options);
  const frontend::KittiSequence s = Open(f);
  int a, b;
  Range(s, f.first, f.last, &a, &b);
  io::StagedDirectory staged(f.out, "scenario.yaml");
  const fs::path dir = staged.path();
  fs::create_directory(dir / "matches");
  long rows = 0;
  ForEachPair(s, a, b, f.options,
              [&](int k, const std::vector<StereoMatch>& m, const std::vector<int>&,
                  const std::vector<std::int64_t>& tracks) {
                char name[32];
                std::snprintf(name, sizeof name, "%06d.csv", k);
                io::WriteFileAtomic(dir / "matches" / name, MatchesCsv(m, tracks));
                rows += static_cast<long>(m.size());
              });
  io::WriteFileAtomic(dir / "calib.txt", io::FormatCalib(s.rig));
  if (!s.ground_truth.empty()) io::WriteFileAtomic(dir / "poses.txt", io::FormatPoses(RebasedTruth(s, a, b)));
  // A minimal scenario.yaml: the real rig and its image size (what `noisevo vo --sequence` reads).
  char yaml[512];
  std::snprintf(
      yaml, sizeof yaml,
      "# Front-end matches of %s, frames %d..%d (noisevo matches); only the rig is meaningful here.\n"
      "name: kitti_%s_frontend\nrig:\n  preset: custom\n  f: %.10g\n  cx: %.10g\n  cy: %.10g\n"
      "  baseline_m: %.10g\n  width: %d\n  height: %d\n",
      s.directory.c_str(), a, b, f.seq.c_str(), s.rig.f, s.rig.cx, s.rig.cy, s.rig.baseline, s.rig.width,
      s.rig.height);
  io::WriteFileAtomic(dir / "scenario.yaml", yaml);
  staged.Commit();
  std::printf(
      "matches: %d pairs of %s, %ld temporal matches (%.0f a pair); wrote %s/{calib.txt, matches/, %s%s}\n",
      b - a, s.directory.c_str(), rows, static_cast<double>(rows) / (b - a), f.out.c_str(),
      s.ground_truth.empty() ? "" : "poses.txt, ", "scenario.yaml");
  return 0;
}

RealMatches LoadFrontendMatches(const FrontendFlags& f, int row_every, bool require_truth) {
  CheckFrontend(f.options);
  const frontend::KittiSequence s = Open(f);
  int a, b;
  Range(s, f.first, f.last, &a, &b);
  if (require_truth && s.ground_truth.empty())  // refused before the front end runs
    throw io::InputError(s.directory + ": no ground truth (poses/NN.txt) for this sequence");
  RealMatches real;
  real.source = s.directory;
  real.rig = s.rig;
  if (!s.ground_truth.empty()) real.truth = RebasedTruth(s, a, b);
  ForEachPair(s, a, b, f.options,
              [&](int, const std::vector<StereoMatch>& m, const std::vector<int>&,
                  const std::vector<std::int64_t>& tracks) {
                std::vector<StereoMatch> pair = m;
                for (size_t j = 0; j < pair.size(); ++j) pair[j].track = tracks[j];
                real.pairs.push_back(std::move(pair));
              });
  for (int k = a; row_every > 0 && k <= b; k += row_every) {
    std::vector<frontend::StereoFeature> mutual;
    frontend::DetectStereo(ReadGrayImage(s.left[k]), ReadGrayImage(s.right[k]), f.options, &mutual);
    for (const frontend::StereoFeature& m : mutual) real.row_dv.push_back(m.vl - m.vr), real.row_ul.push_back(m.ul);
  }
  return real;
}

int RunVoKitti(const VoFlags& flags, const FrontendFlags& f) {
  CheckFrontend(f.options);
  const VoConfig config = ToVoConfig(flags.estimator);
  FrontendFlags opened = f;
  opened.kitti_root = flags.kitti_root;
  opened.seq = flags.seq;
  const frontend::KittiSequence s = Open(opened);
  int a, b;
  Range(s, f.first, f.last, &a, &b);
  // The library's pipeline does the chaining and the constant-velocity stand-in; the loader runs the front
  // end, frame by frame (RunVo asks for pairs in order).
  frontend::StereoFrame prev =
      frontend::DetectStereo(ReadGrayImage(s.left[a]), ReadGrayImage(s.right[a]), f.options);
  TrackLinker linker{std::vector<std::int64_t>(prev.features.size(), -1)};  // for the sliding window
  Progress progress("vo", b - a);
  const VoResult result = RunVo(
      b - a + 1,
      [&](int k) {
        frontend::StereoFrame curr =
            frontend::DetectStereo(ReadGrayImage(s.left[a + k]), ReadGrayImage(s.right[a + k]), f.options);
        std::vector<int> index, prev_index;
        std::vector<StereoMatch> matches =
            frontend::MatchTemporal(prev, curr, f.options, &index, &prev_index);
        const std::vector<std::int64_t> tracks = linker.Link(index, prev_index, curr.features.size());
        for (size_t j = 0; j < matches.size(); ++j) matches[j].track = tracks[j];
        prev = std::move(curr);
        return matches;
      },
      s.rig, config, [&](int k) { progress.Update(k); });
  progress.Finish();
  const std::vector<Rigid3>& poses = result.world_from_cam;
  const int failed = result.failed_pairs;
  io::WriteFileAtomic(flags.out, io::FormatPoses(poses));
  nlohmann::json against;
  if (!s.ground_truth.empty()) against = AgainstTruth(RebasedTruth(s, a, b), result);
  if (!flags.report.empty()) {
    nlohmann::json j = VoReportJson(s.directory, flags.estimator, result);
    if (!s.ground_truth.empty()) j["against_truth"] = against;
    io::WriteFileAtomic(flags.report, j.dump(1) + "\n");
  }
  std::printf("vo: %s frames %d..%d, %d pairs, %d failed (constant velocity used); wrote %s%s%s\n",
              s.directory.c_str(), a, b, b - a, failed, flags.out.c_str(),
              flags.report.empty() ? "" : " and ", flags.report.c_str());
  if (!s.ground_truth.empty()) PrintAgainstTruth(against);
  return 0;
}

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
  const double med = Median(core);
  std::vector<double> dev;
  for (double x : core) dev.push_back(std::abs(x - med));
  const double sigma = 1.4826 * Median(dev);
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
// ended before the last (neither cut by the sequence): the definition of tools/measure_tracks.py, whose
// number the simulator's tracks.mean_length takes (docs/simulator.md).
int RunTemporalStats(const std::vector<std::string>& images, const frontend::FrontendOptions& o,
                     double track_max_px) {
  CheckFrontend(o);
  if (images.size() < 2) throw io::InputError("temporal-stats: give at least two images");
  if (!(track_max_px > 0 && track_max_px <= 10000))
    throw io::InputError("--track-max-px: must be in (0, 10000] px");
  std::printf("%-40s %8s %12s %12s %12s\n", "pair", "matches", "median |d|", "p90 |d|", "median dv");
  frontend::LeftFrame prev = frontend::DetectLeft(ReadGrayImage(images[0]), o);
  std::vector<std::int64_t> prev_track(prev.keypoints.size());
  std::vector<int> born, length;  // per track: first image, images seen
  for (size_t i = 0; i < prev_track.size(); ++i) {
    prev_track[i] = static_cast<std::int64_t>(born.size());
    born.push_back(0);
    length.push_back(1);
  }
  std::vector<int> ended;  // lengths of the tracks born and ended inside
  for (size_t k = 1; k < images.size(); ++k) {
    frontend::LeftFrame curr = frontend::DetectLeft(ReadGrayImage(images[k]), o);
    std::vector<double> mag, dv;
    std::vector<std::int64_t> curr_track(curr.keypoints.size(), -1);
    for (const auto& [pi, ci] : frontend::MatchLeft(prev, curr)) {
      const cv::Point2f d = curr.keypoints[ci].pt - prev.keypoints[pi].pt;
      mag.push_back(std::hypot(d.x, d.y));
      dv.push_back(d.y);
      if (mag.back() <= track_max_px) curr_track[ci] = prev_track[pi];
    }
    std::vector<char> continued(born.size(), 0);
    for (std::int64_t t : curr_track)
      if (t >= 0) continued[t] = 1;
    for (std::int64_t t : prev_track)
      if (!continued[t] && born[t] > 0) ended.push_back(length[t]);
    for (std::int64_t& t : curr_track) {
      if (t < 0) {
        t = static_cast<std::int64_t>(born.size());
        born.push_back(static_cast<int>(k));
        length.push_back(0);
      }
      ++length[t];
    }
    std::vector<double> sorted = mag;
    std::sort(sorted.begin(), sorted.end());
    const double p90 = sorted.empty() ? NAN : sorted[static_cast<size_t>(0.9 * (sorted.size() - 1))];
    std::printf(
        "%-40s %8zu %10.2f px %10.2f px %10.2f px\n",
        (fs::path(images[k - 1]).filename().string() + " -> " + fs::path(images[k]).filename().string())
            .c_str(),
        mag.size(), Median(mag), p90, Median(dv));
    prev = std::move(curr);
    prev_track = std::move(curr_track);
  }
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
  std::vector<double> sorted(ended.begin(), ended.end());
  std::printf(
      "tracks: %zu born and ended inside the %zu images; length mean %.2f, median %.0f, share >= 2 frames "
      "%.2f, mean of those %.2f\n",
      ended.size(), images.size(), sum / ended.size(), Median(sorted),
      static_cast<double>(two) / ended.size(), two ? sum2 / two : NAN);
  return 0;
}

}  // namespace noisevo::cli

#include "sim/simulator.h"
#include "sim/trajectory.h"
#include "tools/frontend/renderer.h"
#include "tools/io/scenario_yaml.h"

namespace noisevo::cli {

int RunRender(const std::string& scenario_path, const std::string& out,
              const frontend::RenderOptions& options, std::optional<std::uint64_t> seed) {
  sim::Scenario s = io::LoadScenarioFile(scenario_path);
  if (seed) s.seed = *seed;
  const sim::SequenceSimulator simulator(s);  // checks the scenario, builds the trajectory
  frontend::RenderOptions o = options;
  const std::string why = o.Check();
  if (!why.empty()) throw io::InputError(why);
  const frontend::StreetRenderer renderer(s, simulator.world_from_cam(), o);
  io::StagedDirectory staged(out, "sequences");
  const fs::path seq = staged.path() / "sequences" / "00";
  for (const char* sub : {"image_0", "image_1", "depth_0"}) fs::create_directories(seq / sub);
  fs::create_directories(staged.path() / "poses");
  Progress progress("render", renderer.num_frames());
  std::string times;
  for (int k = 0; k < renderer.num_frames(); ++k) {
    const frontend::RenderedFrame f = renderer.Render(k);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    cv::Mat depth_mm;
    f.depth_left.convertTo(depth_mm, CV_16U, 1000.0);  // millimetres, 0 = sky
    if (!cv::imwrite((seq / "image_0" / name).string(), f.left) ||
        !cv::imwrite((seq / "image_1" / name).string(), f.right) ||
        !cv::imwrite((seq / "depth_0" / name).string(), depth_mm))
      throw io::InputError((seq / name).string() + ": cannot be written");
    char t[32];
    std::snprintf(t, sizeof t, "%.6e\n", k / s.trajectory.frame_rate_hz);
    times += t;
    progress.Update(k + 1);
  }
  progress.Finish();
  io::WriteFileAtomic(seq / "calib.txt", io::FormatCalib(s.rig));  // the NOMINAL calibration
  io::WriteFileAtomic(seq / "times.txt", times);
  io::WriteFileAtomic(staged.path() / "poses" / "00.txt", io::FormatPoses(simulator.world_from_cam()));
  io::WriteFileAtomic(staged.path() / "scenario.yaml", io::ScenarioToYaml(s));
  staged.Commit();
  std::printf(
      "render: %d stereo frames of %s (%dx%d, true rig %s), wrote %s/{sequences/00/{image_0,image_1,depth_0,"
      "calib.txt,times.txt}, poses/00.txt, scenario.yaml}\n",
      renderer.num_frames(), s.name.c_str(), s.rig.width, s.rig.height,
      s.bias.IsZero() ? "= nominal" : "biased", out.c_str());
  return 0;
}

namespace {

// Depth (m) at a sub-pixel position of a depth_0 image (millimetres), nearest pixel; 0 when unknown or on an
// edge.
double DepthAt(const cv::Mat& depth_mm, double u, double v) {
  // Range-checked in double first: a far-off or NaN position must not reach the int cast.
  if (!(u >= 1 && v >= 1 && u < depth_mm.cols - 1 && v < depth_mm.rows - 1)) return 0;
  const int x = static_cast<int>(u), y = static_cast<int>(v);
  const double d = depth_mm.at<std::uint16_t>(y, x) * 1e-3;
  // Near a depth edge the nearest pixel may belong to the other surface: skip.
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (std::abs(depth_mm.at<std::uint16_t>(y + dy, x + dx) * 1e-3 - d) > 0.02 * d) return 0;
  return d;
}

}  // namespace

int RunFrontendNoise(const FrontendFlags& f, const std::string& out_csv) {
  CheckFrontend(f.options);
  const frontend::KittiSequence s = frontend::OpenKittiSequence(f.kitti_root, f.seq);
  if (s.ground_truth.empty())
    throw io::InputError(f.kitti_root + "/poses/" + f.seq + ".txt: needed (exact poses)");
  int a, b;
  Range(s, f.first, f.last, &a, &b);
  const StereoRig& rig = s.rig;
  std::string csv = "frame,ul,v,disparity,octave,e_disparity,e_ul_prev,e_ur_prev,e_v_prev,distance\n";
  std::vector<double> ed, er, eu_prev;
  long total = 0, known = 0;
  char buf[256];
  ForEachPair(s, a, b, f.options,
              [&](int k, const std::vector<StereoMatch>& matches, const std::vector<int>& octaves,
                  const std::vector<std::int64_t>&) {
                const int frame = a + k;
                char name[32];
                std::snprintf(name, sizeof name, "%06d.png", frame);
                const cv::Mat depth =
                    cv::imread((fs::path(s.directory) / "depth_0" / name).string(), cv::IMREAD_UNCHANGED);
                if (depth.empty() || depth.type() != CV_16U)
                  throw io::InputError((fs::path(s.directory) / "depth_0" / name).string() +
                                       ": needed (noisevo render writes it)");
                const Rigid3 prev_from_curr = s.ground_truth[frame - 1].Inverse() * s.ground_truth[frame];
                for (size_t i = 0; i < matches.size(); ++i) {
                  const StereoMatch& m = matches[i];
                  ++total;
                  const double Z = DepthAt(depth, m.curr.x(), m.curr.z());
                  if (!(Z > 0)) continue;
                  ++known;
                  // The true surface point behind the measured left pixel of frame k, and its exact
                  // projections.
                  const Eigen::Vector3d Yc((m.curr.x() - rig.cx) * Z / rig.f,
                                           (m.curr.z() - rig.cy) * Z / rig.f, Z);
                  const double e_disp = (m.curr.x() - m.curr.y()) - rig.f * rig.baseline / Z;
                  const Eigen::Vector3d Yp = prev_from_curr * Yc;
                  if (!(Yp.z() > 0)) continue;
                  const Eigen::Vector3d e_prev = m.prev - rig.Project(Yp);
                  ed.push_back(e_disp);
                  eu_prev.push_back(e_prev.x());
                  std::snprintf(buf, sizeof buf, "%d,%.3f,%.3f,%.3f,%d,%.4f,%.4f,%.4f,%.4f,%.0f\n", frame,
                                m.curr.x(), m.curr.z(), m.curr.x() - m.curr.y(), octaves[i], e_disp,
                                e_prev.x(), e_prev.y(), e_prev.z(), m.distance);
                  csv += buf;
                }
              });
  auto robust = [](std::vector<double> v, double* median, double* outliers) {
    std::sort(v.begin(), v.end());
    *median = v.empty() ? NAN : v[v.size() / 2];
    std::vector<double> dev;
    for (double x : v) dev.push_back(std::abs(x - *median));
    std::sort(dev.begin(), dev.end());
    const double sigma = dev.empty() ? NAN : 1.4826 * dev[dev.size() / 2];
    *outliers =
        v.empty()
            ? NAN
            : static_cast<double>(std::count_if(
                  v.begin(), v.end(), [&](double x) { return std::abs(x - *median) > 3 * sigma + 1; })) /
                  v.size();
    return sigma;
  };
  double m1, o1, m2, o2;
  const double s1 = robust(ed, &m1, &o1), s2 = robust(eu_prev, &m2, &o2);
  std::printf("front-end localisation noise against exact projections (%s, frames %d..%d)\n",
              s.directory.c_str(), a, b);
  std::printf("  %ld temporal matches, %ld with a known depth (not on a depth edge)\n", total, known);
  std::printf("  disparity error uL - uR - fB/Z: median %.3f px, robust sigma %.3f px, outliers %.1f%%\n", m1,
              s1, 100 * o1);
  std::printf(
      "  previous-frame uL error (true point moved by the true motion): median %.3f px, robust sigma %.3f "
      "px, "
      "outliers %.1f%%\n",
      m2, s2, 100 * o2);
  if (!out_csv.empty()) {
    io::WriteFileAtomic(out_csv, csv);
    std::printf("  wrote %s\n", out_csv.c_str());
  }
  return 0;
}

}  // namespace noisevo::cli
