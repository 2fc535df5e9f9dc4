// Files in and out: KITTI calib/poses, matches CSV, scenario YAML (every rejection names file, line and key),
// and the sequence folder (byte-for-byte deterministic, written whole or not at all).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "estimators/geometry/so3.h"
#include "sim/trajectory.h"
#include "tests/shared_data.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"
#include "tools/io/points_csv.h"
#include "tools/io/scenario_yaml.h"
#include "tools/io/sequence_folder.h"

namespace noisevo::io {
namespace {
namespace fs = std::filesystem;

const fs::path kShared = NOISEVO_SHARED_DATA;
const fs::path kSource = NOISEVO_SOURCE_DIR;

fs::path Scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("noisevo_io_test_" + std::to_string(::getpid())) / name;
  fs::create_directories(p.parent_path());
  return p;
}

fs::path WriteText(const std::string& name, const std::string& text) {
  const fs::path p = Scratch(name);
  std::ofstream(p) << text;
  return p;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message of the InputError `f` throws ("" when it throws nothing).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(KittiFiles, CalibRoundTrip) {
  const StereoRig rig = TsukubaRig();
  const fs::path p = WriteText("calib.txt", FormatCalib(rig));
  const StereoRig back = ReadCalib(p.string());
  EXPECT_NEAR(back.f, rig.f, 1e-9);
  EXPECT_NEAR(back.cx, rig.cx, 1e-9);
  EXPECT_NEAR(back.cy, rig.cy, 1e-9);
  EXPECT_NEAR(back.baseline, rig.baseline, 1e-12);
  EXPECT_EQ(back.width, 640);  // round(2 cx) x round(2 cy) when the file has no size
  EXPECT_EQ(back.height, 480);
}

TEST(KittiFiles, RealKittiCalibrations) {
  NOISEVO_REQUIRE_SHARED_FILE(kShared / "kitti/calib");
  const StereoRig r00 = ReadCalib((kShared / "kitti/calib/calib_00-02.txt").string());
  EXPECT_NEAR(r00.f, 718.856, 1e-9);
  EXPECT_NEAR(r00.cx, 607.1928, 1e-9);
  EXPECT_NEAR(r00.cy, 185.2157, 1e-9);
  EXPECT_NEAR(r00.baseline, 0.537, 1e-3);
  EXPECT_NEAR(r00.baseline, KittiRig().baseline, 1e-12);
  for (const char* f : {"calib_03.txt", "calib_04-12.txt"})
    EXPECT_NEAR(ReadCalib((kShared / "kitti/calib" / f).string()).baseline, 0.537, 5e-3) << f;
}

TEST(KittiFiles, BadCalibNamesFileAndLine) {
  const fs::path p = WriteText("bad_calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 0 0 x 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadCalib(p.string()); }).find("bad_calib.txt:2: P1"), std::string::npos);
  const fs::path q = WriteText("no_p1.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadCalib(q.string()); }).find("no P1"), std::string::npos);
  const fs::path r = WriteText("neg_b.txt", "P0: 7 0 3 0 0 7 2 0 0 0 1 0\nP1: 7 0 3 7 0 7 2 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadCalib(r.string()); }).find("neg_b.txt:2"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadCalib("/nonexistent/calib.txt"); }).find("cannot be opened"),
            std::string::npos);
}

TEST(KittiFiles, PosesRoundTripAndRealSequence) {
  const std::vector<Rigid3> poses = sim::MakeTrajectory(sim::TrajectoryOptions{}, 3);
  const fs::path p = WriteText("poses.txt", "# a comment line\n" + FormatPoses(poses));
  const std::vector<Rigid3> back = ReadPoses(p.string());
  ASSERT_EQ(back.size(), poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    EXPECT_LT(TranslationDistance(back[k], poses[k]), 1e-9);
    EXPECT_LT(RotationDistance(back[k], poses[k]), 1e-11);
  }
  NOISEVO_REQUIRE_SHARED_FILE(kShared / "kitti/poses/00.txt");
  const std::vector<Rigid3> kitti = ReadPoses((kShared / "kitti/poses/00.txt").string());
  EXPECT_EQ(kitti.size(), 4541u);
  EXPECT_LT(kitti[0].translation.norm(), 1e-9);
}

TEST(KittiFiles, BadPosesNameFileAndLine) {
  const fs::path p = WriteText("bad_poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_NE(ErrorOf([&] { ReadPoses(p.string()); }).find("bad_poses.txt:2:"), std::string::npos);
  const fs::path q = WriteText("not_rot.txt", "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadPoses(q.string()); }).find("not_rot.txt:1: the 3x3 part"), std::string::npos);
  const fs::path r = WriteText("nan_pose.txt", "nan 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadPoses(r.string()); }).find("nan_pose.txt:1:"), std::string::npos);
}

TEST(MatchesCsv, ColumnsInAnyOrderOptionalAndExtraColumns) {
  const fs::path p = WriteText("m.csv",
                               "# comment\nv,extra,ur,ul,inlier,v_prev,ur_prev,ul_prev,id\n"
                               "3,x,2,1,1,6,5,4,17\n"
                               "nan,y,20,10,0,60,50,40,18\n");
  const MatchesTable t = ReadMatches(p.string());
  ASSERT_EQ(t.matches.size(), 2u);
  EXPECT_EQ(t.matches[0].curr, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t.matches[0].prev, Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(std::isnan(t.matches[1].curr.z()));  // read as is; estimators reject and count such rows
  EXPECT_EQ(t.inlier, (std::vector<int>{1, 0}));
  EXPECT_EQ(t.id, (std::vector<long>{17, 18}));
}

TEST(MatchesCsv, TheDistanceColumnIsReadWrittenAndChecked) {
  // Written by the simulator when its match_distance model is on, read back to the same integers.
  sim::Scenario s;
  s.trajectory.frames = 3;
  s.scene.points_per_pair = 50;
  s.match_distance.enabled = true;
  const sim::SimulatedPair pair = sim::SequenceSimulator(s).SimulatePair(1);
  const fs::path p = WriteText("dist.csv", FormatSimulatedMatches(pair));
  const MatchesTable t = ReadMatches(p.string());
  ASSERT_EQ(t.matches.size(), pair.matches.size());
  for (size_t i = 0; i < t.matches.size(); ++i) EXPECT_EQ(t.matches[i].distance, pair.matches[i].distance);
  // Empty or missing: unknown (NaN). Negative, not a number: an error naming the column.
  const fs::path q =
      WriteText("d1.csv", "ul_prev,ur_prev,v_prev,ul,ur,v,distance\n1,2,3,4,5,6,\n1,2,3,4,5,6,40\n");
  const MatchesTable u = ReadMatches(q.string());
  EXPECT_TRUE(std::isnan(u.matches[0].distance));
  EXPECT_EQ(u.matches[1].distance, 40.0);
  EXPECT_TRUE(
      std::isnan(ReadMatches(WriteText("d0.csv", "ul_prev,ur_prev,v_prev,ul,ur,v\n1,2,3,4,5,6\n").string())
                     .matches[0]
                     .distance));
  const fs::path r = WriteText("d2.csv", "ul_prev,ur_prev,v_prev,ul,ur,v,distance\n1,2,3,4,5,6,-3\n");
  EXPECT_NE(
      ErrorOf([&] { ReadMatches(r.string()); }).find("d2.csv:2: column 'distance' must be a number >= 0"),
      std::string::npos);
}

TEST(MatchesCsv, TheTrackColumnIsTheSimulatorsTrackAndOptional) {
  // Issue 27: the simulator writes each row's exact feature track (-1: a row of this pair alone); the column
  // is optional, and a value that is no track id is an error naming the file and line.
  sim::Scenario s;
  s.trajectory.frames = 4;
  s.tracks.enabled = true;
  const sim::SequenceSimulator simulator(s);
  int shared = 0;
  for (int k = 1; k <= 2; ++k) {
    const sim::SimulatedPair pair = simulator.SimulatePair(k);
    const MatchesTable t = ReadMatches(WriteText("track.csv", FormatSimulatedMatches(pair)).string());
    ASSERT_EQ(t.track.size(), pair.matches.size());
    for (size_t i = 0; i < t.track.size(); ++i) {
      EXPECT_EQ(t.track[i], pair.truth[i].track);
      shared += t.track[i] >= 0;
    }
  }
  EXPECT_GT(shared, 100);
  EXPECT_TRUE(ReadMatches(WriteText("t0.csv", "ul_prev,ur_prev,v_prev,ul,ur,v\n1,2,3,4,5,6\n").string())
                  .track.empty());
  EXPECT_EQ(
      ReadMatches(WriteText("t1.csv", "ul_prev,ur_prev,v_prev,ul,ur,v,track\n1,2,3,4,5,6,-1\n1,2,3,4,5,6,7\n")
                      .string())
          .track,
      (std::vector<std::int64_t>{-1, 7}));
  for (const char* bad : {"-2", "1.5", "x", ""}) {
    const fs::path p =
        WriteText("t2.csv", std::string("ul_prev,ur_prev,v_prev,ul,ur,v,track\n1,2,3,4,5,6,") + bad + "\n");
    EXPECT_NE(ErrorOf([&] { ReadMatches(p.string()); }).find("t2.csv:2: column 'track' must be an integer"),
              std::string::npos)
        << bad;
  }
  // A feature is matched once per pair: a track id on two rows is refused, naming both lines (-1 may repeat).
  const fs::path twice =
      WriteText("t3.csv",
                "ul_prev,ur_prev,v_prev,ul,ur,v,track\n1,2,3,4,5,6,-1\n1,2,3,4,5,6,4\n1,2,3,4,5,6,-1\n"
                "1,2,3,4,5,6,4\n");
  EXPECT_NE(ErrorOf([&] { ReadMatches(twice.string()); }).find("t3.csv:5: track 4 is also on line 3"),
            std::string::npos);
}

TEST(MatchesCsv, MalformedFilesNameFileAndLine) {
  const fs::path a = WriteText("a.csv", "ul_prev,ur_prev,v_prev,ul,ur\n1,2,3,4,5\n");
  EXPECT_NE(ErrorOf([&] { ReadMatches(a.string()); }).find("a.csv:1: header has no 'v' column"),
            std::string::npos);
  const fs::path b = WriteText("b.csv", "ul_prev,ur_prev,v_prev,ul,ur,v\n1,2,3,4,5,6\n1,2,3\n");
  EXPECT_NE(ErrorOf([&] { ReadMatches(b.string()); }).find("b.csv:3: row has 3 fields"), std::string::npos);
  const fs::path c = WriteText("c.csv", "ul_prev,ur_prev,v_prev,ul,ur,v\n1,2,3,4,five,6\n");
  EXPECT_NE(ErrorOf([&] { ReadMatches(c.string()); }).find("c.csv:2: column 'ur'"), std::string::npos);
  const fs::path d = WriteText("d.csv", "");
  EXPECT_NE(ErrorOf([&] { ReadMatches(d.string()); }).find("no header"), std::string::npos);
}

TEST(Scenario, PerCameraCalibrationErrorsReadAndRoundTrip) {
  // Issue 24: calibration_bias.left and .right, each camera's own f, cx, cy, k1, k2.
  const std::string yaml =
      "name: per_camera\ncalibration_bias:\n  k1: -0.001\n  right: {k1: 0.01, cx_px: 0.5}\n"
      "  left: {focal_px: -1.5}\n";
  const sim::Scenario s = ParseScenario(yaml, "per_camera.yaml", "/");
  EXPECT_EQ(s.bias.k1, -0.001);
  EXPECT_EQ(s.bias.right.k1, 0.01);
  EXPECT_EQ(s.bias.right.cx_px, 0.5);
  EXPECT_EQ(s.bias.left.focal_px, -1.5);
  EXPECT_EQ(s.bias.left.k1, 0.0);
  const std::string text = ScenarioToYaml(s);
  const sim::Scenario back = ParseScenario(text, "resolved", "/");
  EXPECT_EQ(back.bias.right.k1, 0.01);
  EXPECT_EQ(back.bias.left.focal_px, -1.5);
  EXPECT_EQ(ScenarioToYaml(back), text);
  EXPECT_NE(ErrorOf([&] {
              ParseScenario("calibration_bias: {right: {k3: 1}}\n", "bad.yaml", "/");
            }).find("calibration_bias.right.k3"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParseScenario("calibration_bias: {left: {focal_px: -800}}\n", "bad.yaml", "/");
            }).find("calibration_bias.left.focal_px"),
            std::string::npos);
}

TEST(Scenario, EveryShippedScenarioLoadsAndRoundTrips) {
  int loaded = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    if (entry.path().filename() == "kitti_00_replay.yaml") continue;  // its own test: it needs ../shared/data
    SCOPED_TRACE(entry.path().string());
    const sim::Scenario s = LoadScenarioFile(entry.path().string());
    // The resolved YAML reads back to the same scenario: same text when written again.
    const std::string text = ScenarioToYaml(s);
    EXPECT_EQ(ScenarioToYaml(ParseScenario(text, "resolved", "/")), text);
    ++loaded;
  }
  EXPECT_GE(loaded, 3);
  const sim::Scenario d = ParseScenario(EmbeddedDefaultScenarioYaml(), "embedded", "/");
  EXPECT_EQ(d.name, "kitti_like");
  EXPECT_EQ(d.scene.points_per_pair, 1000);
}

TEST(Scenario, ReplayUsesTheRealTrajectoryRebased) {
  NOISEVO_REQUIRE_SHARED_FILE(kShared / "kitti/poses/00.txt");
  const sim::Scenario s = LoadScenarioFile((kSource / "scenarios/kitti_00_replay.yaml").string());
  EXPECT_EQ(s.trajectory.frames, 200);
  const std::vector<Rigid3> truth = ReadPoses((kShared / "kitti/poses/00.txt").string());
  const std::vector<Rigid3> poses = sim::MakeTrajectory(s.trajectory, s.seed);
  ASSERT_EQ(poses.size(), 200u);
  for (int k = 1; k < 200; ++k) {
    const Rigid3 expected = truth[k].Inverse() * truth[k - 1];
    EXPECT_LT(RotationDistance(sim::CurrFromPrev(poses, k), expected), 1e-9);
    EXPECT_LT(TranslationDistance(sim::CurrFromPrev(poses, k), expected), 1e-9);
  }
  // A sub-range is rebased so that its first pose is the identity.
  sim::TrajectoryOptions t = s.trajectory;
  t.first_frame = 100;
  t.last_frame = 120;
  const auto sub = sim::MakeTrajectory(t, 1);
  EXPECT_EQ(sub.size(), 21u);
  EXPECT_LT(sub[0].translation.norm(), 1e-12);
  EXPECT_LT(TranslationDistance(sim::CurrFromPrev(sub, 5), truth[105].Inverse() * truth[104]), 1e-9);
}

// The fuzz harness found this: a poses file reached through a symlink resolved to one path on the first read
// and to another on the second (weakly_canonical stops resolving symlinks below a missing directory), so the
// resolved scenario did not read back to itself.
TEST(Scenario, AReplayPosesFileBehindASymlinkResolvesToOnePath) {
  std::string poses;
  for (int k = 0; k < 3; ++k) poses += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(k) + "\n";
  const fs::path real = WriteText("real_dir/poses.txt", poses);
  const fs::path link = Scratch("link_dir");
  fs::remove(link);
  fs::create_directory_symlink(real.parent_path(), link);
  const std::string yaml =
      "trajectory:\n  type: replay\n  poses_file: " + (link / "poses.txt").string() + "\n";
  const sim::Scenario s = ParseScenario(yaml, "replay.yaml", "/");
  EXPECT_EQ(s.trajectory.poses_file, fs::canonical(real).string());
  EXPECT_EQ(s.trajectory.frames, 3);
  const std::string resolved = ScenarioToYaml(s);
  EXPECT_EQ(ScenarioToYaml(ParseScenario(resolved, "resolved", "/")), resolved);
  // Below a directory that does not exist the path cannot resolve: it is an error naming it, never a lexical
  // guess.
  EXPECT_THROW(ParseScenario("trajectory:\n  type: replay\n  poses_file: /nonexistent/../" +
                                 real.relative_path().string() + "\n",
                             "replay.yaml", "/"),
               InputError);
}

TEST(PointsCsv, RoundTripsAndRefusesBadRowsNamingFileAndLine) {
  std::vector<sim::ScenePoint> points = {{1, 7, {1.25, -0.5, 12.0}, sim::OutlierKind::kNone},
                                         {1, -1, {3.0, 0.25, 30.5}, sim::OutlierKind::kWrongDisparity},
                                         {2, 7, {1.25, -0.5, 12.0}, sim::OutlierKind::kNone},
                                         {2, -1, {0.5, 0.5, 8.0}, sim::OutlierKind::kUniform}};
  const fs::path ok = WriteText("points.csv", FormatScenePoints(points));
  const std::vector<sim::ScenePoint> back = ReadScenePoints(ok.string());
  ASSERT_EQ(back.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(back[i].pair, points[i].pair);
    EXPECT_EQ(back[i].track, points[i].track);
    EXPECT_EQ(back[i].world, points[i].world);
    EXPECT_EQ(back[i].kind, points[i].kind);
  }
  struct Case {
    const char* text;
    const char* expected;
  };
  const std::string h = "pair,track,x,y,z,kind\n";
  const Case cases[] = {
      {"pair,track,x,y,z\n1,0,1,2,3\n", "bad_points.csv:1: the header must be 'pair,track,x,y,z,kind'"},
      {"pair,track,x,y,z,kind\n0,0,1,2,3,inlier\n", "bad_points.csv:2: pair '0' is not an integer >= 1"},
      {"pair,track,x,y,z,kind\n1,-2,1,2,3,inlier\n", "bad_points.csv:2: track '-2'"},
      {"pair,track,x,y,z,kind\n1,0,1,nan,3,inlier\n", "bad_points.csv:2: y 'nan' is not a finite number"},
      {"pair,track,x,y,z,kind\n1,0,1,2,3,cluster\n", "bad_points.csv:2: kind 'cluster' is not one of"},
      {"pair,track,x,y,z,kind\n1,0,1,2,3\n", "bad_points.csv:2: expects 6 fields"},
      {"pair,track,x,y,z,kind\n1,4,1,2,3,uniform\n", "bad_points.csv:2: an outlier row belongs to no track"},
      {"pair,track,x,y,z,kind\n1,4,1,2,3,inlier\n1,4,1,2,3,inlier\n", "bad_points.csv:3: track 4 has a second row in pair 1 (line 2)"},
      {"pair,track,x,y,z,kind\n1,4,1,2,3,inlier\n2,4,1,2,3.5,inlier\n", "bad_points.csv:3: track 4's point differs from its row on line 2"},
      {"pair,track,x,y,z,kind\n", "bad_points.csv: no rows"},
      {"", "bad_points.csv: empty"},
  };
  for (const Case& c : cases) {
    const fs::path p = WriteText("bad_points.csv", c.text);
    const std::string error = ErrorOf([&] { ReadScenePoints(p.string()); });
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.text << "error: " << error;
  }
  // A points scene reads its file relative to the scenario and writes it back; the border disparity error too.
  const fs::path yaml = WriteText("points_scenario.yaml", "trajectory: {frames: 3}\nscene: {type: points, points_file: points.csv}\n"
                                  "calibration_bias: {border_disparity_px: 0.7}\n");
  const sim::Scenario s = LoadScenarioFile(yaml.string());
  EXPECT_EQ(s.scene.points.size(), 4u);
  EXPECT_EQ(s.bias.border_disparity_px, 0.7);
  const sim::Scenario again = ParseScenario(ScenarioToYaml(s), "again.yaml", yaml.parent_path());
  EXPECT_EQ(again.scene.points.size(), 4u);
  EXPECT_EQ(again.bias.border_disparity_px, 0.7);
  EXPECT_EQ(ScenarioToYaml(again), ScenarioToYaml(s));
  // Pair 3 of a 3-frame trajectory does not exist (pairs 1, 2).
  points.push_back({3, -1, {0, 0, 10}, sim::OutlierKind::kUniform});
  WriteText("points.csv", FormatScenePoints(points));
  EXPECT_NE(ErrorOf([&] { LoadScenarioFile(yaml.string()); }).find("row 5: pair 3 is outside the trajectory's pairs 1..2"),
            std::string::npos);
}

TEST(Scenario, BadFilesAreRejectedNamingFileLineAndKey) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"name: x\nnoise:\n  sigma: 0.5\n", "bad.yaml:3: key 'noise.sigma': unknown key"},
      {"name: x\nnoise:\n  sigma_px: lots\n", "bad.yaml:3: key 'noise.sigma_px': expects a number"},
      {"name: x\nnoise:\n  sigma_px: -0.5\n", "bad.yaml:3: key 'noise.sigma_px': must be >= 0"},
      {"name: x\nscene:\n  points_per_pair: 10.5\n",
       "bad.yaml:3: key 'scene.points_per_pair': expects an integer"},
      {"colour: red\n", "bad.yaml:1: key 'colour': unknown key"},
      {"trajectory:\n  type: boat\n",
       "bad.yaml:2: key 'trajectory.type': 'boat' is not one of: car, handheld, replay"},
      {"outliers:\n  rate: 1.2\n", "bad.yaml:2: key 'outliers.rate': must be in [0, 1]"},
      {"calibration_bias:\n  right_rotation_deg: [1, 2]\n",
       "key 'calibration_bias.right_rotation_deg': expects a list of 3"},
      {"noise:\n  covariance_px2: [[1, 0, 0], [0, 1, 0]]\n", "key 'noise.covariance_px2': expects a 3x3"},
      {"noise:\n  covariance_px2: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]\n", "must be positive semi-definite"},
      {"scene: [1, 2]\n", "bad.yaml:1: key 'scene': expects a map"},
      {"noise: {sigma_px: 0.5\n", "bad.yaml:2: not valid YAML"},
      {"trajectory:\n  type: replay\n", "key 'trajectory.poses_file': a replay trajectory needs"},
      {"name: \"e\\r\\r\"\n", "key 'name': must not contain control characters"},
      {"match_distance: {inlier_sd: -1}\n", "key 'match_distance': sds must be in [0, 486] bits"},
      {"match_distance: {enabled: maybe}\n", "key 'match_distance.enabled': expects true or false"},
      {"trajectory:\n  type: replay\n  poses_file: missing.txt\n", "missing.txt: cannot be opened"},
      {"", "the scenario is empty"},
      {"scene: {type: points}\n", "key 'scene.points_file': a points scene needs a points file"},
      {"scene: {type: street, points_file: p.csv}\n", "key 'scene.points_file': is read only by a points scene"},
      {"scene: {type: points, points_file: missing.csv}\n", "missing.csv: cannot be opened"},
      {"calibration_bias: {border_disparity_px: 500}\n", "key 'calibration_bias.border_disparity_px': must be"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf([&] { ParseScenario(c.yaml, "bad.yaml", "/nonexistent"); });
    EXPECT_NE(error.find(c.expected), std::string::npos) << "yaml:\n" << c.yaml << "error: " << error;
  }
}

TEST(SequenceFolder, SameSeedSameBytesDifferentSeedDifferentBytes) {
  sim::Scenario s = ParseScenario(EmbeddedDefaultScenarioYaml(), "embedded", "/");
  s.trajectory.frames = 4;
  const fs::path a = Scratch("seq_a"), b = Scratch("seq_b"), c = Scratch("seq_c");
  WriteSequence(sim::SequenceSimulator(s), a);
  WriteSequence(sim::SequenceSimulator(s), b);
  s.seed = 99;
  WriteSequence(sim::SequenceSimulator(s), c);
  for (const char* f :
       {"calib.txt", "poses.txt", "scenario.yaml", "matches/000001.csv", "matches/000003.csv"}) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    EXPECT_EQ(ReadText(a / f), ReadText(b / f)) << f;
  }
  EXPECT_NE(ReadText(a / "matches/000001.csv"), ReadText(c / "matches/000001.csv"));
  EXPECT_FALSE(fs::exists(a / "matches/000004.csv"));
  // The matches file reads back, and its truth columns are there.
  const MatchesTable t = ReadMatches((a / "matches/000002.csv").string());
  EXPECT_EQ(t.matches.size(), 1000u);
  EXPECT_EQ(t.inlier.size(), 1000u);
  // The resolved scenario reproduces the run.
  const sim::Scenario again = LoadScenarioFile((a / "scenario.yaml").string());
  const fs::path d = Scratch("seq_d");
  WriteSequence(sim::SequenceSimulator(again), d);
  EXPECT_EQ(ReadText(a / "matches/000003.csv"), ReadText(d / "matches/000003.csv"));
}

TEST(SequenceFolder, NeverOverwritesForeignFoldersAndLeavesNothingHalfWritten) {
  const fs::path foreign = Scratch("foreign");
  fs::create_directories(foreign);
  std::ofstream(foreign / "thesis.tex") << "precious";
  sim::Scenario s;
  s.trajectory.frames = 3;
  EXPECT_NE(ErrorOf([&] { WriteSequence(sim::SequenceSimulator(s), foreign); }).find("not an output folder"),
            std::string::npos);
  EXPECT_EQ(ReadText(foreign / "thesis.tex"), "precious");
  // A failure mid-way (pair 2 impossible) leaves neither the destination nor a staging folder behind.
  s.scene.min_depth_m = 59;
  s.scene.max_depth_m = 59.5;
  s.scene.type = sim::SceneType::kRandom;
  s.trajectory.speed_mps = 100;
  const fs::path out = Scratch("failing");
  EXPECT_THROW(WriteSequence(sim::SequenceSimulator(s), out), std::invalid_argument);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".failing.partial"), std::string::npos);
}

}  // namespace
}  // namespace noisevo::io
