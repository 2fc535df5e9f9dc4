// An error in the calibration a stereo rig is rectified with, and the simulator's bias it amounts to
// (sim/true_camera.h). `noisevo euroc-stats --inject` rectifies real EuRoC pairs with such an error and sets the
// measured statistics beside the simulator's prediction for SimulatorEquivalent(error) (docs/real-data.md).
#pragma once

#include <Eigen/Core>
#include <string>

#include "sim/scenario.h"

namespace noisevo::sim {

struct CalibrationError {
  double k1 = 0, pitch_deg = 0, yaw_deg = 0, roll_deg = 0, baseline_rel = 0, cx_px = 0, cy_px = 0;
  // One camera's own k1 error (cam0 = left, cam1 = right), added to the shared k1.
  double k1_left = 0, k1_right = 0;
  bool IsZero() const;
  std::string Describe() const;  // "none", "k1=0.01", "roll_deg=0.05,cx_px=0.5", ... (the keys below)
};

// Every key with its field, in the order Describe writes them: the one list parsing and describing use.
struct CalibrationErrorKey {
  const char* name;
  double CalibrationError::*field;
};
inline constexpr CalibrationErrorKey kCalibrationErrorKeys[] = {
    {"k1", &CalibrationError::k1},           {"pitch_deg", &CalibrationError::pitch_deg},
    {"yaw_deg", &CalibrationError::yaw_deg}, {"roll_deg", &CalibrationError::roll_deg},
    {"baseline_rel", &CalibrationError::baseline_rel}, {"cx_px", &CalibrationError::cx_px},
    {"cy_px", &CalibrationError::cy_px},     {"k1_left", &CalibrationError::k1_left},
    {"k1_right", &CalibrationError::k1_right}};

// What the simulator needs of one raw camera: its radial distortion and focal lengths (px).
struct RawLens {
  double k1 = 0, k2 = 0, fu = 0, fv = 0;
};

// The radial error that rectifying with k1 + d leaves when the lens has (k1, k2): the undistorted radius r'
// solves r' (1 + (k1 + d) r'^2 + k2 r'^4) = r (1 + k1 r^2 + k2 r^4), and the simulator's model of what is left,
// r' = r (1 + a r^2 + b r^4), is fitted to it by least squares over the image's radii up to r_max (normalised;
// weight r: uniform over the image area). Returns (a, b). To first order a = -d, but on a strongly distorted
// lens (EuRoC's k1 = -0.28) the lens's own slope 1 + 3 k1 r^2 + 5 k2 r^4 makes the error at the corners about
// half as large again.
Eigen::Vector2d ResidualDistortion(double k1, double k2, double d, double r_max);

// The simulator's bias that rectifying with the error amounts to: the residual distortion above for k1 (shared,
// on the mean lens; and each camera's own, on its own lens); turning the believed right camera by T turns the
// rectified right camera by T^-1 against the left (R_cam1_from_cam0 nearly the identity, as on EuRoC); a right
// principal point believed Delta px off moves the right image by -Delta f_rect / f_raw px, which is the right
// camera turned by -Delta / fu about y (cx) or +Delta / fv about x (cy). The baseline changes no pixel, only the
// metric scale (depth by 1 + baseline_rel): it has no pixel prediction. r_max: the image's half diagonal over f.
CalibrationBias SimulatorEquivalent(const CalibrationError& e, const RawLens& left, const RawLens& right,
                                    double r_max);

}  // namespace noisevo::sim
