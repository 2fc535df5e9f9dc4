// The image front end and the dataset readers: on the real KITTI pair in ../shared/data (skipped when absent) and on
// small KITTI-layout fixtures written by the test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "tools/frontend/kitti_dataset.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"

namespace noisevo::frontend {
namespace {
namespace fs = std::filesystem;
const fs::path kShared = NOISEVO_SHARED_DATA;

template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Frontend, RealStereoPairGivesHundredsOfRowConsistentMatches) {
  const fs::path dir = kShared / "kitti/seq00_stereo_pair";
  if (!fs::exists(dir / "left.png")) GTEST_SKIP() << "../shared/data is absent";
  const cv::Mat left = cv::imread((dir / "left.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread((dir / "right.png").string(), cv::IMREAD_GRAYSCALE);
  FrontendOptions o;
  std::vector<StereoFeature> all;
  const StereoFrame frame = DetectStereo(left, right, o, &all);
  int within_1px = 0;
  for (const StereoFeature& f : all) within_1px += std::abs(f.vl - f.vr) < 1.0;
  // Measured: 973 mutual matches, 711 (73%) with |vL - vR| < 1 px; 819 pass the 2 px epipolar test.
  EXPECT_GE(within_1px, 300);
  EXPECT_GT(within_1px, static_cast<int>(all.size()) / 2);
  for (const StereoFeature& f : frame.features) {
    EXPECT_LE(std::abs(f.vl - f.vr), o.max_row_diff_px);
    EXPECT_GT(f.ul - f.ur, o.min_disparity_px);
  }
  // Temporal matching of the pair with itself: every feature matches itself, exactly.
  const std::vector<StereoMatch> same = MatchTemporal(frame, frame, FrontendOptions{.bucket_size_px = 0});
  EXPECT_EQ(same.size(), frame.features.size());
  for (const StereoMatch& m : same) EXPECT_EQ(m.prev, m.curr);
}

TEST(Frontend, BucketingKeepsAtMostTheLimitPerCell) {
  const fs::path dir = kShared / "kitti/seq00_stereo_pair";
  if (!fs::exists(dir / "left.png")) GTEST_SKIP() << "../shared/data is absent";
  const cv::Mat left = cv::imread((dir / "left.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread((dir / "right.png").string(), cv::IMREAD_GRAYSCALE);
  const StereoFrame frame = DetectStereo(left, right, FrontendOptions{});
  FrontendOptions o;
  o.bucket_size_px = 50;
  o.bucket_max = 2;
  const std::vector<StereoMatch> kept = MatchTemporal(frame, frame, o);
  std::map<std::pair<int, int>, int> per_cell;
  for (const StereoMatch& m : kept) ++per_cell[{static_cast<int>(m.curr.x()) / 50, static_cast<int>(m.curr.z()) / 50}];
  for (const auto& [cell, n] : per_cell) EXPECT_LE(n, 2);
  EXPECT_LT(kept.size(), frame.features.size());
  EXPECT_GT(kept.size(), 50u);
}

fs::path Fixture(const std::string& name) {
  const fs::path root = fs::temp_directory_path() / ("noisevo_frontend_" + std::to_string(::getpid())) / name;
  fs::remove_all(root);
  fs::create_directories(root / "sequences/00/image_0");
  fs::create_directories(root / "sequences/00/image_1");
  fs::create_directories(root / "poses");
  cv::Mat image(60, 80, CV_8UC1);
  cv::randu(image, 0, 255);
  for (int k = 0; k < 3; ++k) {
    char name_k[32];
    std::snprintf(name_k, sizeof name_k, "%06d.png", k);
    cv::imwrite((root / "sequences/00/image_0" / name_k).string(), image);
    cv::imwrite((root / "sequences/00/image_1" / name_k).string(), image);
  }
  StereoRig rig = KittiRig();
  std::ofstream(root / "sequences/00/calib.txt") << io::FormatCalib(rig);
  std::ofstream(root / "sequences/00/times.txt") << "0.0\n0.1\n0.2\n";
  std::ofstream(root / "poses/00.txt") << io::FormatPoses({Rigid3(), Rigid3(), Rigid3()});
  return root;
}

TEST(KittiReader, ReadsTheLayoutAndNamesWhatIsMissing) {
  const fs::path root = Fixture("ok");
  const KittiSequence s = OpenKittiSequence(root.string(), "00");
  EXPECT_EQ(s.left.size(), 3u);
  EXPECT_EQ(s.times.size(), 3u);
  EXPECT_EQ(s.ground_truth.size(), 3u);
  EXPECT_EQ(s.rig.width, 80);  // from the image: calib.txt has no size
  EXPECT_EQ(s.rig.height, 60);
  EXPECT_NEAR(s.rig.baseline, KittiRig().baseline, 1e-9);
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(root.string(), "05"); }).find("sequences/05: no such"), std::string::npos);
  fs::remove(root / "sequences/00/image_1/000002.png");
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(root.string(), "00"); }).find("image_1/000002.png: missing"),
            std::string::npos);
  const fs::path bad = Fixture("bad_times");
  std::ofstream(bad / "sequences/00/times.txt") << "0.0\nsoon\n0.2\n";
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(bad.string(), "00"); }).find("times.txt:2"), std::string::npos);
  const fs::path short_gt = Fixture("short_gt");
  std::ofstream(short_gt / "poses/00.txt") << io::FormatPoses({Rigid3()});
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(short_gt.string(), "00"); }).find("1 poses for 3 frames"), std::string::npos);
  const fs::path no_calib = Fixture("no_calib");
  fs::remove(no_calib / "sequences/00/calib.txt");
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(no_calib.string(), "00"); }).find("calib.txt"), std::string::npos);
}

TEST(TsukubaReader, CameraTrackInTheKittiConvention) {
  const fs::path p = fs::temp_directory_path() / ("noisevo_track_" + std::to_string(::getpid()) + ".txt");
  // Frame 0 at the origin; frame 1 moved 10 cm along the renderer's -z (forward) and yawed 90 deg about its y (up).
  std::ofstream(p) << "0, 0, 0, 0, 0, 0\n0, 0, -10, 0, 90, 0\n";
  const std::vector<Rigid3> poses = ReadTsukubaCameraTrack(p.string(), 0.10);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_LT(poses[0].translation.norm(), 1e-12);
  // Worked by hand: in the KITTI frame (F = diag(1, -1, -1)) the midpoint of frame 1 is at (0, 0, 0.10) m and
  // world_R_cam = F Ry(90) F = [0 0 -1; 0 1 0; 1 0 0]; its left camera is half a baseline along its -x axis:
  // (0, 0, 0.10) + world_R_cam (-0.05, 0, 0) = (0, 0, 0.05). Frame 0's left camera is at (-0.05, 0, 0); rebased on it,
  // frame 1 is at (0.05, 0, 0.05).
  EXPECT_NEAR(RotationDistance(poses[0], poses[1]) * 180 / M_PI, 90.0, 1e-9);
  EXPECT_LT((poses[1].translation - Eigen::Vector3d(0.05, 0.0, 0.05)).norm(), 1e-12);
  Eigen::Matrix3d expected_R;
  expected_R << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  EXPECT_LT((poses[1].R() - expected_R).norm(), 1e-12);
  std::ofstream(p) << "1, 2, 3\n";
  EXPECT_NE(ErrorOf([&] { ReadTsukubaCameraTrack(p.string()); }).find(":1: expected 6 numbers"), std::string::npos);
}

}  // namespace
}  // namespace noisevo::frontend
