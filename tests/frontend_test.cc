// The image front end and the dataset readers: on the real KITTI pair in ../shared/data (skipped when absent)
// and on small KITTI-layout fixtures written by the test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "estimators/geometry/two_view_point.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/eval/kitti_metric.h"
#include "sim/simulator.h"
#include "tests/shared_data.h"
#include "tools/frontend/kitti_dataset.h"
#include "tools/frontend/renderer.h"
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
  NOISEVO_REQUIRE_SHARED_FILE(dir / "left.png");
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
  NOISEVO_REQUIRE_SHARED_FILE(dir / "left.png");
  const cv::Mat left = cv::imread((dir / "left.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread((dir / "right.png").string(), cv::IMREAD_GRAYSCALE);
  const StereoFrame frame = DetectStereo(left, right, FrontendOptions{});
  FrontendOptions o;
  o.bucket_size_px = 50;
  o.bucket_max = 2;
  const std::vector<StereoMatch> kept = MatchTemporal(frame, frame, o);
  std::map<std::pair<int, int>, int> per_cell;
  for (const StereoMatch& m : kept)
    ++per_cell[{static_cast<int>(m.curr.x()) / 50, static_cast<int>(m.curr.z()) / 50}];
  for (const auto& [cell, n] : per_cell) EXPECT_LE(n, 2);
  EXPECT_LT(kept.size(), frame.features.size());
  EXPECT_GT(kept.size(), 50u);
}

// A rectified pair with known disparities: a textured background at 10 px and 12 textured squares in front of
// it at 30 px. Away from the squares' edges a feature's disparity is 10 or 30 exactly; a keypoint on an edge
// sees a square in one image and background in the other, and its disparity is neither surface's.
TEST(Frontend, StereoNccRefusesMatchesAtDepthDiscontinuities) {
  cv::RNG rng(7);
  auto texture = [&rng](int rows, int cols) {
    cv::Mat t(rows, cols, CV_8UC1);
    rng.fill(t, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(t, t, cv::Size(0, 0), 1.5);
    return t;
  };
  const cv::Mat background = texture(300, 460);
  cv::Mat left = background(cv::Rect(20, 0, 400, 300)).clone();
  cv::Mat right = background(cv::Rect(30, 0, 400, 300)).clone();  // right(x) = left scene at x + 10
  std::vector<cv::Rect> squares;  // in the left image
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 4; ++col) {
      const cv::Rect r(40 + 90 * col, 20 + 95 * row, 50, 50);
      const cv::Mat square = texture(50, 50);
      square.copyTo(left(r));
      square.copyTo(right(r - cv::Point(30, 0)));
      squares.push_back(r);
    }
  FrontendOptions o;
  o.akaze_threshold = 0.0005f;
  auto off_by = [&](const StereoFeature& f) {  // how far the disparity is from the surface seen at (uL, vL)
    bool on_square = false;
    for (const cv::Rect& r : squares) on_square |= f.ul >= r.x && f.ul < r.x + r.width && f.vl >= r.y && f.vl < r.y + r.height;
    return std::abs(f.ul - f.ur - (on_square ? 30.0 : 10.0));
  };
  const StereoFrame all = DetectStereo(left, right, o);
  int wrong = 0;
  for (const StereoFeature& f : all.features) wrong += off_by(f) > 0.5;
  o.min_stereo_ncc = 0.9;
  const StereoFrame checked = DetectStereo(left, right, o);
  int wrong_kept = 0;
  for (const StereoFeature& f : checked.features) wrong_kept += off_by(f) > 0.5;
  // Measured: 4 of 222 matches off their surface without the test, 0 of 211 with it.
  std::printf("off their surface: %d of %zu matches without the test, %d of %zu with it\n", wrong,
              all.features.size(), wrong_kept, checked.features.size());
  EXPECT_GE(wrong, 3);
  EXPECT_EQ(wrong_kept, 0);
  EXPECT_GT(checked.features.size(), all.features.size() * 3 / 4);  // the surfaces' own matches stay
  EXPECT_EQ(checked.descriptors.rows, static_cast<int>(checked.features.size()));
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
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(root.string(), "05"); }).find("sequences/05: no such"),
            std::string::npos);
  fs::remove(root / "sequences/00/image_1/000002.png");
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(root.string(), "00"); }).find("image_1/000002.png: missing"),
            std::string::npos);
  const fs::path bad = Fixture("bad_times");
  std::ofstream(bad / "sequences/00/times.txt") << "0.0\nsoon\n0.2\n";
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(bad.string(), "00"); }).find("times.txt:2"), std::string::npos);
  const fs::path short_gt = Fixture("short_gt");
  std::ofstream(short_gt / "poses/00.txt") << io::FormatPoses({Rigid3()});
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(short_gt.string(), "00"); }).find("1 poses for 3 frames"),
            std::string::npos);
  const fs::path no_calib = Fixture("no_calib");
  fs::remove(no_calib / "sequences/00/calib.txt");
  EXPECT_NE(ErrorOf([&] { OpenKittiSequence(no_calib.string(), "00"); }).find("calib.txt"),
            std::string::npos);
}

