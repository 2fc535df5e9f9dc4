// `noisevo twin`: the simulated twin of a real sequence (docs/real-sequences.md#the-twin). The real matches are
// taken once (the front end, or a matches folder); the twin's geometry, noise, outliers and calibration are
// fitted on them against the ground truth (sim/eval/twin_fit.h); every configuration then runs on the real
// matches and on N simulated trials of the twin, and the two are compared pair by pair against the ground truth.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "estimators/geometry/random.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/eval/calibration_fit.h"
#include "sim/eval/noise_fit.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/statistics.h"
#include "sim/eval/trajectory_metrics.h"
#include "sim/eval/truth_error.h"
#include "sim/eval/twin_fit.h"
#include "sim/simulator.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"
#include "tools/io/points_csv.h"
#include "tools/io/scenario_yaml.h"
#include "tools/io/sequence_folder.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

constexpr int kRowEvery = 10;  // frames whose stereo rows measure the rectification's roll and pitch
// The calibration grid: the border disparity error b (px) and the step scale s (the baseline error B (1/s - 1)).
constexpr double kBorderGrid[] = {0.0, 0.35, 0.7, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0};
constexpr double kScaleGrid[] = {0.99, 1.0, 1.01, 1.02, 1.03, 1.04, 1.06, 1.08};
// With the physical border (--calibration physical) the scale alone is searched, on a wider grid: a border term
// larger than the grid's lengthens the steps, which a scale below 0.99 must take back (06: 1.29 px, 0.99 at the edge).
constexpr double kScaleGridPhysical[] = {0.95, 0.96, 0.97, 0.98, 0.99, 1.0, 1.01, 1.02, 1.03, 1.04, 1.06, 1.08};
constexpr int kFitTrials = 2;
constexpr int kMinValidatePairs = 5;  // a part's real error is a mean over its pairs

struct Config {
  std::string name;  // init/refine[+viso2]
  VoConfig vo;
};

// A configuration name as results write it (ParseConfigurationName): "msac/ba+viso2" is MSAC under the paper's
// isotropic residual model (a name without +propagated), BA and the LIBVISO2 weights.
Config ParseConfig(const std::string& text, std::uint64_t seed) {
  EstimatorFlags flags;
  flags.seed = seed;
  flags.SetConfigurationName("--configs", text);
  try {
    return {text, ToVoConfig(flags)};
  } catch (const io::InputError& e) {
    throw io::InputError("--configs: '" + text + "': " + e.what());
  }
}

RealMatches LoadMatchesFolder(const std::string& folder) {
  const fs::path dir = folder;
  if (!fs::is_directory(dir)) throw io::InputError(folder + ": not a folder");
  RealMatches real;
  real.source = fs::absolute(dir).string();
  real.rig = io::ReadSequenceRig(dir);  // with scenario.yaml's image size, as vo --sequence reads it
  if (!fs::exists(dir / "poses.txt")) throw io::InputError((dir / "poses.txt").string() + ": the twin needs the ground truth");
  real.truth = io::ReadPoses((dir / "poses.txt").string());
  const int pairs = io::CountSequencePairs(dir);
  if (pairs < 1) throw io::InputError((dir / "matches").string() + ": no matches/000001.csv");
  for (int k = 1; k <= pairs; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.csv", k);
    real.pairs.push_back(io::ReadMatches((dir / "matches" / name).string()).matches);
  }
  return real;
}

// Per-pair errors of an estimate against the ground truth: mean translation (mm) and rotation (deg) error, and
// the mean step ratio |t_est| / |t_true| over the pairs that move (> 1 cm).
struct Errors {
  double trans_mm = 0, rot_deg = 0, step_ratio = NAN;
  int failed = 0;
  std::vector<double> pair_trans_mm;  // each pair's
};
Errors ErrorsOf(const std::vector<Rigid3>& truth, const VoResult& r) {
  Errors e;
  std::vector<Rigid3> estimates;
  for (const auto& pair : r.pairs) estimates.push_back(pair.curr_from_prev);
  const eval::PairErrors pair = eval::ErrorsAgainstTruth(truth, estimates);  // vo's per-pair errors
  double steps = 0;
  int moving = 0;
  const size_t n = r.pairs.size();
  for (size_t k = 0; k < n; ++k) {
    e.trans_mm += pair.trans_mm[k];
    e.rot_deg += pair.rot_deg[k];
    if (pair.true_step_m[k] > 0.01) steps += pair.step_ratio[k], ++moving;
  }
  e.pair_trans_mm = pair.trans_mm;
  e.trans_mm /= static_cast<double>(n);
  e.rot_deg /= static_cast<double>(n);
  if (moving > 0) e.step_ratio = steps / moving;
  e.failed = r.failed_pairs;
  return e;
}

VoResult RunOnPairs(const std::vector<std::vector<StereoMatch>>& pairs, const StereoRig& rig, const VoConfig& config) {
  return RunVo(static_cast<int>(pairs.size()) + 1, [&](int k) { return pairs[k - 1]; }, rig, config);
}

VoResult RunOnTwin(const sim::SequenceSimulator& twin, const VoConfig& config, std::uint64_t trial) {
  return RunVo(
      twin.num_frames(), [&](int k) { return twin.SimulatePair(k, trial).matches; }, twin.nominal_rig(), config, {},
      trial);
}

// Runs jobs 0 .. n-1 on `threads` threads; each writes its own result, so the order of running changes nothing.
template <typename F>
void ParallelFor(int n, int threads, const char* what, F job) {
  Progress progress(what, n);
  std::atomic<int> next{0}, done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
      progress.Update(++done);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  progress.Finish();
  if (failure) std::rethrow_exception(failure);
}

// The factors of the gap study (docs/real-sequences.md#the-twin), each the twin with one factor taken from the
// reference scenario instead (its noise, calibration, outliers, rows per pair, depths), and the twin without the
// correlation along its tracks.
constexpr const char* kFactors[] = {"noise", "calibration", "outliers", "rows", "depth", "tracks"};

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
// An empty CSV field and a JSON null for what is not defined (a CI from one sample, a share of no gap).
std::string FixedOrEmpty(double v, int digits) { return std::isfinite(v) ? Fixed(v, digits) : std::string(); }
nlohmann::json JsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Whether the reference's value of `factor` is the twin's own: the twin with that part replaced by the
// reference's writes the same scenario and points. Such a factor is the twin itself, unchanged (a resampled copy
// of the same outlier rate, rows per pair or depths would only add noise to a gap of zero).
bool FactorIsTheTwins(const std::string& factor, const sim::Scenario& twin, const sim::Scenario& ref) {
  sim::Scenario v = twin;
  if (factor == "noise") v.noise = ref.noise;
  if (factor == "calibration") v.bias = ref.bias;
  if (factor == "outliers") v.outliers = ref.outliers;
  if (factor == "rows") v.scene.points_per_pair = ref.scene.points_per_pair;
  if (factor == "depth") {
    v.scene = ref.scene;
    v.scene.points_file = twin.scene.points_file;  // where the points came from is not the scene
  }
  if (factor == "tracks") return false;  // the twin without its tracks' correlation, whatever the reference
  return io::ScenarioToYaml(v) == io::ScenarioToYaml(twin) &&
         io::FormatScenePoints(v.scene.points) == io::FormatScenePoints(twin.scene.points);
}

// The depth factor needs the reference's depth along a ray: a points scene has none (its points are its own
// sequence's), so from a points reference that is not the twin's own scene the factor is not defined.
bool FactorDefined(const std::string& factor, const sim::Scenario& twin, const sim::Scenario& ref) {
  return factor != std::string("depth") || ref.scene.type != sim::SceneType::kPoints ||
         FactorIsTheTwins(factor, twin, ref);
}

