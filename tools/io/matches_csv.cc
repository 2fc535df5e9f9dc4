#include "tools/io/matches_csv.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <unordered_map>

#include "tools/io/input_error.h"

namespace noisevo::io {
namespace {

std::vector<std::string_view> SplitCsv(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '"'))
    s.remove_suffix(1);
  return std::string(s);
}

constexpr std::array<const char*, 6> kRequired = {"ul_prev", "ur_prev", "v_prev", "ul", "ur", "v"};

}  // namespace

MatchesTable ReadMatches(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be opened");
  MatchesTable table;
  std::array<int, 6> column{};
  column.fill(-1);
  int inlier_col = -1, id_col = -1, distance_col = -1, track_col = -1;
  std::unordered_map<std::int64_t, int> track_line;  // a feature is matched once per pair: one row per track
  size_t num_fields = 0;
  bool have_header = false;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto fields = SplitCsv(line);
    if (!have_header) {
      std::vector<std::string> seen;
      for (size_t i = 0; i < fields.size(); ++i) {
        std::string name = Trim(fields[i]);
        if (i == 0) StripUtf8Bom(&name);
        // A repeated name is refused, whether or not the reader uses it: which copy is meant cannot be known.
        if (!name.empty() && std::find(seen.begin(), seen.end(), name) != seen.end())
          throw InputError(Where(path, n, "header names column '" + name + "' twice"));
        seen.push_back(name);
        for (size_t r = 0; r < kRequired.size(); ++r)
          if (name == kRequired[r]) column[r] = static_cast<int>(i);
        if (name == "inlier") inlier_col = static_cast<int>(i);
        if (name == "id") id_col = static_cast<int>(i);
        if (name == "distance") distance_col = static_cast<int>(i);
        if (name == "track") track_col = static_cast<int>(i);
      }
      for (size_t r = 0; r < kRequired.size(); ++r)
        if (column[r] < 0)
          throw InputError(Where(path, n,
                                 std::string("header has no '") + kRequired[r] +
                                     "' column (required: ul_prev,ur_prev,v_prev,ul,ur,v)"));
      num_fields = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != num_fields)
      throw InputError(Where(path, n,
                             "row has " + std::to_string(fields.size()) + " fields, the header has " +
                                 std::to_string(num_fields)));
    double v[6];
    for (size_t r = 0; r < kRequired.size(); ++r)
      if (!ParseDouble(fields[column[r]], &v[r]))
        throw InputError(Where(path, n, std::string("column '") + kRequired[r] + "' is not a number"));
    StereoMatch m;
    m.prev = {v[0], v[1], v[2]};
    m.curr = {v[3], v[4], v[5]};
    table.matches.push_back(m);
    if (distance_col >= 0) {  // optional: an empty field is an unknown distance
      const std::string text = Trim(fields[distance_col]);
      double d = std::numeric_limits<double>::quiet_NaN();
      if (!text.empty() && text != "nan" &&
          (!ParseDouble(fields[distance_col], &d) || !(d >= 0) || !std::isfinite(d)))
        throw InputError(Where(path, n, "column 'distance' must be a number >= 0 (or empty: unknown)"));
      table.matches.back().distance = d;
    }
    if (inlier_col >= 0) {
      const std::string flag = Trim(fields[inlier_col]);
      if (flag != "0" && flag != "1") throw InputError(Where(path, n, "column 'inlier' must be 0 or 1"));
      table.inlier.push_back(flag == "1");
    }
    if (id_col >= 0) {
      double id;
      // Range-checked before the cast: a double outside long's range (1e308, inf, nan) is undefined
      // behaviour.
      if (!ParseDouble(fields[id_col], &id) || !(std::abs(id) <= 9007199254740992.0) || id != std::floor(id))
        throw InputError(Where(path, n, "column 'id' must be an integer in [-2^53, 2^53]"));
      table.id.push_back(static_cast<long>(id));
    }
    if (track_col >= 0) {
      double track;
      if (!ParseDouble(fields[track_col], &track) || !(track >= -1 && track <= 9007199254740992.0) ||
          track != std::floor(track))
        throw InputError(Where(path, n, "column 'track' must be an integer in [-1, 2^53] (-1: no track)"));
      table.track.push_back(static_cast<std::int64_t>(track));
      table.matches.back().track = table.track.back();
      if (track >= 0) {
        const auto [it, fresh] = track_line.emplace(table.track.back(), n);
        if (!fresh)
          throw InputError(Where(path, n,
                                 "track " + std::to_string(table.track.back()) + " is also on line " +
                                     std::to_string(it->second) +
                                     " (a feature is matched once per pair: one row per track)"));
      }
    }
  }
  if (!have_header)
    throw InputError(Where(path, 0, "no header row (required: ul_prev,ur_prev,v_prev,ul,ur,v)"));
  return table;
}

std::string FormatSimulatedMatches(const sim::SimulatedPair& pair) {
  std::string s =
      "id,ul_prev,ur_prev,v_prev,ul,ur,v,inlier,kind,ul_prev_clean,ur_prev_clean,v_prev_clean,ul_clean,ur_"
      "clean,"
      "v_clean,x_prev,y_prev,z_prev,distance,track\n";
  s.reserve(s.size() + pair.matches.size() * 240);
  char buf[512];
  for (size_t i = 0; i < pair.matches.size(); ++i) {
    const StereoMatch& m = pair.matches[i];
    const sim::MatchTruth& t = pair.truth[i];
    std::snprintf(buf, sizeof buf,
                  "%zu,%.10f,%.10f,%.10f,%.10f,%.10f,%.10f,%d,%s,%.10f,%.10f,%.10f,%.10f,%.10f,%.10f,%.10f,%."
                  "10f,%.10f,%s,%lld\n",
                  i, m.prev.x(), m.prev.y(), m.prev.z(), m.curr.x(), m.curr.y(), m.curr.z(), t.inlier ? 1 : 0,
                  sim::ToString(t.kind), t.clean_prev.x(), t.clean_prev.y(), t.clean_prev.z(),
                  t.clean_curr.x(), t.clean_curr.y(), t.clean_curr.z(), t.point_prev.x(), t.point_prev.y(),
                  t.point_prev.z(),
                  std::isfinite(m.distance) ? std::to_string(static_cast<int>(m.distance)).c_str() : "",
                  static_cast<long long>(t.track));
    s += buf;
  }
  return s;
}

}  // namespace noisevo::io
