#include "estimators/refine/refine.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "estimators/geometry/enum_names.h"
#include "estimators/geometry/so3.h"
#include "estimators/refine/ceres_backend.h"
#include "estimators/refine/pair_lm.h"
#include "estimators/refine/inlier_noise_em.h"
#include "estimators/refine/losses.h"
#include "estimators/refine/two_view_kernel.h"
#include "estimators/robust/magsac.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/residual_noise.h"

namespace noisevo {
namespace {

using Row = RefineRow;

}  // namespace

namespace {

// The rows to refine into *rows (its capacity kept): `inliers` (input row indices), or every usable row when null.
void SelectRows(const std::vector<StereoMatch>& matches, const PreparedMatches& m, const std::vector<int>* inliers,
                bool viso2_weights, std::vector<Row>* selected) {
  thread_local std::vector<char> keep;  // this call's only, kept between calls (issue 38: no allocation)
  keep.assign(matches.size(), inliers == nullptr);
  if (inliers)
    for (int i : *inliers)
      if (i >= 0 && i < static_cast<int>(matches.size())) keep[i] = 1;
  std::vector<Row>& rows = *selected;
  rows.clear();
  rows.reserve(inliers ? inliers->size() : m.size());
  double weight_sum = 0;
  for (int j = 0; j < m.size(); ++j) {
    const int i = m.row[j];
    if (!keep[i]) continue;
    const double w = viso2_weights ? Viso2Weight(matches[i].curr.x(), m.rig.cx) : 1.0;
    rows.push_back(Row{i, matches[i].prev, matches[i].curr, m.point_prev[j], w});
    weight_sum += w;
  }
  for (Row& r : rows) r.weight *= rows.size() / weight_sum;
}

// The input rows of `rows` into *out (RefineReport::rows).
void InputRowsOf(const std::vector<Row>& rows, std::vector<int>* out) {
  out->resize(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) (*out)[i] = rows[i].input_row;
}

// The motion's Gauss-Newton covariance in the (w, t) tangent at the solution, points marginalised for BA.
// `joint`: one loss on both views of a row (the d = 6 Cauchy of kBundleNoise) instead of one per view.
Matrix6d GaussNewtonCovariance(const std::vector<Row>& rows, const StereoRig& rig, const Rigid3& motion,
                               const Eigen::Matrix3d& W, const RobustLoss& loss,
                               const std::vector<Eigen::Vector3d>* points, bool known_scale, bool joint,
                               double* scale2) {
  const Eigen::Matrix3d R = motion.R();
  Matrix6d H = Matrix6d::Zero();
  double sum_r2 = 0;
  int residuals = 0;
  // The solvers' own normal-equation kernels; row by row below only when a point is behind a camera.
  const bool kernel =
      points ? BundleInformation(rows, rig, W, loss, joint, motion, *points, &H, &sum_r2, &residuals)
             : !joint && MotionInformation(rows, rig, W, loss, motion, &H, &sum_r2, &residuals);
  for (size_t i = 0; i < (kernel ? 0 : rows.size()); ++i) {
    const Row& row = rows[i];
    const Eigen::Vector3d Y = points ? (*points)[i] : row.point;
    const Eigen::Vector3d Yc = R * Y + motion.translation;
    if (!(Yc.z() > 1e-9) || !(Y.z() > 1e-9)) continue;
    const Eigen::Vector3d r = W * (row.z_curr - rig.Project(Yc));
    const Eigen::Vector3d r_prev = W * (row.z_prev - rig.Project(Y));
    const double w2 = row.weight * row.weight;
    const double coef = w2 * loss.Weight(joint ? r.squaredNorm() + r_prev.squaredNorm() : r.squaredNorm());
    const Eigen::Matrix3d WJ = W * rig.ProjectJacobian(Yc);
    Eigen::Matrix<double, 3, 6> Am;
    Am.leftCols<3>() = -Hat(Yc);
    Am.rightCols<3>().setIdentity();
    Am = WJ * Am;
    H.noalias() += coef * Am.transpose() * Am;
    sum_r2 += coef * r.squaredNorm();
    residuals += coef > 0 ? 3 : 0;
    if (points) {
      const Eigen::Matrix3d Ap = WJ * R;
      const Eigen::Vector3d& r0 = r_prev;
      const double coef0 = joint ? coef : w2 * loss.Weight(r0.squaredNorm());
      const Eigen::Matrix3d B = W * rig.ProjectJacobian(Y);
      const Eigen::Matrix3d Hpp = coef * Ap.transpose() * Ap + coef0 * B.transpose() * B;
      const Eigen::Matrix<double, 6, 3> Hmp = coef * Am.transpose() * Ap;
      H.noalias() -= Hmp * Hpp.ldlt().solve(Hmp.transpose());
      sum_r2 += coef0 * r0.squaredNorm();
      residuals += coef0 > 0 ? 3 : 0;
      residuals -= 3;  // the point's three parameters
    }
  }
  const int dof = residuals - 6;
  *scale2 = known_scale ? 1.0 : (dof > 0 ? sum_r2 / dof : std::numeric_limits<double>::quiet_NaN());
  Eigen::LDLT<Matrix6d> ldlt(H);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0))
    return Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Matrix6d covariance = *scale2 * ldlt.solve(Matrix6d::Identity());
  // No covariance rather than a partly infinite one (a residual that overflowed, a degenerate scale).
  return covariance.allFinite() ? covariance : Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
}