sim::Scenario FactorVariant(const std::string& factor, const sim::Scenario& twin, const sim::Scenario& ref,
                            const std::vector<Rigid3>& world_from_cam) {
  if (FactorIsTheTwins(factor, twin, ref)) return twin;
  sim::Scenario v = twin;
  std::vector<sim::ScenePoint>& points = v.scene.points;
  const int pairs = static_cast<int>(world_from_cam.size()) - 1;
  if (factor == "noise") {
    v.noise = ref.noise;
  } else if (factor == "calibration") {
    v.bias = ref.bias;
  } else if (factor == "tracks") {
    for (sim::ScenePoint& p : points) p.track = -1;  // the same points, each pair's noise its own
  } else if (factor == "outliers") {
    // The twin's inliers, and per pair the reference's share of outliers made from them, of its kinds (a moving
    // cluster, which a points scene has not, as uniform); its kinds' ranges too.
    const sim::OutlierOptions& o = ref.outliers;
    v.outliers = o;
    v.outliers.weight_uniform += o.weight_cluster;
    v.outliers.weight_cluster = 0;
    std::vector<sim::ScenePoint> kept;
    for (int k = 1; k <= pairs; ++k) {
      std::vector<sim::ScenePoint> in;
      for (const sim::ScenePoint& p : points)
        if (p.pair == k && p.kind == sim::OutlierKind::kNone) in.push_back(p);
      kept.insert(kept.end(), in.begin(), in.end());
      if (in.empty() || !(o.rate < 1)) continue;
      const int outliers = static_cast<int>(std::lround(o.rate / (1 - o.rate) * static_cast<double>(in.size())));
      Rng rng = Rng::For(twin.seed, k, 0, RngPurpose::kOutliers);
      const double total = o.weight_uniform + o.weight_near_miss + o.weight_wrong_disparity + o.weight_cluster;
      for (int j = 0; j < outliers; ++j) {
        sim::ScenePoint p = in[rng.NextU64() % in.size()];
        p.track = -1;
        double x = rng.Uniform01() * total;
        p.kind = (x -= o.weight_uniform + o.weight_cluster) < 0 ? sim::OutlierKind::kUniform
                 : (x -= o.weight_near_miss) < 0                ? sim::OutlierKind::kNearMiss
                                                                : sim::OutlierKind::kWrongDisparity;
        kept.push_back(p);
      }
    }
    points = kept;
  } else if (factor == "rows") {
    // The reference's rows per pair: each pair's rows drawn again (with their status) until it has that many;
    // a copy is a row of its pair alone (a track has one row a pair).
    std::vector<sim::ScenePoint> grown;
    for (int k = 1; k <= pairs; ++k) {
      std::vector<sim::ScenePoint> rows;
      for (const sim::ScenePoint& p : points)
        if (p.pair == k) rows.push_back(p);
      grown.insert(grown.end(), rows.begin(), rows.end());
      Rng rng = Rng::For(twin.seed, k, 0, RngPurpose::kScene);
      for (int j = static_cast<int>(rows.size()); !rows.empty() && j < ref.scene.points_per_pair; ++j) {
        sim::ScenePoint p = rows[rng.NextU64() % rows.size()];
        p.track = -1;
        grown.push_back(p);
      }
    }
    points = grown;
  } else if (factor == "depth") {
    // Each point moved along its first frame's ray to the reference scene's depth there (a track moves once, so
    // it stays one point); kept where the reference has no surface or the moved point leaves a camera of any
    // pair that uses it.
    std::map<std::int64_t, std::pair<int, int>> span;  // track -> its first and last pair
    for (const sim::ScenePoint& p : points)
      if (p.track >= 0) {
        auto [it, fresh] = span.emplace(p.track, std::pair{p.pair, p.pair});
        if (!fresh) it->second.first = std::min(it->second.first, p.pair), it->second.second = std::max(it->second.second, p.pair);
      }
    std::map<std::int64_t, Eigen::Vector3d> moved;  // track -> its new point
    for (size_t i = 0; i < points.size(); ++i) {
      sim::ScenePoint& p = points[i];
      if (p.track >= 0 && moved.count(p.track)) {
        p.world = moved[p.track];
        continue;
      }
      const auto [first, last] = p.track >= 0 ? span[p.track] : std::pair{p.pair, p.pair};
      const Eigen::Vector3d Y = world_from_cam[first - 1].Inverse() * p.world;
      Rng rng = Rng::For(twin.seed, i, 0, RngPurpose::kScene);
      const double depth = sim::SceneDepthAlongRay(ref.scene, Y / Y.z(), rng.Uniform01());
      const Eigen::Vector3d world = world_from_cam[first - 1] * (Y / Y.z() * depth);
      bool seen = depth > 0;
      for (int f = first - 1; seen && f <= last; ++f) seen = (world_from_cam[f].Inverse() * world).z() > 0.1;
      if (seen) p.world = world;
      if (p.track >= 0) moved[p.track] = p.world;
    }
  }
  return v;
}

// Real against twin per configuration, as grouped bars with the twin's 95% CI (an SVG: no plotting library).
std::string FigureSvg(const std::string& title, const std::vector<std::string>& names, const std::vector<double>& real,
                      const std::vector<double>& twin, const std::vector<double>& ci) {
  const int n = static_cast<int>(names.size());
  const double w = 120.0 * n + 120, h = 380, left = 70, bottom = 300, top = 40;
  double ymax = 1e-9;
  for (int i = 0; i < n; ++i) ymax = std::max({ymax, real[i], twin[i] + (std::isfinite(ci[i]) ? ci[i] : 0)});
  ymax *= 1.15;
  const auto y = [&](double v) { return bottom - (bottom - top) * v / ymax; };
  std::string s = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fixed(w, 0) + "' height='" + Fixed(h, 0) +
                  "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
  s += "<text x='" + Fixed(w / 2, 0) + "' y='20' text-anchor='middle' font-size='13'>" + title + "</text>\n";
  s += "<line x1='" + Fixed(left, 0) + "' y1='" + Fixed(bottom, 0) + "' x2='" + Fixed(w - 20, 0) + "' y2='" +
       Fixed(bottom, 0) + "' stroke='black'/>\n";
  for (int t = 0; t <= 5; ++t) {
    const double v = ymax * t / 5;
    s += "<text x='" + Fixed(left - 6, 0) + "' y='" + Fixed(y(v) + 4, 1) + "' text-anchor='end'>" + Fixed(v, 1) +
         "</text><line x1='" + Fixed(left, 0) + "' y1='" + Fixed(y(v), 1) + "' x2='" + Fixed(w - 20, 0) + "' y2='" +
         Fixed(y(v), 1) + "' stroke='#ddd'/>\n";
  }
  s += "<text x='16' y='" + Fixed((top + bottom) / 2, 0) + "' transform='rotate(-90 16 " + Fixed((top + bottom) / 2, 0) +
       ")' text-anchor='middle'>mean per-pair translation error (mm)</text>\n";
  for (int i = 0; i < n; ++i) {
    const double x0 = left + 30 + 120.0 * i;
    s += "<rect x='" + Fixed(x0, 1) + "' y='" + Fixed(y(real[i]), 1) + "' width='40' height='" +
         Fixed(bottom - y(real[i]), 1) + "' fill='#4878a8'/>\n";
    s += "<rect x='" + Fixed(x0 + 42, 1) + "' y='" + Fixed(y(twin[i]), 1) + "' width='40' height='" +
         Fixed(bottom - y(twin[i]), 1) + "' fill='#e0904a'/>\n";
    if (std::isfinite(ci[i]))
      s += "<line x1='" + Fixed(x0 + 62, 1) + "' y1='" + Fixed(y(twin[i] - ci[i]), 1) + "' x2='" + Fixed(x0 + 62, 1) +
           "' y2='" + Fixed(y(twin[i] + ci[i]), 1) + "' stroke='black'/>\n";
    s += "<text x='" + Fixed(x0 + 41, 1) + "' y='" + Fixed(bottom + 16, 0) + "' text-anchor='middle'>" + names[i] +
         "</text>\n";
  }
  s += "<rect x='" + Fixed(left + 10, 0) + "' y='" + Fixed(h - 40, 0) +
       "' width='12' height='12' fill='#4878a8'/><text x='" + Fixed(left + 26, 0) + "' y='" + Fixed(h - 30, 0) +
       "'>real frames</text><rect x='" + Fixed(left + 130, 0) + "' y='" + Fixed(h - 40, 0) +
       "' width='12' height='12' fill='#e0904a'/><text x='" + Fixed(left + 146, 0) + "' y='" + Fixed(h - 30, 0) +
       "'>twin (mean of the trials, 95% CI)</text>\n</svg>\n";
  return s;
}

// The border disparity error b and the step scale s (as a baseline error B (1/s - 1)) on a grid, whose twin gives
// MSAC + BA's mean step ratio, without and with the LIBVISO2 weights (`configs`), closest to the real ones `real`
// (least squares on their logs; kFitTrials trials of each, trials 1000 + t). Returns the grid as JSON.
// `borders`: the border values searched (kBorderGrid; or the physical calibration's one, --calibration physical,
// which leaves only the scale to the grid, kScaleGridPhysical).
nlohmann::json FitBorderAndScale(const sim::Scenario& twin, const std::vector<Rigid3>& truth,
                                 const std::array<double, 2>& real, const std::array<const Config*, 2>& configs,
                                 const std::vector<double>& borders, int threads, double* chosen_b, double* chosen_s) {
  struct Cell {
    double b, s;
  };
  std::vector<Cell> cells;
  const std::vector<double> scales = borders.size() == 1
                                         ? std::vector<double>(std::begin(kScaleGridPhysical), std::end(kScaleGridPhysical))
                                         : std::vector<double>(std::begin(kScaleGrid), std::end(kScaleGrid));
  for (double b : borders)
    for (double sc : scales) cells.push_back({b, sc});
  const int per_cell = 2 * kFitTrials;
  std::vector<double> ratio(cells.size() * per_cell, NAN);
  ParallelFor(static_cast<int>(ratio.size()), threads, "twin calibration", [&](int j) {
    const Cell& c = cells[j / per_cell];
    sim::Scenario cell = twin;
    cell.bias.border_disparity_px = c.b;
    cell.bias.baseline_m = twin.rig.baseline * (1 / c.s - 1);
    const sim::SequenceSimulator simulator(cell);
    const int within = j % per_cell;
    ratio[j] = ErrorsOf(truth, RunOnTwin(simulator, configs[within / kFitTrials]->vo, 1000 + within % kFitTrials)).step_ratio;
  });
  double best = INFINITY;
  nlohmann::json grid = nlohmann::json::array();
  for (size_t c = 0; c < cells.size(); ++c) {
    double mean[2] = {0, 0};
    for (int w = 0; w < 2; ++w)
      for (int t = 0; t < kFitTrials; ++t) mean[w] += ratio[c * per_cell + w * kFitTrials + t] / kFitTrials;
    const double loss = std::pow(std::log(mean[0] / real[0]), 2) + std::pow(std::log(mean[1] / real[1]), 2);
    grid.push_back({{"border_disparity_px", cells[c].b}, {"step_scale", cells[c].s}, {"step_ratio", mean[0]},
                    {"step_ratio_viso2", mean[1]}, {"loss", loss}});
    if (loss < best) best = loss, *chosen_b = cells[c].b, *chosen_s = cells[c].s;
  }
  return grid;
}

