#include "sim/simulator.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "sim/trajectory.h"

namespace noisevo::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
// How many draws per requested point before a pair is declared impossible.
constexpr int kAttemptsPerPoint = 500;

// Everything one pair's draws need, so that the helpers below stay small.
struct PairContext {
  const Scenario& s;
  const TrueStereoCamera& camera;
  Rigid3 curr_from_prev;
  const InlierNoise& noise;
  double episode_prev_factor;
  double episode_curr_factor;
};

// A pair's context: its motion and its frames' episode factors.
PairContext ContextOf(const Scenario& s, const TrueStereoCamera& camera, const InlierNoise& noise,
                      const SimulatedPair& pair) {
  return {s, camera, pair.curr_from_prev, noise, pair.episode_prev ? s.noise.episode_factor : 1.0,
          pair.episode_curr ? s.noise.episode_factor : 1.0};
}

// The depth of a random scene's point from one uniform u in [0, 1).
double DepthFromUniform(const SceneOptions& o, double u) {
  const double a = o.min_depth_m, b = o.max_depth_m;
  switch (o.depth_distribution) {
    case DepthDistribution::kUniform:
      return a + (b - a) * u;
    case DepthDistribution::kInverseUniform:
      return 1.0 / (1.0 / b + (1.0 / a - 1.0 / b) * u);  // uniform in disparity, as image features are
    case DepthDistribution::kLogUniform:
      return std::exp(std::log(a) + (std::log(b) - std::log(a)) * u);
  }
  return a;
}

double SampleDepth(const SceneOptions& o, Rng& rng) { return DepthFromUniform(o, rng.Uniform01()); }

// Depth along the ray (x, y, 1) of pixel (u, v) to the first street surface, or a negative value for sky.
double StreetDepth(const SceneOptions& o, const Eigen::Vector3d& ray) {
  double best = -1.0;
  auto consider = [&](double t, double y_hit) {
    if (t > 0 && y_hit <= o.camera_height_m + 1e-9 && y_hit >= o.camera_height_m - o.facade_height_m &&
        (best < 0 || t < best))
      best = t;
  };
  if (ray.y() > 0) consider(o.camera_height_m / ray.y(), o.camera_height_m);
  if (ray.x() < 0) consider(-o.left_facade_m / ray.x(), -o.left_facade_m / ray.x() * ray.y());
  if (ray.x() > 0) consider(o.right_facade_m / ray.x(), o.right_facade_m / ray.x() * ray.y());
  return best;
}

bool InDepthRange(const SceneOptions& o, double z) { return z >= o.min_depth_m && z <= o.max_depth_m; }

// A static scene point in frame k-1 that both frames see, in both images, inside the depth range.
bool SampleStaticPoint(const PairContext& c, Rng& rng, Eigen::Vector3d* Y) {
  const StereoRig& rig = c.s.rig;
  // One draw a statement (the order of a call's arguments is unspecified): the row first, as GCC drew it.
  const double v = rng.Uniform(0, rig.height);
  const double u = rng.Uniform(0, rig.width);
  const Eigen::Vector3d ray((u - rig.cx) / rig.f, (v - rig.cy) / rig.f, 1.0);
  const double depth =
      c.s.scene.type == SceneType::kStreet ? StreetDepth(c.s.scene, ray) : SampleDepth(c.s.scene, rng);
  if (!InDepthRange(c.s.scene, depth)) return false;
  const Eigen::Vector3d point = ray * depth;
  const Eigen::Vector3d curr = c.curr_from_prev * point;
  Eigen::Vector3d z;
  if (!InDepthRange(c.s.scene, curr.z()) || !c.camera.Sees(point, &z) || !c.camera.Sees(curr, &z))
    return false;
  *Y = point;
  return true;
}

