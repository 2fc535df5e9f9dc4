#include "tools/frontend/euroc_dataset.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "estimators/geometry/so3.h"
#include "tools/io/input_error.h"

namespace noisevo::frontend {
namespace fs = std::filesystem;
namespace {

// sensor.yaml starts with OpenCV's "%YAML:1.0" directive, which is not YAML 1.x: dropped before parsing.
YAML::Node LoadSensorYaml(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path.string() + ": cannot open (EuRoC sensor.yaml)");
  std::stringstream text;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.rfind("%YAML", 0) == 0) line.clear();
    first = false;
    text << line << '\n';
  }
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw io::InputError(path.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw io::InputError(path.string() + ": expected a map of keys (EuRoC sensor.yaml)");
  // yaml-cpp keeps a repeated key and operator[] reads the first: refused, as everywhere in noisevo.
  std::vector<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw io::InputError(path.string() + ":" + std::to_string(kv.first.Mark().line + 1) + ": key '" + key +
                           "' given twice");
    seen.push_back(key);
  }
  return root;
}

std::vector<double> Numbers(const YAML::Node& node, size_t count, const fs::path& path, const char* key) {
  std::vector<double> v;
  try {
    if (node && node.IsSequence())
      for (const auto& x : node) v.push_back(x.as<double>());
  } catch (const YAML::Exception&) {
    v.clear();
  }
  if (v.size() != count)
    throw io::InputError(path.string() + ": key '" + key + "': expected " + std::to_string(count) + " numbers");
  for (double x : v)
    if (!std::isfinite(x)) throw io::InputError(path.string() + ": key '" + key + "': not finite");
  return v;
}

EurocCamera CameraFromYaml(const YAML::Node& y, const fs::path& path) {
  if (y["camera_model"] && y["camera_model"].as<std::string>("") != "pinhole")
    throw io::InputError(path.string() + ": key 'camera_model': only pinhole is supported");
  if (y["distortion_model"] && y["distortion_model"].as<std::string>("") != "radial-tangential")
    throw io::InputError(path.string() + ": key 'distortion_model': only radial-tangential is supported");
  EurocCamera c;
  const auto k = Numbers(y["intrinsics"], 4, path, "intrinsics");
  c.fu = k[0], c.fv = k[1], c.cu = k[2], c.cv = k[3];
  if (!(c.fu > 0 && c.fv > 0)) throw io::InputError(path.string() + ": key 'intrinsics': focal lengths must be > 0");
  const auto d = Numbers(y["distortion_coefficients"], 4, path, "distortion_coefficients");
  c.k1 = d[0], c.k2 = d[1], c.p1 = d[2], c.p2 = d[3];
  const auto res = Numbers(y["resolution"], 2, path, "resolution");
  // Range-checked before the cast (a double beyond int's range is undefined behaviour there).
  for (double r : res)
    if (!(r >= 1 && r <= 100000 && r == std::floor(r)))
      throw io::InputError(path.string() + ": key 'resolution': two whole numbers of px in [1, 100000]");
  c.width = static_cast<int>(res[0]), c.height = static_cast<int>(res[1]);
  // Found by fuzzing: a T_BS that is a scalar or a list made operator[] throw yaml-cpp's BadSubscript.
  const YAML::Node t_bs = y["T_BS"];
  if (t_bs && !t_bs.IsMap()) throw io::InputError(path.string() + ": key 'T_BS': expected a map with 'data'");
  const auto t = Numbers(t_bs ? t_bs["data"] : YAML::Node(), 16, path, "T_BS.data");
  for (int i = 0; i < 16; ++i) c.body_from_camera(i / 4, i % 4) = t[static_cast<size_t>(i)];
  return c;
}

}  // namespace

EurocCamera ReadEurocCamera(const std::string& dir_text) {
  const fs::path path = fs::path(dir_text) / "sensor.yaml";
  const YAML::Node y = LoadSensorYaml(path);
  try {
    return CameraFromYaml(y, path);
  } catch (const YAML::Exception& e) {
    // Any conversion not caught where it is made is still the file's fault: exit 2 naming it.
    throw io::InputError(path.string() + ":" + std::to_string(e.mark.line + 1) + ": not a EuRoC sensor.yaml: " + e.msg);
  }
}

