#include "tools/io/scenario_yaml.h"

#include <charconv>
#include <type_traits>
#include <variant>
#include <vector>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/points_csv.h"

namespace noisevo::io {
namespace fs = std::filesystem;
namespace {

// Walks one YAML map, recording where each key was, and converting values with errors that name file, line
// and key.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& key, const std::string& what) const {
    const int line = at.IsDefined() && at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw InputError(Where(source_, line, "key '" + key + "': " + what));
  }

  // Rejects keys not in `allowed`; `section` is null for the top level.
  void CheckKeys(const YAML::Node& map, const std::string& prefix, const std::vector<std::string_view>& allowed) {
    if (!map.IsMap()) Fail(map, prefix.empty() ? "(top level)" : prefix, "expects a map of keys");
    std::vector<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      // yaml-cpp keeps repeated keys, and the later one would silently win: refuse it.
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) Fail(kv.first, full, "given twice");
      seen.push_back(key);
      bool known = false;
      for (auto a : allowed) known |= (a == key);
      if (!known) {
        std::string list;
        for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(kv.first, full, "unknown key (allowed here: " + list + ")");
      }
      lines_[full] = kv.first.Mark().line + 1;
    }
  }

  template <typename T>
  void Get(const YAML::Node& map, const std::string& prefix, const char* key, T* out, const char* type_name) {
    const YAML::Node v = map[key];
    if (!v.IsDefined()) return;
    const std::string full = prefix + "." + key;
    if (!v.IsScalar()) Fail(v, full, std::string("expects ") + type_name);
    try {
      *out = v.as<T>();
    } catch (const YAML::Exception&) {
      Fail(v, full, std::string("expects ") + type_name + ", got '" + v.Scalar() + "'");
    }
  }
  void Number(const YAML::Node& m, const std::string& p, const char* k, double* out) {
    Get(m, p, k, out, "a number");
  }
  void Integer(const YAML::Node& m, const std::string& p, const char* k, int* out) {
    Get(m, p, k, out, "an integer");
  }
  void Bool(const YAML::Node& m, const std::string& p, const char* k, bool* out) {
    Get(m, p, k, out, "true or false");
  }
  void Text(const YAML::Node& m, const std::string& p, const char* k, std::string* out) {
    Get(m, p, k, out, "a string");
    // Found by fuzzing: carriage returns inside a plain scalar were kept, written back, and read back one
    // fewer each time. A name, description or path has no use for control characters: refuse them.
    for (unsigned char c : *out)
      if (c < 0x20 || c == 0x7f)
        Fail(m[k], p.empty() ? std::string(k) : p + "." + k, "must not contain control characters");
  }

  void Numbers(const YAML::Node& map, const std::string& prefix, const char* key, double* out, int n) {
    const YAML::Node v = map[key];
    if (!v.IsDefined()) return;
    const std::string full = prefix + "." + key;
    const std::string expect = "expects a list of " + std::to_string(n) + " numbers";
    if (!v.IsSequence() || static_cast<int>(v.size()) != n) Fail(v, full, expect);
    for (int i = 0; i < n; ++i) {
      try {
        out[i] = v[i].as<double>();
      } catch (const YAML::Exception&) {
        Fail(v, full, expect);
      }
    }
  }
  void Vector3(const YAML::Node& m, const std::string& p, const char* k, Eigen::Vector3d* out) {
    Numbers(m, p, k, out->data(), 3);
  }

  // An enum by its scenario-file name (the EnumNameTable beside it in sim/scenario.h).
  template <NamedEnum E>
  void Enum(const YAML::Node& map, const std::string& prefix, const char* key, E* out) {
    std::string text;
    Text(map, prefix, key, &text);
    if (text.empty()) return;
    if (!ParseEnum(text, out))
      Fail(map[key], prefix + "." + key, "'" + text + "' is not one of: " + EnumNames<E>(", "));
  }

  int LineOf(const std::string& key) const {
    for (std::string k = key;; k = k.substr(0, k.rfind('.'))) {
      auto it = lines_.find(k);
      if (it != lines_.end()) return it->second;
      if (k.find('.') == std::string::npos) return 0;
    }
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::map<std::string, int> lines_;
};