// The gap study (--reference): the reference's own prediction, and the twin with one factor at a time from it.
struct GapStudy {
  std::string csv, text;  // factors.csv, and the lines printed
  nlohmann::json json = nlohmann::json::object();
};

GapStudy RunGapStudy(sim::Scenario ref, const sim::Scenario& twin, const std::vector<Config>& configs,
                     const std::vector<std::vector<double>>& twin_mm, int trials, int threads) {
  const std::vector<Rigid3>& world_from_cam = twin.trajectory.replay_world_from_cam;
  if (ref.trajectory.type != sim::TrajectoryType::kReplay) ref.trajectory.frames = static_cast<int>(world_from_cam.size());
  std::vector<std::string> variants{"reference"};
  std::vector<sim::SequenceSimulator> simulators;
  simulators.emplace_back(ref);
  for (const char* f : kFactors) {
    if (!FactorDefined(f, twin, ref)) continue;
    // Without tracks is not the reference's value (it has tracks too) but the twin without the correlation.
    variants.push_back(std::string(f) == "tracks" ? "twin_without_tracks" : std::string("twin_with_reference_") + f);
    simulators.emplace_back(FactorVariant(f, twin, ref, world_from_cam));
  }
  const int per_variant = static_cast<int>(configs.size()) * trials;
  std::vector<double> mm(variants.size() * per_variant, NAN);
  ParallelFor(static_cast<int>(mm.size()), threads, "twin factors", [&](int j) {
    const sim::SequenceSimulator& sim = simulators[j / per_variant];
    const int c = (j % per_variant) / trials, t = j % trials;
    mm[j] = ErrorsOf(sim.world_from_cam(), RunOnTwin(sim, configs[c].vo, t)).trans_mm;
  });
  const auto cell = [&](size_t v, size_t c) {
    return eval::Describe(std::vector<double>(mm.begin() + v * per_variant + c * trials, mm.begin() + v * per_variant + (c + 1) * trials));
  };
  GapStudy g;
  g.csv = "variant,config,trans_err_mm,trans_err_mm_ci95,twin_trans_err_mm,share_of_gap\n";
  g.text = "  the gap: what the reference " + ref.name +
           " predicts (mm), and the twin with one factor from it (its share of the twin-to-reference gap):\n";
  for (size_t v = 0; v < variants.size(); ++v) {
    nlohmann::json per = nlohmann::json::object();
    char head[64];
    std::snprintf(head, sizeof head, "    %-34s", variants[v].c_str());
    std::string line = head;
    for (size_t c = 0; c < configs.size(); ++c) {
      const eval::SampleStats st = cell(v, c), twin_stats = eval::Describe(twin_mm[c]), reference_stats = cell(0, c);
      const double gap = twin_stats.mean - reference_stats.mean;
      // A share of a gap that its own 95% CI does not separate from 0 means nothing: n/a (empty, null).
      const bool has_gap = std::abs(gap) > std::hypot(twin_stats.ci, reference_stats.ci) && std::isfinite(gap);
      const double share = has_gap ? (twin_stats.mean - st.mean) / gap : NAN;
      g.csv += variants[v] + "," + configs[c].name + "," + Fixed(st.mean, 4) + "," + FixedOrEmpty(st.ci, 4) + "," +
               Fixed(twin_stats.mean, 4) + "," + FixedOrEmpty(share, 4) + "\n";
      per[configs[c].name] = {{"trans_err_mm", st.mean}, {"ci95", JsonNumber(st.ci)}, {"share_of_gap", JsonNumber(share)}};
      line += "  " + configs[c].name + " " + Fixed(st.mean, 2) +
              (v ? (has_gap ? " (" + Fixed(100 * share, 0) + "%)" : " (n/a)") : "");
    }
    g.json[variants[v]] = per;
    g.text += line + "\n";
  }
  return g;
}

}  // namespace

// What a twin carries to frames it was not fitted on (--from, --validate): its noise and its calibration (the
// border disparity error, the baseline, the rectification's roll and pitch), as its twin.yaml has them. The
// geometry, the outlier mix and the rows are always those of the frames it predicts.
struct TwinModel {
  std::string source;  // the twin folder, or the part, it was fitted on
  sim::NoiseOptions noise;
  sim::CalibrationBias bias;
  double truth_trans_sd_mm = 0, truth_rot_sd_deg = 0;  // its ground-truth error model (per pair and axis)
};

TwinModel LoadTwinModel(const std::string& folder) {
  const fs::path yaml = fs::path(folder) / "twin.yaml";
  if (!fs::is_regular_file(yaml))
    throw io::InputError("--from: " + yaml.string() + ": not found (give the --out folder of a noisevo twin run)");
  const sim::Scenario fitted = io::LoadScenarioFile(yaml.string());  // names the file and line when malformed
  TwinModel model{fs::absolute(folder).lexically_normal().string(), fitted.noise, fitted.bias};
  // The ground-truth error model is twin.json's (a twin written before it had one: none).
  const fs::path json_path = fs::path(folder) / "twin.json";
  if (fs::is_regular_file(json_path)) {
    try {
      std::ifstream in(json_path);
      const nlohmann::json j = nlohmann::json::parse(in);
      if (j.contains("truth_error")) {
        model.truth_trans_sd_mm = j.at("truth_error").at("trans_sd_mm").get<double>();
        model.truth_rot_sd_deg = j.at("truth_error").at("rot_sd_deg").get<double>();
      }
    } catch (const nlohmann::json::exception& e) {
      throw io::InputError("--from: " + json_path.string() + ": " + e.what());
    }
    if (!(model.truth_trans_sd_mm >= 0 && model.truth_rot_sd_deg >= 0 && std::isfinite(model.truth_trans_sd_mm) &&
          std::isfinite(model.truth_rot_sd_deg)))
      throw io::InputError("--from: " + json_path.string() + ": truth_error is not two finite numbers >= 0");
  }
  return model;
}

// Pairs [first, first + count) of a sequence, with their poses (first .. first + count, rebased so that the first
// is the identity: the replayed trajectory starts there, and the twin's world points are in its frame) and the
// rectification rows of their frames.
RealMatches PartOf(const RealMatches& real, int first, int count) {
  RealMatches part;
  part.source = real.source;
  part.rig = real.rig;
  part.pairs.assign(real.pairs.begin() + first, real.pairs.begin() + first + count);
  const Rigid3 first_from_world = real.truth[first].Inverse();
  for (int k = first; k <= first + count; ++k) part.truth.push_back(first_from_world * real.truth[k]);
  for (size_t i = 0; i < real.row_frame.size(); ++i)
    if (real.row_frame[i] >= first && real.row_frame[i] <= first + count)
      part.row_dv.push_back(real.row_dv[i]), part.row_ul.push_back(real.row_ul[i]),
          part.row_frame.push_back(real.row_frame[i] - first);
  return part;
}

// The twin of some frames: their geometry (rows, tracks, outliers; from MSAC + BA's estimate on them), and the
// noise and calibration fitted on them, or `given`'s. Writes its twin.yaml, poses.txt and twin_points.csv into
// `dir` and reads the scenario back as `noisevo simulate` reads it.
struct TwinPart {
  VoResult reference_run;  // MSAC + BA on the real pairs: the motion the rows are classified about
  eval::TwinGeometry geometry;
  eval::TwinNoise noise, closed_form;  // noise.noise is the scenario's, fitted or given
  eval::RowOffset row_offset;
  eval::PhysicalCalibration physical;  // the rows' own calibration, each pair's motion free (calibration_fit.h)
  nlohmann::json candidates = nlohmann::json::array();
  nlohmann::json calibration;
  double border_px = 0, step_scale = 1;
  Errors real_reference, real_reference_viso2;
  // The ground truth's own error: MSAC + BA's spread on the real pairs beyond what its twin (the estimator alone,
  // on the same geometry, noise and calibration, against an exact truth) makes, and beyond its covariances (an
  // upper bound).
  eval::TruthErrorEstimate truth_error, truth_error_covariance;
  // The ground-truth error model the twin predicts against: its own estimate, or the given model's.
  double truth_trans_sd_mm = 0, truth_rot_sd_deg = 0;
  sim::Scenario scenario;
};

