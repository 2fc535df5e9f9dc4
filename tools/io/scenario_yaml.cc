#include "tools/io/scenario_yaml.h"

#include <charconv>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"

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
  void CheckKeys(const YAML::Node& map, const std::string& prefix,
                 std::initializer_list<std::string_view> allowed) {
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

  template <typename E>
  void Enum(const YAML::Node& map, const std::string& prefix, const char* key, E* out,
            std::initializer_list<std::pair<const char*, E>> names) {
    std::string text;
    Text(map, prefix, key, &text);
    if (text.empty()) return;
    std::string list;
    for (const auto& [name, value] : names) {
      if (text == name) {
        *out = value;
        return;
      }
      list += (list.empty() ? "" : ", ") + std::string(name);
    }
    Fail(map[key], prefix + "." + key, "'" + text + "' is not one of: " + list);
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

void ReadRig(Reader& r, const YAML::Node& n, StereoRig* rig) {
  r.CheckKeys(n, "rig", {"preset", "f", "cx", "cy", "baseline_m", "width", "height"});
  std::string preset;
  r.Text(n, "rig", "preset", &preset);
  if (preset == "kitti")
    *rig = KittiRig();
  else if (preset == "tsukuba")
    *rig = TsukubaRig();
  else if (!preset.empty() && preset != "custom")
    r.Fail(n["preset"], "rig.preset", "must be kitti, tsukuba or custom");
  r.Number(n, "rig", "f", &rig->f);
  r.Number(n, "rig", "cx", &rig->cx);
  r.Number(n, "rig", "cy", &rig->cy);
  r.Number(n, "rig", "baseline_m", &rig->baseline);
  r.Integer(n, "rig", "width", &rig->width);
  r.Integer(n, "rig", "height", &rig->height);
}

void ReadBias(Reader& r, const YAML::Node& n, sim::CalibrationBias* b) {
  const std::string p = "calibration_bias";
  r.CheckKeys(n, p, {"focal_px", "cx_px", "cy_px", "baseline_m", "k1", "k2", "right_rotation_deg", "left", "right"});
  r.Number(n, p, "focal_px", &b->focal_px);
  r.Number(n, p, "cx_px", &b->cx_px);
  r.Number(n, p, "cy_px", &b->cy_px);
  r.Number(n, p, "baseline_m", &b->baseline_m);
  r.Number(n, p, "k1", &b->k1);
  r.Number(n, p, "k2", &b->k2);
  r.Vector3(n, p, "right_rotation_deg", &b->right_rotation_deg);
  for (const auto& [key, camera] : {std::pair<const char*, sim::CameraBias*>{"left", &b->left}, {"right", &b->right}}) {
    if (!n[key]) continue;
    const std::string q = p + "." + key;
    r.CheckKeys(n[key], q, {"focal_px", "cx_px", "cy_px", "k1", "k2"});
    r.Number(n[key], q, "focal_px", &camera->focal_px);
    r.Number(n[key], q, "cx_px", &camera->cx_px);
    r.Number(n[key], q, "cy_px", &camera->cy_px);
    r.Number(n[key], q, "k1", &camera->k1);
    r.Number(n[key], q, "k2", &camera->k2);
  }
}

void ReadTrajectory(Reader& r, const YAML::Node& n, const fs::path& base_dir, sim::TrajectoryOptions* t) {
  const std::string p = "trajectory";
  r.CheckKeys(n, p,
              {"type", "frames", "frame_rate_hz", "speed_mps", "yaw_rate_mean_deg_s",
               "yaw_rate_amplitude_deg_s", "yaw_period_s", "pitch_jitter_deg", "roll_jitter_deg", "step_m",
               "rot_step_deg", "poses_file", "first_frame", "last_frame"});
  r.Enum(n, p, "type", &t->type,
         {{"car", sim::TrajectoryType::kCar},
          {"handheld", sim::TrajectoryType::kHandheld},
          {"replay", sim::TrajectoryType::kReplay}});
  r.Integer(n, p, "frames", &t->frames);
  r.Number(n, p, "frame_rate_hz", &t->frame_rate_hz);
  r.Number(n, p, "speed_mps", &t->speed_mps);
  r.Number(n, p, "yaw_rate_mean_deg_s", &t->yaw_rate_mean_deg_s);
  r.Number(n, p, "yaw_rate_amplitude_deg_s", &t->yaw_rate_amplitude_deg_s);
  r.Number(n, p, "yaw_period_s", &t->yaw_period_s);
  r.Number(n, p, "pitch_jitter_deg", &t->pitch_jitter_deg);
  r.Number(n, p, "roll_jitter_deg", &t->roll_jitter_deg);
  r.Number(n, p, "step_m", &t->step_m);
  r.Number(n, p, "rot_step_deg", &t->rot_step_deg);
  r.Text(n, p, "poses_file", &t->poses_file);
  r.Integer(n, p, "first_frame", &t->first_frame);
  r.Integer(n, p, "last_frame", &t->last_frame);
  if (t->type == sim::TrajectoryType::kReplay) {
    if (t->poses_file.empty())
      r.Fail(n, "trajectory.poses_file", "a replay trajectory needs a KITTI poses file");
    fs::path file = t->poses_file;
    if (file.is_relative()) file = base_dir / file;
    // The canonical path (symlinks resolved) when the file exists, so the resolved scenario reads back to itself;
    // a path that does not resolve is kept as given, and ReadPoses names it. (weakly_canonical is not idempotent:
    // below a missing directory it normalises "a/../b" lexically and stops resolving symlinks.)
    std::error_code ec;
    const fs::path canonical = fs::canonical(file, ec);
    t->poses_file = ec ? file.string() : canonical.string();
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

void ReadScene(Reader& r, const YAML::Node& n, sim::SceneOptions* s) {
  const std::string p = "scene";
  r.CheckKeys(n, p,
              {"type", "points_per_pair", "min_depth_m", "max_depth_m", "depth_distribution",
               "camera_height_m", "left_facade_m", "right_facade_m", "facade_height_m"});
  r.Enum(n, p, "type", &s->type, {{"random", sim::SceneType::kRandom}, {"street", sim::SceneType::kStreet}});
  r.Integer(n, p, "points_per_pair", &s->points_per_pair);
  r.Number(n, p, "min_depth_m", &s->min_depth_m);
  r.Number(n, p, "max_depth_m", &s->max_depth_m);
  r.Enum(n, p, "depth_distribution", &s->depth_distribution,
         {{"uniform", sim::DepthDistribution::kUniform},
          {"inverse_uniform", sim::DepthDistribution::kInverseUniform},
          {"log_uniform", sim::DepthDistribution::kLogUniform}});
  r.Number(n, p, "camera_height_m", &s->camera_height_m);
  r.Number(n, p, "left_facade_m", &s->left_facade_m);
  r.Number(n, p, "right_facade_m", &s->right_facade_m);
  r.Number(n, p, "facade_height_m", &s->facade_height_m);
}

void ReadNoise(Reader& r, const YAML::Node& n, sim::NoiseOptions* o) {
  const std::string p = "noise";
  r.CheckKeys(n, p,
              {"distribution", "sigma_px", "covariance_px2", "student_t_dof", "mixture_fraction",
               "mixture_factor", "radial_gain", "episode_probability", "episode_factor"});
  r.Enum(n, p, "distribution", &o->distribution,
         {{"gaussian", sim::NoiseDistribution::kGaussian},
          {"student_t", sim::NoiseDistribution::kStudentT},
          {"laplace", sim::NoiseDistribution::kLaplace},
          {"gaussian_mixture", sim::NoiseDistribution::kGaussianMixture}});
  r.Number(n, p, "sigma_px", &o->sigma_px);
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
  r.Number(n, p, "student_t_dof", &o->student_t_dof);
  r.Number(n, p, "mixture_fraction", &o->mixture_fraction);
  r.Number(n, p, "mixture_factor", &o->mixture_factor);
  r.Number(n, p, "radial_gain", &o->radial_gain);
  r.Number(n, p, "episode_probability", &o->episode_probability);
  r.Number(n, p, "episode_factor", &o->episode_factor);
}

void ReadOutliers(Reader& r, const YAML::Node& n, sim::OutlierOptions* o) {
  const std::string p = "outliers";
  r.CheckKeys(n, p,
              {"rate", "weights", "near_miss_px", "wrong_disparity_px", "cluster_translation_m",
               "cluster_rotation_deg", "cluster_radius_px"});
  r.Number(n, p, "rate", &o->rate);
  if (n["weights"].IsDefined()) {
    const YAML::Node w = n["weights"];
    const std::string pw = "outliers.weights";
    r.CheckKeys(w, pw, {"uniform", "near_miss", "wrong_disparity", "cluster"});
    r.Number(w, pw, "uniform", &o->weight_uniform);
    r.Number(w, pw, "near_miss", &o->weight_near_miss);
    r.Number(w, pw, "wrong_disparity", &o->weight_wrong_disparity);
    r.Number(w, pw, "cluster", &o->weight_cluster);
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
  r.Number(n, p, "cluster_rotation_deg", &o->cluster_rotation_deg);
  r.Number(n, p, "cluster_radius_px", &o->cluster_radius_px);
}

void ReadMatchDistance(Reader& r, const YAML::Node& n, sim::MatchDistanceOptions* d) {
  const std::string p = "match_distance";
  r.CheckKeys(n, p, {"enabled", "inlier_mean", "inlier_sd", "outlier_mean", "outlier_sd"});
  d->enabled = true;  // a match_distance block turns the model on unless it says enabled: false
  r.Bool(n, p, "enabled", &d->enabled);
  r.Number(n, p, "inlier_mean", &d->inlier_mean);
  r.Number(n, p, "inlier_sd", &d->inlier_sd);
  r.Number(n, p, "outlier_mean", &d->outlier_mean);
  r.Number(n, p, "outlier_sd", &d->outlier_sd);
}

void ReadTracks(Reader& r, const YAML::Node& n, sim::TrackOptions* t) {
  const std::string p = "tracks";
  r.CheckKeys(n, p, {"enabled", "mean_length"});
  t->enabled = true;  // a tracks block turns them on unless it says enabled: false
  r.Bool(n, p, "enabled", &t->enabled);
  r.Number(n, p, "mean_length", &t->mean_length);
}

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
  if (root["scene"]) ReadScene(r, root["scene"], &s.scene);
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
  e << YAML::Key << "rig" << YAML::Value << YAML::BeginMap << YAML::Key << "preset" << YAML::Value << "custom"
    << YAML::Key << "f" << YAML::Value << Num(s.rig.f) << YAML::Key << "cx" << YAML::Value << Num(s.rig.cx)
    << YAML::Key << "cy" << YAML::Value << Num(s.rig.cy) << YAML::Key << "baseline_m" << YAML::Value
    << Num(s.rig.baseline) << YAML::Key << "width" << YAML::Value << s.rig.width << YAML::Key << "height"
    << YAML::Value << s.rig.height << YAML::EndMap;
  const auto& b = s.bias;
  e << YAML::Key << "calibration_bias" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "focal_px" << YAML::Value << Num(b.focal_px) << YAML::Key << "cx_px" << YAML::Value
    << Num(b.cx_px) << YAML::Key << "cy_px" << YAML::Value << Num(b.cy_px) << YAML::Key << "baseline_m"
    << YAML::Value << Num(b.baseline_m) << YAML::Key << "k1" << YAML::Value << Num(b.k1) << YAML::Key << "k2"
    << YAML::Value << Num(b.k2) << YAML::Key << "right_rotation_deg" << YAML::Value;
  EmitVector(e, b.right_rotation_deg.data(), 3);
  for (const auto& [key, camera] : {std::pair<const char*, const sim::CameraBias*>{"left", &b.left}, {"right", &b.right}}) {
    if (camera->IsZero()) continue;  // absent is zero: files without per-camera errors stay as they were
    e << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "focal_px" << YAML::Value
      << Num(camera->focal_px) << YAML::Key << "cx_px" << YAML::Value << Num(camera->cx_px) << YAML::Key << "cy_px"
      << YAML::Value << Num(camera->cy_px) << YAML::Key << "k1" << YAML::Value << Num(camera->k1) << YAML::Key
      << "k2" << YAML::Value << Num(camera->k2) << YAML::EndMap;
  }
  e << YAML::EndMap;
  const auto& t = s.trajectory;
  static const char* kTrajectory[] = {"car", "handheld", "replay"};
  e << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "type" << YAML::Value << kTrajectory[static_cast<int>(t.type)];
  e << YAML::Key << "frames" << YAML::Value << t.frames;
  e << YAML::Key << "frame_rate_hz" << YAML::Value << Num(t.frame_rate_hz);
  e << YAML::Key << "speed_mps" << YAML::Value << Num(t.speed_mps);
  e << YAML::Key << "yaw_rate_mean_deg_s" << YAML::Value << Num(t.yaw_rate_mean_deg_s);
  e << YAML::Key << "yaw_rate_amplitude_deg_s" << YAML::Value << Num(t.yaw_rate_amplitude_deg_s);
  e << YAML::Key << "yaw_period_s" << YAML::Value << Num(t.yaw_period_s);
  e << YAML::Key << "pitch_jitter_deg" << YAML::Value << Num(t.pitch_jitter_deg);
  e << YAML::Key << "roll_jitter_deg" << YAML::Value << Num(t.roll_jitter_deg);
  e << YAML::Key << "step_m" << YAML::Value << Num(t.step_m);
  e << YAML::Key << "rot_step_deg" << YAML::Value << Num(t.rot_step_deg);
  if (t.type == sim::TrajectoryType::kReplay) {
    e << YAML::Key << "poses_file" << YAML::Value << t.poses_file;
    e << YAML::Key << "first_frame" << YAML::Value << t.first_frame;
    e << YAML::Key << "last_frame" << YAML::Value << t.first_frame + t.frames - 1;
  }
  e << YAML::EndMap;
  const auto& sc = s.scene;
  static const char* kScene[] = {"random", "street"};
  static const char* kDepth[] = {"uniform", "inverse_uniform", "log_uniform"};
  e << YAML::Key << "scene" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "type" << YAML::Value << kScene[static_cast<int>(sc.type)];
  e << YAML::Key << "points_per_pair" << YAML::Value << sc.points_per_pair;
  e << YAML::Key << "min_depth_m" << YAML::Value << Num(sc.min_depth_m);
  e << YAML::Key << "max_depth_m" << YAML::Value << Num(sc.max_depth_m);
  e << YAML::Key << "depth_distribution" << YAML::Value << kDepth[static_cast<int>(sc.depth_distribution)];
  e << YAML::Key << "camera_height_m" << YAML::Value << Num(sc.camera_height_m);
  e << YAML::Key << "left_facade_m" << YAML::Value << Num(sc.left_facade_m);
  e << YAML::Key << "right_facade_m" << YAML::Value << Num(sc.right_facade_m);
  e << YAML::Key << "facade_height_m" << YAML::Value << Num(sc.facade_height_m);
  e << YAML::EndMap;
  const auto& n = s.noise;
  static const char* kDist[] = {"gaussian", "student_t", "laplace", "gaussian_mixture"};
  e << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "distribution" << YAML::Value << kDist[static_cast<int>(n.distribution)];
  e << YAML::Key << "sigma_px" << YAML::Value << Num(n.sigma_px);
  if (n.covariance_px2) {
    e << YAML::Key << "covariance_px2" << YAML::Value << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d row = n.covariance_px2->row(i).transpose();
      EmitVector(e, row.data(), 3);
    }
    e << YAML::EndSeq;
  }
  e << YAML::Key << "student_t_dof" << YAML::Value << Num(n.student_t_dof);
  e << YAML::Key << "mixture_fraction" << YAML::Value << Num(n.mixture_fraction);
  e << YAML::Key << "mixture_factor" << YAML::Value << Num(n.mixture_factor);
  e << YAML::Key << "radial_gain" << YAML::Value << Num(n.radial_gain);
  e << YAML::Key << "episode_probability" << YAML::Value << Num(n.episode_probability);
  e << YAML::Key << "episode_factor" << YAML::Value << Num(n.episode_factor);
  e << YAML::EndMap;
  const auto& o = s.outliers;
  e << YAML::Key << "outliers" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rate" << YAML::Value << Num(o.rate);
  e << YAML::Key << "weights" << YAML::Value << YAML::BeginMap << YAML::Key << "uniform" << YAML::Value
    << Num(o.weight_uniform) << YAML::Key << "near_miss" << YAML::Value << Num(o.weight_near_miss)
    << YAML::Key << "wrong_disparity" << YAML::Value << Num(o.weight_wrong_disparity) << YAML::Key
    << "cluster" << YAML::Value << Num(o.weight_cluster) << YAML::EndMap;
  const double nm[2] = {o.near_miss_min_px, o.near_miss_max_px};
  const double wd[2] = {o.wrong_disparity_min_px, o.wrong_disparity_max_px};
  e << YAML::Key << "near_miss_px" << YAML::Value;
  EmitVector(e, nm, 2);
  e << YAML::Key << "wrong_disparity_px" << YAML::Value;
  EmitVector(e, wd, 2);
  e << YAML::Key << "cluster_translation_m" << YAML::Value;
  EmitVector(e, o.cluster_translation_m.data(), 3);
  e << YAML::Key << "cluster_rotation_deg" << YAML::Value << Num(o.cluster_rotation_deg);
  e << YAML::Key << "cluster_radius_px" << YAML::Value << Num(o.cluster_radius_px);
  e << YAML::EndMap;
  if (s.match_distance.enabled) {  // written only when on: an older resolved scenario reads back the same
    const auto& d = s.match_distance;
    e << YAML::Key << "match_distance" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "enabled" << YAML::Value << true;
    e << YAML::Key << "inlier_mean" << YAML::Value << Num(d.inlier_mean);
    e << YAML::Key << "inlier_sd" << YAML::Value << Num(d.inlier_sd);
    e << YAML::Key << "outlier_mean" << YAML::Value << Num(d.outlier_mean);
    e << YAML::Key << "outlier_sd" << YAML::Value << Num(d.outlier_sd);
    e << YAML::EndMap;
  }
  if (s.tracks.enabled) {  // written only when on, as match_distance
    e << YAML::Key << "tracks" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "enabled" << YAML::Value << true;
    e << YAML::Key << "mean_length" << YAML::Value << Num(s.tracks.mean_length);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace noisevo::io
