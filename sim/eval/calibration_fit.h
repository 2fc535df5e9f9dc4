// A real sequence's residual calibration error as camera parameters, fitted from its rows under its ground-truth
// motions (issue 36; docs/real-sequences.md#the-physical-calibration).
//
// The rig a sequence is rectified with differs from the true one by a few parameters; the measurements are the
// true rig's, the estimators use the nominal one (sim/true_camera.h, the simulator's exact meaning of each). To
// first order each parameter theta_j moves a row's six measurements z = (uL, uR, v)_{k-1}, (uL, uR, v)_k by
// phi_j(z) theta_j (the columns of Phi below). Under a known motion the row's best point profiles the 3 point
// coordinates out: its residual e = z - (pi(Y*), pi(X Y*)) changes by -Q Phi delta for a change delta, where
// Q = I - A (A^T A)^-1 A^T projects out the point's Jacobian A (6 x 3). So theta is the least-squares solution of
//     min_theta  sum_pairs sum_rows |Q_i (e_i - Phi_i theta)|^2,
// solved by Gauss-Newton (the rows corrected by -Phi theta, their points re-profiled, the inliers re-selected by
// the cut, `iterations` times). The parameters (calibration_bias keys of a scenario):
//   right_cx_px          the right camera's principal point: uR += c (a constant disparity offset, -c)
//   border_disparity_px  the border term: uR += b ((uL - cx) / cx)^2 (a right-camera yaw psi with its constant
//                        part absorbed by a principal point, b = f psi (cx / f)^2: the same in the rows)
//   baseline_rel         the baseline, B_true = B (1 + eps): uR -= eps (uL - uR) (the disparity scaled)
//   focal_rel            the focal length, f_true = f (1 + eps): every (u - cx), (v - cy) scaled by 1 + eps
//   k1                   radial distortion of both cameras: (u - cx, v - cy) scaled by 1 + k1 r^2, r in f units
//   right_focal_rel      the right camera's focal length alone: uR - cx scaled by 1 + eps (an odd disparity error)
//   right_k1             the right camera's radial distortion alone: uR - cx scaled by 1 + k1 r^2 (odd, x^3)
// The ground truth's own per-pair error moves every row of a pair together, so the rows of one pair are not
// independent: the CIs are a percentile bootstrap over the pairs (one Gauss-Newton step from the estimate on each
// resample of the pairs' normal equations), from the stream (seed, 0, 0, kBootstrap).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "sim/scenario.h"

namespace noisevo::eval {

enum class CalibrationParameter { kRightCx, kBorder, kBaseline, kFocal, kRadial, kRightFocal, kRightRadial };

// The key a scenario and twin.json name it by: "right_cx_px", "border_disparity_px", ...
const char* CalibrationParameterName(CalibrationParameter p);

// A set of parameters fitted together, and its name ("offset+baseline", ...).
struct CalibrationModel {
  std::string name;
  std::vector<CalibrationParameter> parameters;
};

// The candidates the twin compares (docs/real-sequences.md#the-physical-calibration), in the order it prefers
// them when several are stable: fewest parameters first.
const std::vector<CalibrationModel>& CalibrationCandidates();

struct CalibrationFitOptions {
  double cut_px = 3.0;  // a row is used when its residual (6-vector norm) under the truth is below it
  int iterations = 4;
  int bootstrap = 1000;
  std::uint64_t seed = 0;
  int min_rows = 100;
  // false: each pair's motion is the ground truth's. true: each pair's motion is a nuisance, started at the ground
  // truth's and profiled out with the points (the calibration from the rows' geometry alone; a parameter that only
  // scales the reconstruction, the baseline, is then not determined and its model is refused as singular).
  bool free_motion = false;
  // A calibration error already known (e.g. the rectification's roll and pitch measured on the stereo rows): each
  // row's measurements are corrected by what it does (the true camera's projection of the row's triangulated point
  // less the nominal one, sim/true_camera.h) before the fit, so the parameters fitted are what is left.
  sim::CalibrationBias known;
};

struct CalibrationEstimate {
  CalibrationModel model;
  std::vector<double> value, sd;               // per parameter; sd over the bootstrap resamples
  std::vector<std::array<double, 2>> ci95;     // percentile bootstrap
  int pairs = 0, rows = 0;                     // used at the final iteration
  double rms_before_px = 0, rms_after_px = 0;  // of the used rows' residual per coordinate, theta = 0 and fitted
  bool ok = false;
  std::string failure;  // when !ok: too few rows, a singular system

  // The scenario's calibration_bias of this estimate on `nominal` (the parameters not in the model are 0).
  sim::CalibrationBias AsBias(const StereoRig& nominal) const;
};

// pairs[k - 1]: frames k-1 -> k; world_from_cam_truth: one pose a frame (pairs + 1). std::invalid_argument
// when the sizes disagree or the model is empty.
CalibrationEstimate FitCalibration(const StereoRig& rig, const std::vector<Rigid3>& world_from_cam_truth,
                                   const std::vector<std::vector<StereoMatch>>& pairs, const CalibrationModel& model,
                                   const CalibrationFitOptions& options);

// Two estimates of one model agree when every parameter's difference is within 1.96 sqrt(sd_a^2 + sd_b^2) (the
// 95% CI of the difference of independent estimates). `worst` (optional): the largest |difference| / that bound.
bool CalibrationsAgree(const CalibrationEstimate& a, const CalibrationEstimate& b, double* worst = nullptr);

// The right-camera yaw (deg) whose even part is a border term b: a yaw psi moves uR by f psi (1 + x^2), x =
// (uR - cx) / f; with its constant part absorbed by the right principal point, f psi x^2 = b ((u - cx) / cx)^2
// gives psi = b / (f (cx / f)^2).
double BorderAsRightYawDeg(double border_px, const StereoRig& rig);

// How far one unit of the parameter moves a measurement at the image corner (px; the largest of the six).
double CornerEffectPx(CalibrationParameter p, const StereoRig& rig);

// The physical calibration of a sequence (issue 36): every candidate fitted with each pair's motion free
// (free_motion: the ground truth's own error cannot enter), on the whole sequence and on each half. A candidate
// is stable when both halves are fitted and agree (CalibrationsAgree); with fewer than 2 min_half_pairs pairs
// the halves are not judged and every candidate fitted on the whole counts as stable. It is supported when each
// of its parameters is at least 3 bootstrap sds from 0 and moves a measurement at the image corner (uL = width -
// 1, v = height - 1, a disparity of 20 px) by at least 0.1 px: thousands of rows make any parameter
// "significant", so a parameter must also matter. The one kept is the stable, supported candidate of the lowest
// residual on the whole; none (kept = -1) when there is none.
struct PhysicalCalibration {
  std::vector<CalibrationEstimate> whole, first_half, second_half;  // per candidate (CalibrationCandidates())
  std::vector<bool> stable, supported;
  std::vector<double> worst;  // per candidate: the largest |difference| / its bound between the halves
  bool halves_judged = false;
  int kept = -1;
  const CalibrationEstimate* Kept() const { return kept >= 0 ? &whole[kept] : nullptr; }
};
PhysicalCalibration FitPhysicalCalibration(const StereoRig& rig, const std::vector<Rigid3>& world_from_cam_truth,
                                           const std::vector<std::vector<StereoMatch>>& pairs,
                                           CalibrationFitOptions options, int min_half_pairs = 5);

}  // namespace noisevo::eval
