#include "sim/eval/calibration_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/geometry/two_view_point.h"
#include "sim/eval/statistics.h"
#include "sim/true_camera.h"

namespace noisevo::eval {
namespace {

using MatrixX = Eigen::MatrixXd;
using VectorX = Eigen::VectorXd;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

// Column j of Phi (calibration_fit.h) for parameter p at a row's measurements z (prev uL, uR, v; curr uL, uR, v):
// the first-order change of the six measurements per unit of the parameter, the simulator's model (true_camera.cc).
Vector6d Column(CalibrationParameter p, const StereoRig& rig, const Vector6d& z) {
  Vector6d c = Vector6d::Zero();
  for (int view = 0; view < 2; ++view) {
    const double uL = z(3 * view), uR = z(3 * view + 1), v = z(3 * view + 2);
    double* out = c.data() + 3 * view;
    switch (p) {
      case CalibrationParameter::kRightCx:
        out[1] = 1.0;
        break;
      case CalibrationParameter::kBorder: {
        const double x = (uL - rig.cx) / rig.cx;
        out[1] = x * x;
        break;
      }
      case CalibrationParameter::kBaseline:
        out[1] = -(uL - uR);
        break;
      case CalibrationParameter::kFocal:
        out[0] = uL - rig.cx, out[1] = uR - rig.cx, out[2] = v - rig.cy;
        break;
      case CalibrationParameter::kRadial: {
        const double xl = (uL - rig.cx) / rig.f, xr = (uR - rig.cx) / rig.f, y = (v - rig.cy) / rig.f;
        const double rl2 = xl * xl + y * y, rr2 = xr * xr + y * y;
        out[0] = (uL - rig.cx) * rl2, out[1] = (uR - rig.cx) * rr2, out[2] = (v - rig.cy) * rl2;
        break;
      }
      case CalibrationParameter::kRightFocal:
        out[1] = uR - rig.cx;
        break;
      case CalibrationParameter::kRightRadial: {
        const double xr = (uR - rig.cx) / rig.f, y = (v - rig.cy) / rig.f;
        out[1] = (uR - rig.cx) * (xr * xr + y * y);
        break;
      }
    }
  }
  return c;
}

// One pair's normal equations at theta, its points (and with a free motion, the motion) eliminated:
// G = sum Phi^T Q Phi, h = sum Phi^T Q e over its rows within the cut, less the motion's part
// G_tm G_mm^-1 (G_mt, h_m) when the motion is free. MotionStep (free motion): the motion's Gauss-Newton step
// for a step delta of theta, G_mm^-1 (h_m - G_mt delta).
struct PairSystem {
  MatrixX G;
  VectorX h;
  double e2 = 0;  // sum |e|^2
  int rows = 0;
  MatrixX G_tm;  // p x 6
  Matrix6d G_mm = Matrix6d::Zero();
  Vector6d h_m = Vector6d::Zero();
  Vector6d MotionStep(const VectorX& delta) const {
    return G_mm.ldlt().solve(h_m - G_tm.transpose() * delta);
  }
};

PairSystem PairNormalEquations(const StereoRig& rig, const Rigid3& curr_from_prev, const std::vector<StereoMatch>& rows,
                               const std::vector<CalibrationParameter>& parameters, const VectorX& theta,
                               double cut_px, bool free_motion, const sim::TrueStereoCamera* known) {
  const int p = static_cast<int>(parameters.size());
  PairSystem s;
  s.G = MatrixX::Zero(p, p);
  s.h = VectorX::Zero(p);
  s.G_tm = MatrixX::Zero(p, 6);
  const Eigen::Matrix3d R = curr_from_prev.R();
  Eigen::Matrix<double, 6, Eigen::Dynamic> phi(6, p);
  for (const StereoMatch& m : rows) {
    Vector6d z;
    z << m.prev, m.curr;
    if (!z.allFinite()) continue;
    if (known) {  // the known error's effect at the row's frame k-1 triangulation, taken out of both views
      Eigen::Vector3d Y;
      if (!rig.Triangulate(m.prev, &Y)) continue;
      const Eigen::Vector3d X = R * Y + curr_from_prev.translation;
      if (!(X.z() > 0.1)) continue;
      z.head<3>() -= known->Project(Y) - rig.Project(Y);
      z.tail<3>() -= known->Project(X) - rig.Project(X);
    }
    for (int j = 0; j < p; ++j) phi.col(j) = Column(parameters[j], rig, z);
    const Vector6d corrected = z - phi * theta;
    StereoMatch c = m;
    c.prev = corrected.head<3>(), c.curr = corrected.tail<3>();
    const TwoViewPoint tv = RefinePointTwoView(rig, curr_from_prev, c);
    if (!tv.ok || !tv.residual.allFinite() || !(tv.residual.norm() < cut_px)) continue;
    // Phi at the row's prediction (pi(Y*), pi(X Y*)) rather than at its measurements: a column that scales with a
    // measured coordinate (the baseline's, -d) would carry the noise into the regressor and bias the fit toward 0
    // and into the other parameters (errors in variables: 1% of baseline came back as 1.45% beside a border term).
    const Vector6d predicted = corrected - tv.residual;
    for (int j = 0; j < p; ++j) phi.col(j) = Column(parameters[j], rig, predicted);
    const Eigen::Vector3d moved = R * tv.point + curr_from_prev.translation;
    const Eigen::Matrix3d J_curr = rig.ProjectJacobian(moved);
    Matrix63 A;
    A.topRows<3>() = rig.ProjectJacobian(tv.point);
    A.bottomRows<3>() = J_curr * R;
    const Eigen::Matrix3d AtA = A.transpose() * A;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(AtA);
    if (ldlt.info() != Eigen::Success) continue;
    // Q X = X - A (A^T A)^-1 A^T X; Q is symmetric and idempotent, so X^T Q Y = (Q X)^T (Q Y).
    const Eigen::Matrix<double, 6, Eigen::Dynamic> q_phi = phi - A * ldlt.solve(A.transpose() * phi);
    s.G.noalias() += q_phi.transpose() * q_phi;
    s.h.noalias() += q_phi.transpose() * tv.residual;
    if (free_motion) {
      // The motion's Jacobian on the left (Exp(w) X + dt): zero for frame k-1, J_pi(X') [-[X']x | I] for frame k.
      Matrix6d Jm = Matrix6d::Zero();
      Jm.block<3, 3>(3, 0) = -J_curr * Hat(moved);
      Jm.block<3, 3>(3, 3) = J_curr;
      const Matrix6d q_jm = Jm - A * ldlt.solve(A.transpose() * Jm);
      s.G_tm.noalias() += q_phi.transpose() * q_jm;
      s.G_mm.noalias() += q_jm.transpose() * q_jm;
      s.h_m.noalias() += q_jm.transpose() * tv.residual;
    }
    s.e2 += tv.residual.squaredNorm();
    ++s.rows;
  }
  if (free_motion && s.rows > 0) {
    const Eigen::LDLT<Matrix6d> mm(s.G_mm);
    s.G -= s.G_tm * mm.solve(s.G_tm.transpose());
    s.h -= s.G_tm * mm.solve(s.h_m);
  }
  return s;
}

// The Gauss-Newton step of the pairs `use` (repeats allowed), false when the system is singular: its
// Jacobi-scaled form's smallest eigenvalue below 1e-10 of its largest (a parameter the rows do not determine).
bool Step(const std::vector<PairSystem>& systems, const std::vector<int>& use, VectorX* delta) {
  const int p = static_cast<int>(systems.front().h.size());
  MatrixX G = MatrixX::Zero(p, p);
  VectorX h = VectorX::Zero(p);
  for (int k : use) G += systems[k].G, h += systems[k].h;
  const VectorX scale = G.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const MatrixX S = scale.asDiagonal() * G * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<MatrixX> eig(S);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 1e-10 * eig.eigenvalues().maxCoeff()))
    return false;
  *delta = scale.asDiagonal() * S.ldlt().solve(scale.asDiagonal() * h);
  return delta->allFinite();
}