std::string Num(double v) {
  char buf[64];
  const auto res =
      std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back to the same double
  return std::string(buf, res.ptr);
}

void EmitVector(YAML::Emitter& e, const double* v, int n) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) e << Num(v[i]);
  e << YAML::EndSeq;
}

// A scalar field of a section: its key and its member. A section's table is the one list its reading, its
// writing (in table order) and its allowed keys come from.
template <typename S, typename... Enums>
struct Field {
  const char* key;
  std::variant<double S::*, int S::*, bool S::*, Enums S::*...> member;
};

template <typename S, typename... E, size_t N>
void ReadFields(Reader& r, const YAML::Node& n, const std::string& p, const Field<S, E...> (&fields)[N], S* s) {
  for (const auto& f : fields)
    std::visit(
        [&](auto m) {
          using T = std::remove_reference_t<decltype(s->*m)>;
          if constexpr (std::is_same_v<T, double>) r.Number(n, p, f.key, &(s->*m));
          else if constexpr (std::is_same_v<T, int>) r.Integer(n, p, f.key, &(s->*m));
          else if constexpr (std::is_same_v<T, bool>) r.Bool(n, p, f.key, &(s->*m));
          else r.Enum(n, p, f.key, &(s->*m));
        },
        f.member);
}

template <typename S, typename... E, size_t N>
void EmitFields(YAML::Emitter& e, const Field<S, E...> (&fields)[N], const S& s) {
  for (const auto& f : fields) {
    e << YAML::Key << f.key << YAML::Value;
    std::visit(
        [&](auto m) {
          using T = std::remove_cv_t<std::remove_reference_t<decltype(s.*m)>>;
          if constexpr (std::is_same_v<T, double>) e << Num(s.*m);
          else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, bool>) e << s.*m;
          else e << noisevo::ToString(s.*m);
        },
        f.member);
  }
}

// The allowed keys of a section: its tables' and the ones read by hand.
template <typename... Tables>
std::vector<std::string_view> KeysOf(std::initializer_list<std::string_view> extra, const Tables&... tables) {
  std::vector<std::string_view> keys(extra);
  (([&] {
     for (const auto& f : tables) keys.push_back(f.key);
   }()),
   ...);
  return keys;
}

using sim::CameraBias, sim::CalibrationBias, sim::TrajectoryOptions, sim::SceneOptions, sim::NoiseOptions,
    sim::OutlierOptions, sim::MatchDistanceOptions, sim::TrackOptions;

const Field<StereoRig> kRigFields[] = {{"f", &StereoRig::f},           {"cx", &StereoRig::cx},
                                       {"cy", &StereoRig::cy},         {"baseline_m", &StereoRig::baseline},
                                       {"width", &StereoRig::width},   {"height", &StereoRig::height}};
const Field<CalibrationBias> kBiasFields[] = {
    {"focal_px", &CalibrationBias::focal_px},     {"cx_px", &CalibrationBias::cx_px},
    {"cy_px", &CalibrationBias::cy_px},           {"baseline_m", &CalibrationBias::baseline_m},
    {"k1", &CalibrationBias::k1},                 {"k2", &CalibrationBias::k2}};
const Field<CameraBias> kCameraBiasFields[] = {{"focal_px", &CameraBias::focal_px}, {"cx_px", &CameraBias::cx_px},
                                               {"cy_px", &CameraBias::cy_px},       {"k1", &CameraBias::k1},
                                               {"k2", &CameraBias::k2}};
const Field<TrajectoryOptions, sim::TrajectoryType> kTrajectoryFields[] = {
    {"type", &TrajectoryOptions::type},
    {"frames", &TrajectoryOptions::frames},
    {"frame_rate_hz", &TrajectoryOptions::frame_rate_hz},
    {"speed_mps", &TrajectoryOptions::speed_mps},
    {"yaw_rate_mean_deg_s", &TrajectoryOptions::yaw_rate_mean_deg_s},
    {"yaw_rate_amplitude_deg_s", &TrajectoryOptions::yaw_rate_amplitude_deg_s},
    {"yaw_period_s", &TrajectoryOptions::yaw_period_s},
    {"pitch_jitter_deg", &TrajectoryOptions::pitch_jitter_deg},
    {"roll_jitter_deg", &TrajectoryOptions::roll_jitter_deg},
    {"step_m", &TrajectoryOptions::step_m},
    {"rot_step_deg", &TrajectoryOptions::rot_step_deg}};
