#include "tools/io/points_csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "tools/io/input_error.h"

namespace noisevo::io {
namespace {

constexpr const char* kHeader = "pair,track,x,y,z,kind";

bool ParseInteger(const std::string& text, long long* value) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, *value);
  return r.ec == std::errc() && r.ptr == end;
}

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  size_t a = 0;
  while (a < s.size() && (s[a] == ' ' || s[a] == '\t')) ++a;
  return s.substr(a);
}

}  // namespace

std::vector<sim::ScenePoint> ReadScenePoints(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be opened");
  std::vector<sim::ScenePoint> points;
  std::map<std::pair<std::int64_t, int>, int> track_pair_line;  // (track, pair) -> line: one row a pair
  std::unordered_map<std::int64_t, std::pair<Eigen::Vector3d, int>> track_point;  // its point and first line
  bool have_header = false;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = Trimmed(line);
    if (!have_header) StripUtf8Bom(&line);
    if (line.empty() || line[0] == '#') continue;
    if (!have_header) {
      if (line != kHeader) throw InputError(Where(path, n, std::string("the header must be '") + kHeader + "'"));
      have_header = true;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string field; std::getline(ss, field, ',');) f.push_back(Trimmed(field));
    if (!line.empty() && line.back() == ',') f.push_back("");
    if (f.size() != 6) throw InputError(Where(path, n, "expects 6 fields (" + std::string(kHeader) + "), got " + std::to_string(f.size())));
    sim::ScenePoint p;
    long long pair = 0, track = 0;
    if (!ParseInteger(f[0], &pair) || pair < 1 || pair > 100000000)
      throw InputError(Where(path, n, "pair '" + f[0] + "' is not an integer >= 1"));
    if (!ParseInteger(f[1], &track) || track < -1)
      throw InputError(Where(path, n, "track '" + f[1] + "' is not an integer >= -1"));
    p.pair = static_cast<int>(pair);
    p.track = track;
    for (int c = 0; c < 3; ++c)
      if (!ParseDouble(f[2 + c], &p.world[c]) || !std::isfinite(p.world[c]))
        throw InputError(Where(path, n, std::string(1, "xyz"[c]) + " '" + f[2 + c] +
                                            "' is not a finite number"));
    if (f[5] == "inlier") p.kind = sim::OutlierKind::kNone;
    else if (f[5] == "uniform") p.kind = sim::OutlierKind::kUniform;
    else if (f[5] == "near_miss") p.kind = sim::OutlierKind::kNearMiss;
    else if (f[5] == "wrong_disparity") p.kind = sim::OutlierKind::kWrongDisparity;
    else throw InputError(Where(path, n, "kind '" + f[5] + "' is not one of inlier, uniform, near_miss, wrong_disparity"));
    if (p.track >= 0) {
      if (p.kind != sim::OutlierKind::kNone)
        throw InputError(Where(path, n, "an outlier row belongs to no track (track must be -1)"));
      const auto [it, fresh] = track_pair_line.emplace(std::pair{p.track, p.pair}, n);
      if (!fresh)
        throw InputError(Where(path, n, "track " + f[1] + " has a second row in pair " + f[0] + " (line " +
                                            std::to_string(it->second) + ")"));
      const auto [pt, first] = track_point.emplace(p.track, std::pair{p.world, n});
      if (!first && pt->second.first != p.world)
        throw InputError(Where(path, n, "track " + f[1] + "'s point differs from its row on line " +
                                            std::to_string(pt->second.second)));
    }
    points.push_back(p);
  }
  if (!have_header) throw InputError(path + ": empty (no header '" + std::string(kHeader) + "')");
  if (points.empty()) throw InputError(path + ": no rows");
  return points;
}

std::string FormatScenePoints(const std::vector<sim::ScenePoint>& points) {
  std::string s = std::string(kHeader) + "\n";
  char buf[64];
  const auto number = [&](double v) {  // the shortest text that reads back to the same double
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  };
  for (const sim::ScenePoint& p : points) {
    s += std::to_string(p.pair) + "," + std::to_string(p.track);
    for (int c = 0; c < 3; ++c) s += ",", number(p.world[c]);
    s += ",";
    s += p.kind == sim::OutlierKind::kNone ? "inlier" : sim::ToString(p.kind);
    s += "\n";
  }
  return s;
}

}  // namespace noisevo::io