constexpr double kSignificantSds = 3.0;  // a parameter kept is this many bootstrap sds from 0 ...
constexpr double kMaterialPx = 0.1;      // ... and moves a measurement at the image corner by at least this much

}  // namespace

const char* CalibrationParameterName(CalibrationParameter p) {
  switch (p) {
    case CalibrationParameter::kRightCx:
      return "right_cx_px";
    case CalibrationParameter::kBorder:
      return "border_disparity_px";
    case CalibrationParameter::kBaseline:
      return "baseline_rel";
    case CalibrationParameter::kFocal:
      return "focal_rel";
    case CalibrationParameter::kRadial:
      return "k1";
    case CalibrationParameter::kRightFocal:
      return "right_focal_rel";
    case CalibrationParameter::kRightRadial:
      return "right_k1";
  }
  return "?";
}

const std::vector<CalibrationModel>& CalibrationCandidates() {
  using P = CalibrationParameter;
  static const std::vector<CalibrationModel> candidates = {
      {"border", {P::kBorder}},
      {"offset", {P::kRightCx}},
      {"offset+border", {P::kRightCx, P::kBorder}},
      {"offset+border+right_focal", {P::kRightCx, P::kBorder, P::kRightFocal}},
      {"offset+border+right_k1", {P::kRightCx, P::kBorder, P::kRightRadial}},
      {"offset+border+k1", {P::kRightCx, P::kBorder, P::kRadial}},
  };
  return candidates;
}