// Classification::kTwoView: the usable rows whose two-view residual under `motion` is below T.
std::vector<int> TwoViewInliers(const std::vector<StereoMatch>& matches, const PreparedMatches& m,
                                const Rigid3& motion, double threshold_px) {
  // Each row's best point for both frames (RefinePointTwoView), four rows at a time
  // (refine/two_view_kernel.h).
  // This thread's buffers, kept between calls (issue 38): every padded row is written before it is read.
  thread_local TwoViewRowsSoA soa;
  thread_local std::vector<double> s;
  TwoViewRowsInto(matches, m, &soa);
  s.resize(soa.padded);
  if (soa.n > 0)
    TwoViewSquaredResiduals(
        soa, MakeMotionKernelParams(motion.R(), motion.translation, Eigen::Matrix3d::Identity(), m.rig), 5,
        s.data());
  std::vector<int> inliers;
  inliers.reserve(soa.n);
  const double t2 = threshold_px * threshold_px;
  for (int j = 0; j < soa.n; ++j)
    if (s[j] < t2) inliers.push_back(m.row[j]);  // NaN (no two-view point) is never below
  std::sort(inliers.begin(), inliers.end());
  return inliers;
}

// Classification::kTwoView under the propagated residual noise (motion only): the two-view residual to first
// order. With the point's correction eliminated in closed form, min over the point of the two views' squared
// residuals is e^T (I + M M^T)^-1 e = |W e|^2 / 2 (docs/noise-models.md#propagated), so a row is an inlier when
// |W e|^2 < 2 T^2: the model's own whitened residual, one closed-form whitening per row instead of the point's
// iterations. A row whose point the motion puts at or behind the camera is not an inlier.
// ForEachFirstOrderTwoViewInlier calls `f(j)` for each usable row j that is one (NaN never is).
template <class F>
void ForEachFirstOrderTwoViewInlier(const PreparedMatches& m, const Rigid3& motion, double threshold_px, F f) {
  const int n = m.size();
  thread_local RowWhitenings whitening;  // kept between calls (issue 38); every row is written before it is read
  whitening.Resize(n);
  PropagatedWhitener(m.rig, motion).Apply(m.X.data(), m.Y.data(), m.Z.data(), &whitening);
  double* const* U = whitening.U;
  const Eigen::Matrix3d R = motion.R();
  const double limit = 2.0 * threshold_px * threshold_px;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d moved = R * m.point_prev[j] + motion.translation;
    if (!(moved.z() > 1e-9)) continue;
    const Eigen::Vector3d e = Eigen::Vector3d(m.ul[j], m.ur[j], m.v[j]) - m.rig.Project(moved);
    const double r0 = U[0][j] * e(0) + U[1][j] * e(1) + U[2][j] * e(2), r1 = U[3][j] * e(1) + U[4][j] * e(2),
                 r2 = U[5][j] * e(2);
    if (r0 * r0 + r1 * r1 + r2 * r2 < limit) f(j);
  }
}