const Field<SceneOptions, sim::SceneType, sim::DepthDistribution> kSceneFields[] = {
    {"type", &SceneOptions::type},
    {"points_per_pair", &SceneOptions::points_per_pair},
    {"min_depth_m", &SceneOptions::min_depth_m},
    {"max_depth_m", &SceneOptions::max_depth_m},
    {"depth_distribution", &SceneOptions::depth_distribution},
    {"camera_height_m", &SceneOptions::camera_height_m},
    {"left_facade_m", &SceneOptions::left_facade_m},
    {"right_facade_m", &SceneOptions::right_facade_m},
    {"facade_height_m", &SceneOptions::facade_height_m}};
// The noise's fields before and after its optional covariance_px2 (written between them).
const Field<NoiseOptions, sim::NoiseDistribution> kNoiseHead[] = {{"distribution", &NoiseOptions::distribution},
                                                                  {"sigma_px", &NoiseOptions::sigma_px}};
const Field<NoiseOptions> kNoiseTail[] = {{"student_t_dof", &NoiseOptions::student_t_dof},
                                          {"mixture_fraction", &NoiseOptions::mixture_fraction},
                                          {"mixture_factor", &NoiseOptions::mixture_factor},
                                          {"radial_gain", &NoiseOptions::radial_gain},
                                          {"episode_probability", &NoiseOptions::episode_probability},
                                          {"episode_factor", &NoiseOptions::episode_factor}};
const Field<OutlierOptions> kOutlierWeights[] = {{"uniform", &OutlierOptions::weight_uniform},
                                                 {"near_miss", &OutlierOptions::weight_near_miss},
                                                 {"wrong_disparity", &OutlierOptions::weight_wrong_disparity},
                                                 {"cluster", &OutlierOptions::weight_cluster}};
const Field<OutlierOptions> kOutlierTail[] = {{"cluster_rotation_deg", &OutlierOptions::cluster_rotation_deg},
                                              {"cluster_radius_px", &OutlierOptions::cluster_radius_px}};
const Field<MatchDistanceOptions> kMatchDistanceFields[] = {{"enabled", &MatchDistanceOptions::enabled},
                                                            {"inlier_mean", &MatchDistanceOptions::inlier_mean},
                                                            {"inlier_sd", &MatchDistanceOptions::inlier_sd},
                                                            {"outlier_mean", &MatchDistanceOptions::outlier_mean},
                                                            {"outlier_sd", &MatchDistanceOptions::outlier_sd}};
const Field<TrackOptions> kTrackFields[] = {{"enabled", &TrackOptions::enabled},
                                            {"mean_length", &TrackOptions::mean_length}};

// The canonical path (symlinks resolved) when the file exists, so the resolved scenario reads back to itself;
// a path that does not resolve is kept as given, and its reader names it. (weakly_canonical is not idempotent:
// below a missing directory it normalises "a/../b" lexically and stops resolving symlinks.)
std::string ResolvedPath(const std::string& given, const fs::path& base_dir) {
  fs::path file = given;
  if (file.is_relative()) file = base_dir / file;
  std::error_code ec;
  const fs::path canonical = fs::canonical(file, ec);
  return ec ? file.string() : canonical.string();
}

void ReadRig(Reader& r, const YAML::Node& n, StereoRig* rig) {
  r.CheckKeys(n, "rig", KeysOf({"preset"}, kRigFields));
  std::string preset;
  r.Text(n, "rig", "preset", &preset);
  if (preset == "kitti")
    *rig = KittiRig();
  else if (preset == "tsukuba")
    *rig = TsukubaRig();
  else if (!preset.empty() && preset != "custom")
    r.Fail(n["preset"], "rig.preset", "must be kitti, tsukuba or custom");
  ReadFields(r, n, "rig", kRigFields, rig);
}