sim::CalibrationBias CalibrationEstimate::AsBias(const StereoRig& nominal) const {
  sim::CalibrationBias b;
  for (size_t j = 0; j < model.parameters.size() && j < value.size(); ++j) {
    switch (model.parameters[j]) {
      case CalibrationParameter::kRightCx:
        b.right.cx_px = value[j];
        break;
      case CalibrationParameter::kBorder:
        b.border_disparity_px = value[j];
        break;
      case CalibrationParameter::kBaseline:
        b.baseline_m = nominal.baseline * value[j];
        break;
      case CalibrationParameter::kFocal:
        b.focal_px = nominal.f * value[j];
        break;
      case CalibrationParameter::kRadial:
        b.k1 = value[j];
        break;
      case CalibrationParameter::kRightFocal:
        b.right.focal_px = nominal.f * value[j];
        break;
      case CalibrationParameter::kRightRadial:
        b.right.k1 = value[j];
        break;
    }
  }
  return b;
}

CalibrationEstimate FitCalibration(const StereoRig& rig, const std::vector<Rigid3>& world_from_cam_truth,
                                   const std::vector<std::vector<StereoMatch>>& pairs, const CalibrationModel& model,
                                   const CalibrationFitOptions& options) {
  if (model.parameters.empty()) throw std::invalid_argument("FitCalibration: a model without parameters");
  if (world_from_cam_truth.size() != pairs.size() + 1)
    throw std::invalid_argument("FitCalibration: " + std::to_string(world_from_cam_truth.size()) + " poses for " +
                                std::to_string(pairs.size()) + " pairs (one a frame)");
  const int p = static_cast<int>(model.parameters.size());
  const int n = static_cast<int>(pairs.size());
  CalibrationEstimate r;
  r.model = model;
  if (options.free_motion && std::count(model.parameters.begin(), model.parameters.end(), CalibrationParameter::kBaseline)) {
    r.failure = "baseline_rel only scales the reconstruction: with each pair's motion free it is not determined";
    return r;
  }
  std::vector<Rigid3> motion(n);
  for (int k = 0; k < n; ++k) motion[k] = world_from_cam_truth[k + 1].Inverse() * world_from_cam_truth[k];
  VectorX theta = VectorX::Zero(p);
  std::vector<PairSystem> systems(n);
  std::optional<sim::TrueStereoCamera> known;
  if (!options.known.IsZero()) known.emplace(rig, options.known);
  const auto evaluate = [&] {
    int rows = 0;
    double e2 = 0;
    for (int k = 0; k < n; ++k) {
      systems[k] = PairNormalEquations(rig, motion[k], pairs[k], model.parameters, theta, options.cut_px,
                                       options.free_motion, known ? &*known : nullptr);
      rows += systems[k].rows, e2 += systems[k].e2;
    }
    r.rows = rows;
    return rows > 0 ? std::sqrt(e2 / (6.0 * rows)) : NAN;
  };
  std::vector<int> used;
  const auto used_pairs = [&] {
    used.clear();
    for (int k = 0; k < n; ++k)
      if (systems[k].rows > 0) used.push_back(k);
    r.pairs = static_cast<int>(used.size());
  };
  r.rms_before_px = r.rms_after_px = evaluate();  // after: until a step is taken
  for (int it = 0; it < options.iterations; ++it) {
    used_pairs();
    VectorX delta;
    if (r.rows < options.min_rows || !Step(systems, used, &delta)) break;
    theta += delta;
    if (options.free_motion) {
      for (int k : used) {
        const Vector6d step = systems[k].MotionStep(delta);
        if (!step.allFinite()) continue;
        const Eigen::Matrix3d E = ExpSO3(step.head<3>());
        motion[k] = Rigid3(E * motion[k].R(), E * motion[k].translation + step.tail<3>());
      }
    }
    r.rms_after_px = evaluate();
  }
  used_pairs();
  VectorX delta;
  if (r.rows < options.min_rows) {
    r.failure = std::to_string(r.rows) + " rows within " + std::to_string(options.cut_px) + " px under the truth (" +
                std::to_string(options.min_rows) + " needed)";
    return r;
  }
  if (!Step(systems, used, &delta)) {
    r.failure = "the rows do not determine the parameters of " + model.name + " (a singular system)";
    return r;
  }
  // The estimate at the last evaluation, one step on (the step is ~0 there after the iterations).
  theta += delta;
  r.value.assign(theta.data(), theta.data() + p);
  // The percentile bootstrap over the pairs, one step from the estimate on each resample.
  Rng rng = Rng::For(options.seed, 0, 0, RngPurpose::kBootstrap);
  std::vector<std::vector<double>> draws(p);
  std::vector<int> use(used.size());
  for (int b = 0; b < options.bootstrap; ++b) {
    for (int& k : use) k = used[rng.UniformInt(used.size())];
    VectorX d;
    if (!Step(systems, use, &d)) continue;
    for (int j = 0; j < p; ++j) draws[j].push_back(theta(j) - delta(j) + d(j));
  }
  r.sd.resize(p);
  r.ci95.resize(p);
  for (int j = 0; j < p; ++j) {
    std::vector<double>& v = draws[j];
    if (v.size() < 2) {
      r.sd[j] = NAN, r.ci95[j] = {NAN, NAN};
      continue;
    }
    double mean = 0, var = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) var += (x - mean) * (x - mean) / static_cast<double>(v.size() - 1);
    r.sd[j] = std::sqrt(var);
    std::sort(v.begin(), v.end());
    r.ci95[j] = {SortedQuantile(v, 0.025), SortedQuantile(v, 0.975)};
  }
  r.ok = true;
  return r;
}