OutlierKind DrawOutlierKind(const OutlierOptions& o, Rng& rng) {
  const double total = o.weight_uniform + o.weight_near_miss + o.weight_wrong_disparity + o.weight_cluster;
  double x = rng.Uniform01() * total;
  if ((x -= o.weight_uniform) < 0) return OutlierKind::kUniform;
  if ((x -= o.weight_near_miss) < 0) return OutlierKind::kNearMiss;
  if ((x -= o.weight_wrong_disparity) < 0) return OutlierKind::kWrongDisparity;
  return o.weight_cluster > 0 ? OutlierKind::kCluster : OutlierKind::kUniform;
}

bool Triangulable(const StereoRig& rig, const Eigen::Vector3d& z) {
  return z.x() - z.y() > 1e-3 && rig.InBothImages(z);
}

// A measurement uniform over the image and the disparity range (0, D], D = f B / min_depth.
Eigen::Vector3d UniformMeasurement(const PairContext& c, Rng& rng) {
  const StereoRig& rig = c.s.rig;
  const double D = rig.DisparityAtDepth(c.s.scene.min_depth_m);
  while (true) {
    const double ul = rng.Uniform(0, rig.width);
    const double ur = ul - rng.Uniform(0.5, std::max(D, 1.0));
    if (ur >= 0) return {ul, ur, rng.Uniform(0, rig.height)};
  }
}

// Corrupts a row into an outlier of the given kind; false when this draw cannot make one (the caller draws
// again).
bool MakeOutlier(const PairContext& c, OutlierKind kind, Rng& rng, StereoMatch* m) {
  const OutlierOptions& o = c.s.outliers;
  switch (kind) {
    case OutlierKind::kUniform:
      m->curr = UniformMeasurement(c, rng);
      return true;
    case OutlierKind::kNearMiss: {
      // The same feature found a few px off in both images (repeated texture), so the disparity stays
      // plausible.
      const double r = rng.Uniform(o.near_miss_min_px, o.near_miss_max_px);
      const double a = rng.Uniform(0, 2 * M_PI);
      m->curr += Eigen::Vector3d(r * std::cos(a), r * std::cos(a), r * std::sin(a));
      return Triangulable(c.s.rig, m->curr);
    }
    case OutlierKind::kWrongDisparity: {
      // A wrong left-right match in one of the two frames: uR off by +-[min, max] px.
      Eigen::Vector3d& z = rng.Bernoulli(0.5) ? m->prev : m->curr;
      const double delta = rng.Uniform(o.wrong_disparity_min_px, o.wrong_disparity_max_px);
      z.y() += rng.Bernoulli(0.5) ? delta : -delta;
      return Triangulable(c.s.rig, z);
    }
    case OutlierKind::kCluster:
    case OutlierKind::kNone:
      break;
  }
  return true;
}

// One row of the given kind; false when this draw must be retried (point not seen, outlier not triangulable).
bool DrawRow(const PairContext& c, OutlierKind kind, const Eigen::Vector3d& cluster_centre,
             const Rigid3& object_motion, Rng& scene_rng, Rng& noise_rng, Rng& outlier_rng, StereoMatch* m,
             MatchTruth* truth) {
  const Scenario& s = c.s;
  truth->inlier = kind == OutlierKind::kNone;
  truth->kind = kind;
  Eigen::Vector3d moved_curr = Eigen::Vector3d::Zero();  // where a cluster point really is in frame k
  if (kind == OutlierKind::kCluster) {
    // A point on the object: near its centre in the image, at about its depth; it must be seen after moving.
    const Eigen::Vector3d zc = s.rig.Project(cluster_centre);
    const double r = s.outliers.cluster_radius_px * std::sqrt(scene_rng.Uniform01());
    const double a = scene_rng.Uniform(0, 2 * M_PI);
    const double depth = cluster_centre.z() * scene_rng.Uniform(0.95, 1.05);
    const Eigen::Vector3d ray((zc.x() + r * std::cos(a) - s.rig.cx) / s.rig.f,
                              (zc.z() + r * std::sin(a) - s.rig.cy) / s.rig.f, 1.0);
    truth->point_prev = ray * depth;
    Eigen::Vector3d seen;
    if (!c.camera.Sees(truth->point_prev, &seen) ||
        !c.camera.Sees(c.curr_from_prev * (object_motion * truth->point_prev), &moved_curr))
      return false;
  } else if (!SampleStaticPoint(c, scene_rng, &truth->point_prev)) {
    return false;
  }
  truth->clean_prev = c.camera.Project(truth->point_prev);
  truth->clean_curr = c.camera.Project(c.curr_from_prev * truth->point_prev);
  m->prev = truth->clean_prev + c.noise.Draw(truth->clean_prev, c.episode_prev_factor, noise_rng);
  const Eigen::Vector3d& seen_curr = kind == OutlierKind::kCluster ? moved_curr : truth->clean_curr;
  m->curr = seen_curr + c.noise.Draw(seen_curr, c.episode_curr_factor, noise_rng);
  if (kind != OutlierKind::kNone && !MakeOutlier(c, kind, outlier_rng, m)) return false;
  // Every row must be a usable putative match: positive disparity in both frames.
  return m->prev.x() - m->prev.y() > 1e-3 && m->curr.x() - m->curr.y() > 1e-3;
}

