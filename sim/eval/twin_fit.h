// The simulated twin of a real sequence (noisevo twin; docs/real-sequences.md#the-twin): what the twin takes from
// the real frames, fitted against their ground truth.
//
// Geometry: every real row becomes a row of a points scene (sim/scenario.h ScenePoint) in its pair, so the twin
// has the real rows per pair, their image positions and depths, and their tracks:
//   - an inlier (its two-view residual under the estimated motion within cut_px, 6-vector norm) that a track
//     carries through consecutive pairs (the same track id, and pair k's curr measurement is pair k + 1's prev,
//     as the sliding window joins them) gets one world point for the whole track, fitted to all its frames
//     under the ground-truth poses (Gauss-Newton on the stereo reprojection error);
//   - any other inlier gets its two-view point under the ground-truth motion (RefinePointTwoView);
//   - an outlier keeps its frame k-1 triangulation, and a kind from its residual: wrong_disparity when the
//     two uR components hold most of it, near_miss within near_miss_max_px, else uniform;
//   - a row no point can be given (not triangulable, behind a camera) is dropped and counted.
// Noise: the inliers' two-view residuals r under the estimated motion. The point takes 3 of a row's 6 degrees
// of freedom: component i has variance sigma^2 (1 - h_ii), h_ii its leverage (about 1/2), and
// d = sqrt 2 r_i / sqrt(1 - h_ii) has the variance of a difference of two detections (at the identity motion it
// is exactly e1 - e2), which is what eval::FitDifferenceNoise fits (noise_fit.h). First the radial
// growth of the spread, robust sigma per band of r/r_max = sigma0 (1 + g (r/r_max)^2) (the simulator's
// noise.radial_gain; r_max the half diagonal); then the family on the samples divided by (1 + g rho^2); then each
// coordinate's (uL, uR, v) share of the spread, as a diagonal noise.covariance_px2.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "sim/eval/noise_fit.h"
#include "sim/scenario.h"

namespace noisevo::eval {

struct TwinOptions {
  double cut_px = 3.0;             // an inlier's two-view residual (6-vector norm) under the estimated motion
  double near_miss_max_px = 10.0;  // outliers within it (and not wrong disparities) are near misses
};

struct TwinGeometry {
  std::vector<sim::ScenePoint> points;  // the rows kept, pair by pair in the real rows' order
  int rows = 0, dropped = 0, inliers = 0;
  int uniform = 0, near_miss = 0, wrong_disparity = 0;  // the outliers by kind
  int tracks = 0, tracked_rows = 0;                     // tracks of two or more pairs, and their rows
  double mean_track_frames = 0;
  std::array<double, 2> near_miss_px{2, 6}, wrong_disparity_px{2, 20};  // 10th and 90th percentiles
  // Per inlier row: its residual under the estimated motion (z_prev - pi(Y), z_curr - pi(X Y)), each component
  // over sqrt(1 - its leverage) (one detection's scale), and the two measurements it was taken at.
  std::vector<Vector6d> standardised;
  std::vector<StereoMatch> measured;
  // The median inlier residual (6-vector norm) under the estimated and under the ground-truth motion: the
  // second holds the ground truth's own error too.
  double median_residual_estimated_px = 0, median_residual_truth_px = 0;
};

// pairs[k - 1] and estimated_curr_from_prev[k - 1] are pair k's rows and its estimated motion;
// world_from_cam_truth has one pose a frame (pairs + 1). std::invalid_argument when the sizes disagree.
TwinGeometry BuildTwinGeometry(const StereoRig& rig, const std::vector<Rigid3>& world_from_cam_truth,
                               const std::vector<std::vector<StereoMatch>>& pairs,
                               const std::vector<Rigid3>& estimated_curr_from_prev, const TwinOptions& options);

struct TwinNoise {
  sim::NoiseOptions noise;  // distribution, sigma_px (the centre's), radial_gain, covariance_px2 (diagonal)
  NoiseFit family;          // the family fitted to d / (1 + g rho^2) (FitDifferenceNoise's best)
  std::vector<double> band_rho2, band_sigma_px;  // per radius band: mean (r/r_max)^2, robust sigma of d / sqrt 2
  std::array<double, 3> component_sigma_px{};    // (uL, uR, v): robust sigma of d / sqrt 2 / (1 + g rho^2)
  int samples = 0;
};

// std::invalid_argument with fewer than 100 inlier rows.
TwinNoise FitTwinNoise(const StereoRig& rig, const TwinGeometry& geometry, double cut_px);

// One candidate of the calibration below: a family and shape, its fitted sigma and gain, and how its twin's
// residual statistics compare with the real ones (sim / real).
struct TwinNoiseCandidate {
  std::string name;
  sim::NoiseOptions noise;
  double q95_ratio = NAN, q99_ratio = NAN, band_rms_log_ratio = NAN;
};

// The noise fitted by simulation (indirect inference): the leverage-standardised residual d is a combination of
// several detections, so the closed-form fit of FitTwinNoise is a start, not the answer (a Laplace noise comes out
// as a Gaussian mixture, a Gaussian one with a small heavy tail). Each candidate family and shape (gaussian,
// laplace, student_t with nu 3, 5, 10, gaussian_mixture on a grid of f and k) gets the sigma and radial gain
// whose twin, simulated and measured as the real rows were (BuildTwinGeometry under the true motion), has the
// real robust sigma in every radius band (3 rounds of a multiplicative least-squares update); the answer is the
// first candidate in that order whose q95 and q99 of d / band sigma are within `tolerance` of the real ones, else
// the one closest to them. `twin` is the points scene (its noise is replaced); `trials` simulated trials per
// evaluation. Deterministic: trials 5000 + t of the twin's seed.
struct TwinNoiseCalibration {
  TwinNoise chosen;
  std::vector<TwinNoiseCandidate> candidates;
  double real_q95 = NAN, real_q99 = NAN;  // of |d| / band sigma over the core
};
TwinNoiseCalibration CalibrateTwinNoise(const sim::Scenario& twin, const TwinGeometry& real, const TwinNoise& start,
                                        const TwinOptions& options, int trials = 2, double tolerance = 0.03);

}  // namespace noisevo::eval