namespace {

// data.csv: "#timestamp [ns],filename" then one line a frame.
std::map<std::int64_t, std::string> ReadFrames(const fs::path& dir) {
  const fs::path path = dir / "data.csv";
  std::ifstream in(path);
  if (!in) throw io::InputError(path.string() + ": cannot open (EuRoC data.csv)");
  std::map<std::int64_t, std::string> frames;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const size_t comma = line.find(',');
    std::int64_t t = 0;
    size_t used = 0;
    try {
      t = std::stoll(line.substr(0, comma), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (comma == std::string::npos || used != comma || comma + 1 >= line.size())
      throw io::InputError(io::Where(path.string(), n, "expected 'timestamp_ns,filename'"));
    const fs::path image = dir / "data" / line.substr(comma + 1);
    if (!fs::exists(image)) throw io::InputError(io::Where(path.string(), n, image.string() + ": no such image"));
    if (!frames.emplace(t, image.string()).second)
      throw io::InputError(io::Where(path.string(), n, "timestamp " + std::to_string(t) + " appears twice"));
  }
  return frames;
}

cv::Mat Camera(const EurocCamera& c) { return (cv::Mat_<double>(3, 3) << c.fu, 0, c.cu, 0, c.fv, c.cv, 0, 0, 1); }

}  // namespace

EurocSequence OpenEurocSequence(const std::string& root_text) {
  fs::path root = root_text;
  if (root.filename() == "mav0" || (!fs::exists(root / "mav0") && fs::exists(root / "cam0"))) root = root.parent_path();
  const fs::path mav0 = root / "mav0";
  for (const char* cam : {"cam0", "cam1"})
    if (!fs::is_directory(mav0 / cam)) throw io::InputError((mav0 / cam).string() + ": missing (EuRoC ASL layout)");
  EurocSequence s;
  s.root = root.string();
  s.cam0 = ReadEurocCamera((mav0 / "cam0").string());
  s.cam1 = ReadEurocCamera((mav0 / "cam1").string());
  if (s.cam0.width != s.cam1.width || s.cam0.height != s.cam1.height)
    throw io::InputError((mav0 / "cam1" / "sensor.yaml").string() + ": resolution differs from cam0's");
  const auto f0 = ReadFrames(mav0 / "cam0"), f1 = ReadFrames(mav0 / "cam1");
  for (const auto& [t, path] : f0) {
    const auto it = f1.find(t);
    if (it == f1.end()) continue;  // a frame only one camera has is not a stereo pair
    s.times_ns.push_back(t);
    s.left.push_back(path);
    s.right.push_back(it->second);
  }
  if (s.left.size() < 2) throw io::InputError((mav0 / "cam0" / "data.csv").string() + ": fewer than 2 stereo pairs");
  return s;
}

CalibrationError ParseCalibrationError(const std::string& text) {
  CalibrationError e;
  if (text.empty() || text == "none") return e;
  std::stringstream in(text);
  std::string item;
  std::vector<std::string> seen;
  while (std::getline(in, item, ',')) {
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw io::InputError("--inject: key '" + key + "' given twice in '" + text + "'");
    seen.push_back(key);
    double v = 0;
    const sim::CalibrationErrorKey* found = nullptr;
    std::string names;
    for (const sim::CalibrationErrorKey& k : sim::kCalibrationErrorKeys) {
      if (key == k.name) found = &k;
      names += (names.empty() ? "" : ", ") + std::string(k.name);
    }
    if (!found) throw io::InputError("--inject: unknown key '" + key + "' (expected " + names + ")");
    if (eq == std::string::npos || !io::ParseDouble(item.substr(eq + 1), &v) || !std::isfinite(v))
      throw io::InputError("--inject: key '" + key + "': expected a finite number, got '" + item + "'");
    e.*(found->field) = v;
  }
  // Ranges of a calibration error that a rectification can still use (docs/real-data.md).
  if (!(e.baseline_rel > -0.5 && e.baseline_rel <= 1)) throw io::InputError("--inject: key 'baseline_rel' must be in (-0.5, 1]");
  if (!(std::abs(e.k1) <= 1)) throw io::InputError("--inject: key 'k1' must be in [-1, 1]");
  if (!(std::abs(e.k1_left) <= 1)) throw io::InputError("--inject: key 'k1_left' must be in [-1, 1]");
  if (!(std::abs(e.k1_right) <= 1)) throw io::InputError("--inject: key 'k1_right' must be in [-1, 1]");
  for (const double* deg : {&e.pitch_deg, &e.yaw_deg, &e.roll_deg})
    if (!(std::abs(*deg) <= 10)) throw io::InputError("--inject: the rotation keys (pitch_deg, yaw_deg, roll_deg) must be in [-10, 10] deg");
  if (!(std::abs(e.cx_px) <= 100 && std::abs(e.cy_px) <= 100))
    throw io::InputError("--inject: keys 'cx_px', 'cy_px' must be in [-100, 100] px");
  return e;
}

EurocRectifier::EurocRectifier(const EurocSequence& s, const CalibrationError& error,
                               const EurocRectifier* intrinsics_of) {
  EurocCamera cams[2] = {s.cam0, s.cam1};
  for (auto& c : cams) c.k1 += error.k1;
  cams[0].k1 += error.k1_left;
  cams[1].k1 += error.k1_right;
  cams[1].cu += error.cx_px;
  cams[1].cv += error.cy_px;
  // cam1_from_cam0 = inv(T_B_S1) T_B_S0, then the injected turn of cam1 about its own axes.
  const Eigen::Matrix4d cam1_from_cam0 = s.cam1.body_from_camera.inverse() * s.cam0.body_from_camera;
  const Eigen::Vector3d turn_deg(error.pitch_deg, error.yaw_deg, error.roll_deg);
  const Eigen::Matrix3d turn = ExpSO3(turn_deg * (M_PI / 180.0));
  const Eigen::Matrix3d R = turn * cam1_from_cam0.topLeftCorner<3, 3>();
  const Eigen::Vector3d T = turn * cam1_from_cam0.topRightCorner<3, 1>() * (1.0 + error.baseline_rel);
  cv::Mat Rcv, Tcv;
  cv::eigen2cv(R, Rcv);
  cv::eigen2cv(T, Tcv);
  const cv::Size size(s.cam0.width, s.cam0.height);
  for (int i = 0; i < 2; ++i) {
    K_[i] = Camera(cams[i]);
    D_[i] = (cv::Mat_<double>(1, 4) << cams[i].k1, cams[i].k2, cams[i].p1, cams[i].p2);
  }
  cv::Mat Q;
  cv::stereoRectify(K_[0], D_[0], K_[1], D_[1], size, Rcv, Tcv, R_[0], R_[1], P_[0], P_[1], Q,
                    cv::CALIB_ZERO_DISPARITY, 0.0, size);
  if (intrinsics_of) {
    const double scale = intrinsics_of->P_[0].at<double>(0, 0) / P_[0].at<double>(0, 0);
    for (int i = 0; i < 2; ++i) {
      const double tx = P_[i].at<double>(0, 3) * scale;  // -f B: the baseline stays the injected one
      P_[i] = intrinsics_of->P_[i].clone();
      P_[i].at<double>(0, 3) = tx;
    }
  }
  for (int i = 0; i < 2; ++i)
    cv::initUndistortRectifyMap(K_[i], D_[i], R_[i], P_[i], size, CV_32FC1, map_x_[i], map_y_[i]);
  rig_.f = P_[0].at<double>(0, 0);
  rig_.cx = P_[0].at<double>(0, 2);
  rig_.cy = P_[0].at<double>(1, 2);
  rig_.baseline = -P_[1].at<double>(0, 3) / P_[1].at<double>(0, 0);
  rig_.width = size.width;
  rig_.height = size.height;
}

void EurocRectifier::Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right, cv::Mat* left, cv::Mat* right) const {
  cv::remap(raw_left, *left, map_x_[0], map_y_[0], cv::INTER_LINEAR);
  cv::remap(raw_right, *right, map_x_[1], map_y_[1], cv::INTER_LINEAR);
}

cv::Point2d EurocRectifier::RawFromRectified(const cv::Point2d& p, bool left) const {
  const int i = left ? 0 : 1;
  const int x0 = std::clamp(static_cast<int>(std::floor(p.x)), 0, map_x_[i].cols - 2);
  const int y0 = std::clamp(static_cast<int>(std::floor(p.y)), 0, map_x_[i].rows - 2);
  const double ax = p.x - x0, ay = p.y - y0;
  auto bilinear = [&](const cv::Mat& m) {
    return (1 - ay) * ((1 - ax) * m.at<float>(y0, x0) + ax * m.at<float>(y0, x0 + 1)) +
           ay * ((1 - ax) * m.at<float>(y0 + 1, x0) + ax * m.at<float>(y0 + 1, x0 + 1));
  };
  return {bilinear(map_x_[i]), bilinear(map_y_[i])};
}

cv::Point2d EurocRectifier::RectifiedFromRaw(const cv::Point2d& p, bool left) const {
  const int i = left ? 0 : 1;
  std::vector<cv::Point2d> in = {p}, out;
  cv::undistortPoints(in, out, K_[i], D_[i], R_[i], P_[i],
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
  return out[0];
}

}  // namespace noisevo::frontend
