#include "tools/frontend/kitti_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "estimators/geometry/so3.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"

namespace noisevo::frontend {
namespace fs = std::filesystem;

KittiSequence OpenKittiSequence(const std::string& root, const std::string& seq) {
  KittiSequence s;
  const fs::path dir = fs::path(root) / "sequences" / seq;
  s.directory = dir.string();
  if (!fs::is_directory(dir)) throw io::InputError(dir.string() + ": no such KITTI sequence folder");
  for (const char* sub : {"image_0", "image_1"})
    if (!fs::is_directory(dir / sub)) throw io::InputError((dir / sub).string() + ": missing (KITTI layout)");
  s.rig = io::ReadCalib((dir / "calib.txt").string());
  for (int k = 0;; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    const fs::path l = dir / "image_0" / name, r = dir / "image_1" / name;
    if (!fs::exists(l)) break;
    if (!fs::exists(r)) throw io::InputError(r.string() + ": missing (image_0 has this frame)");
    s.left.push_back(l.string());
    s.right.push_back(r.string());
  }
  if (s.left.size() < 2)
    throw io::InputError((dir / "image_0").string() + ": fewer than 2 frames (000000.png, ...)");
  const cv::Mat first = cv::imread(s.left.front(), cv::IMREAD_GRAYSCALE);
  if (first.empty()) throw io::InputError(s.left.front() + ": not a readable image");
  s.rig.width = first.cols;
  s.rig.height = first.rows;
  const fs::path times = dir / "times.txt";
  if (fs::exists(times)) {
    std::ifstream in(times);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      double t;
      if (!io::ParseDouble(line, &t))
        throw io::InputError(io::Where(times.string(), n, "not a time in seconds"));
      s.times.push_back(t);
    }
    if (s.times.size() != s.left.size())
      throw io::InputError(times.string() + ": " + std::to_string(s.times.size()) + " times for " +
                           std::to_string(s.left.size()) + " frames");
  }
  const fs::path poses = fs::path(root) / "poses" / (seq + ".txt");
  if (fs::exists(poses)) {
    s.ground_truth = io::ReadPoses(poses.string());
    if (s.ground_truth.size() != s.left.size())
      throw io::InputError(poses.string() + ": " + std::to_string(s.ground_truth.size()) + " poses for " +
                           std::to_string(s.left.size()) + " frames");
  }
  return s;
}

KittiSequence OpenTsukubaSequence(const std::string& root, const std::string& illumination) {
  KittiSequence s;
  const fs::path dir = fs::path(root) / "illumination" / illumination;
  s.directory = dir.string();
  auto list = [&](const char* side) {
    const fs::path d = dir / side;
    if (!fs::is_directory(d)) throw io::InputError(d.string() + ": missing (New Tsukuba layout)");
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".png") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
  };
  s.left = list("left");
  s.right = list("right");
  if (s.left.size() != s.right.size())
    throw io::InputError(dir.string() + ": " + std::to_string(s.left.size()) + " left and " +
                         std::to_string(s.right.size()) + " right images");
  if (s.left.size() < 2) throw io::InputError((dir / "left").string() + ": fewer than 2 images");
  s.rig = TsukubaRig();
  const fs::path track = fs::path(root) / "groundtruth" / "camera_track.txt";
  if (fs::exists(track)) {
    s.ground_truth = ReadTsukubaCameraTrack(track.string());
    if (s.ground_truth.size() < s.left.size())
      throw io::InputError(track.string() + ": " + std::to_string(s.ground_truth.size()) + " poses for " +
                           std::to_string(s.left.size()) + " frames");
    s.ground_truth.resize(s.left.size());
  }
  return s;
}

std::vector<Rigid3> ReadTsukubaCameraTrack(const std::string& path, TsukubaTrackOrigin origin,
                                           double baseline_m) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path + ": cannot be opened");
  std::vector<Rigid3> poses;
  std::string line;
  constexpr double kDeg = M_PI / 180.0;
  // Convention adopted (docs/real-data.md): the track is in a right-handed y-up, z-backward frame (the
  // renderer's); R = Rz(C) Ry(B) Rx(A); the KITTI camera frame is that frame with y and z flipped: F =
  // diag(1, -1, -1).
  const Eigen::Matrix3d F = Eigen::Vector3d(1, -1, -1).asDiagonal();
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::stringstream ss(line);
    double v[6];
    int count = 0;
    std::string token;
    while (ss >> token) {
      if (count >= 6 || !io::ParseDouble(token, &v[count])) count = 7;
      ++count;
    }
    if (count != 6)
      throw io::InputError(io::Where(path, n, "expected 6 numbers: X, Y, Z (cm), A, B, C (deg)"));
    // Found by fuzzing: nan (and inf, or values so large that rebasing overflows) became a NaN pose.
    for (double x : v)
      if (!(std::abs(x) <= 1e9))
        throw io::InputError(
            io::Where(path, n, "a value that is not a finite number within +-1e9 (cm or deg)"));
    const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0, 0, v[5] * kDeg)) *
                              ExpSO3(Eigen::Vector3d(0, v[4] * kDeg, 0)) *
                              ExpSO3(Eigen::Vector3d(v[3] * kDeg, 0, 0));
    const Eigen::Matrix3d world_R_cam = F * R * F;
    const Eigen::Vector3d position = F * Eigen::Vector3d(v[0], v[1], v[2]) * 0.01;
    // Under the midpoint reading the left camera sits half a baseline to the left (-x), in the camera's axes.
    const double lever = origin == TsukubaTrackOrigin::kBaselineMidpoint ? -0.5 * baseline_m : 0.0;
    const Eigen::Vector3d left = position + world_R_cam * Eigen::Vector3d(lever, 0, 0);
    poses.emplace_back(world_R_cam, left);
  }
  if (poses.empty()) throw io::InputError(path + ": no camera poses");
  const Rigid3 first_inv = poses.front().Inverse();
  for (Rigid3& p : poses) p = first_inv * p;
  return poses;
}

}  // namespace noisevo::frontend