// Descriptor distances last, from their own stream: enabling them changes no other number.
void AddMatchDistances(const Scenario& s, std::uint64_t trial, SimulatedPair* pair) {
  if (!s.match_distance.enabled) return;
  Rng distance_rng = Rng::For(s.seed, pair->frame, trial, RngPurpose::kMatchDistance);
  const MatchDistanceOptions& d = s.match_distance;
  for (size_t i = 0; i < pair->matches.size(); ++i) {
    const bool in = pair->truth[i].inlier;
    const double x = (in ? d.inlier_mean : d.outlier_mean) + (in ? d.inlier_sd : d.outlier_sd) * distance_rng.Normal();
    pair->matches[i].distance = std::clamp(std::round(x), 0.0, 486.0);
  }
}

}  // namespace

double SceneDepthAlongRay(const SceneOptions& scene, const Eigen::Vector3d& ray, double u) {
  const double depth = scene.type == SceneType::kStreet ? StreetDepth(scene, ray) : DepthFromUniform(scene, u);
  return InDepthRange(scene, depth) ? depth : -1.0;
}

Rigid3 ClusterObjectMotion(const OutlierOptions& o) {
  return Rigid3(ExpSO3(Eigen::Vector3d(0, o.cluster_rotation_deg * kDeg, 0)), o.cluster_translation_m);
}

SequenceSimulator::SequenceSimulator(Scenario scenario)
    : scenario_(std::move(scenario)),
      camera_(scenario_.rig, scenario_.bias),
      noise_(scenario_.noise, scenario_.rig) {
  const std::string why = CheckScenario(scenario_);
  if (!why.empty()) throw std::invalid_argument(why);
  world_from_cam_ = MakeTrajectory(scenario_.trajectory, scenario_.seed);
  for (const Rigid3& T : world_from_cam_) cam_from_world_.push_back(T.Inverse());
  if (scenario_.scene.type == SceneType::kPoints) {
    points_of_pair_.resize(world_from_cam_.size());
    const auto& points = scenario_.scene.points;
    for (size_t i = 0; i < points.size(); ++i) {
      const ScenePoint& p = points[i];
      const std::string row = "scene.points_file row " + std::to_string(i + 1) + ": ";
      if (p.pair < 1 || p.pair >= num_frames())
        throw std::invalid_argument(row + "pair " + std::to_string(p.pair) + " is outside the trajectory's pairs");
      // A point behind either camera has no measurement: the file is wrong, not the draw.
      if (!((cam_from_world_[p.pair - 1] * p.world).z() > 0.1 && (cam_from_world_[p.pair] * p.world).z() > 0.1))
        throw std::invalid_argument(row + "the point is not in front of both frames of pair " + std::to_string(p.pair));
      points_of_pair_[p.pair].push_back(static_cast<int>(i));
    }
  }
}

