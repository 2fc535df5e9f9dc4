#include "sim/calibration_error.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>

namespace noisevo::sim {

bool CalibrationError::IsZero() const {
  for (const CalibrationErrorKey& k : kCalibrationErrorKeys)
    if (this->*k.field != 0) return false;
  return true;
}

std::string CalibrationError::Describe() const {
  std::string out;
  char buf[64];
  for (const CalibrationErrorKey& k : kCalibrationErrorKeys) {
    const double v = this->*k.field;
    if (v == 0) continue;
    std::snprintf(buf, sizeof buf, "%s%s=%g", out.empty() ? "" : ",", k.name, v);
    out += buf;
  }
  return out.empty() ? "none" : out;
}

Eigen::Vector2d ResidualDistortion(double k1, double k2, double d, double r_max) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (int i = 1; i <= 200; ++i) {
    const double r = r_max * i / 200.0;
    const double target = r * (1 + k1 * r * r + k2 * r * r * r * r);
    double q = r;  // Newton on the wrong model's distortion function
    for (int it = 0; it < 30; ++it) {
      const double q2 = q * q;
      const double g = q * (1 + (k1 + d) * q2 + k2 * q2 * q2) - target;
      const double dg = 1 + 3 * (k1 + d) * q2 + 5 * k2 * q2 * q2;
      q -= g / dg;
    }
    const double rho = q / r - 1;
    const Eigen::Vector2d basis(r * r, r * r * r * r);
    A += r * basis * basis.transpose();
    rhs += r * basis * rho;
  }
  return A.ldlt().solve(rhs);
}

CalibrationBias SimulatorEquivalent(const CalibrationError& e, const RawLens& left, const RawLens& right,
                                    double r_max) {
  CalibrationBias b;
  // k1 + d on a lens (k1, k2): the residual (k1, k2) the simulator leaves in the images; nothing for d = 0.
  const auto residual = [&](double k1, double k2, double d, double* out_k1, double* out_k2) {
    if (d == 0) return;
    const Eigen::Vector2d ab = ResidualDistortion(k1, k2, d, r_max);
    *out_k1 = ab[0], *out_k2 = ab[1];
  };
  // Both cameras (the mean lens), and each camera's own k1 on its own lens (sim::CameraBias).
  residual(0.5 * (left.k1 + right.k1), 0.5 * (left.k2 + right.k2), e.k1, &b.k1, &b.k2);
  residual(left.k1, left.k2, e.k1_left, &b.left.k1, &b.left.k2);
  residual(right.k1, right.k2, e.k1_right, &b.right.k1, &b.right.k2);
  b.right_rotation_deg = -Eigen::Vector3d(e.pitch_deg, e.yaw_deg, e.roll_deg) +
                         Eigen::Vector3d(e.cy_px / right.fv, -e.cx_px / right.fu, 0.0) * (180.0 / M_PI);
  return b;
}

}  // namespace noisevo::sim