// Each pair's tangent error (eval::TangentError) of a run against a truth; NaN for a failed pair.
std::vector<Vector6d> TangentErrorsOf(const std::vector<Rigid3>& world_from_cam, const VoResult& run) {
  std::vector<Vector6d> d;
  for (size_t k = 0; k < run.pairs.size(); ++k)
    d.push_back(run.pairs[k].success
                    ? eval::TangentError(run.pairs[k].curr_from_prev, world_from_cam[k + 1].Inverse() * world_from_cam[k])
                    : Vector6d::Constant(NAN));
  return d;
}

// The ground truth's own error (sim/eval/truth_error.h) from MSAC + BA's estimates and covariances on the real
// pairs; failed pairs are left out.
eval::TruthErrorEstimate TruthErrorOf(const std::vector<Rigid3>& world_from_cam, const VoResult& run,
                                      std::uint64_t seed) {
  std::vector<Rigid3> truth, estimate;
  std::vector<Matrix6d> covariance;
  for (size_t k = 0; k < run.pairs.size(); ++k) {
    const PairEstimate& p = run.pairs[k];
    truth.push_back(world_from_cam[k + 1].Inverse() * world_from_cam[k]);
    estimate.push_back(p.curr_from_prev);
    covariance.push_back(p.success ? p.refine.motion_covariance : Matrix6d::Constant(NAN));
  }
  return eval::EstimateTruthError(truth, estimate, covariance, seed);
}

// The physical calibration's candidates, each on the whole and on each half, their agreement and the one kept.
nlohmann::json PhysicalCalibrationJson(const eval::PhysicalCalibration& pc, const StereoRig& rig) {
  const auto estimate = [](const eval::CalibrationEstimate& e) {
    nlohmann::json j = {{"ok", e.ok}, {"pairs", e.pairs}, {"rows", e.rows}, {"rms_before_px", JsonNumber(e.rms_before_px)},
                        {"rms_after_px", JsonNumber(e.rms_after_px)}};
    if (!e.ok) j["failure"] = e.failure;
    for (size_t p = 0; p < e.value.size(); ++p)
      j[eval::CalibrationParameterName(e.model.parameters[p])] = {
          {"value", e.value[p]}, {"sd", JsonNumber(e.sd[p])}, {"ci95", {JsonNumber(e.ci95[p][0]), JsonNumber(e.ci95[p][1])}}};
    return j;
  };
  nlohmann::json candidates = nlohmann::json::array();
  for (size_t c = 0; c < pc.whole.size(); ++c) {
    nlohmann::json j = {{"name", pc.whole[c].model.name}, {"stable", static_cast<bool>(pc.stable[c])},
                        {"supported", static_cast<bool>(pc.supported[c])},
                        {"halves_worst_ratio", JsonNumber(pc.worst[c])}, {"whole", estimate(pc.whole[c])}};
    if (pc.halves_judged) j["first_half"] = estimate(pc.first_half[c]), j["second_half"] = estimate(pc.second_half[c]);
    candidates.push_back(j);
  }
  nlohmann::json j = {{"motion", "free (each pair's motion profiled out with the points)"},
                      {"halves_judged", pc.halves_judged},
                      {"kept", pc.Kept() ? nlohmann::json(pc.Kept()->model.name) : nlohmann::json(nullptr)},
                      {"candidates", candidates}};
  if (const eval::CalibrationEstimate* k = pc.Kept()) {
    for (size_t p = 0; p < k->value.size(); ++p)
      if (k->model.parameters[p] == eval::CalibrationParameter::kBorder)
        j["border_as_right_yaw_deg"] = eval::BorderAsRightYawDeg(k->value[p], rig);
  }
  return j;
}

// One line: the kept physical calibration with its CIs and its halves' values, or why there is none.
std::string PhysicalCalibrationLine(const eval::PhysicalCalibration& pc) {
  const eval::CalibrationEstimate* k = pc.Kept();
  if (!k) return "no candidate is stable between the halves and supported by its parameters";
  std::string line = k->model.name + " (rms " + Fixed(k->rms_before_px, 3) + " -> " + Fixed(k->rms_after_px, 3) + " px):";
  for (size_t p = 0; p < k->value.size(); ++p) {
    const int digits = std::abs(k->value[p]) < 0.01 ? 5 : 3;
    line += std::string(" ") + eval::CalibrationParameterName(k->model.parameters[p]) + " " + Fixed(k->value[p], digits) +
            " [" + Fixed(k->ci95[p][0], digits) + ", " + Fixed(k->ci95[p][1], digits) + "]";
    if (pc.halves_judged)
      line += " (halves " + Fixed(pc.first_half[pc.kept].value[p], digits) + ", " +
              Fixed(pc.second_half[pc.kept].value[p], digits) + ")";
  }
  int stable = 0, supported = 0;
  for (size_t c = 0; c < pc.stable.size(); ++c) stable += pc.stable[c], supported += pc.stable[c] && pc.supported[c];
  return line + "; of " + std::to_string(pc.stable.size()) + " candidates " + std::to_string(stable) + " stable, " +
         std::to_string(supported) + " of them supported";
}