int SequenceSimulator::TrackBirthsPerFrame() const {
  // A track of mean length m spans m - 1 pairs; 3x covers those that leave the view early (at KITTI-like
  // motion about half the points leave a street view before their length is up).
  const double inliers = scenario_.scene.points_per_pair * (1.0 - scenario_.outliers.rate);
  return static_cast<int>(std::ceil(3.0 * inliers / (scenario_.tracks.mean_length - 1.0))) + 1;
}

std::vector<SequenceSimulator::Track> SequenceSimulator::TracksOfPair(int k, std::uint64_t trial) const {
  const Scenario& s = scenario_;
  const double m = s.tracks.mean_length;
  const int cap = static_cast<int>(std::ceil(4 * m));
  const double p = 1.0 / (m - 1.0);  // L - 2 ~ Geometric(p): E[L] = 2 + (1 - p) / p = m
  const int births = TrackBirthsPerFrame();
  const StereoRig& rig = s.rig;
  auto seen = [&](const Eigen::Vector3d& world, int frame) {
    const Eigen::Vector3d Y = cam_from_world_[frame] * world;
    Eigen::Vector3d z;
    return InDepthRange(s.scene, Y.z()) && camera_.Sees(Y, &z);
  };
  std::vector<Track> alive;
  for (int b = std::max(0, k - cap); b <= k - 1; ++b) {
    // A frame's births are one stream of four uniforms each (length, pixel, depth): stateless, so any pair
    // regenerates exactly the tracks its neighbours see.
    Rng rng = Rng::For(s.seed, static_cast<std::uint64_t>(b), trial, RngPurpose::kTracks);
    for (int i = 0; i < births; ++i) {
      const double ul = rng.Uniform01(), u = rng.Uniform(0, rig.width), v = rng.Uniform(0, rig.height);
      const double du = rng.Uniform01();
      const int length = p >= 1 ? 2 : std::min(cap, 2 + static_cast<int>(std::floor(std::log1p(-ul) / std::log1p(-p))));
      if (b + length - 1 < k) continue;
      const Eigen::Vector3d ray((u - rig.cx) / rig.f, (v - rig.cy) / rig.f, 1.0);
      const double depth = s.scene.type == SceneType::kStreet ? StreetDepth(s.scene, ray) : DepthFromUniform(s.scene, du);
      if (!InDepthRange(s.scene, depth)) continue;
      const Eigen::Vector3d world = world_from_cam_[b] * (ray * depth);
      bool visible = true;  // a track ends at the first frame it is not seen in
      for (int j = b; j <= k && visible; ++j) visible = seen(world, j);
      if (visible) alive.push_back({static_cast<std::int64_t>(b) * (1 << 20) + i, world});
    }
  }
  // A fixed priority per track (a hash of its id), so that consecutive pairs, which take the first rows they
  // need, pick the same tracks: a track is used in every pair it is alive in, or in none.
  std::vector<std::pair<std::uint64_t, size_t>> order;
  for (size_t i = 0; i < alive.size(); ++i)
    order.emplace_back(HashKey(s.seed, static_cast<std::uint64_t>(alive[i].id), trial,
                               static_cast<std::uint64_t>(RngPurpose::kTrackNoise)),
                       i);
  std::sort(order.begin(), order.end());
  std::vector<Track> sorted;
  sorted.reserve(alive.size());
  for (const auto& [key, i] : order) sorted.push_back(alive[i]);
  return sorted;
}

bool SequenceSimulator::IsEpisode(int k, std::uint64_t trial) const {
  const double p = scenario_.noise.episode_probability;
  if (p <= 0) return false;
  return Rng::For(scenario_.seed, k, trial, RngPurpose::kEpisode).Bernoulli(p);
}

