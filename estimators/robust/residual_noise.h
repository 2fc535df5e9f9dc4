// The residual's own noise model (beyond the paper): each row's covariance propagated from both frames.
//
// The residual of a row under a motion X = (R, t) is e = z_k - pi(R Y + t) with Y = tri(z_{k-1}) triangulated
// from the frame k-1 measurement (paper eq. error_svo). Both measurements are noisy, so to first order
//   Sigma_e = C_k + M C_{k-1} M^T,   M = d pi(R tri(z) + t) / dz = J_pi(R Y + t) R J_pi(Y)^-1
// (J_pi the stereo projection's 3x3 Jacobian, docs/geometry.md; tri = pi^-1 in a rectified rig). With the
// same isotropic measurement noise C = sigma^2 I in both frames (the bench's model; sigma cancels below),
// Sigma_e = sigma^2 (I + M M^T): about 2 sigma^2 I for a small motion (M = I exactly at the identity), larger
// and anisotropic for near points moving toward the camera, and correlated between uL and uR.
//
// Whitening. Each row gets the upper-triangular W_i with W_i^T W_i = 2 (I + M M^T)^-1, and every scorer,
// the classification and the refinement judge r_i = W_i e_i instead of e_i. The factor 2 normalises to the
// small-motion residual: at M = I, W = I and r = e, so a threshold T keeps its meaning (T^2 / (2 sigma^2) is
// the chi-square_3 quantile of the whitened residual: T = 2.79 sqrt(2) sigma at 95%), and every row is judged
// by how far it is from its own expected spread rather than the average row's.
//
// Where M is evaluated. M depends on the motion being estimated. noisevo evaluates it at a prior for the
// hypothesis loop (InitOptions::motion_prior: the VO's constant-velocity prediction; the identity when none,
// where W = I and the loop is the isotropic one), then re-evaluates it at the best hypothesis for the final
// score, the classification and the fitted noise model, and at each refined motion in motion-only
// refinement (refine/refine.h). The cost: one closed-form U per row per evaluation (PropagatedWhitener below,
// about 150 flops, four rows at a time), never inside the hypothesis loop.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimators/geometry/enum_names.h"
#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

// kAuto (the default): propagated where it applies (the hypothesise-and-test scorers, and motion-only
// refinement after them), isotropic for ERODE and LIBVISO2, which have no per-row scoring to whiten
// (InitOptions::EffectiveResidualNoise). kIsotropic is the paper's protocol.
enum class ResidualNoise { kIsotropic, kPropagated, kAuto };
template <>
struct EnumNameTable<ResidualNoise> {
  static constexpr std::pair<ResidualNoise, const char*> kNames[] = {{ResidualNoise::kIsotropic, "isotropic"},
                                                                     {ResidualNoise::kPropagated, "propagated"},
                                                                     {ResidualNoise::kAuto, "auto"}};
};

// I + M M^T for the row whose frame k-1 point is `point_prev` (Sigma_e / sigma^2 at unit measurement noise).
// The identity's 2 I when the moved point is at or behind the camera (no propagation is defined there).
Eigen::Matrix3d PropagatedResidualCovariance(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                             const Rigid3& curr_from_prev);

// The upper-triangular W with W^T W = 2 (I + M M^T)^-1 (W = I at M = I).
Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev);
// The same on top of a noise model's whitening V (V C V^T = I for the measurement covariance C of both frames):
// V Sigma_e V^T = I + N N^T with N = V M V^-1, and the row's whitening is U V with U^T U = 2 (I + N N^T)^-1.
// Returns U (the identity where no propagation is defined).
Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev, const Eigen::Matrix3d& model_whitening);

// Many rows' upper-triangular whitenings: U[0..6) = (u00, u01, u02, u11, u12, u22), arrays of n.
class RowWhitenings {
 public:
  explicit RowWhitenings(int n = 0);
  RowWhitenings(const RowWhitenings&) = delete;  // U points into store_
  RowWhitenings& operator=(const RowWhitenings&) = delete;
  void Resize(int n);  // n rows, keeping the storage's capacity (a workspace reused between solves)
  int size() const { return n_; }
  Eigen::Matrix3d operator()(int i) const;  // row i's U
  double* U[6];

 private:
  int n_;
  std::vector<double> store_;
};

// The two functions above for many rows at one motion: R (and V^-1) computed once. M and U are in closed form
// (residual_noise.cc: about 150 flops a row, no loop, no allocation).
class PropagatedWhitener {
 public:
  PropagatedWhitener(const StereoRig& rig, const Rigid3& curr_from_prev);
  PropagatedWhitener(const StereoRig& rig, const Rigid3& curr_from_prev, const Eigen::Matrix3d& model_whitening);
  Eigen::Matrix3d operator()(const Eigen::Vector3d& point_prev) const;
  // n rows at once, four at a time (the same bits as operator()): the frame k-1 points (X, Y, Z) in, U's upper
  // triangle out, U[0..6) = (u00, u01, u02, u11, u12, u22) arrays of n.
  void Apply(int n, const double* X, const double* Y, const double* Z, double* const U[6]) const;
  void Apply(const double* X, const double* Y, const double* Z, RowWhitenings* out) const;  // out->size() rows

  // The motion, the rig and the model whitening as plain numbers (row-major).
  struct Params {
    double R[9], t[3];
    double f = 0, inv_f = 0, inv_b = 0, fb = 0;
    bool has_model = false;  // V = I otherwise, and N = M
    double V[9] = {}, Vinv[9] = {};
  };

 private:
  Params params_;
};

// Fills m's per-row whitening at `curr_from_prev` and sets m->whitened (the residual kernels then return
// |W e|^2 and W e). No allocation once m's whitening arrays have their size.
void SetPropagatedWhitening(PreparedMatches* m, const Rigid3& curr_from_prev);

}  // namespace noisevo