TwinPart BuildTwinPart(const RealMatches& real, const TwinFlags& flags, const fs::path& dir, const TwinModel* given,
                       int threads) {
  TwinPart part;
  const std::vector<Rigid3>& truth = real.truth;
  const std::string source = fs::absolute(real.source).lexically_normal().string();
  // The estimated motion the noise is measured about (MSAC + BA), then the geometry and the noise.
  const Config reference = ParseConfig("msac/ba", flags.seed);
  part.reference_run = RunOnPairs(real.pairs, real.rig, reference.vo);
  part.truth_error_covariance = TruthErrorOf(real.truth, part.reference_run, flags.seed);
  std::vector<Rigid3> estimated;
  for (const PairEstimate& p : part.reference_run.pairs) estimated.push_back(p.curr_from_prev);
  eval::TwinOptions twin_options;
  twin_options.cut_px = flags.cut_px;
  part.geometry = eval::BuildTwinGeometry(real.rig, truth, real.pairs, estimated, twin_options);
  const eval::TwinGeometry& geometry = part.geometry;
  const bool fit = !given && !flags.noiseless;
  if (fit) {
    try {
      part.noise = eval::FitTwinNoise(real.rig, geometry, flags.cut_px);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(real.source + ": " + e.what());
    }
    if (real.row_dv.size() >= 20)
      part.row_offset = eval::FitRowOffset(real.row_dv, real.row_ul, real.rig.cx, flags.cut_px);
    eval::CalibrationFitOptions calibration_options;
    calibration_options.cut_px = flags.cut_px;
    calibration_options.seed = flags.seed;
    part.physical = eval::FitPhysicalCalibration(real.rig, truth, real.pairs, calibration_options);
  }

  // The twin scenario: its files first, read back as `noisevo simulate` will read them.
  sim::Scenario& s = part.scenario;
  s.name = "twin";
  s.description = "the simulated twin of " + source + " (noisevo twin)";
  s.seed = flags.seed;
  s.rig = real.rig;
  s.trajectory.type = sim::TrajectoryType::kReplay;
  s.trajectory.poses_file = "poses.txt";
  s.trajectory.first_frame = 0;
  s.trajectory.last_frame = static_cast<int>(truth.size()) - 1;
  s.trajectory.frames = static_cast<int>(truth.size());
  s.scene.type = sim::SceneType::kPoints;
  s.scene.points_file = "twin_points.csv";
  s.scene.points_per_pair = std::max(1, static_cast<int>(geometry.points.size() / real.pairs.size()));
  std::vector<sim::ScenePoint> points = geometry.points;
  if (flags.noiseless) {
    std::erase_if(points, [](const sim::ScenePoint& p) { return p.kind != sim::OutlierKind::kNone; });
    s.noise = sim::NoiseOptions{};
    s.noise.sigma_px = 0;
    s.outliers.rate = 0;
  } else {
    s.noise = given ? given->noise : part.noise.noise;
    const int outliers = geometry.uniform + geometry.near_miss + geometry.wrong_disparity;
    s.outliers.rate = static_cast<double>(outliers) / std::max<size_t>(1, geometry.points.size());
    s.outliers.weight_uniform = geometry.uniform;
    s.outliers.weight_near_miss = geometry.near_miss;
    s.outliers.weight_wrong_disparity = geometry.wrong_disparity;
    if (outliers == 0) s.outliers.weight_uniform = 1;
    s.outliers.near_miss_min_px = geometry.near_miss_px[0];
    s.outliers.near_miss_max_px = geometry.near_miss_px[1];
    s.outliers.wrong_disparity_min_px = geometry.wrong_disparity_px[0];
    s.outliers.wrong_disparity_max_px = geometry.wrong_disparity_px[1];
    if (given)
      s.bias = given->bias;
    else if (part.row_offset.used > 0)
      s.bias.right_rotation_deg =
          Eigen::Vector3d(part.row_offset.intercept_px / s.rig.f, 0.0, -part.row_offset.slope) * (180.0 / M_PI);
  }
  fs::create_directories(dir);
  io::WriteFileAtomic(dir / "poses.txt", io::FormatPoses(truth));
  io::WriteFileAtomic(dir / "twin_points.csv", io::FormatScenePoints(points));
  s.trajectory.replay_world_from_cam = io::ReadPoses((dir / "poses.txt").string());
  s.scene.points = io::ReadScenePoints((dir / "twin_points.csv").string());
  // The noise fitted by simulation, from the closed-form fit (sim/eval/twin_fit.h).
  if (fit) {
    const eval::TwinNoiseCalibration calibrated = eval::CalibrateTwinNoise(s, geometry, part.noise, twin_options);
    for (const eval::TwinNoiseCandidate& c : calibrated.candidates)
      part.candidates.push_back({{"name", c.name}, {"sigma_px", c.noise.sigma_px}, {"radial_gain", c.noise.radial_gain},
                                 {"q95_ratio", c.q95_ratio}, {"q99_ratio", c.q99_ratio},
                                 {"band_rms_log_ratio", c.band_rms_log_ratio}});
    part.closed_form = part.noise;
    part.noise = calibrated.chosen;
    s.noise = part.noise.noise;
  } else {
    part.noise.noise = s.noise;
  }

  // The calibration: the border disparity error and the step scale whose twin gives MSAC + BA's mean step
  // ratio, without and with the LIBVISO2 weights, closest to the real ones (least squares on their logs).
  const Config reference_viso2 = ParseConfig("msac/ba+viso2", flags.seed);
  part.real_reference = ErrorsOf(truth, part.reference_run);
  part.real_reference_viso2 = ErrorsOf(truth, RunOnPairs(real.pairs, real.rig, reference_viso2.vo));
  part.calibration = {{"mode", flags.noiseless ? "none (noiseless)" : given ? "from " + given->source : flags.calibration},
                      {"real_step_ratio", part.real_reference.step_ratio},
                      {"real_step_ratio_viso2", part.real_reference_viso2.step_ratio}};
  if (fit) part.calibration["physical"] = PhysicalCalibrationJson(part.physical, real.rig);
  // --calibration physical: the kept physical parameters (the border term, a right principal point, ...) as the
  // rows measure them, and only the step scale from the step ratios (the rows cannot see a scale).
  const eval::CalibrationEstimate* physical =
      fit && flags.calibration == "physical" ? part.physical.Kept() : nullptr;
  if (fit && flags.calibration == "physical" && !physical) {  // the grid's border and scale instead, said so
    part.calibration["mode"] = "fit (physical asked: no candidate is stable and supported)";
    std::fprintf(stderr, "twin: %s: --calibration physical: no candidate calibration is stable between the halves "
                 "and supported; the border and the step scale are fitted to the step ratios instead\n",
                 real.source.c_str());
  }
  if (physical) {
    const sim::CalibrationBias b = physical->AsBias(real.rig);
    s.bias.right.cx_px = b.right.cx_px, s.bias.right.focal_px = b.right.focal_px, s.bias.right.k1 = b.right.k1;
    s.bias.k1 = b.k1;
  }
  if (fit && flags.calibration != "none") {
    const std::vector<double> borders =
        physical ? std::vector<double>{physical->AsBias(real.rig).border_disparity_px}
                 : std::vector<double>(std::begin(kBorderGrid), std::end(kBorderGrid));
    part.calibration["grid"] =
        FitBorderAndScale(s, truth, {part.real_reference.step_ratio, part.real_reference_viso2.step_ratio},
                          {&reference, &reference_viso2}, borders, threads, &part.border_px, &part.step_scale);
    s.bias.border_disparity_px = part.border_px;
    s.bias.baseline_m = s.rig.baseline * (1 / part.step_scale - 1);
  } else if (given) {
    part.border_px = s.bias.border_disparity_px;
    part.step_scale = 1 / (1 + s.bias.baseline_m / s.rig.baseline);
  }
  // The ground truth's own error against the twin of MSAC + BA (trials 0 .. trials - 1, as the comparison's).
  if (!flags.noiseless) {
    const sim::SequenceSimulator simulator(s);
    std::vector<std::vector<Vector6d>> twin_d(flags.trials);
    ParallelFor(flags.trials, threads, "twin truth error", [&](int t) {
      twin_d[t] = TangentErrorsOf(truth, RunOnTwin(simulator, reference.vo, t));
    });
    part.truth_error =
        eval::EstimateTruthErrorAgainstTwin(TangentErrorsOf(truth, part.reference_run), twin_d, flags.seed);
    part.truth_trans_sd_mm = given ? given->truth_trans_sd_mm : part.truth_error.trans_sd_mm;
    part.truth_rot_sd_deg = given ? given->truth_rot_sd_deg : part.truth_error.rot_sd_deg;
  }
  part.calibration["border_disparity_px"] = part.border_px;
  part.calibration["step_scale"] = part.step_scale;
  part.calibration["baseline_m"] = s.bias.baseline_m;
  {
    const std::string why = sim::CheckScenario(s);
    if (!why.empty()) throw std::invalid_argument(why);
  }
  // twin.yaml names its side files relative to itself.
  sim::Scenario written = s;
  written.trajectory.poses_file = "poses.txt";
  written.scene.points_file = "twin_points.csv";
  io::WriteFileAtomic(dir / "twin.yaml",
                      "# The simulated twin of " + source + " (noisevo twin): noisevo simulate twin.yaml --out DIR\n" +
                          io::ScenarioToYaml(written));
  return part;
}

// A ground truth drawn from the part's ground-truth error model around the exact one (trial t's: every
// configuration's trial t is measured against the same draw), chained from the first pose.
std::vector<Rigid3> DrawnTruth(const std::vector<Rigid3>& world_from_cam, const TwinPart& part, std::uint64_t seed,
                               int trial) {
  if (part.truth_trans_sd_mm == 0 && part.truth_rot_sd_deg == 0) return world_from_cam;
  std::vector<Rigid3> drawn = {world_from_cam[0]};
  for (size_t k = 1; k < world_from_cam.size(); ++k) {
    const Rigid3 motion = world_from_cam[k].Inverse() * world_from_cam[k - 1];
    const Rigid3 noisy = eval::PerturbMotion(motion, 1e-3 * part.truth_trans_sd_mm, part.truth_rot_sd_deg * M_PI / 180,
                                             seed, static_cast<int>(k), static_cast<std::uint64_t>(trial));
    drawn.push_back(drawn.back() * noisy.Inverse());
  }
  return drawn;
}

// Every configuration on the part's real matches (index c * (1 + trials)) and on its twin's trials 0 .. trials - 1
// (the indices after it). A twin trial's errors are against a ground truth drawn from the part's ground-truth
// error model (the prediction of what the real column measures); `exact`, when given, gets them against the
// twin's exact truth (the estimator alone). `real_poses`, when given, gets each configuration's real trajectory.
std::vector<Errors> RunConfigs(const RealMatches& real, const TwinPart& part, const std::vector<Config>& configs,
                               int trials, int threads, std::uint64_t seed, std::vector<std::vector<Rigid3>>* real_poses,
                               std::vector<Errors>* exact = nullptr) {
  const sim::SequenceSimulator twin(part.scenario);
  const int per_config = 1 + trials;
  std::vector<Errors> errors(configs.size() * per_config);
  if (exact) exact->assign(errors.size(), Errors{});
  std::vector<std::vector<Rigid3>> drawn(trials);  // once a trial, for every configuration
  for (int t = 0; t < trials; ++t) drawn[t] = DrawnTruth(real.truth, part, seed, t);
  ParallelFor(static_cast<int>(errors.size()), threads, "twin", [&](int j) {
    const Config& config = configs[j / per_config];
    const int within = j % per_config;
    if (within == 0) {
      const VoResult r = RunOnPairs(real.pairs, real.rig, config.vo);
      if (real_poses) (*real_poses)[j / per_config] = r.world_from_cam;
      errors[j] = ErrorsOf(real.truth, r);
      if (exact) (*exact)[j] = errors[j];
    } else {
      const VoResult r = RunOnTwin(twin, config.vo, within - 1);
      errors[j] = ErrorsOf(drawn[within - 1], r);
      if (exact) (*exact)[j] = ErrorsOf(real.truth, r);
    }
  });
  return errors;
}