SimulatedPair SequenceSimulator::SimulatePair(int k, std::uint64_t trial) const {
  if (k < 1 || k >= num_frames())
    throw std::out_of_range("pair index " + std::to_string(k) + " outside the sequence");
  SimulatedPair pair;
  pair.frame = k;
  pair.curr_from_prev = CurrFromPrev(world_from_cam_, k);
  pair.episode_prev = IsEpisode(k - 1, trial);
  pair.episode_curr = IsEpisode(k, trial);
  if (scenario_.scene.type == SceneType::kPoints) return SimulatePointsPair(std::move(pair), trial);
  const Scenario& s = scenario_;
  const PairContext c = ContextOf(s, camera_, noise_, pair);

  Rng scene_rng = Rng::For(s.seed, k, trial, RngPurpose::kScene);
  Rng noise_rng = Rng::For(s.seed, k, trial, RngPurpose::kInlierNoise);
  Rng outlier_rng = Rng::For(s.seed, k, trial, RngPurpose::kOutliers);

  const int n = s.scene.points_per_pair;
  const long max_attempts = static_cast<long>(kAttemptsPerPoint) * (n + 10);
  long attempts = 0;
  auto give_up = [&]() {
    throw std::invalid_argument(  // the scenario asks for what its scene cannot give: a user error
        "pair " + std::to_string(k) + ": the scene could not supply " + std::to_string(n) +
        " points seen by both frames inside the depth range (check scene and trajectory keys)");
  };

  // The independently moving object, if any: its centre point and its own motion in frame k-1 coordinates.
  const bool has_cluster = s.outliers.rate > 0 && s.outliers.weight_cluster > 0;
  Eigen::Vector3d cluster_centre = Eigen::Vector3d::Zero();
  const Rigid3 object_motion = ClusterObjectMotion(s.outliers);
  if (has_cluster) {
    while (!SampleStaticPoint(c, scene_rng, &cluster_centre))
      if (++attempts > max_attempts) give_up();
  }

  pair.matches.reserve(n);
  pair.truth.reserve(n);
  std::vector<Track> tracks;
  if (s.tracks.enabled) tracks = TracksOfPair(k, trial);
  size_t next_track = 0;
  while (static_cast<int>(pair.matches.size()) < n) {
    // The row's status is drawn once and kept while its geometry is retried, so the outlier fraction is
    // exactly Bernoulli(rate) per row whatever the kinds' acceptance rates.
    const bool outlier = outlier_rng.Bernoulli(s.outliers.rate);
    const OutlierKind kind = outlier ? DrawOutlierKind(s.outliers, outlier_rng) : OutlierKind::kNone;
    if (kind == OutlierKind::kNone && next_track < tracks.size()) {
      // A tracked feature: each observation's noise comes from the track's own stream for that frame, so the
      // frame-k measurement here is the prev measurement of the same track in pair k + 1.
      const Track& t = tracks[next_track++];
      const std::uint64_t track_seed = HashKey(s.seed, static_cast<std::uint64_t>(t.id), trial,
                                               static_cast<std::uint64_t>(RngPurpose::kTracks));
      MatchTruth truth;
      truth.track = t.id;
      truth.point_prev = cam_from_world_[k - 1] * t.world;
      truth.clean_prev = camera_.Project(truth.point_prev);
      truth.clean_curr = camera_.Project(cam_from_world_[k] * t.world);
      Rng prev_rng = Rng::For(track_seed, static_cast<std::uint64_t>(k - 1), trial, RngPurpose::kTrackNoise);
      Rng curr_rng = Rng::For(track_seed, static_cast<std::uint64_t>(k), trial, RngPurpose::kTrackNoise);
      StereoMatch m;
      m.track = t.id;
      m.prev = truth.clean_prev + noise_.Draw(truth.clean_prev, c.episode_prev_factor, prev_rng);
      m.curr = truth.clean_curr + noise_.Draw(truth.clean_curr, c.episode_curr_factor, curr_rng);
      if (m.prev.x() - m.prev.y() > 1e-3 && m.curr.x() - m.curr.y() > 1e-3) {
        pair.matches.push_back(m);
        pair.truth.push_back(truth);
        continue;
      }
    }
    while (true) {
      if (++attempts > max_attempts) give_up();
      StereoMatch m;
      MatchTruth truth;
      if (DrawRow(c, kind, cluster_centre, object_motion, scene_rng, noise_rng, outlier_rng, &m, &truth)) {
        pair.matches.push_back(m);
        pair.truth.push_back(truth);
        break;
      }
    }
  }
  AddMatchDistances(s, trial, &pair);
  return pair;
}

