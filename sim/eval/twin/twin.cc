#include "sim/eval/twin/twin.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "estimators/geometry/random.h"
#include "sim/eval/monte_carlo.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/statistics.h"
#include "sim/eval/trajectory_metrics.h"
#include "sim/simulator.h"

namespace noisevo::eval {
namespace {

// The calibration grid: the border disparity error b (px) and the step scale s (the baseline error B (1/s - 1)).
constexpr double kBorderGrid[] = {0.0, 0.35, 0.7, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0};
constexpr double kScaleGrid[] = {0.99, 1.0, 1.01, 1.02, 1.03, 1.04, 1.06, 1.08};
constexpr int kFitTrials = 2;

// The factors of the gap study (docs/real-sequences.md#the-twin), each the twin with one factor taken from the
// reference scenario instead (its noise, calibration, outliers, rows per pair, depths), and the twin without the
// correlation along its tracks.
constexpr const char* kFactors[] = {"noise", "calibration", "outliers", "rows", "depth", "tracks"};

// ParallelFor with the settings' threads and a progress reporter for `what`.
void Parallel(const TwinSettings& settings, long n, const char* what, const std::function<void(long)>& job) {
  ParallelOptions o;
  o.threads = settings.threads;
  if (settings.progress) o.progress = settings.progress(what, n);
  ParallelFor(n, o, job);
}

std::vector<Vector6d> TangentErrorsOf(const std::vector<Rigid3>& world_from_cam, const VoResult& run) {
  std::vector<Vector6d> d;
  for (size_t k = 0; k < run.pairs.size(); ++k)
    d.push_back(run.pairs[k].success
                    ? TangentError(run.pairs[k].curr_from_prev, world_from_cam[k + 1].Inverse() * world_from_cam[k])
                    : Vector6d::Constant(NAN));
  return d;
}

TruthErrorEstimate TruthErrorOf(const std::vector<Rigid3>& world_from_cam, const VoResult& run,
                                      std::uint64_t seed) {
  std::vector<Rigid3> truth, estimate;
  std::vector<Matrix6d> covariance;
  for (size_t k = 0; k < run.pairs.size(); ++k) {
    const PairEstimate& p = run.pairs[k];
    truth.push_back(world_from_cam[k + 1].Inverse() * world_from_cam[k]);
    estimate.push_back(p.curr_from_prev);
    covariance.push_back(p.success ? p.refine.motion_covariance : Matrix6d::Constant(NAN));
  }
  return EstimateTruthError(truth, estimate, covariance, seed);
}

std::vector<Rigid3> DrawnTruth(const std::vector<Rigid3>& world_from_cam, const TwinPart& part, std::uint64_t seed,
                               int trial) {
  if (part.truth_trans_sd_mm == 0 && part.truth_rot_sd_deg == 0) return world_from_cam;
  std::vector<Rigid3> drawn = {world_from_cam[0]};
  for (size_t k = 1; k < world_from_cam.size(); ++k) {
    const Rigid3 motion = world_from_cam[k].Inverse() * world_from_cam[k - 1];
    const Rigid3 noisy = PerturbMotion(motion, 1e-3 * part.truth_trans_sd_mm, part.truth_rot_sd_deg * M_PI / 180,
                                             seed, static_cast<int>(k), static_cast<std::uint64_t>(trial));
    drawn.push_back(drawn.back() * noisy.Inverse());
  }
  return drawn;
}

bool FactorIsTheTwins(const std::string& factor, const sim::Scenario& twin, const sim::Scenario& ref,
                      const std::function<bool(const sim::Scenario&, const sim::Scenario&)>& same) {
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
  return same(v, twin);
}

bool FactorDefined(const std::string& factor, const sim::Scenario& twin, const sim::Scenario& ref,
                   const std::function<bool(const sim::Scenario&, const sim::Scenario&)>& same) {
  return factor != std::string("depth") || ref.scene.type != sim::SceneType::kPoints ||
         FactorIsTheTwins(factor, twin, ref, same);
}

sim::Scenario FactorVariant(const std::string& factor, const sim::Scenario& twin, const sim::Scenario& ref,
                            const std::vector<Rigid3>& world_from_cam,
                            const std::function<bool(const sim::Scenario&, const sim::Scenario&)>& same) {
  if (FactorIsTheTwins(factor, twin, ref, same)) return twin;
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

// The border disparity error b and the step scale s (as a baseline error B (1/s - 1)) on a grid, whose twin gives
// the reference's mean step ratio, without and with the LIBVISO2 weights, closest to the real ones `real` (least
// squares on their logs; kFitTrials trials of each, trials 1000 + t) over `borders` (kBorderGrid).
// Each cell's mean step ratios of the reference without and with the LIBVISO2 weights on the twin under the cell's
// border term and step scale (`trials` trials of each, trials 1000 + t), and their loss against the real ones `real`
// (least squares on their logs); all cells' runs in one pool.
void EvaluateCells(const sim::Scenario& twin, const std::vector<Rigid3>& truth, const std::array<double, 2>& real,
                   const TwinSettings& settings, int trials, std::vector<TwinGridCell>* cells) {
  const std::array<const TwinConfig*, 2> configs = {&settings.reference, &settings.reference_viso2};
  const int per_cell = 2 * trials;
  std::vector<double> ratio(cells->size() * per_cell, NAN);
  Parallel(settings, static_cast<long>(ratio.size()), "twin calibration", [&](long j) {
    const TwinGridCell& c = (*cells)[j / per_cell];
    sim::Scenario cell = twin;
    cell.bias.border_disparity_px = c.border_px;
    cell.bias.baseline_m = twin.rig.baseline * (1 / c.step_scale - 1);
    const sim::SequenceSimulator simulator(cell);
    const int within = static_cast<int>(j % per_cell);
    ratio[j] = TwinErrorsOf(truth, RunVoOnTrial(simulator, configs[within / trials]->vo,
                                                1000 + static_cast<std::uint64_t>(within % trials)))
                   .step_ratio;
  });
  for (size_t c = 0; c < cells->size(); ++c) {
    double mean[2] = {0, 0};
    for (int w = 0; w < 2; ++w)
      for (int t = 0; t < trials; ++t) mean[w] += ratio[c * per_cell + w * trials + t] / trials;
    TwinGridCell& cell = (*cells)[c];
    cell.loss = std::pow(std::log(mean[0] / real[0]), 2) + std::pow(std::log(mean[1] / real[1]), 2);
    cell.step_ratio = mean[0], cell.step_ratio_viso2 = mean[1];
  }
}

std::vector<TwinGridCell> FitBorderAndScale(const sim::Scenario& twin, const std::vector<Rigid3>& truth,
                                            const std::array<double, 2>& real, const TwinSettings& settings,
                                            const std::vector<double>& borders, double* chosen_b, double* chosen_s) {
  std::vector<TwinGridCell> cells;
  for (double b : borders)
    for (double sc : kScaleGrid) cells.push_back({b, sc});
  EvaluateCells(twin, truth, real, settings, kFitTrials, &cells);
  double best = INFINITY;
  for (const TwinGridCell& c : cells)
    if (c.loss < best) best = c.loss, *chosen_b = c.border_px, *chosen_s = c.step_scale;
  return cells;
}

// The step scale for a given calibration (kPhysical): a baseline error B (1/s - 1) scales every depth, so every
// step, by s, and the twin's step ratio is s times its ratio at s = 1 (to first order; its robust parts aside).
// The scale is solved for, not searched on a grid (whose 1% steps moved 06's twin errors by 50%): s = exp(mean_i
// log(real_i / twin_i)) over the reference without and with the LIBVISO2 weights, twin_i at the current s
// (kScaleTrials trials each), from s = 1, then once more at that s. The cells are the two evaluations.
constexpr int kScaleTrials = 6;
std::vector<TwinGridCell> SolveScale(const sim::Scenario& twin, const std::vector<Rigid3>& truth,
                                     const std::array<double, 2>& real, const TwinSettings& settings, double border_px,
                                     double* chosen_s) {
  std::vector<TwinGridCell> cells;
  double scale = 1.0;
  for (int round = 0; round < 2; ++round) {
    std::vector<TwinGridCell> cell = {{border_px, scale}};
    EvaluateCells(twin, truth, real, settings, kScaleTrials, &cell);
    cells.push_back(cell[0]);
    const double step = 0.5 * (std::log(real[0] / cell[0].step_ratio) + std::log(real[1] / cell[0].step_ratio_viso2));
    if (!std::isfinite(step)) break;
    scale *= std::exp(std::clamp(step, -0.2, 0.2));
  }
  *chosen_s = scale;
  return cells;
}

}  // namespace

TwinErrors TwinErrorsOf(const std::vector<Rigid3>& truth, const VoResult& r) {
  TwinErrors e;
  std::vector<Rigid3> estimates;
  for (const auto& pair : r.pairs) estimates.push_back(pair.curr_from_prev);
  const PairErrors pair = ErrorsAgainstTruth(truth, estimates);  // vo's per-pair errors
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

RealSequence PartOf(const RealSequence& real, int first, int count) {
  RealSequence part;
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

TwinPart BuildTwinPart(const RealSequence& real, const TwinSettings& settings, const TwinModel* given,
                       const TwinStore& store, const std::string& folder) {
  TwinPart part;
  const std::vector<Rigid3>& truth = real.truth;
  // The estimated motion the noise is measured about (the reference, MSAC + BA), then the geometry and the noise.
  part.reference_run = RunVoOnPairs(real.pairs, real.rig, settings.reference.vo);
  part.truth_error_covariance = TruthErrorOf(real.truth, part.reference_run, settings.seed);
  std::vector<Rigid3> estimated;
  for (const PairEstimate& p : part.reference_run.pairs) estimated.push_back(p.curr_from_prev);
  TwinOptions twin_options;
  twin_options.cut_px = settings.cut_px;
  part.geometry = BuildTwinGeometry(real.rig, truth, real.pairs, estimated, twin_options);
  const TwinGeometry& geometry = part.geometry;
  const bool fit = !given && !settings.noiseless;
  if (fit) {
    try {
      part.noise = FitTwinNoise(real.rig, geometry, settings.cut_px);
    } catch (const std::invalid_argument& e) {
      throw TwinInputError(real.source + ": " + e.what());
    }
    if (real.row_dv.size() >= 20)
      part.row_offset = FitRowOffset(real.row_dv, real.row_ul, real.rig.cx, settings.cut_px);
    CalibrationFitOptions calibration_options;
    calibration_options.cut_px = settings.cut_px;
    calibration_options.seed = settings.seed;
    // The rectification's roll and pitch the stereo rows measure (the twin's right_rotation_deg below) move uR
    // too: the physical parameters are fitted on what they leave.
    if (part.row_offset.used > 0)
      calibration_options.known.right_rotation_deg =
          Eigen::Vector3d(part.row_offset.intercept_px / real.rig.f, 0.0, -part.row_offset.slope) * (180.0 / M_PI);
    part.physical = FitPhysicalCalibration(real.rig, truth, real.pairs, calibration_options);
  }

  // The twin scenario; its files first (the store's), read back as `noisevo simulate` will read them.
  sim::Scenario& s = part.scenario;
  s.name = "twin";
  s.description = "the simulated twin of " + real.source + " (noisevo twin)";
  s.seed = settings.seed;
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
  if (settings.noiseless) {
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
  s.trajectory.replay_world_from_cam = truth;
  s.scene.points = points;
  if (store.round_trip) store.round_trip(folder, &s);
  // The noise fitted by simulation, from the closed-form fit (sim/eval/twin_fit.h).
  if (fit) {
    const TwinNoiseCalibration calibrated = CalibrateTwinNoise(s, geometry, part.noise, twin_options);
    part.noise_candidates = calibrated.candidates;
    part.closed_form = part.noise;
    part.noise = calibrated.chosen;
    s.noise = part.noise.noise;
  } else {
    part.noise.noise = s.noise;
  }

  // The calibration: the border disparity error and the step scale whose twin gives the reference's mean step
  // ratio, without and with the LIBVISO2 weights, closest to the real ones (least squares on their logs).
  part.real_reference = TwinErrorsOf(truth, part.reference_run);
  part.real_reference_viso2 = TwinErrorsOf(truth, RunVoOnPairs(real.pairs, real.rig, settings.reference_viso2.vo));
  TwinCalibration& calibration = part.calibration;
  const char* mode_name = settings.calibration == TwinCalibrationMode::kFit        ? "fit"
                          : settings.calibration == TwinCalibrationMode::kPhysical ? "physical"
                                                                                   : "none";
  calibration.mode = settings.noiseless ? "none (noiseless)" : given ? "from " + given->source : mode_name;
  calibration.real_step_ratio = part.real_reference.step_ratio;
  calibration.real_step_ratio_viso2 = part.real_reference_viso2.step_ratio;
  calibration.physical_fitted = fit;
  // kPhysical: the kept physical parameters (the border term, a right principal point, ...) as the rows measure
  // them, and only the step scale from the step ratios (the rows cannot see a scale).
  const bool physical_asked = fit && settings.calibration == TwinCalibrationMode::kPhysical;
  const CalibrationEstimate* physical = physical_asked ? part.physical.Kept() : nullptr;
  if (physical_asked && !physical) {  // the grid's border and scale instead, said so
    calibration.mode = "fit (physical asked: no candidate is stable and supported)";
    std::fprintf(stderr, "twin: %s: --calibration physical: no candidate calibration is stable between the halves "
                 "and supported; the border and the step scale are fitted to the step ratios instead\n",
                 real.source.c_str());
  }
  if (physical) {
    const sim::CalibrationBias b = physical->AsBias(real.rig);
    s.bias.right.cx_px = b.right.cx_px, s.bias.right.focal_px = b.right.focal_px, s.bias.right.k1 = b.right.k1;
    s.bias.k1 = b.k1;
  }
  const std::array<double, 2> real_ratios = {part.real_reference.step_ratio, part.real_reference_viso2.step_ratio};
  if (physical) {
    calibration.border_px = physical->AsBias(real.rig).border_disparity_px;
    calibration.grid = SolveScale(s, truth, real_ratios, settings, calibration.border_px, &calibration.step_scale);
    s.bias.border_disparity_px = calibration.border_px;
    s.bias.baseline_m = s.rig.baseline * (1 / calibration.step_scale - 1);
  } else if (fit && settings.calibration != TwinCalibrationMode::kNone) {
    const std::vector<double> borders(std::begin(kBorderGrid), std::end(kBorderGrid));
    calibration.grid =
        FitBorderAndScale(s, truth, real_ratios, settings, borders, &calibration.border_px, &calibration.step_scale);
    s.bias.border_disparity_px = calibration.border_px;
    s.bias.baseline_m = s.rig.baseline * (1 / calibration.step_scale - 1);
  } else if (given) {
    calibration.border_px = s.bias.border_disparity_px;
    calibration.step_scale = 1 / (1 + s.bias.baseline_m / s.rig.baseline);
  }
  // The ground truth's own error against the twin of the reference (trials 0 .. trials - 1, as the comparison's).
  if (!settings.noiseless) {
    const sim::SequenceSimulator simulator(s);
    std::vector<std::vector<Vector6d>> twin_d(settings.trials);
    Parallel(settings, settings.trials, "twin truth error", [&](long t) {
      twin_d[t] = TangentErrorsOf(truth, RunVoOnTrial(simulator, settings.reference.vo, static_cast<std::uint64_t>(t)));
    });
    part.truth_error = EstimateTruthErrorAgainstTwin(TangentErrorsOf(truth, part.reference_run), twin_d, settings.seed);
    part.truth_trans_sd_mm = given ? given->truth_trans_sd_mm : part.truth_error.trans_sd_mm;
    part.truth_rot_sd_deg = given ? given->truth_rot_sd_deg : part.truth_error.rot_sd_deg;
  }
  calibration.baseline_m = s.bias.baseline_m;
  {
    const std::string why = sim::CheckScenario(s);
    if (!why.empty()) throw std::invalid_argument(why);
  }
  if (store.write) store.write(folder, s);
  return part;
}

std::vector<TwinErrors> RunTwinConfigs(const RealSequence& real, const TwinPart& part,
                                       const std::vector<TwinConfig>& configs, const TwinSettings& settings,
                                       std::vector<std::vector<Rigid3>>* real_poses, std::vector<TwinErrors>* exact) {
  const int trials = settings.trials;
  const sim::SequenceSimulator twin(part.scenario);
  const int per_config = 1 + trials;
  std::vector<TwinErrors> errors(configs.size() * per_config);
  if (exact) exact->assign(errors.size(), TwinErrors{});
  if (real_poses) real_poses->assign(configs.size(), {});
  std::vector<std::vector<Rigid3>> drawn(trials);  // once a trial, for every configuration
  for (int t = 0; t < trials; ++t) drawn[t] = DrawnTruth(real.truth, part, settings.seed, t);
  Parallel(settings, static_cast<long>(errors.size()), "twin", [&](long j) {
    const TwinConfig& config = configs[j / per_config];
    const int within = static_cast<int>(j % per_config);
    if (within == 0) {
      const VoResult r = RunVoOnPairs(real.pairs, real.rig, config.vo);
      if (real_poses) (*real_poses)[j / per_config] = r.world_from_cam;
      errors[j] = TwinErrorsOf(real.truth, r);
      if (exact) (*exact)[j] = errors[j];
    } else {
      const VoResult r = RunVoOnTrial(twin, config.vo, static_cast<std::uint64_t>(within - 1));
      errors[j] = TwinErrorsOf(drawn[within - 1], r);
      if (exact) (*exact)[j] = TwinErrorsOf(real.truth, r);
    }
  });
  return errors;
}

Validation ValidateTwin(const RealSequence& real, int K, const std::vector<TwinConfig>& configs,
                        const TwinSettings& settings, const TwinStore& store) {
  const int n = static_cast<int>(real.pairs.size());
  if (K < 2 || n / K < kMinValidatePairs)
    throw std::invalid_argument(std::to_string(n) + " pairs make parts of fewer than " +
                                std::to_string(kMinValidatePairs) + " pairs");
  Validation v;
  std::vector<RealSequence> parts;
  for (int i = 0; i < K; ++i) {
    const int first = i * n / K, last = (i + 1) * n / K;  // pairs [first, last): frames first .. last
    parts.push_back(PartOf(real, first, last - first));
    v.names.push_back(std::to_string(first) + "-" + std::to_string(last));
  }
  std::vector<TwinModel> models;
  for (int i = 0; i < K; ++i) {
    v.fitted.push_back(BuildTwinPart(parts[i], settings, nullptr, store, "parts/" + v.names[i]));
    models.push_back(v.fitted[i].Model("frames " + v.names[i]));
  }
  for (int i = 0; i < K; ++i) {
    for (int j = 0; j < K; ++j) {
      // In sample: the part's own twin; out of sample: part i's model on part j's geometry.
      const TwinPart predicted =
          i == j ? TwinPart{}
                 : BuildTwinPart(parts[j], settings, &models[i], store, "parts/" + v.names[j] + "_from_" + v.names[i]);
      const TwinPart& twin = i == j ? v.fitted[i] : predicted;
      const std::vector<TwinErrors> e = RunTwinConfigs(parts[j], twin, configs, settings);
      for (size_t c = 0; c < configs.size(); ++c) {
        const TwinErrors& r = e[c * (1 + settings.trials)];
        std::vector<double> t_mm, r_deg;
        for (int t = 1; t <= settings.trials; ++t)
          t_mm.push_back(e[c * (1 + settings.trials) + t].trans_mm),
              r_deg.push_back(e[c * (1 + settings.trials) + t].rot_deg);
        const SampleStats tt = Describe(t_mm), tr = Describe(r_deg);
        v.rows.push_back({configs[c].name, v.names[i], v.names[j], i == j, r.trans_mm, r.rot_deg, tt.mean, tt.ci,
                          tr.mean, tt.mean / r.trans_mm});
      }
    }
  }
  // Whether each physical candidate's values on the parts agree (every two parts).
  for (size_t c = 0; c < CalibrationCandidates().size(); ++c) {
    CalibrationAgreement a{CalibrationCandidates()[c].name, true, 0};
    for (int i = 0; i < K; ++i)
      for (int j = i + 1; j < K; ++j) {
        double w = NAN;
        a.parts_agree = CalibrationsAgree(v.fitted[i].physical.whole[c], v.fitted[j].physical.whole[c], &w) && a.parts_agree;
        if (std::isfinite(w)) a.worst_ratio = std::max(a.worst_ratio, w);
      }
    v.agreement.push_back(a);
  }
  return v;
}

GapStudy RunGapStudy(sim::Scenario ref, const sim::Scenario& twin, const std::vector<TwinConfig>& configs,
                     const std::vector<std::vector<double>>& twin_mm, const TwinSettings& settings,
                     const std::function<bool(const sim::Scenario&, const sim::Scenario&)>& same) {
  const int trials = settings.trials;
  const std::vector<Rigid3>& world_from_cam = twin.trajectory.replay_world_from_cam;
  if (ref.trajectory.type != sim::TrajectoryType::kReplay) ref.trajectory.frames = static_cast<int>(world_from_cam.size());
  GapStudy g;
  g.variants = {"reference"};
  std::vector<sim::SequenceSimulator> simulators;
  simulators.emplace_back(ref);
  for (const char* f : kFactors) {
    if (!FactorDefined(f, twin, ref, same)) continue;
    // Without tracks is not the reference's value (it has tracks too) but the twin without the correlation.
    g.variants.push_back(std::string(f) == "tracks" ? "twin_without_tracks" : std::string("twin_with_reference_") + f);
    simulators.emplace_back(FactorVariant(f, twin, ref, world_from_cam, same));
  }
  const int per_variant = static_cast<int>(configs.size()) * trials;
  std::vector<double> mm(g.variants.size() * per_variant, NAN);
  Parallel(settings, static_cast<long>(mm.size()), "twin factors", [&](long j) {
    const sim::SequenceSimulator& sim = simulators[j / per_variant];
    const int c = static_cast<int>((j % per_variant) / trials), t = static_cast<int>(j % trials);
    mm[j] = TwinErrorsOf(sim.world_from_cam(), RunVoOnTrial(sim, configs[c].vo, static_cast<std::uint64_t>(t))).trans_mm;
  });
  const auto cell = [&](size_t v, size_t c) {
    return Describe(std::vector<double>(mm.begin() + v * per_variant + c * trials,
                                        mm.begin() + v * per_variant + (c + 1) * trials));
  };
  for (size_t v = 0; v < g.variants.size(); ++v) {
    std::vector<GapCell> row;
    for (size_t c = 0; c < configs.size(); ++c) {
      const SampleStats st = cell(v, c), twin_stats = Describe(twin_mm[c]), reference_stats = cell(0, c);
      const double gap = twin_stats.mean - reference_stats.mean;
      // A share of a gap that its own 95% CI does not separate from 0 means nothing: NaN.
      const bool has_gap = std::abs(gap) > std::hypot(twin_stats.ci, reference_stats.ci) && std::isfinite(gap);
      row.push_back({st.mean, st.ci, has_gap ? (twin_stats.mean - st.mean) / gap : NAN});
    }
    g.cells.push_back(row);
  }
  for (size_t c = 0; c < configs.size(); ++c) g.twin_mean.push_back(Describe(twin_mm[c]).mean);
  return g;
}

}  // namespace noisevo::eval