// --validate K: the sequence cut into K consecutive parts; each part's twin is fitted on it (parts/N/) and
// predicts every part, itself (in sample) and the others (out of sample: its noise and calibration on their
// geometry, refitting nothing). validation.csv has one row per configuration and (fitted on, predicted) pair.
void Validate(const RealMatches& real, const TwinFlags& flags, const std::vector<Config>& configs, const fs::path& dir,
              int threads, std::string* csv, nlohmann::json* json, nlohmann::json* agreement, std::string* text) {
  const int K = flags.validate_parts, n = static_cast<int>(real.pairs.size());  // n / K >= kMinValidatePairs (RunTwin)
  std::vector<RealMatches> parts;
  std::vector<std::string> names;
  for (int i = 0; i < K; ++i) {
    const int first = i * n / K, last = (i + 1) * n / K;  // pairs [first, last): frames first .. last
    parts.push_back(PartOf(real, first, last - first));
    names.push_back(std::to_string(first) + "-" + std::to_string(last));
  }
  std::vector<TwinPart> fitted;
  std::vector<TwinModel> models;
  for (int i = 0; i < K; ++i) {
    fitted.push_back(BuildTwinPart(parts[i], flags, dir / "parts" / names[i], nullptr, threads));
    models.push_back({"frames " + names[i], fitted[i].scenario.noise, fitted[i].scenario.bias,
                      fitted[i].truth_trans_sd_mm, fitted[i].truth_rot_sd_deg});
  }
  *csv = "config,fitted_frames,predicted_frames,in_sample,real_trans_err_mm,twin_trans_err_mm,twin_trans_err_mm_ci95,"
         "twin_over_real,real_rot_err_deg,twin_rot_err_deg\n";
  *json = nlohmann::json::array();
  char line[512];
  std::snprintf(line, sizeof line, "  validation: %d parts of about %d pairs, each twin fitted on one and predicting each (%d trials)\n",
                K, n / K, flags.trials);
  *text = line;
  std::snprintf(line, sizeof line, "  %-22s %-9s %-9s %10s %22s %9s\n", "config", "fitted", "predicted", "real (mm)",
                "twin (mm, 95% CI)", "twin/real");
  *text += line;
  for (int i = 0; i < K; ++i) {
    for (int j = 0; j < K; ++j) {
      // In sample: the part's own twin; out of sample: part i's model on part j's geometry.
      const TwinPart predicted =
          i == j ? TwinPart{} : BuildTwinPart(parts[j], flags, dir / "parts" / (names[j] + "_from_" + names[i]),
                                              &models[i], threads);
      const TwinPart& twin = i == j ? fitted[i] : predicted;
      const std::vector<Errors> e = RunConfigs(parts[j], twin, configs, flags.trials, threads, flags.seed, nullptr);
      for (size_t c = 0; c < configs.size(); ++c) {
        const Errors& r = e[c * (1 + flags.trials)];
        std::vector<double> t_mm, r_deg;
        for (int t = 1; t <= flags.trials; ++t)
          t_mm.push_back(e[c * (1 + flags.trials) + t].trans_mm), r_deg.push_back(e[c * (1 + flags.trials) + t].rot_deg);
        const eval::SampleStats tt = eval::Describe(t_mm), tr = eval::Describe(r_deg);
        const double ratio = tt.mean / r.trans_mm;
        *csv += configs[c].name + "," + names[i] + "," + names[j] + "," + (i == j ? "1" : "0") + "," + Fixed(r.trans_mm, 4) +
                "," + Fixed(tt.mean, 4) + "," + FixedOrEmpty(tt.ci, 4) + "," + Fixed(ratio, 4) + "," + Fixed(r.rot_deg, 6) +
                "," + Fixed(tr.mean, 6) + "\n";
        json->push_back({{"config", configs[c].name}, {"fitted_frames", names[i]}, {"predicted_frames", names[j]},
                         {"in_sample", i == j}, {"real_trans_err_mm", r.trans_mm}, {"twin_trans_err_mm", tt.mean},
                         {"twin_trans_err_mm_ci95", JsonNumber(tt.ci)}, {"twin_over_real", ratio}});
        std::snprintf(line, sizeof line, "  %-22s %-9s %-9s %10.2f %13.2f +- %6.2f %8.2fx%s\n", configs[c].name.c_str(),
                      names[i].c_str(), names[j].c_str(), r.trans_mm, tt.mean, tt.ci, ratio, i == j ? " (in sample)" : "");
        *text += line;
      }
    }
  }
  for (int i = 0; i < K; ++i)
    *text += "  part " + names[i] + ": physical calibration " + PhysicalCalibrationLine(fitted[i].physical) + "\n";
  // Whether each candidate's values on the parts agree (every pair of parts), beside each part's own halves.
  for (size_t c = 0; K >= 2 && c < eval::CalibrationCandidates().size(); ++c) {
    bool all = true;
    double worst = 0;
    for (int i = 0; i < K; ++i)
      for (int j = i + 1; j < K; ++j) {
        double w = NAN;
        all = eval::CalibrationsAgree(fitted[i].physical.whole[c], fitted[j].physical.whole[c], &w) && all;
        if (std::isfinite(w)) worst = std::max(worst, w);
      }
    *text += "  calibration " + eval::CalibrationCandidates()[c].name + ": the parts " + (all ? "agree" : "disagree") +
             " (largest difference / its 95% bound " + Fixed(worst, 2) + ")\n";
    agreement->push_back({{"candidate", eval::CalibrationCandidates()[c].name}, {"parts_agree", all},
                          {"worst_ratio", worst}});
  }
  for (int i = 0; i < K; ++i)
  {
    std::snprintf(line, sizeof line,
                  "  part %s: border disparity %.2f px, step scale %.3f, noise sigma %.3f px (gain %.3f), ground truth's "
                  "error %.2f mm [%.2f, %.2f] and %.4f deg a pair per axis\n",
                  names[i].c_str(), fitted[i].border_px, fitted[i].step_scale, fitted[i].scenario.noise.sigma_px,
                  fitted[i].scenario.noise.radial_gain, fitted[i].truth_error.trans_sd_mm,
                  fitted[i].truth_error.trans_sd_ci_mm[0], fitted[i].truth_error.trans_sd_ci_mm[1],
                  fitted[i].truth_error.rot_sd_deg);
    *text += line;
  }
}

nlohmann::json TruthErrorJson(const eval::TruthErrorEstimate& g) {
  return {{"pairs", g.pairs},
          {"skipped", g.skipped},
          {"trans_sd_mm", g.trans_sd_mm},
          {"trans_sd_ci95_mm", g.trans_sd_ci_mm},
          {"rot_sd_deg", g.rot_sd_deg},
          {"rot_sd_ci95_deg", g.rot_sd_ci_deg},
          {"trans_spread_ratio", g.trans_spread_ratio},
          {"rot_spread_ratio", g.rot_spread_ratio},
          {"trans_bias_mm", {g.trans_bias_mm.x(), g.trans_bias_mm.y(), g.trans_bias_mm.z()}},
          {"trans_lag1", g.trans_lag1}};
}