// A points scene: the file's rows of pair k, in its order. An inlier is its point's exact projections plus the
// inlier noise (a tracked row's from its track's stream for that frame, as SimulatePair's tracks, so pair k's
// curr is pair k + 1's prev); an outlier is made from the same measurements by its kind. A noise draw that
// would leave a non-positive disparity (a distant point) is drawn again from the same stream: a real stereo
// matcher reports no such match.
SimulatedPair SequenceSimulator::SimulatePointsPair(SimulatedPair pair, std::uint64_t trial) const {
  const Scenario& s = scenario_;
  const int k = pair.frame;
  const PairContext c = ContextOf(s, camera_, noise_, pair);
  Rng noise_rng = Rng::For(s.seed, k, trial, RngPurpose::kInlierNoise);
  Rng outlier_rng = Rng::For(s.seed, k, trial, RngPurpose::kOutliers);
  const auto measure = [&](const Eigen::Vector3d& clean, double factor, Rng& rng) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const Eigen::Vector3d z = clean + noise_.Draw(clean, factor, rng);
      if (z.x() - z.y() > 1e-3) return z;
    }
    return clean;  // a clean disparity at or below 1e-3 px: measured as it is (the estimators refuse the row)
  };
  const std::vector<int>& rows = points_of_pair_[k];
  pair.matches.reserve(rows.size());
  pair.truth.reserve(rows.size());
  for (int i : rows) {
    const ScenePoint& p = s.scene.points[i];
    MatchTruth truth;
    truth.inlier = p.kind == OutlierKind::kNone;
    truth.kind = p.kind;
    truth.point_prev = cam_from_world_[k - 1] * p.world;
    truth.clean_prev = camera_.Project(truth.point_prev);
    truth.clean_curr = camera_.Project(cam_from_world_[k] * p.world);
    StereoMatch m;
    if (truth.inlier && p.track >= 0) {
      truth.track = m.track = p.track;
      const std::uint64_t track_seed = HashKey(s.seed, static_cast<std::uint64_t>(p.track), trial,
                                               static_cast<std::uint64_t>(RngPurpose::kTracks));
      Rng prev_rng = Rng::For(track_seed, static_cast<std::uint64_t>(k - 1), trial, RngPurpose::kTrackNoise);
      Rng curr_rng = Rng::For(track_seed, static_cast<std::uint64_t>(k), trial, RngPurpose::kTrackNoise);
      m.prev = measure(truth.clean_prev, c.episode_prev_factor, prev_rng);
      m.curr = measure(truth.clean_curr, c.episode_curr_factor, curr_rng);
    } else {
      m.prev = measure(truth.clean_prev, c.episode_prev_factor, noise_rng);
      m.curr = measure(truth.clean_curr, c.episode_curr_factor, noise_rng);
    }
    if (!truth.inlier) {
      const StereoMatch base = m;
      bool made = false;
      for (int attempt = 0; attempt < 100 && !made; ++attempt) {
        m = base;
        made = MakeOutlier(c, p.kind, outlier_rng, &m) && m.prev.x() - m.prev.y() > 1e-3 && m.curr.x() - m.curr.y() > 1e-3;
      }
      if (!made) {  // e.g. a wrong disparity that no draw keeps positive: a uniform outlier instead
        m = base;
        m.curr = UniformMeasurement(c, outlier_rng);
        truth.kind = OutlierKind::kUniform;
      }
    }
    pair.matches.push_back(m);
    pair.truth.push_back(truth);
  }
  AddMatchDistances(s, trial, &pair);
  return pair;
}

}  // namespace noisevo::sim
