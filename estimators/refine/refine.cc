#include "estimators/refine/refine.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <memory>

#include "estimators/geometry/so3.h"
#include "estimators/geometry/two_view_point.h"
#include "estimators/refine/losses.h"
#include "estimators/refine/noise_costs.h"
#include "estimators/refine/stereo_costs.h"
#include "estimators/robust/prepared_matches.h"

namespace noisevo {
namespace {

struct Row {
  int input_row;
  Eigen::Vector3d z_prev, z_curr, point;  // point: triangulated in frame k-1
  double weight;                          // LIBVISO2 weight (mean-normalised), 1 when off
};

}  // namespace

// The refinement cost of each fitted noise model (estimators/robust/noise_model.h). std::visit over an
// overload set: a kind without its case here does not compile.
RefinementCost CostFor(const FittedNoiseModel& model) {
  return std::visit(
      Overloaded{
          [](const TopHat&) {
            RefinementCost c;  // least squares on the inliers
            return c;
          },
          [](const AContrario&) {
            RefinementCost c;  // least squares on the inliers within the threshold found
            return c;
          },
          [](const TruncatedQuadratic& m) {
            RefinementCost c;
            c.name = "truncated_quadratic";
            c.inliers_only = false;
            c.loss = std::make_shared<TruncatedQuadraticLoss>(m.threshold_px);
            return c;
          },
          [](const GaussianUniform& m) {
            RefinementCost c;
            c.name = "gaussian_uniform";
            c.inliers_only = false;
            c.known_scale = true;
            // r = L^-1 e with Sigma = L L^T, so |r|^2 = e^T Sigma^-1 e.
            c.whitening = Eigen::Matrix3d(Eigen::LLT<Eigen::Matrix3d>(m.sigma).matrixL()).inverse();
            c.loss = std::make_shared<GaussianUniformLoss>(m.gamma, std::log(m.sigma.determinant()),
                                                           m.outlier_volume);
            return c;
          },
          [](const PseudoHuber& m) {
            RefinementCost c;
            c.name = "pseudo_huber";
            c.inliers_only = false;
            c.loss = std::make_shared<ceres::SoftLOneLoss>(m.b_px);
            return c;
          },
          [](const CauchySigma& m) {
            RefinementCost c;
            c.name = "cauchy";
            c.known_scale = true;
            // log(1 + e^T Sigma^-1 e): whitened by Sigma, ceres::CauchyLoss(1).
            c.whitening = Eigen::Matrix3d(Eigen::LLT<Eigen::Matrix3d>(m.sigma).matrixL()).inverse();
            c.loss = std::make_shared<ceres::CauchyLoss>(1.0);
            return c;
          },
      },
      model);
}

namespace {

// The rows to refine: `inliers` (input row indices), or every usable row when null.
std::vector<Row> SelectRows(const std::vector<StereoMatch>& matches, const PreparedMatches& m,
                            const std::vector<int>* inliers, bool viso2_weights) {
  std::vector<char> keep(matches.size(), inliers == nullptr);
  if (inliers)
    for (int i : *inliers)
      if (i >= 0 && i < static_cast<int>(matches.size())) keep[i] = 1;
  std::vector<Row> rows;
  double weight_sum = 0;
  for (int j = 0; j < m.size(); ++j) {
    const int i = m.row[j];
    if (!keep[i]) continue;
    const double w = viso2_weights ? Viso2Weight(matches[i].curr.x(), m.rig.cx) : 1.0;
    rows.push_back({i, matches[i].prev, matches[i].curr, m.point_prev[j], w});
    weight_sum += w;
  }
  for (Row& r : rows) r.weight *= rows.size() / weight_sum;
  return rows;
}

ceres::Solver::Options SolverOptions(const RefineOptions& o, bool schur) {
  ceres::Solver::Options s;
  s.max_num_iterations = o.max_iterations;
  s.linear_solver_type = schur ? ceres::DENSE_SCHUR : ceres::DENSE_NORMAL_CHOLESKY;
  s.function_tolerance = 1e-12;
  s.gradient_tolerance = 1e-12;
  s.parameter_tolerance = 1e-12;
  s.num_threads = 1;  // deterministic; parallelism is across pairs and trials
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  return s;
}

// The loss of one block: the model's, scaled by w^2 when weights are on. Owned by `owned`.
ceres::LossFunction* BlockLoss(ceres::LossFunction* loss, double weight, bool weighted,
                               std::vector<std::unique_ptr<ceres::LossFunction>>* owned) {
  if (!weighted) return loss;
  owned->push_back(std::make_unique<ceres::ScaledLoss>(loss, weight * weight, ceres::DO_NOT_TAKE_OWNERSHIP));
  return owned->back().get();
}

// The motion's Gauss-Newton covariance in the (w, t) tangent at the solution, points marginalised for BA.
// `joint`: one loss on both views of a row (the d = 6 Cauchy of kBundleNoise) instead of one per view.
Matrix6d GaussNewtonCovariance(const std::vector<Row>& rows, const StereoRig& rig, const Rigid3& motion,
                               const Eigen::Matrix3d& W, const ceres::LossFunction* loss,
                               const std::vector<Eigen::Vector3d>* points, bool known_scale, bool joint,
                               double* scale2) {
  const Eigen::Matrix3d R = motion.R();
  Matrix6d H = Matrix6d::Zero();
  double sum_r2 = 0;
  int residuals = 0;
  auto robust_weight = [&](double s) {
    if (!loss) return 1.0;
    double rho[3];
    loss->Evaluate(s, rho);
    return rho[1];
  };
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    const Eigen::Vector3d Y = points ? (*points)[i] : row.point;
    const Eigen::Vector3d Yc = R * Y + motion.translation;
    if (!(Yc.z() > 1e-9) || !(Y.z() > 1e-9)) continue;
    const Eigen::Vector3d r = W * (row.z_curr - rig.Project(Yc));
    const Eigen::Vector3d r_prev = W * (row.z_prev - rig.Project(Y));
    const double w2 = row.weight * row.weight;
    const double coef = w2 * robust_weight(joint ? r.squaredNorm() + r_prev.squaredNorm() : r.squaredNorm());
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
      const double coef0 = joint ? coef : w2 * robust_weight(r0.squaredNorm());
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

// The threshold of a threshold kind, NaN for the others.
double ThresholdOf(const FittedNoiseModel& model) {
  return std::visit(
      Overloaded{[](const TopHat& m) { return m.threshold_px; },
                 [](const AContrario& m) { return m.threshold_px; },
                 [](const TruncatedQuadratic& m) { return m.threshold_px; },
                 [](const GaussianUniform&) { return std::numeric_limits<double>::quiet_NaN(); },
                 [](const PseudoHuber&) { return std::numeric_limits<double>::quiet_NaN(); },
                 [](const CauchySigma&) { return std::numeric_limits<double>::quiet_NaN(); }},
      model);
}

// Classification::kTwoView: the usable rows whose two-view residual under `motion` is below T.
std::vector<int> TwoViewInliers(const std::vector<StereoMatch>& matches, const PreparedMatches& m,
                                const Rigid3& motion, double threshold_px) {
  std::vector<int> inliers;
  const double t2 = threshold_px * threshold_px;
  for (int j = 0; j < m.size(); ++j) {
    const TwoViewPoint tv = RefinePointTwoView(m.rig, motion, matches[m.row[j]]);
    if (tv.ok && tv.residual.squaredNorm() < t2) inliers.push_back(m.row[j]);
  }
  std::sort(inliers.begin(), inliers.end());
  return inliers;
}

struct Solution {
  double q[4];
  double t[3];
  std::vector<Eigen::Vector3d> points;
  ceres::Solver::Summary summary;
};

Solution Start(const Rigid3& motion) {
  Solution s;
  Eigen::Map<Eigen::Vector4d>(s.q) = motion.rotation.coeffs();
  Eigen::Map<Eigen::Vector3d>(s.t) = motion.translation;
  return s;
}

Rigid3 MotionOf(const Solution& s) {
  return Rigid3(Eigen::Quaterniond(s.q[3], s.q[0], s.q[1], s.q[2]), Eigen::Vector3d(s.t[0], s.t[1], s.t[2]));
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options p;
  p.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return p;
}

void SolveMotion(const std::vector<Row>& rows, const StereoRig& rig, const RefinementCost& model,
                 const RefineOptions& o, Solution* s) {
  ceres::Problem problem(ProblemOptions());
  std::vector<std::unique_ptr<ceres::LossFunction>> owned;
  for (const Row& row : rows) {
    ceres::CostFunction* cost =
        o.autodiff ? static_cast<ceres::CostFunction*>(
                         new ceres::AutoDiffCostFunction<MotionResidualAutoDiff, 3, 4, 3>(
                             new MotionResidualAutoDiff{rig, row.point, row.z_curr, model.whitening}))
                   : new MotionCost(rig, row.point, row.z_curr, model.whitening);
    problem.AddResidualBlock(cost, BlockLoss(model.loss.get(), row.weight, o.viso2_weights, &owned), s->q,
                             s->t);
  }
  problem.SetManifold(s->q, new ceres::EigenQuaternionManifold);
  ceres::Solve(SolverOptions(o, false), &problem, &s->summary);
}

void SolveBundle(const std::vector<Row>& rows, const StereoRig& rig, const RefinementCost& model,
                 const RefineOptions& o, Solution* s) {
  if (s->points.empty())
    for (const Row& row : rows) s->points.push_back(row.point);
  ceres::Problem problem(ProblemOptions());
  std::vector<std::unique_ptr<ceres::LossFunction>> owned;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    double* Y = s->points[i].data();
    ceres::LossFunction* loss = BlockLoss(model.loss.get(), row.weight, o.viso2_weights, &owned);
    problem.AddResidualBlock(new PrevViewCost(rig, row.z_prev, model.whitening), loss, Y);
    ceres::CostFunction* curr =
        o.autodiff ? static_cast<ceres::CostFunction*>(
                         new ceres::AutoDiffCostFunction<CurrViewResidualAutoDiff, 3, 4, 3, 3>(
                             new CurrViewResidualAutoDiff{rig, row.z_curr, model.whitening}))
                   : new CurrViewCost(rig, row.z_curr, model.whitening);
    problem.AddResidualBlock(curr, loss, s->q, s->t, Y);
    ordering->AddElementToGroup(Y, 0);  // points first: eliminated by the Schur complement
  }
  ordering->AddElementToGroup(s->q, 1);
  ordering->AddElementToGroup(s->t, 1);
  problem.SetManifold(s->q, new ceres::EigenQuaternionManifold);
  ceres::Solver::Options options = SolverOptions(o, true);
  options.linear_solver_ordering.reset(ordering);
  ceres::Solve(options, &problem, &s->summary);
}

// A robust starting Sigma for the rows' two-view residuals: a diagonal from the median absolute residuals,
// then the Cauchy (t, nu = 1, d = 6) fixed point Sigma <- (7 / 2N) sum (e_p e_p^T + e_c e_c^T) / (1 + m),
// which outliers barely move (each contributes a bounded term).
Eigen::Matrix3d RobustStartCovariance(const std::vector<Eigen::Vector3d>& e_prev,
                                      const std::vector<Eigen::Vector3d>& e_curr) {
  const size_t n = e_prev.size();
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (int c = 0; c < 3; ++c) {
    std::vector<double> a;
    for (size_t i = 0; i < n; ++i) a.push_back(std::abs(e_prev[i](c))), a.push_back(std::abs(e_curr[i](c)));
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    const double mad_sigma = std::max(1.4826 * a[a.size() / 2], 1e-3);
    sigma(c, c) = mad_sigma * mad_sigma;
  }
  for (int it = 0; it < 30; ++it) {
    const Eigen::Matrix3d P = sigma.inverse();
    Eigen::Matrix3d next = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      const double m = e_prev[i].dot(P * e_prev[i]) + e_curr[i].dot(P * e_curr[i]);
      next += (e_prev[i] * e_prev[i].transpose() + e_curr[i] * e_curr[i].transpose()) / (1.0 + m);
    }
    next *= 7.0 / (2.0 * n);
    next += 1e-9 * Eigen::Matrix3d::Identity();  // exact data: keep it invertible
    sigma = next;
  }
  return sigma;
}

// BA + inlier noise from the initial motion; returns Sigma.
Eigen::Matrix3d SolveBundleNoise(const std::vector<Row>& rows, const StereoRig& rig, const RefineOptions& o,
                                 Solution* s, double noise[kNoiseParameters]) {
  // Start: each point fitted to both views at the initial motion, Sigma from those residuals.
  const Rigid3 X = MotionOf(*s);
  std::vector<Eigen::Vector3d> e_prev, e_curr;
  s->points.clear();
  for (const Row& row : rows) {
    const TwoViewPoint p = RefinePointTwoView(rig, X, {row.z_prev, row.z_curr});
    s->points.push_back(p.ok ? p.point : row.point);
    e_prev.push_back(row.z_prev - rig.Project(s->points.back()));
    e_curr.push_back(row.z_curr - rig.Project(X * s->points.back()));
  }
  const Eigen::Matrix3d start = RobustStartCovariance(e_prev, e_curr);
  ParametersFromCovariance(start, noise);
  // Sigma^-1 = L L^T is bounded entry-wise by 4 / sigma_min of the start: with free points and a full Sigma
  // the joint likelihood is unbounded (each point can zero its residual along one direction in both views,
  // and Sigma then collapses along it); the bound keeps Sigma above about a tenth of its robust start in
  // every direction (docs/refinement.md, "A degeneracy").
  const double sigma_min =
      std::sqrt(std::max(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(start).eigenvalues()(0), 1e-12));
  const double bound = 4.0 / sigma_min;

  ceres::Problem problem(ProblemOptions());
  ceres::CauchyLoss cauchy(1.0);  // rho(s) = log(1 + s)
  std::vector<std::unique_ptr<ceres::LossFunction>> owned;
  auto* ordering = new ceres::ParameterBlockOrdering;
  double weight2_sum = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    double* Y = s->points[i].data();
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<CauchyTwoViewResidual, 6, 4, 3, 3, kNoiseParameters>(
            new CauchyTwoViewResidual{rig, row.z_prev, row.z_curr}),
        BlockLoss(&cauchy, row.weight, o.viso2_weights, &owned), s->q, s->t, Y, noise);
    ordering->AddElementToGroup(Y, 0);
    weight2_sum += o.viso2_weights ? row.weight * row.weight : 1.0;
  }
  // The normalisation term: a = 2N / (d + 1), d = 6 (weighted rows); C = a (sum d_i + 50).
  const double a = 2.0 * weight2_sum / 7.0;
  if (o.log_det_term)
    problem.AddResidualBlock(new LogDetNormaliserCost(a, a * (noise[0] + noise[1] + noise[2] + 50.0)),
                             nullptr, noise);
  if (o.log_det_term) {
    for (int i = 0; i < 3; ++i) problem.SetParameterUpperBound(noise, i, std::log(bound));
    for (int i = 3; i < kNoiseParameters; ++i) {
      problem.SetParameterLowerBound(noise, i, -bound);
      problem.SetParameterUpperBound(noise, i, bound);
    }
  }
  ordering->AddElementToGroup(s->q, 1);
  ordering->AddElementToGroup(s->t, 1);
  ordering->AddElementToGroup(noise, 1);
  problem.SetManifold(s->q, new ceres::EigenQuaternionManifold);
  ceres::Solver::Options options = SolverOptions(o, true);
  options.max_num_iterations = 2 * o.max_iterations;
  options.linear_solver_ordering.reset(ordering);
  ceres::Solve(options, &problem, &s->summary);
  return InverseCovarianceFromParameters(noise).inverse();
}

}  // namespace