void ReadBias(Reader& r, const YAML::Node& n, CalibrationBias* b) {
  const std::string p = "calibration_bias";
  r.CheckKeys(n, p, KeysOf({"border_disparity_px", "right_rotation_deg", "left", "right"}, kBiasFields));
  ReadFields(r, n, p, kBiasFields, b);
  r.Number(n, p, "border_disparity_px", &b->border_disparity_px);
  r.Vector3(n, p, "right_rotation_deg", &b->right_rotation_deg);
  for (const auto& [key, camera] : {std::pair<const char*, CameraBias*>{"left", &b->left}, {"right", &b->right}}) {
    if (!n[key]) continue;
    const std::string q = p + "." + key;
    r.CheckKeys(n[key], q, KeysOf({}, kCameraBiasFields));
    ReadFields(r, n[key], q, kCameraBiasFields, camera);
  }
}

void ReadTrajectory(Reader& r, const YAML::Node& n, const fs::path& base_dir, sim::TrajectoryOptions* t) {
  const std::string p = "trajectory";
  // poses_file, first_frame, last_frame: a replay's, written only for one (last_frame from frames).
  r.CheckKeys(n, p, KeysOf({"poses_file", "first_frame", "last_frame"}, kTrajectoryFields));
  ReadFields(r, n, p, kTrajectoryFields, t);
  r.Text(n, p, "poses_file", &t->poses_file);
  r.Integer(n, p, "first_frame", &t->first_frame);
  r.Integer(n, p, "last_frame", &t->last_frame);
  if (t->type == sim::TrajectoryType::kReplay) {
    if (t->poses_file.empty())
      r.Fail(n, "trajectory.poses_file", "a replay trajectory needs a KITTI poses file");
    t->poses_file = ResolvedPath(t->poses_file, base_dir);
    t->replay_world_from_cam = ReadPoses(t->poses_file);  // its own errors name the poses file and line
    const int n_poses = static_cast<int>(t->replay_world_from_cam.size());
    const int last = t->last_frame < 0 ? n_poses - 1 : t->last_frame;
    if (t->first_frame < 0 || last >= n_poses || last <= t->first_frame)
      r.Fail(n["first_frame"].IsDefined() ? n["first_frame"] : n["last_frame"], "trajectory.first_frame",
             "frame range [" + std::to_string(t->first_frame) + ", " + std::to_string(last) +
                 "] must hold >= 2 of the " + std::to_string(n_poses) + " poses in " + t->poses_file);
    t->frames = last - t->first_frame + 1;
  }
}

void ReadScene(Reader& r, const YAML::Node& n, const fs::path& base_dir, SceneOptions* s) {
  r.CheckKeys(n, "scene", KeysOf({"points_file"}, kSceneFields));
  ReadFields(r, n, "scene", kSceneFields, s);
  r.Text(n, "scene", "points_file", &s->points_file);
  if (s->type == sim::SceneType::kPoints) {
    if (s->points_file.empty()) r.Fail(n, "scene.points_file", "a points scene needs a points file");
    s->points_file = ResolvedPath(s->points_file, base_dir);
    s->points = ReadScenePoints(s->points_file);  // its own errors name the points file and line
  } else if (!s->points_file.empty()) {
    r.Fail(n["points_file"], "scene.points_file", "is read only by a points scene (scene.type: points)");
  }
}

void ReadNoise(Reader& r, const YAML::Node& n, NoiseOptions* o) {
  const std::string p = "noise";
  r.CheckKeys(n, p, KeysOf({"covariance_px2"}, kNoiseHead, kNoiseTail));
  ReadFields(r, n, p, kNoiseHead, o);
  if (n["covariance_px2"].IsDefined()) {
    const YAML::Node c = n["covariance_px2"];
    const char* expect = "expects a 3x3 list of lists over (uL, uR, v), px^2";
    if (!c.IsSequence() || c.size() != 3) r.Fail(c, "noise.covariance_px2", expect);
    Eigen::Matrix3d C;
    for (int i = 0; i < 3; ++i) {
      if (!c[i].IsSequence() || c[i].size() != 3) r.Fail(c, "noise.covariance_px2", expect);
      for (int j = 0; j < 3; ++j) {
        try {
          C(i, j) = c[i][j].as<double>();
        } catch (const YAML::Exception&) {
          r.Fail(c, "noise.covariance_px2", expect);
        }
      }
    }
    o->covariance_px2 = C;
  }
  ReadFields(r, n, p, kNoiseTail, o);
}

