#include "tools/io/kitti_files.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tools/io/input_error.h"

namespace noisevo::io {

std::string Where(const std::string& file, int line, const std::string& what) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + what : file + ": " + what;
}

bool ParseDouble(std::string_view text, double* value) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size();
}

void StripUtf8Bom(std::string* header) {
  if (header->rfind("\xEF\xBB\xBF", 0) == 0) header->erase(0, 3);
}

namespace {

std::ifstream OpenOrThrow(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be opened");
  return in;
}

// Splits on white space and parses every token; false if any token is not a number.
bool ParseNumbers(const std::string& text, std::vector<double>* out) {
  std::istringstream ss(text);
  std::string token;
  out->clear();
  while (ss >> token) {
    double v;
    if (!ParseDouble(token, &v)) return false;
    out->push_back(v);
  }
  return true;
}

std::string Format12(const double* v) {
  std::string s;
  char buf[32];
  for (int i = 0; i < 12; ++i) {
    std::snprintf(buf, sizeof buf, i ? " %.12e" : "%.12e", v[i]);
    s += buf;
  }
  return s;
}

}  // namespace

StereoRig ReadCalib(const std::string& path) {
  std::ifstream in = OpenOrThrow(path);
  std::vector<double> p0, p1;
  int p0_line = 0, p1_line = 0;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon);
    if (key != "P0" && key != "P1") continue;
    std::vector<double> values;
    if (!ParseNumbers(line.substr(colon + 1), &values) || values.size() != 12)
      throw InputError(Where(path, n, key + " must be followed by 12 numbers"));
    for (double v : values)
      if (!std::isfinite(v)) throw InputError(Where(path, n, key + " has a value that is not finite"));
    const int first_line = key == "P0" ? p0_line : p1_line;
    if (first_line > 0)
      throw InputError(Where(path, n, key + " is given twice (first on line " + std::to_string(first_line) + ")"));
    (key == "P0" ? p0 : p1) = values;
    (key == "P0" ? p0_line : p1_line) = n;
  }
  if (p0.empty()) throw InputError(Where(path, 0, "no P0: row (the left camera's 3x4 projection)"));
  if (p1.empty()) throw InputError(Where(path, 0, "no P1: row (the right camera's 3x4 projection)"));
  StereoRig rig;
  rig.f = p0[0];
  rig.cx = p0[2];
  rig.cy = p0[6];
  if (!(rig.f > 0)) throw InputError(Where(path, p0_line, "P0 focal length must be positive"));
  if (std::abs(p0[5] - p0[0]) > 1e-6 * p0[0])
    throw InputError(Where(path, p0_line, "P0 has fx != fy; a rectified rig with square pixels is expected"));
  if (!(p1[0] > 0)) throw InputError(Where(path, p1_line, "P1 focal length must be positive"));
  rig.baseline = -p1[3] / p1[0];
  if (!(rig.baseline > 0))
    throw InputError(Where(
        path, p1_line,
        "P1[0,3] must be -f*B with a positive baseline B (got B = " + std::to_string(rig.baseline) + ")"));
  // The image size is taken as twice the principal point; bounded first, so the cast below is defined.
  if (!(rig.cx > 0 && rig.cx < 1e6 && rig.cy > 0 && rig.cy < 1e6))
    throw InputError(Where(path, p0_line, "P0 principal point must lie in (0, 1e6) px"));
  rig.width = std::max(1, static_cast<int>(std::lround(2 * rig.cx)));
  rig.height = std::max(1, static_cast<int>(std::lround(2 * rig.cy)));
  return rig;
}

std::string FormatCalib(const StereoRig& rig) {
  const double p0[12] = {rig.f, 0, rig.cx, 0, 0, rig.f, rig.cy, 0, 0, 0, 1, 0};
  const double p1[12] = {rig.f, 0, rig.cx, -rig.f * rig.baseline, 0, rig.f, rig.cy, 0, 0, 0, 1, 0};
  return "P0: " + Format12(p0) + "\nP1: " + Format12(p1) + "\n";
}

std::vector<Rigid3> ReadPoses(const std::string& path) {
  std::ifstream in = OpenOrThrow(path);
  std::vector<Rigid3> poses;
  std::string line;
  std::vector<double> v;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!ParseNumbers(line, &v) || v.size() != 12)
      throw InputError(Where(path, n, "a pose line must hold 12 numbers (row-major 3x4 [R|t])"));
    Matrix34d Rt;
    for (int i = 0; i < 12; ++i) Rt(i / 4, i % 4) = v[i];
    if (!Rt.allFinite()) throw InputError(Where(path, n, "pose has a value that is not finite"));
    const Eigen::Matrix3d R = Rt.leftCols<3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
      throw InputError(Where(path, n, "the 3x3 part of the pose is not a rotation"));
    poses.push_back(Rigid3::FromMatrix34(Rt));
  }
  return poses;
}

std::string FormatPoses(const std::vector<Rigid3>& world_from_cam) {
  std::string s;
  for (const Rigid3& T : world_from_cam) {
    const Matrix34d Rt = T.ToMatrix34();
    double v[12];
    for (int i = 0; i < 12; ++i) v[i] = Rt(i / 4, i % 4);
    s += Format12(v) + "\n";
  }
  return s;
}

}  // namespace noisevo::io