int RunTwin(const TwinFlags& flags) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool kitti = !flags.frontend.kitti_root.empty() || !flags.frontend.tsukuba_root.empty();
  if (kitti == !flags.sequence.empty()) throw io::InputError("twin: give --kitti ROOT --seq NN or --sequence DIR (one of them)");
  if (!kitti && (flags.frontend.first != 0 || flags.frontend.last != -1))
    throw io::InputError("--first/--last: apply to --kitti (a matches folder is taken whole)");
  if (flags.trials < 2 || flags.trials > 10000) throw io::InputError("--trials: must be a whole number in [2, 10000] (the twin's CI needs two)");
  if (flags.threads < 0 || flags.threads > 256) throw io::InputError("--threads: must be in [0, 256] (0: every core)");
  CheckCutPx(flags.cut_px);
  if (flags.calibration != "fit" && flags.calibration != "physical" && flags.calibration != "none")
    throw io::InputError("--calibration: '" + flags.calibration + "' is not fit, physical or none");
  if (flags.configs.empty()) throw io::InputError("--configs: give at least one init/refine[+viso2]");
  if (!flags.from.empty() && flags.noiseless) throw io::InputError("--from: not with --noiseless (which has no noise to take)");
  if (!flags.from.empty() && flags.calibration != "fit")
    throw io::InputError("--calibration: not with --from (the calibration is the other twin's)");
  if (!flags.from.empty() && flags.validate_parts > 0)
    throw io::InputError("--validate: not with --from (each part's twin is fitted on it)");
  if (flags.noiseless && flags.validate_parts > 0) throw io::InputError("--validate: not with --noiseless");
  std::vector<Config> configs;
  for (const std::string& c : flags.configs) {
    for (const Config& d : configs)
      if (d.name == c) throw io::InputError("--configs: '" + c + "' given twice");
    configs.push_back(ParseConfig(c, flags.seed));
  }
  const int threads = flags.threads > 0 ? flags.threads : std::max(1u, std::thread::hardware_concurrency());
  // Every input that can be refused cheaply is read before the front end and the fits run.
  std::optional<sim::Scenario> reference_scenario;
  if (!flags.reference.empty()) reference_scenario = io::LoadScenarioFile(flags.reference);
  io::StagedDirectory staged(flags.out, "twin.yaml");  // refuses a --out that is someone else's folder, before any work
  const fs::path dir = staged.path();

  // 1. The real matches, once.
  const RealMatches loaded =
      kitti ? LoadFrontendMatches(flags.frontend, kRowEvery, /*require_truth=*/true) : LoadMatchesFolder(flags.sequence);
  if (loaded.truth.empty()) throw io::InputError(loaded.source + ": the twin needs the ground truth (poses/NN.txt)");
  if (loaded.truth.size() != loaded.pairs.size() + 1)
    throw io::InputError(loaded.source + ": " + std::to_string(loaded.truth.size()) + " poses for " +
                         std::to_string(loaded.pairs.size()) + " pairs (expected pairs + 1)");
  if (flags.validate_parts > 0 && static_cast<int>(loaded.pairs.size()) / flags.validate_parts < kMinValidatePairs)
    throw io::InputError("--validate: " + std::to_string(loaded.pairs.size()) + " pairs make parts of fewer than " +
                         std::to_string(kMinValidatePairs) + " pairs");
  // Its poses rebased to the first (a poses file need not start at the identity; the replay does, PartOf).
  const RealMatches real = PartOf(loaded, 0, static_cast<int>(loaded.pairs.size()));
  const std::string source = fs::absolute(real.source).lexically_normal().string();
  const auto t_frontend = Clock::now();

  // 2-4. The twin of the whole sequence: its geometry, and its noise and calibration fitted on it, or (--from)
  // another twin's.
  std::optional<TwinModel> from;
  if (!flags.from.empty()) from = LoadTwinModel(flags.from);
  const TwinPart whole = BuildTwinPart(real, flags, dir, from ? &*from : nullptr, threads);
  const sim::Scenario& s = whole.scenario;
  const eval::TwinGeometry& geometry = whole.geometry;
  const eval::TwinNoise& noise = whole.noise;
  const auto t_fit = Clock::now();

  // 5. Every configuration on the real matches and on the twin's trials.
  const int per_config = 1 + flags.trials;
  std::vector<std::vector<Rigid3>> real_poses(configs.size());
  std::vector<Errors> exact_errors;
  const std::vector<Errors> errors =
      RunConfigs(real, whole, configs, flags.trials, threads, flags.seed, &real_poses, &exact_errors);
  // 5a. Out of sample (--validate): each part's twin predicts the others, on their geometry.
  std::string validation_csv, validation_text;
  nlohmann::json validation_json, calibration_agreement = nlohmann::json::array();
  if (flags.validate_parts > 0)
    Validate(real, flags, configs, dir, threads, &validation_csv, &validation_json, &calibration_agreement,
             &validation_text);
  const auto t_runs = Clock::now();

  // 5b. The gap (with --reference): the reference scenario's own prediction, and the twin with one factor at a
  // time taken from the reference.
  GapStudy gap;
  if (!flags.reference.empty()) {
    std::vector<std::vector<double>> twin_mm(configs.size());
    for (size_t c = 0; c < configs.size(); ++c)
      for (int t = 1; t < per_config; ++t)  // the factors are simulations against their exact truth: so is the twin
        twin_mm[c].push_back(exact_errors[c * per_config + t].trans_mm);
    gap = RunGapStudy(*reference_scenario, s, configs, twin_mm, flags.trials, threads);
  }
  const auto t_factors = Clock::now();

  // 6. The outputs.
  fs::create_directory(dir / "real_poses");
  std::string csv =
      "config,real_trans_err_mm,real_rot_err_deg,twin_trans_err_mm,twin_trans_err_mm_ci95,twin_rot_err_deg,"
      "twin_over_real,real_step_ratio,twin_step_ratio,real_failed_pairs,twin_failed_pairs_mean,real_poses,"
      "twin_truth_trans_err_mm,twin_truth_rot_err_deg\n";
  nlohmann::json configs_json = nlohmann::json::object();
  std::vector<std::string> names;
  std::vector<double> real_bar, twin_bar, twin_ci;
  std::printf("twin of %s: %zu pairs, %d rows (%d dropped), %d inliers, %d tracks of >= 2 pairs\n", source.c_str(),
              real.pairs.size(), geometry.rows, geometry.dropped, geometry.inliers, geometry.tracks);
  if (flags.noiseless)  // the real rows' outlier kinds are not simulated: the twin has none
    std::printf("  noise none (noiseless); outliers none (the real sequence's %d are left out)\n",
                geometry.uniform + geometry.near_miss + geometry.wrong_disparity);
  else
    std::printf("  noise %s, sigma %.3f px at the centre, radial gain %.3f; outliers %.1f%% (uniform %d, near miss %d, "
                "wrong disparity %d)\n",
                from ? ("from " + from->source).c_str() : noise.family.Name().c_str(), noise.noise.sigma_px,
                noise.noise.radial_gain, 100 * s.outliers.rate, geometry.uniform, geometry.near_miss,
                geometry.wrong_disparity);
  std::printf("  calibration%s: border disparity %.2f px, step scale %.2f (baseline %+.4f m); real step ratio %.4f "
              "(%.4f with the weights)\n",
              from ? " (given)" : "", whole.border_px, whole.step_scale, s.bias.baseline_m,
              whole.real_reference.step_ratio, whole.real_reference_viso2.step_ratio);
  if (!flags.noiseless && !from)
    std::printf("  physical calibration (from the rows, each pair's motion free): %s\n",
                PhysicalCalibrationLine(whole.physical).c_str());
  if (!flags.noiseless) {
    const eval::TruthErrorEstimate& g = whole.truth_error;
    const eval::TruthErrorEstimate& c = whole.truth_error_covariance;
    std::printf("  ground truth's own error (MSAC + BA's spread beyond its twin's, %d pairs): %.2f mm [%.2f, %.2f] and "
                "%.4f deg [%.4f, %.4f] a pair per axis (spread real / twin %.2f, %.2f; lag-1 correlation %+.2f); "
                "beyond its covariances (a bound): %.2f mm, %.4f deg\n",
                g.pairs, g.trans_sd_mm, g.trans_sd_ci_mm[0], g.trans_sd_ci_mm[1], g.rot_sd_deg, g.rot_sd_ci_deg[0],
                g.rot_sd_ci_deg[1], g.trans_spread_ratio, g.rot_spread_ratio, g.trans_lag1, c.trans_sd_mm,
                c.rot_sd_deg);
  }
  std::printf("  %-22s %12s %22s %8s %18s\n", "config", "real (mm)", "twin (mm, 95% CI)", "twin/real",
              "twin, exact truth");
  for (size_t c = 0; c < configs.size(); ++c) {
    const Errors& r = errors[c * per_config];
    std::vector<double> t_mm, r_deg, steps, failed, exact_mm, exact_deg;
    for (int t = 1; t < per_config; ++t) {
      const Errors& e = errors[c * per_config + t];
      t_mm.push_back(e.trans_mm), r_deg.push_back(e.rot_deg), steps.push_back(e.step_ratio), failed.push_back(e.failed);
      exact_mm.push_back(exact_errors[c * per_config + t].trans_mm);
      exact_deg.push_back(exact_errors[c * per_config + t].rot_deg);
    }
    const eval::SampleStats te = eval::Describe(exact_mm), tre = eval::Describe(exact_deg);
    const eval::SampleStats tt = eval::Describe(t_mm), tr = eval::Describe(r_deg), ts = eval::Describe(steps), tf = eval::Describe(failed);
    std::string file = configs[c].name;
    std::replace(file.begin(), file.end(), '/', '-');
    std::replace(file.begin(), file.end(), '+', '_');
    const std::string rel = "real_poses/" + file + ".txt";
    io::WriteFileAtomic(dir / rel, io::FormatPoses(real_poses[c]));
    const double ratio = tt.mean / r.trans_mm;
    csv += configs[c].name + "," + Fixed(r.trans_mm, 4) + "," + Fixed(r.rot_deg, 6) + "," + Fixed(tt.mean, 4) + "," +
           FixedOrEmpty(tt.ci, 4) + "," + Fixed(tr.mean, 6) + "," + Fixed(ratio, 4) + "," + Fixed(r.step_ratio, 5) + "," +
           Fixed(ts.mean, 5) + "," + std::to_string(r.failed) + "," + Fixed(tf.mean, 2) + "," + rel + "," +
           Fixed(te.mean, 4) + "," + Fixed(tre.mean, 6) + "\n";
    configs_json[configs[c].name] = {{"real_trans_err_mm", r.trans_mm}, {"real_rot_err_deg", r.rot_deg},
                                     {"real_step_ratio", r.step_ratio}, {"twin_trans_err_mm", t_mm},
                                     {"twin_rot_err_deg", r_deg},       {"twin_step_ratio", steps},
                                     {"twin_over_real", ratio},         {"twin_truth_trans_err_mm", exact_mm},
                                     {"twin_truth_rot_err_deg", exact_deg}};
    names.push_back(configs[c].name), real_bar.push_back(r.trans_mm), twin_bar.push_back(tt.mean), twin_ci.push_back(tt.ci);
    std::printf("  %-22s %12.2f %13.2f +- %6.2f %8.2fx %18.2f\n", configs[c].name.c_str(), r.trans_mm, tt.mean, tt.ci,
                ratio, te.mean);
  }
  io::WriteFileAtomic(dir / "comparison.csv", csv);
  if (!gap.csv.empty()) io::WriteFileAtomic(dir / "factors.csv", gap.csv);
  // The ranking: for every two configurations, the real difference of their per-pair errors (paired over the
  // pairs, its 95% CI) and the twin's (paired over the trials). Where the real CI excludes 0, does the twin's
  // difference have the same sign?
  std::string ranking =
      "config_a,config_b,real_diff_mm,real_diff_ci95,twin_diff_mm,twin_diff_ci95,real_separated,twin_agrees\n";
  int separated = 0, agree = 0, undefined = 0;
  std::string disagreements;
  for (size_t a = 0; a < configs.size(); ++a) {
    for (size_t b = a + 1; b < configs.size(); ++b) {
      const Errors& ra = errors[a * per_config];
      const Errors& rb = errors[b * per_config];
      std::vector<double> real_diff, twin_diff;
      for (size_t k = 0; k < ra.pair_trans_mm.size(); ++k) real_diff.push_back(ra.pair_trans_mm[k] - rb.pair_trans_mm[k]);
      for (int t = 1; t < per_config; ++t)
        twin_diff.push_back(errors[a * per_config + t].trans_mm - errors[b * per_config + t].trans_mm);
      const eval::SampleStats rd = eval::Describe(real_diff), td = eval::Describe(twin_diff);
      // Fewer than two pairs give no CI (NaN): not separated, and the row says so with empty fields.
      const bool defined = std::isfinite(rd.ci);
      const bool sep = defined && std::abs(rd.mean) > rd.ci;
      undefined += !defined;
      const bool same = (rd.mean > 0) == (td.mean > 0);
      separated += sep;
      agree += sep && same;
      if (sep && !same) disagreements += " " + configs[a].name + " vs " + configs[b].name + ";";
      ranking += configs[a].name + "," + configs[b].name + "," + Fixed(rd.mean, 4) + "," + FixedOrEmpty(rd.ci, 4) + "," +
                 Fixed(td.mean, 4) + "," + FixedOrEmpty(td.ci, 4) + "," + (defined ? (sep ? "1" : "0") : "") + "," +
                 (sep ? (same ? "1" : "0") : "") + "\n";
    }
  }
  io::WriteFileAtomic(dir / "ranking.csv", ranking);
  if (!validation_csv.empty()) io::WriteFileAtomic(dir / "validation.csv", validation_csv);
  std::fputs(gap.text.c_str(), stdout);
  std::fputs(validation_text.c_str(), stdout);
  if (undefined > 0)
    std::printf("  ranking: no real CI from %zu pair%s (a CI needs two): no pair of configurations is separated\n",
                real.pairs.size(), real.pairs.size() == 1 ? "" : "s");
  else
    std::printf("  ranking: the real CIs separate %d of %zu pairs of configurations; the twin ranks %d of them the same%s%s\n",
                separated, configs.size() * (configs.size() - 1) / 2, agree, disagreements.empty() ? "" : ", not:",
                disagreements.c_str());
  io::WriteFileAtomic(dir / "twin_real_vs_twin.svg",
                      FigureSvg("real frames against their twin: " + source, names,
                                real_bar, twin_bar, twin_ci));
  const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  nlohmann::json band = nlohmann::json::array();
  for (size_t b = 0; b < noise.band_rho2.size(); ++b)
    band.push_back({{"rho2_mean", noise.band_rho2[b]}, {"sigma_px", noise.band_sigma_px[b]}});
  nlohmann::json j = {
      {"source", source},
      {"pairs", real.pairs.size()},
      {"trials", flags.trials},
      {"seed", flags.seed},
      {"cut_px", flags.cut_px},
      {"noiseless", flags.noiseless},
      {"geometry",
       {{"rows", geometry.rows}, {"dropped", geometry.dropped}, {"inliers", geometry.inliers},
        {"uniform", geometry.uniform}, {"near_miss", geometry.near_miss}, {"wrong_disparity", geometry.wrong_disparity},
        {"tracks", geometry.tracks}, {"tracked_rows", geometry.tracked_rows},
        {"mean_track_frames", geometry.mean_track_frames},
        {"median_residual_estimated_px", geometry.median_residual_estimated_px},
        {"median_residual_truth_px", geometry.median_residual_truth_px}}},
      {"noise",
       {{"family", noise.family.Name()}, {"sigma_px", noise.noise.sigma_px}, {"radial_gain", noise.noise.radial_gain},
        {"component_sigma_px", noise.component_sigma_px}, {"bands", band}, {"samples", noise.samples},
        {"reproduces", noise.family.reproduces}, {"misfit", noise.family.misfit},
        {"closed_form", {{"family", whole.closed_form.family.Name()}, {"sigma_px", whole.closed_form.noise.sigma_px},
                         {"radial_gain", whole.closed_form.noise.radial_gain}}},
        {"candidates", whole.candidates}}},
      {"row_offset",
       {{"intercept_px", whole.row_offset.intercept_px}, {"slope", whole.row_offset.slope}, {"used", whole.row_offset.used},
        {"right_rotation_deg",
         {s.bias.right_rotation_deg.x(), s.bias.right_rotation_deg.y(), s.bias.right_rotation_deg.z()}}}},
      {"calibration", whole.calibration},
      {"from", from ? nlohmann::json(from->source) : nlohmann::json(nullptr)},
      {"truth_error", TruthErrorJson(whole.truth_error)},
      {"truth_error_covariance_bound", TruthErrorJson(whole.truth_error_covariance)},
      {"validation", flags.validate_parts > 0 ? validation_json : nlohmann::json(nullptr)},
      {"calibration_agreement_between_parts",
       flags.validate_parts > 0 ? calibration_agreement : nlohmann::json(nullptr)},
      {"factors", gap.json},
      {"configs", configs_json},
      {"seconds",
       {{"front_end", seconds(t0, t_frontend)}, {"fit", seconds(t_frontend, t_fit)}, {"runs", seconds(t_fit, t_runs)},
        {"factors", seconds(t_runs, t_factors)}, {"total", seconds(t0, Clock::now())}}}};
  io::WriteFileAtomic(dir / "twin.json", j.dump(1) + "\n");
  staged.Commit();
  std::printf("  %.0f s (front end %.0f s, fit %.0f s, runs %.0f s, factors %.0f s); wrote %s/{twin.yaml, twin_points.csv, "
              "poses.txt, comparison.csv, ranking.csv,%s%s twin.json, twin_real_vs_twin.svg, real_poses/}\n",
              seconds(t0, Clock::now()), seconds(t0, t_frontend), seconds(t_frontend, t_fit), seconds(t_fit, t_runs),
              seconds(t_runs, t_factors), flags.out.c_str(), gap.csv.empty() ? "" : " factors.csv,",
              validation_csv.empty() ? "" : " validation.csv, parts/,");
  return 0;
}