// The inliers in Classification::kTwoView's first-order form (input row indices, ascending).
std::vector<int> PropagatedTwoViewInliers(const PreparedMatches& m, const Rigid3& motion, double threshold_px) {
  std::vector<int> inliers;
  inliers.reserve(m.size());
  ForEachFirstOrderTwoViewInlier(m, motion, threshold_px, [&](int j) { inliers.push_back(m.row[j]); });
  std::sort(inliers.begin(), inliers.end());
  return inliers;
}

// The divergence test's support: the usable rows whose two-view residual under `motion` is below T, in the
// first-order form (one closed-form whitening a row, 4 rows at a time, instead of the point's 5 iterations; the
// same verdict as the iterated residual on 924 of 924 rows near T, ResidualNoise.FirstOrderTwoViewResidualIs...).
int TwoViewSupport(const PreparedMatches& m, const Rigid3& motion, double threshold_px) {
  int support = 0;
  ForEachFirstOrderTwoViewInlier(m, motion, threshold_px, [&](int) { ++support; });
  return support;
}

// The rows' propagated whitening (robust/residual_noise.h) at `motion`, on top of the model's.
void WhitenRows(const StereoRig& rig, const Eigen::Matrix3d& model_whitening, const Rigid3& motion,
                std::vector<Row>* rows) {
  const PropagatedWhitener whitening(rig, motion, model_whitening);
  for (Row& row : *rows) {
    row.whitened = true;
    row.row_whitening = whitening(row.point);
  }
}

// One solve of the strategy's problem on `rows` with the chosen back end, from and into (motion, points).
// Motion only with the propagated residual noise: solved again with the rows' whitening re-evaluated at each
// result until the motion moves less than 1e-7 (rad + m: the whitening changes by ~1e-7 relative there), at
// most `propagation_rounds` solves. With all of them (`settle`), the rows keep the whitening of the final
// motion, or of one within 1e-7 of it (for its covariance); with fewer the motion is only a step of the fixed
// point, for a re-classification to follow.
SolverSummary Solve(std::vector<Row>& rows, const StereoRig& rig, const RefinementCost& model,
                    const RefineOptions& o, bool propagated_motion, Rigid3* motion, std::vector<Eigen::Vector3d>* points,
                    BundleWorkspace* workspace, int propagation_rounds = kPropagationRounds) {
  const bool ceres_backend = o.backend == SolverBackend::kCeres;
  const auto motion_solve = [&](Rigid3* m) {
    return ceres_backend ? SolveMotionCeres(rows, rig, model, o, m)
                         : SolveMotionLevenbergMarquardt(rows, rig, model.whitening, model.loss, SettingsOf(o), m);
  };
  if (propagated_motion) {
    const bool settle = propagation_rounds == kPropagationRounds;
    SolverSummary s;
    bool settled = false;
    if (!ceres_backend) {
      s = SolveMotionPropagatedLevenbergMarquardt(&rows, rig, model.whitening, model.loss, SettingsOf(o),
                                           propagation_rounds, motion, &settled);
    } else {
      for (int round = 0; round < propagation_rounds && !settled; ++round) {
        WhitenRows(rig, model.whitening, *motion, &rows);
        const Rigid3 before = *motion;
        s = motion_solve(motion);
        if (!s.usable) return s;
        settled = TranslationDistance(*motion, before) + RotationDistance(*motion, before) < 1e-7;
      }
    }
    if (s.usable && settle && !settled) WhitenRows(rig, model.whitening, *motion, &rows);
    return s;
  }
  if (o.strategy == RefineStrategy::kMotion) return motion_solve(motion);
  return ceres_backend ? SolveBundleCeres(rows, rig, model.whitening, model.loss, false, o, motion, points)
                       : SolveBundleLevenbergMarquardt(rows, rig, model.whitening, model.loss, false, SettingsOf(o),
                                                motion, points, workspace);
}

}  // namespace


