// `noisevo render` (a simulated scene as stereo images) and `noisevo frontend-noise` (the A-KAZE front end's
// localisation noise against those images' exact projections).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/frontend/kitti_dataset.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/frontend_commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/progress.h"

#include "sim/simulator.h"
#include "sim/trajectory.h"
#include "tools/frontend/renderer.h"
#include "tools/io/scenario_yaml.h"

namespace noisevo::cli {
namespace fs = std::filesystem;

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

Command AddRenderCommand(CLI::App* app) {
  struct Flags {
    std::string scenario, out;
    std::optional<std::uint64_t> seed;
    frontend::RenderOptions options;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("render", "render stereo images of a simulated street in the KITTI layout");
  cmd->add_option("scenario", f->scenario, "scenario YAML (trajectory, rig, calibration bias)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", f->out, "KITTI Odometry root to write")->required();
  cmd->add_option("--seed", f->seed, "replaces the scenario's seed")->check(kUint64Text);
  cmd->add_option("--sensor-noise", f->options.sensor_noise, "pixel noise sigma (gray levels)")->capture_default_str();
  cmd->add_option("--blur", f->options.blur_sigma_px, "Gaussian blur sigma (px)")->capture_default_str();
  cmd->add_option("--exposure-jitter", f->options.exposure_jitter, "per-frame gain sd")->capture_default_str();
  cmd->add_option("--texture", f->options.texture_path,
                  "texture image (default: KITTI 07 frame 0 if present, "
                  "else procedural)");
  cmd->add_option("--texture-scale", f->options.texture_px_per_m, "texture pixels per metre")->capture_default_str();
  return {cmd, [f] {
            if (f->options.texture_path.empty()) {
              const std::string kitti07 = std::string(NOISEVO_SHARED_DATA) + "/kitti/seq07_left/image_0/000000.png";
              if (fs::exists(kitti07)) f->options.texture_path = kitti07;
            }
            return RunRender(f->scenario, f->out, f->options, f->seed);
          }};
}

Command AddFrontendNoiseCommand(CLI::App* app) {
  struct Flags {
    FrontendFlags frontend;
    std::string csv;
  };
  auto f = std::make_shared<Flags>();
  FrontendFlags& fn = f->frontend;
  fn.seq = "00";
  CLI::App* cmd = app->add_subcommand(
      "frontend-noise", "A-KAZE localisation error on a rendered sequence against exact projections");
  cmd->add_option("--kitti", fn.kitti_root, "root written by noisevo render")->required();
  cmd->add_option("--seq", fn.seq, "sequence")->capture_default_str();
  cmd->add_option("--first", fn.first, "first frame")->capture_default_str();
  cmd->add_option("--last", fn.last, "last frame (-1: the last)")->capture_default_str();
  cmd->add_option("--csv", f->csv, "write every match's errors here");
  AddFrontendFlags(cmd, &fn.options);
  return {cmd, [f] { return RunFrontendNoise(f->frontend, f->csv); }};
}

}  // namespace noisevo::cli