void ReadOutliers(Reader& r, const YAML::Node& n, OutlierOptions* o) {
  const std::string p = "outliers";
  r.CheckKeys(n, p, KeysOf({"rate", "weights", "near_miss_px", "wrong_disparity_px", "cluster_translation_m"}, kOutlierTail));
  r.Number(n, p, "rate", &o->rate);
  if (n["weights"].IsDefined()) {
    const std::string pw = "outliers.weights";
    r.CheckKeys(n["weights"], pw, KeysOf({}, kOutlierWeights));
    ReadFields(r, n["weights"], pw, kOutlierWeights, o);
  }
  double range[2] = {o->near_miss_min_px, o->near_miss_max_px};
  r.Numbers(n, p, "near_miss_px", range, 2);
  o->near_miss_min_px = range[0];
  o->near_miss_max_px = range[1];
  double wd[2] = {o->wrong_disparity_min_px, o->wrong_disparity_max_px};
  r.Numbers(n, p, "wrong_disparity_px", wd, 2);
  o->wrong_disparity_min_px = wd[0];
  o->wrong_disparity_max_px = wd[1];
  r.Vector3(n, p, "cluster_translation_m", &o->cluster_translation_m);
  ReadFields(r, n, p, kOutlierTail, o);
}

void ReadMatchDistance(Reader& r, const YAML::Node& n, MatchDistanceOptions* d) {
  r.CheckKeys(n, "match_distance", KeysOf({}, kMatchDistanceFields));
  d->enabled = true;  // a match_distance block turns the model on unless it says enabled: false
  ReadFields(r, n, "match_distance", kMatchDistanceFields, d);
}

void ReadTracks(Reader& r, const YAML::Node& n, TrackOptions* t) {
  r.CheckKeys(n, "tracks", KeysOf({}, kTrackFields));
  t->enabled = true;  // a tracks block turns them on unless it says enabled: false
  ReadFields(r, n, "tracks", kTrackFields, t);
}

}  // namespace

namespace {

sim::Scenario ReadScenarioNode(const YAML::Node& root, const std::string& source, const fs::path& base_dir) {
  Reader r(source);
  sim::Scenario s;
  if (!root.IsDefined() || root.IsNull()) throw InputError(Where(source, 0, "the scenario is empty"));
  r.CheckKeys(
      root, "",
      {"name", "description", "seed", "rig", "calibration_bias", "trajectory", "scene", "noise", "outliers",
       "match_distance", "tracks"});
  r.Text(root, "", "name", &s.name);
  r.Text(root, "", "description", &s.description);
  if (root["seed"].IsDefined()) {
    try {
      s.seed = root["seed"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      r.Fail(root["seed"], "seed", "expects a non-negative integer");
    }
  }
  if (root["rig"]) ReadRig(r, root["rig"], &s.rig);
  if (root["calibration_bias"]) ReadBias(r, root["calibration_bias"], &s.bias);
  if (root["trajectory"]) ReadTrajectory(r, root["trajectory"], base_dir, &s.trajectory);
  if (root["scene"]) ReadScene(r, root["scene"], base_dir, &s.scene);
  if (root["noise"]) ReadNoise(r, root["noise"], &s.noise);
  if (root["outliers"]) ReadOutliers(r, root["outliers"], &s.outliers);
  if (root["match_distance"]) ReadMatchDistance(r, root["match_distance"], &s.match_distance);
  if (root["tracks"]) ReadTracks(r, root["tracks"], &s.tracks);
  if (const auto issue = sim::FindScenarioIssue(s))
    throw InputError(Where(source, r.LineOf(issue->key), "key '" + issue->key + "': " + issue->what));
  return s;
}

}  // namespace

sim::Scenario ParseScenarioNode(const YAML::Node& root, const std::string& source, const fs::path& base_dir) {
  try {
    return ReadScenarioNode(root, source, base_dir);
  } catch (const YAML::Exception& e) {
    // A conversion not caught where it is made (e.g. a key that is itself a list) is the file's fault too.
    throw InputError(Where(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "wrong type: " + e.msg));
  }
}

sim::Scenario ParseScenario(const std::string& yaml_text, const std::string& source,
                            const fs::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(Where(source, e.mark.line + 1, "not valid YAML: " + e.msg));
  }
  return ParseScenarioNode(root, source, base_dir);
}

