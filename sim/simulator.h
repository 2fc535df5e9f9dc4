// The sequence simulator: exact stereo correspondences of a scene along a trajectory, with inlier noise,
// outliers and calibration bias, and the exact truth of every row.
//
// A points scene (the twin of a real sequence) gives every pair's rows instead (SimulatePointsPair).
//
// Pairs are independent draws: pair k (frames k-1 -> k) has its own points, sampled in the field of view of
// frame k-1 and kept only when both frames see them in both images inside the depth range. Every random draw
// of pair k, trial j comes from the streams (seed, k, j, purpose), so a pair can be regenerated alone, in any
// order, on any thread.
#pragma once

#include <cstdint>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "sim/inlier_noise.h"
#include "sim/scenario.h"
#include "sim/true_camera.h"

namespace noisevo::sim {

// What is exactly known of one row.
struct MatchTruth {
  bool inlier = true;
  OutlierKind kind = OutlierKind::kNone;
  Eigen::Vector3d point_prev = Eigen::Vector3d::Zero();  // the row's 3D point in frame k-1 coordinates (m)
  // The noise-free measurements a perfect detector would make of that point through the true rig, in frame
  // k-1 and frame k if it were a static inlier. measured - clean is the inlier noise, or for an outlier its
  // displacement.
  Eigen::Vector3d clean_prev = Eigen::Vector3d::Zero();
  Eigen::Vector3d clean_curr = Eigen::Vector3d::Zero();
  // With tracks on: the feature track this inlier row belongs to (birth frame b, index i within that frame's
  // births, as b * 2^20 + i: CheckScenario keeps the births per frame below 2^20), shared by every pair the track spans; -1 for a row of this pair alone.
  std::int64_t track = -1;
};

struct SimulatedPair {
  int frame = 0;  // k: the pair k-1 -> k
  Rigid3 curr_from_prev;
  std::vector<StereoMatch> matches;
  std::vector<MatchTruth> truth;  // one per match
  bool episode_prev = false;      // frame k-1 / k is a noisy episode
  bool episode_curr = false;
};

// The independently moving object's own motion per frame, in frame k-1 coordinates: its points Y move to
// O * Y before the camera's motion applies, so they are seen at pi(curr_from_prev * O * Y).
Rigid3 ClusterObjectMotion(const OutlierOptions& o);

// The depth of a scene along the ray (x, y, 1) of frame k-1's camera: a street's first surface, or a random
// scene's depth law at the uniform u in [0, 1); negative when the ray meets nothing inside the depth range (a
// street's sky). (The twin's depth factor moves real points to the reference scene's depths with it.)
double SceneDepthAlongRay(const SceneOptions& scene, const Eigen::Vector3d& ray, double u);

class SequenceSimulator {
 public:
  // Throws std::invalid_argument when the scenario is invalid (CheckScenario) or its trajectory cannot be
  // built.
  explicit SequenceSimulator(Scenario scenario);

  const Scenario& scenario() const { return scenario_; }
  const std::vector<Rigid3>& world_from_cam() const { return world_from_cam_; }
  int num_frames() const { return static_cast<int>(world_from_cam_.size()); }
  const StereoRig& nominal_rig() const { return scenario_.rig; }
  const TrueStereoCamera& camera() const { return camera_; }
  const InlierNoise& noise() const { return noise_; }

  // Pair k (1 <= k < num_frames) of Monte-Carlo trial `trial`. Throws std::invalid_argument when the scene
  // cannot supply enough visible points for the pair (e.g. a depth range the motion leaves no room for).
  SimulatedPair SimulatePair(int k, std::uint64_t trial = 0) const;

  // Whether frame k is a noise episode (a property of the frame, shared by the two pairs that use it).
  bool IsEpisode(int k, std::uint64_t trial = 0) const;

  // With tracks on: the tracks seen in both frames of pair k (their world points and ids), in the order of a
  // fixed per-track priority, so that consecutive pairs that need fewer rows than are alive pick the same ones.
  struct Track {
    std::int64_t id;
    Eigen::Vector3d world;
  };
  std::vector<Track> TracksOfPair(int k, std::uint64_t trial = 0) const;
  // Births per frame: enough that the pair's share of inliers is filled from tracks (the rest is dropped).
  int TrackBirthsPerFrame() const;

 private:
  SimulatedPair SimulatePointsPair(SimulatedPair pair, std::uint64_t trial) const;

  Scenario scenario_;
  TrueStereoCamera camera_;
  InlierNoise noise_;
  std::vector<Rigid3> world_from_cam_;
  std::vector<Rigid3> cam_from_world_;
  std::vector<std::vector<int>> points_of_pair_;  // a points scene: pair k's rows of scene.points, in file order
};

}  // namespace noisevo::sim