RefinementCost RefinementCostOf(const FittedNoiseModel& model, const RefineOptions& o) {
  // kSquared: least squares on the initialiser's inliers (RefinementCost's defaults), the same for every
  // kind.
  RefinementCost cost = o.cost == RefineCostChoice::kSquared ? RefinementCost{} : CostFor(model);
  // Under the two-view classification MSAC's truncated quadratic is refined as its minimum is characterised:
  // least squares on the rows below T, the rows re-classified by their two-view residual until the set stops
  // changing. Refined on every row, min(|e|^2, T^2) per view would drop a far inlier whose frame-k residual
  // against its frame k-1 point exceeds T from the first iteration (rho' = 0 there), the very loss the
  // two-view classification exists to avoid (docs/refinement.md).
  if (o.classification == Classification::kTwoView && std::isfinite(ThresholdOf(model)) &&
      std::holds_alternative<TruncatedQuadratic>(model)) {
    cost.inliers_only = true;
    cost.loss = RobustLoss::Squared();
  }
  return cost;
}

double SupportThresholdOf(const FittedNoiseModel& model, double threshold_px) {
  const double t = ThresholdOf(model);
  if (std::isfinite(t) && t > 0) return t;
  if (std::isfinite(threshold_px) && threshold_px > 0) return threshold_px;
  return kThresholdPaperPx;
}

SolverSettings SettingsOf(const RefineOptions& o) {
  SolverSettings s;
  s.max_iterations = o.max_iterations;
  s.function_tolerance = s.gradient_tolerance = s.parameter_tolerance = o.tolerance;
  return s;
}

std::string RefineOptions::Check() const {
  // "key: what is wrong", as InitOptions::Check.
  // Each range is its constant's (refine.h), so the message prints what is tested.
  if (!kRefineIterationsRange.Contains(max_iterations)) return kRefineIterationsRange.Message("refine_iterations");
  if (!kRefineToleranceRange.Contains(tolerance)) return kRefineToleranceRange.Message("refine_tolerance");
  if (!kMaxReclassificationsRange.Contains(max_reclassifications))
    return kMaxReclassificationsRange.Message("max_reclassifications");
  if (!kMaxEmIterationsRange.Contains(max_em_iterations)) return kMaxEmIterationsRange.Message("max_em_iterations");
  if (!kWindowRange.Contains(window_frames)) return kWindowRange.Message("window");
  if (!kNoiseDofRange.Contains(noise_dof)) return kNoiseDofRange.Message("noise_dof");
  // The option table's Applicability refuses it first, naming the strategies too; the library says the same.
  if (autodiff && backend != SolverBackend::kCeres) return "autodiff: applies with backend=ceres; not with backend=gauss_newton";
  return "";
}

RefineReport Refine(const std::vector<StereoMatch>& matches, const StereoRig& rig, const InitReport& init,
                    const RefineOptions& o) {
  return Refine(matches, PrepareMatches(matches, rig, false), init, o);
}