TEST(TsukubaReader, ImageFoldersAndTrack) {
  const fs::path root = fs::temp_directory_path() / ("noisevo_tsukuba_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "illumination/daylight/left");
  fs::create_directories(root / "illumination/daylight/right");
  fs::create_directories(root / "groundtruth");
  cv::Mat image(48, 64, CV_8UC1, cv::Scalar(100));
  for (int k = 1; k <= 3; ++k) {
    char l[64], r[64];
    std::snprintf(l, sizeof l, "tsukuba_daylight_L_%05d.png", k);
    std::snprintf(r, sizeof r, "tsukuba_daylight_R_%05d.png", k);
    cv::imwrite((root / "illumination/daylight/left" / l).string(), image);
    cv::imwrite((root / "illumination/daylight/right" / r).string(), image);
  }
  std::ofstream(root / "groundtruth/camera_track.txt")
      << "0,0,0,0,0,0\n0,0,-1,0,0,0\n0,0,-2,0,0,0\n0,0,-3,0,0,0\n";
  const KittiSequence s = OpenTsukubaSequence(root.string(), "daylight");
  EXPECT_EQ(s.left.size(), 3u);
  EXPECT_NE(s.left[0].find("L_00001"), std::string::npos);
  EXPECT_EQ(s.rig.width, 640);
  ASSERT_EQ(s.ground_truth.size(), 3u);                         // the track is cut to the frames
  EXPECT_NEAR(s.ground_truth[2].translation.z(), 0.02, 1e-12);  // 2 cm forward along -z of the renderer
  EXPECT_NE(ErrorOf([&] { OpenTsukubaSequence(root.string(), "lamps"); }).find("lamps/left: missing"),
            std::string::npos);
  fs::remove(root / "illumination/daylight/right/tsukuba_daylight_R_00003.png");
  EXPECT_NE(ErrorOf([&] { OpenTsukubaSequence(root.string(), "daylight"); }).find("3 left and 2 right"),
            std::string::npos);
}

TEST(TsukubaReader, CameraTrackInTheKittiConvention) {
  const fs::path p = fs::temp_directory_path() / ("noisevo_track_" + std::to_string(::getpid()) + ".txt");
  // Frame 0 at the origin; frame 1 moved 10 cm along the renderer's -z (forward) and yawed 90 deg about its y
  // (up).
  std::ofstream(p) << "0, 0, 0, 0, 0, 0\n0, 0, -10, 0, 90, 0\n";
  const std::vector<Rigid3> poses =
      ReadTsukubaCameraTrack(p.string(), TsukubaTrackOrigin::kBaselineMidpoint, 0.10);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_LT(poses[0].translation.norm(), 1e-12);
  // Worked by hand: in the KITTI frame (F = diag(1, -1, -1)) the midpoint of frame 1 is at (0, 0, 0.10) m and
  // world_R_cam = F Ry(90) F = [0 0 -1; 0 1 0; 1 0 0]; its left camera is half a baseline along its -x axis:
  // (0, 0, 0.10) + world_R_cam (-0.05, 0, 0) = (0, 0, 0.05). Frame 0's left camera is at (-0.05, 0, 0);
  // rebased on it, frame 1 is at (0.05, 0, 0.05).
  EXPECT_NEAR(RotationDistance(poses[0], poses[1]) * 180 / M_PI, 90.0, 1e-9);
  EXPECT_LT((poses[1].translation - Eigen::Vector3d(0.05, 0.0, 0.05)).norm(), 1e-12);
  Eigen::Matrix3d expected_R;
  expected_R << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  EXPECT_LT((poses[1].R() - expected_R).norm(), 1e-12);
  // The default reading (the position is the left camera's centre, as the images say): no lever arm, so
  // frame 1's left camera is where the track puts it, (0, 0, 0.10) m, with the same rotation.
  const std::vector<Rigid3> left = ReadTsukubaCameraTrack(p.string());
  EXPECT_LT((left[1].translation - Eigen::Vector3d(0.0, 0.0, 0.10)).norm(), 1e-12);
  EXPECT_LT((left[1].R() - expected_R).norm(), 1e-12);
  std::ofstream(p) << "1, 2, 3\n";
  EXPECT_NE(ErrorOf([&] { ReadTsukubaCameraTrack(p.string()); }).find(":1: expected 6 numbers"),
            std::string::npos);
  // Found by fuzzing (tests/fuzz/corpus/tsukuba_track/nan.txt): a nan or inf value was a NaN pose.
  for (const char* bad : {"nan", "inf", "1e300"}) {
    std::ofstream(p) << "0, 0, 0, 0, 0, 0\n" << bad << ", 1, 2, 3, 4, 5\n";
    EXPECT_NE(ErrorOf([&] { ReadTsukubaCameraTrack(p.string()); }).find(":2: a value that is not a finite"),
              std::string::npos)
        << bad;
  }
}

// A KITTI-sized street (1241 x 376, the KITTI 00 rig), 30 frames at 1 m per frame.
sim::Scenario RenderScenario() {
  sim::Scenario s;
  s.trajectory.frames = 30;
  s.trajectory.yaw_rate_amplitude_deg_s = 10;
  return s;
}

RenderOptions Texture() {
  RenderOptions o;
  const fs::path t = kShared / "kitti/seq07_left/image_0/000000.png";
  if (fs::exists(t)) o.texture_path = t.string();  // else procedural
  return o;
}

struct RenderedRun {
  std::vector<Rigid3> truth, estimate;
  double border = 0,
         centre = 0;  // mean two-view residual under the true motion, outer / central 20% of columns
};

RenderedRun RunRendered(const sim::Scenario& s) {
  const sim::SequenceSimulator simulator(s);
  const StreetRenderer renderer(s, simulator.world_from_cam(), Texture());
  FrontendOptions fo;
  RenderedRun run;
  run.truth = simulator.world_from_cam();
  run.estimate = {Rigid3::Identity()};
  VoConfig config;
  config.refine.strategy = RefineStrategy::kBundle;
  RenderedFrame f = renderer.Render(0);
  StereoFrame prev = DetectStereo(f.left, f.right, fo);
  std::vector<double> b, c;
  for (int k = 1; k < renderer.num_frames(); ++k) {
    f = renderer.Render(k);
    StereoFrame curr = DetectStereo(f.left, f.right, fo);
    const std::vector<StereoMatch> matches = MatchTemporal(prev, curr, fo);
    const PairEstimate p = EstimatePair(matches, s.rig, config, k);
    run.estimate.push_back(run.estimate.back() * p.curr_from_prev.Inverse());
    const Rigid3 true_motion = run.truth[k].Inverse() * run.truth[k - 1];
    for (const StereoMatch& m : matches) {
      const TwoViewPoint tv = RefinePointTwoView(s.rig, true_motion, m);
      if (!tv.ok || tv.residual.norm() > 5) continue;  // front-end mismatches are not calibration bias
      const double u = m.curr.x() / s.rig.width;
      if (u < 0.1 || u > 0.9) b.push_back(tv.residual.norm());
      if (u > 0.4 && u < 0.6) c.push_back(tv.residual.norm());
    }
    prev = std::move(curr);
  }
  for (double x : b) run.border += x / b.size();
  for (double x : c) run.centre += x / c.size();
  return run;
}

TEST(Rendered, FrontEndPlusMsacAndBundleAdjustmentTrackTheRenderedSequence) {
  // 30 rendered KITTI-sized frames (29 pairs, 29 m): A-KAZE + MSAC + BA. Measured: 0.139% and 0.0029 deg/m on
  // the 8 segments of 4, 8 and 16 m, border/centre 0.99; the bounds are 1% and 1.2.
  const RenderedRun run = RunRendered(RenderScenario());
  const eval::KittiResult r = eval::KittiOdometryError(run.truth, run.estimate, {4.0, 8.0, 16.0});
  std::printf("rendered: %.3f %% and %.5f deg/m over %d segments; border/centre %.2f\n", r.t_err_percent,
              r.r_err_deg_per_m, r.segments, run.border / run.centre);
  EXPECT_EQ(r.segments, 8);
  EXPECT_LT(r.t_err_percent, 1.0);
  // Without a calibration bias the reprojection error under the true motion does not grow toward the borders.
  EXPECT_LT(run.border / run.centre, 1.2);
}

TEST(Rendered, CalibrationBiasInThePixelsShowsAtTheBorders) {
  // The kitti_border_bias bias (k1 = -0.08, right camera yaw 0.02 deg) rendered into the images; estimators
  // and the residual use the nominal rig. Measured border/centre ratio of the two-view residual: 2.33 (1.60
  // px against 0.69 px), against 0.99 for the same street rendered without the bias.
  sim::Scenario s = RenderScenario();
  s.trajectory.frames = 12;
  s.bias.k1 = -0.08;
  s.bias.right_rotation_deg = Eigen::Vector3d(0, 0.02, 0);
  const RenderedRun run = RunRendered(s);
  std::printf("rendered with bias: border/centre %.2f (border %.3f px, centre %.3f px)\n",
              run.border / run.centre, run.border, run.centre);
  EXPECT_GT(run.border / run.centre, 1.5);
}

}  // namespace
}  // namespace noisevo::frontend