Command AddTwinCommand(CLI::App* app) {
  struct Flags {
    TwinFlags twin;
    std::string configs = "msac/motion,msac/ba,msac/ba_noise,acransac/ba,msac/motion+viso2,msac/ba+viso2";
    std::string validate;
  };
  auto f = std::make_shared<Flags>();
  TwinFlags& tw = f->twin;
  CLI::App* cmd = app->add_subcommand(
      "twin", "the simulated twin of a real sequence: real against twin per configuration (docs/real-sequences.md)");
  cmd->add_option("--kitti", tw.frontend.kitti_root, "KITTI Odometry root (the front end runs once)");
  cmd->add_option("--seq", tw.frontend.seq, "sequence number, e.g. 06");
  cmd->add_option("--first", tw.frontend.first, "first frame")->capture_default_str();
  cmd->add_option("--last", tw.frontend.last, "last frame (-1: the last)")->capture_default_str();
  cmd->add_option("--sequence", tw.sequence, "or a matches folder with poses.txt (noisevo matches or simulate)");
  cmd->add_option("--out", tw.out, "output folder")->required();
  cmd->add_option("--configs", f->configs,
                  "configuration names as results write them (msac/ba: the paper's isotropic model; "
                  "msac+propagated/ba), comma-separated")
      ->capture_default_str();
  cmd->add_option("--trials", tw.trials, "simulated trials of the twin per configuration")->capture_default_str();
  cmd->add_option("--threads", tw.threads, "threads (0: every core)")->capture_default_str();
  cmd->add_option("--seed", tw.seed, "the twin's and the estimators' seed")->capture_default_str()->check(kUint64Text);
  cmd->add_option("--cut", tw.cut_px, "inlier bound on a row's two-view residual (px)")->capture_default_str();
  cmd->add_option("--calibration", tw.calibration,
                  "fit: fit the border disparity error and the step scale to the real step ratios; physical: the "
                  "calibration the rows measure (a border term, a right principal point, ...; stable between the "
                  "halves), the step scale fitted; none")
      ->capture_default_str();
  cmd->add_flag("--noiseless", tw.noiseless,
                "the geometry alone: exact rows, no outliers, the nominal calibration (the twin's self-test)");
  cmd->add_option("--reference", tw.reference,
                  "a scenario (e.g. scenarios/kitti_calibrated.yaml): its prediction, and the twin with one factor "
                  "at a time from it (factors.csv)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--from", tw.from,
                  "another twin's --out folder: its noise and calibration on this sequence's geometry, refitting "
                  "neither (prediction on frames it was not fitted on)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--validate", f->validate,
                  "halves, or K (2-10) consecutive parts: each part's twin fitted on it predicts the others "
                  "(validation.csv, parts/)");
  AddFrontendFlags(cmd, &tw.frontend.options);
  return {cmd, [f] {
            TwinFlags& t = f->twin;
            if (!f->validate.empty()) {
              int k = 0;
              const std::string& v = f->validate;
              if (v == "halves") {
                k = 2;
              } else if (v.size() <= 2 && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })) {
                k = std::stoi(v);
              }
              if (k < 2 || k > 10) throw io::InputError("--validate: '" + v + "' is not halves or a whole number in [2, 10]");
              t.validate_parts = k;
            }
            t.configs.clear();
            const std::string& list = f->configs;
            for (size_t a = 0, b; a <= list.size(); a = b + 1) {
              b = std::min(list.find(',', a), list.size());
              if (b > a) t.configs.push_back(list.substr(a, b - a));
            }
            return RunTwin(t);
          }};
}

}  // namespace noisevo::cli