const char* ToString(RefineStrategy s) {
  switch (s) {
    case RefineStrategy::kNone:
      return "none";
    case RefineStrategy::kMotion:
      return "motion";
    case RefineStrategy::kBundle:
      return "ba";
    case RefineStrategy::kBundleNoise:
      return "ba_noise";
  }
  return "?";
}

namespace {
constexpr RefineStrategy kAllStrategies[] = {RefineStrategy::kNone, RefineStrategy::kMotion,
                                             RefineStrategy::kBundle, RefineStrategy::kBundleNoise};
}  // namespace

std::string RefineStrategyNames(const char* separator) {
  std::string s;
  for (RefineStrategy c : kAllStrategies) s += (s.empty() ? "" : separator) + std::string(ToString(c));
  return s;
}

bool ParseRefineStrategy(const std::string& text, RefineStrategy* s) {
  for (RefineStrategy c : kAllStrategies) {
    if (text == ToString(c)) {
      *s = c;
      return true;
    }
  }
  return false;
}

const char* ToString(Classification c) {
  switch (c) {
    case Classification::kPaper:
      return "paper";
    case Classification::kTwoView:
      return "two_view";
  }
  return "?";
}

namespace {
constexpr Classification kAllClassifications[] = {Classification::kPaper, Classification::kTwoView};
}  // namespace