sim::Scenario LoadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path, fs::path(path).parent_path());
}

std::string ScenarioToYaml(const sim::Scenario& s) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << s.name;
  if (!s.description.empty()) e << YAML::Key << "description" << YAML::Value << s.description;
  e << YAML::Key << "seed" << YAML::Value << s.seed;
  e << YAML::Key << "rig" << YAML::Value << YAML::BeginMap << YAML::Key << "preset" << YAML::Value << "custom";
  EmitFields(e, kRigFields, s.rig);
  e << YAML::EndMap;
  const auto& b = s.bias;
  e << YAML::Key << "calibration_bias" << YAML::Value << YAML::BeginMap;
  EmitFields(e, kBiasFields, b);
  // Absent is zero: files without it stay as they were.
  if (b.border_disparity_px != 0) e << YAML::Key << "border_disparity_px" << YAML::Value << Num(b.border_disparity_px);
  e << YAML::Key << "right_rotation_deg" << YAML::Value;
  EmitVector(e, b.right_rotation_deg.data(), 3);
  for (const auto& [key, camera] : {std::pair<const char*, const CameraBias*>{"left", &b.left}, {"right", &b.right}}) {
    if (camera->IsZero()) continue;  // absent is zero: files without per-camera errors stay as they were
    e << YAML::Key << key << YAML::Value << YAML::BeginMap;
    EmitFields(e, kCameraBiasFields, *camera);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  const auto& t = s.trajectory;
  e << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  EmitFields(e, kTrajectoryFields, t);
  if (t.type == sim::TrajectoryType::kReplay) {
    e << YAML::Key << "poses_file" << YAML::Value << t.poses_file;
    e << YAML::Key << "first_frame" << YAML::Value << t.first_frame;
    e << YAML::Key << "last_frame" << YAML::Value << t.first_frame + t.frames - 1;
  }
  e << YAML::EndMap;
  e << YAML::Key << "scene" << YAML::Value << YAML::BeginMap;
  EmitFields(e, kSceneFields, s.scene);
  if (s.scene.type == sim::SceneType::kPoints) e << YAML::Key << "points_file" << YAML::Value << s.scene.points_file;
  e << YAML::EndMap;
  const auto& n = s.noise;
  e << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  EmitFields(e, kNoiseHead, n);
  if (n.covariance_px2) {
    e << YAML::Key << "covariance_px2" << YAML::Value << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d row = n.covariance_px2->row(i).transpose();
      EmitVector(e, row.data(), 3);
    }
    e << YAML::EndSeq;
  }
  EmitFields(e, kNoiseTail, n);
  e << YAML::EndMap;
  const auto& o = s.outliers;
  e << YAML::Key << "outliers" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rate" << YAML::Value << Num(o.rate);
  e << YAML::Key << "weights" << YAML::Value << YAML::BeginMap;
  EmitFields(e, kOutlierWeights, o);
  e << YAML::EndMap;
  const double nm[2] = {o.near_miss_min_px, o.near_miss_max_px};
  const double wd[2] = {o.wrong_disparity_min_px, o.wrong_disparity_max_px};
  e << YAML::Key << "near_miss_px" << YAML::Value;
  EmitVector(e, nm, 2);
  e << YAML::Key << "wrong_disparity_px" << YAML::Value;
  EmitVector(e, wd, 2);
  e << YAML::Key << "cluster_translation_m" << YAML::Value;
  EmitVector(e, o.cluster_translation_m.data(), 3);
  EmitFields(e, kOutlierTail, o);
  e << YAML::EndMap;
  // match_distance and tracks are written only when on: an older resolved scenario reads back the same.
  if (s.match_distance.enabled) {
    e << YAML::Key << "match_distance" << YAML::Value << YAML::BeginMap;
    EmitFields(e, kMatchDistanceFields, s.match_distance);
    e << YAML::EndMap;
  }
  if (s.tracks.enabled) {
    e << YAML::Key << "tracks" << YAML::Value << YAML::BeginMap;
    EmitFields(e, kTrackFields, s.tracks);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace noisevo::io