RefineReport Refine(const std::vector<StereoMatch>& matches, const PreparedMatches& prepared,
                    const InitReport& init, const RefineOptions& options) {
  const StereoRig& rig = prepared.rig;
  RefineReport r;
  r.strategy = options.strategy;
  RefineOptions o = options;
  o.strategy = PairStrategy(options.strategy);  // a window's pairs are refined by two-view BA (+ noise)
  // Motion-only refinement under the propagated residual noise (its rounds, its first-order classification).
  const bool propagated_motion =
      o.strategy == RefineStrategy::kMotion && init.residual_noise == ResidualNoise::kPropagated;
  r.curr_from_prev = init.curr_from_prev;
  r.noise_model = init.noise_model;
  r.inliers = init.inliers;
  if (!init.success) {
    r.failure = "no initial motion: " + init.failure;
    return r;
  }
  if (o.strategy == RefineStrategy::kNone) {
    r.success = true;
    r.cost = "none";
    return r;
  }
  const std::string why = o.Check();
  if (!why.empty()) {
    r.failure = "invalid options: " + why;
    return r;
  }
  RefinementCost model = RefinementCostOf(init.noise_model, o);
  const bool noise = o.strategy == RefineStrategy::kBundleNoise;
  const double threshold = ThresholdOf(init.noise_model);
  const bool two_view = o.classification == Classification::kTwoView && std::isfinite(threshold);
  // BA + inlier noise refines inliers. Under the two-view classification it starts where least-squares BA
  // ends: BA on the two-view inliers of the initial motion with its own re-classification (this function,
  // kBundle with the squared cost), and that motion. Classified once at the raw initial motion instead, a rough
  // 4-point hypothesis (MSAC's fixed T) keeps the wrong rows for the whole fit.
  Rigid3 start_motion = init.curr_from_prev;
  std::vector<int> start_inliers = init.inliers;
  if (noise && two_view) {
    InitReport least_squares_start = init;
    least_squares_start.inliers = TwoViewInliers(matches, prepared, init.curr_from_prev, threshold);
    RefineOptions least_squares = o;
    least_squares.strategy = RefineStrategy::kBundle;
    least_squares.cost = RefineCostChoice::kSquared;
    least_squares.estimate_covariance = false;
    const RefineReport bundle = Refine(matches, prepared, least_squares_start, least_squares);
    start_inliers = bundle.success ? bundle.inliers : least_squares_start.inliers;
    if (bundle.success) start_motion = bundle.curr_from_prev;
    r.inliers = start_inliers;
  }
  // The rows (about 200 B each: 150 KB at N = 1000, beyond glibc's mmap threshold, so a vector made anew was
  // mapped and unmapped each pair, 20 page faults a call) are this thread's, kept between calls as the BA
  // workspace below is: SelectRows overwrites every row, and the recursive least-squares start above has
  // returned before this.
  thread_local std::vector<Row> rows;
  SelectRows(matches, prepared, noise || model.inliers_only ? &start_inliers : nullptr, o.viso2_weights, &rows);
  if (rows.size() < 4) {
    r.failure = "too few rows to refine: " + std::to_string(rows.size());
    return r;
  }
  InputRowsOf(rows, &r.rows);
  r.backend = o.backend;
  Rigid3 motion = start_motion;
  std::vector<Eigen::Vector3d> points;
  // The solver's buffers, kept per thread between calls (issue 38): allocated anew for each pair, glibc gave them
  // back to the system when they were freed and the next pair faulted them in again (159 page faults a BA call at
  // N = 1000, 2.2x its time; tests/bench/allocation_bench.cc). Every solve resizes and overwrites them, so no
  // value carries from one call to the next; the recursive least-squares start above has returned before this.
  thread_local BundleWorkspace workspace;
  SolverSummary summary;
  bool first_pass_only = false;
  if (noise) {
    InlierNoiseSettings settings;
    settings.restricted = o.restricted_noise;
    settings.dof = o.noise_dof;
    settings.accelerate = o.accelerate_noise;
    settings.max_em_iterations = o.max_em_iterations;
    const CauchyBundleSolve solve = [&](const Eigen::Matrix3d& W, double nu, int max_iterations, Rigid3* m,
                                        std::vector<Eigen::Vector3d>* y) {
      RefineOptions inner = o;
      if (max_iterations > 0) inner.max_iterations = max_iterations;
      return o.backend == SolverBackend::kCeres
                 ? SolveBundleCeres(rows, rig, W, RobustLoss::Cauchy(nu), true, inner, m, y)
                 : SolveBundleLevenbergMarquardt(rows, rig, W, RobustLoss::Cauchy(nu), true, SettingsOf(inner), m, y,
                                          &workspace);
    };
    const InlierNoiseFit fit = FitInlierNoise(rows, rig, solve, settings, &motion, &points);
    summary = fit.bundle;
    r.em_iterations = fit.em_iterations;
    r.cost = "cauchy";
    if (!fit.ok) {
      r.failure = "refinement failed: " + fit.failure;
      r.termination = ToString(summary.termination);
      return r;
    }
    r.sigma = fit.sigma;
    r.noise_model = CauchySigma{r.sigma, fit.nu};
    r.noise_dof = fit.nu;
  } else {
    r.cost = model.name;
    // Motion only with the propagated noise, re-classified on an inliers-only cost: the first solve takes one
    // whitening round, because the re-classification changes the rows and the fixed point is sought on the
    // new set; it is settled on the final set below.
    first_pass_only = propagated_motion && two_view && model.inliers_only && o.max_reclassifications > 0;
    summary = Solve(rows, rig, model, o, propagated_motion, &motion, &points, &workspace, first_pass_only ? 1 : kPropagationRounds);
  }
  // Re-classification against the two-view residual under the refined motion (Classification::kTwoView), and
  // for the inliers-only costs a refit on the new set, until it stops changing.
  // The motion of the last first-order classification, whose inlier count is the divergence test's support
  // at that motion and threshold (the same rows, the same test): the test below does not whiten every row again.
  std::optional<Rigid3> classified_at;
  if (two_view && !noise && summary.usable) {
    for (int round = 0; round < o.max_reclassifications; ++round) {
      std::vector<int> inliers = propagated_motion ? PropagatedTwoViewInliers(prepared, motion, threshold)
                                                   : TwoViewInliers(matches, prepared, motion, threshold);
      if (propagated_motion) classified_at = motion;
      const bool changed = inliers != r.inliers;
      r.inliers = std::move(inliers);
      if (!changed && first_pass_only && round == 0)  // the first pass's fixed point, on the same rows
        summary = Solve(rows, rig, model, o, propagated_motion, &motion, &points, &workspace);
      if (!changed || !model.inliers_only || r.inliers.size() < 4) break;
      SelectRows(matches, prepared, &r.inliers, o.viso2_weights, &rows);
      InputRowsOf(rows, &r.rows);
      points.clear();
      ++r.reclassifications;
      summary = Solve(rows, rig, model, o, propagated_motion, &motion, &points, &workspace);
      if (!summary.usable) break;
    }
  }
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.iterations = summary.iterations;
  r.termination = ToString(summary.termination);
  if (!summary.usable || !motion.translation.allFinite()) {
    r.failure = "refinement failed: " + summary.message;
    return r;
  }
  // The divergence test (docs/refinement.md#divergence). A refinement may leave the basin of its start: a
  // robust cost on every row can chase the outliers, and free points can escape to infinity, taking the
  // translation with them, at a lower cost (real KITTI 01, ERODE + BA: 3.6 m off on a 1 m step, the cost down
  // 27%). The cost cannot tell; the rows can. Each row's two-view residual (its best point for both frames,
  // under the motion) is the one test of a motion against the measurements that holds for every strategy and
  // cost: a refinement must keep at least half the rows that support its start within T. The motion's own
  // covariance cannot serve: when the points escape it grows with them (0.44 m sd on that pair).
  {
    const double support_t = SupportThresholdOf(init.noise_model, init.threshold_px);
    const bool classified_here = classified_at && support_t == threshold &&
                                 classified_at->translation == motion.translation &&
                                 classified_at->rotation.coeffs() == motion.rotation.coeffs();
    r.support_refined =
        classified_here ? static_cast<int>(r.inliers.size()) : TwoViewSupport(prepared, motion, support_t);
    // The start's support is at most the usable rows: a refined support of half of them or more passes
    // whatever it is (the usual case), and the start is not evaluated (-1).
    r.support_start =
        2 * r.support_refined >= prepared.size() ? -1 : TwoViewSupport(prepared, init.curr_from_prev, support_t);
    if (2 * r.support_refined < r.support_start) {
      char message[256];
      std::snprintf(message, sizeof message,
                    "refinement diverged: the refined motion keeps %d of the %d rows that support its start "
                    "(two-view residual < %.3g px; %s after %d iterations, step %.3g m from the start)",
                    r.support_refined, r.support_start, support_t, r.termination.c_str(), r.iterations,
                    TranslationDistance(motion, init.curr_from_prev));
      r.failure = message;
      r.diverged = true;
      return r;
    }
  }
  r.curr_from_prev = motion;
  if (o.strategy != RefineStrategy::kMotion) r.points = points;
  if (o.estimate_covariance) {
    if (noise) {
      r.motion_covariance =
          GaussNewtonCovariance(rows, rig, r.curr_from_prev, WhiteningOf(r.sigma),
                                RobustLoss::Cauchy(r.noise_dof), &r.points, false, true, &r.residual_scale2);
    } else {
      r.motion_covariance = GaussNewtonCovariance(rows, rig, r.curr_from_prev, model.whitening, model.loss,
                                                  o.strategy == RefineStrategy::kBundle ? &r.points : nullptr,
                                                  model.known_scale, false, &r.residual_scale2);
    }
  }
  r.success = true;
  return r;
}

}  // namespace noisevo