bool ParseClassification(const std::string& text, Classification* c) {
  for (Classification k : kAllClassifications) {
    if (text == ToString(k)) {
      *c = k;
      return true;
    }
  }
  return false;
}

std::string ClassificationNames(const char* separator) {
  std::string s;
  for (Classification c : kAllClassifications) s += (s.empty() ? "" : separator) + std::string(ToString(c));
  return s;
}

std::string RefineOptions::Check() const {
  if (max_iterations < 1) return "refinement iterations must be >= 1";
  return "";
}

RefineReport Refine(const std::vector<StereoMatch>& matches, const StereoRig& rig, const InitReport& init,
                    const RefineOptions& o) {
  return Refine(matches, PrepareMatches(matches, rig, false), init, o);
}

RefineReport Refine(const std::vector<StereoMatch>& matches, const PreparedMatches& prepared,
                    const InitReport& init, const RefineOptions& o) {
  const StereoRig& rig = prepared.rig;
  RefineReport r;
  r.strategy = ToString(o.strategy);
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
  const RefinementCost model = CostFor(init.noise_model);
  const bool noise = o.strategy == RefineStrategy::kBundleNoise;
  std::vector<Row> rows =
      SelectRows(matches, prepared, noise || model.inliers_only ? &init.inliers : nullptr, o.viso2_weights);
  if (rows.size() < 4) {
    r.failure = "too few rows to refine: " + std::to_string(rows.size());
    return r;
  }
  for (const Row& row : rows) r.rows.push_back(row.input_row);
  Solution s = Start(init.curr_from_prev);
  double noise_parameters[kNoiseParameters];
  if (o.strategy == RefineStrategy::kMotion) {
    r.cost = model.name;
    SolveMotion(rows, rig, model, o, &s);
  } else if (o.strategy == RefineStrategy::kBundle) {
    r.cost = model.name;
    SolveBundle(rows, rig, model, o, &s);
  } else {
    r.sigma = SolveBundleNoise(rows, rig, o, &s, noise_parameters);
    r.cost = "cauchy";
    r.noise_model = CauchySigma{r.sigma};
  }
  // Re-classification against the two-view residual under the refined motion (Classification::kTwoView), and
  // for the inliers-only costs a refit on the new set, until it stops changing.
  const double threshold = ThresholdOf(init.noise_model);
  if (o.classification == Classification::kTwoView && !noise && std::isfinite(threshold) &&
      s.summary.IsSolutionUsable()) {
    for (int round = 0; round < kMaxReclassifications; ++round) {
      std::vector<int> inliers = TwoViewInliers(matches, prepared, MotionOf(s), threshold);
      const bool changed = inliers != r.inliers;
      r.inliers = std::move(inliers);
      if (!changed || !model.inliers_only || r.inliers.size() < 4) break;
      rows = SelectRows(matches, prepared, &r.inliers, o.viso2_weights);
      r.rows.clear();
      for (const Row& row : rows) r.rows.push_back(row.input_row);
      s.points.clear();
      ++r.reclassifications;
      if (o.strategy == RefineStrategy::kMotion)
        SolveMotion(rows, rig, model, o, &s);
      else
        SolveBundle(rows, rig, model, o, &s);
      if (!s.summary.IsSolutionUsable()) break;
    }
  }
  r.curr_from_prev = MotionOf(s);
  r.initial_cost = s.summary.initial_cost;
  r.final_cost = s.summary.final_cost;
  r.iterations = static_cast<int>(s.summary.iterations.size());
  r.termination = ceres::TerminationTypeToString(s.summary.termination_type);
  if (!s.summary.IsSolutionUsable() || !r.curr_from_prev.translation.allFinite()) {
    r.failure = "refinement failed: " + s.summary.message;
    r.curr_from_prev = init.curr_from_prev;
    return r;
  }
  if (o.strategy != RefineStrategy::kMotion) r.points = s.points;
  if (o.estimate_covariance) {
    if (noise) {
      const Eigen::Matrix3d Sinv = InverseCovarianceFromParameters(noise_parameters);
      const Eigen::Matrix3d Lt = Eigen::Matrix3d(Eigen::LLT<Eigen::Matrix3d>(Sinv).matrixL()).transpose();
      ceres::CauchyLoss cauchy(1.0);
      r.motion_covariance = GaussNewtonCovariance(rows, rig, r.curr_from_prev, Lt, &cauchy, &r.points, false,
                                                  true, &r.residual_scale2);
    } else {
      r.motion_covariance =
          GaussNewtonCovariance(rows, rig, r.curr_from_prev, model.whitening, model.loss.get(),
                                o.strategy == RefineStrategy::kBundle ? &r.points : nullptr,
                                model.known_scale, false, &r.residual_scale2);
    }
  }
  r.success = true;
  return r;
}

}  // namespace noisevo
