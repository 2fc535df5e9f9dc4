#include <algorithm>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/kitti_metric.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/frontend_commands.h"
#include "tools/frontend/kitti_dataset.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
void CheckFrontend(const frontend::FrontendOptions& o) {
  const std::string why = o.Check();
  if (!why.empty()) throw io::InputError(why);
}

namespace {

using frontend::ReadGrayImage;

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



// The ground truth of frames [a, b], rebased so that frame a is the identity.
std::vector<Rigid3> RebasedTruth(const frontend::KittiSequence& s, int a, int b) {
  std::vector<Rigid3> gt(s.ground_truth.begin() + a, s.ground_truth.begin() + b + 1);
  const Rigid3 inv = gt.front().Inverse();
  for (Rigid3& p : gt) p = inv * p;
  return gt;
}

frontend::KittiSequence Open(const FrontendFlags& f) {
  if (!f.tsukuba_root.empty()) return frontend::OpenTsukubaSequence(f.tsukuba_root, f.illumination);
  if (f.kitti_root.empty())
    throw io::InputError("give --kitti ROOT --seq NN or --tsukuba ROOT [--illumination NAME]");
  if (f.seq.empty()) throw io::InputError("--kitti: give --seq NN too (the sequence, e.g. 06)");
  return frontend::OpenKittiSequence(f.kitti_root, f.seq);
}

}  // namespace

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
    for (const frontend::StereoFeature& m : mutual)
      real.row_dv.push_back(m.vl - m.vr), real.row_ul.push_back(m.ul), real.row_frame.push_back(k - a);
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
  TrackLinker linker(prev.features.size());  // for the sliding window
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

Command AddMatchesCommand(CLI::App* app) {
  auto f = std::make_shared<FrontendFlags>();
  CLI::App* cmd =
      app->add_subcommand("matches", "the A-KAZE front end's matches of a KITTI sequence, as a sequence folder");
  cmd->add_option("--kitti", f->kitti_root, "KITTI Odometry root");
  cmd->add_option("--seq", f->seq, "sequence number, e.g. 00");
  cmd->add_option("--tsukuba", f->tsukuba_root, "or a New Tsukuba root");
  cmd->add_option("--illumination", f->illumination, "New Tsukuba illumination")->capture_default_str();
  cmd->add_option("--out", f->out, "output sequence folder")->required();
  cmd->add_option("--first", f->first, "first frame")->capture_default_str();
  cmd->add_option("--last", f->last, "last frame (-1: the last)")->capture_default_str();
  AddFrontendFlags(cmd, &f->options);
  return {cmd, [f] { return RunMatches(*f); }};
}

}  // namespace noisevo::cli