bool CalibrationsAgree(const CalibrationEstimate& a, const CalibrationEstimate& b, double* worst) {
  double w = 0;
  bool agree = a.ok && b.ok && a.value.size() == b.value.size();
  for (size_t j = 0; agree && j < a.value.size(); ++j) {
    const double bound = 1.96 * std::hypot(a.sd[j], b.sd[j]);
    const double ratio = std::abs(a.value[j] - b.value[j]) / bound;
    if (!(ratio <= 1.0)) agree = false;
    if (std::isfinite(ratio)) w = std::max(w, ratio);
  }
  if (worst) *worst = agree || a.ok ? w : NAN;
  return agree;
}

double BorderAsRightYawDeg(double border_px, const StereoRig& rig) {
  return border_px / (rig.f * (rig.cx / rig.f) * (rig.cx / rig.f)) * (180.0 / M_PI);
}

double CornerEffectPx(CalibrationParameter p, const StereoRig& rig) {
  Vector6d z;
  const double uL = rig.width - 1.0, uR = uL - 20.0, v = rig.height - 1.0;
  z << uL, uR, v, uL, uR, v;
  return Column(p, rig, z).cwiseAbs().maxCoeff();
}

PhysicalCalibration FitPhysicalCalibration(const StereoRig& rig, const std::vector<Rigid3>& world_from_cam_truth,
                                           const std::vector<std::vector<StereoMatch>>& pairs,
                                           CalibrationFitOptions options, int min_half_pairs) {
  options.free_motion = true;
  PhysicalCalibration r;
  const int n = static_cast<int>(pairs.size());
  const int half = n / 2;
  r.halves_judged = half >= min_half_pairs && n - half >= min_half_pairs;
  const auto slice = [&](int a, int b, std::vector<std::vector<StereoMatch>>* p, std::vector<Rigid3>* t) {
    p->assign(pairs.begin() + a, pairs.begin() + b);
    t->assign(world_from_cam_truth.begin() + a, world_from_cam_truth.begin() + b + 1);
  };
  std::vector<std::vector<StereoMatch>> first_pairs, second_pairs;
  std::vector<Rigid3> first_truth, second_truth;
  if (r.halves_judged) slice(0, half, &first_pairs, &first_truth), slice(half, n, &second_pairs, &second_truth);
  for (const CalibrationModel& model : CalibrationCandidates()) {
    r.whole.push_back(FitCalibration(rig, world_from_cam_truth, pairs, model, options));
    double worst = NAN;
    bool stable = r.whole.back().ok;
    if (r.halves_judged) {
      r.first_half.push_back(FitCalibration(rig, first_truth, first_pairs, model, options));
      r.second_half.push_back(FitCalibration(rig, second_truth, second_pairs, model, options));
      stable = stable && CalibrationsAgree(r.first_half.back(), r.second_half.back(), &worst);
    }
    r.stable.push_back(stable);
    r.worst.push_back(worst);
  }
  for (size_t c = 0; c < r.whole.size(); ++c) {
    const CalibrationEstimate& e = r.whole[c];
    bool supported = e.ok;
    for (size_t j = 0; supported && j < e.value.size(); ++j)
      supported = std::abs(e.value[j]) >= kSignificantSds * e.sd[j] &&
                  CornerEffectPx(e.model.parameters[j], rig) * std::abs(e.value[j]) >= kMaterialPx;
    r.supported.push_back(supported);
    if (!r.stable[c] || !supported) continue;
    if (r.kept < 0 || e.rms_after_px < r.whole[r.kept].rms_after_px) r.kept = static_cast<int>(c);
  }
  return r;
}

}  // namespace noisevo::eval
