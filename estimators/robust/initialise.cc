#include "estimators/robust/initialise.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "estimators/geometry/enum_names.h"
#include "estimators/robust/erode.h"
#include "estimators/robust/hypothesise_and_test.h"
#include "estimators/robust/magsac.h"
#include "estimators/robust/prosac.h"
#include "estimators/robust/viso2.h"

namespace noisevo {
namespace {

constexpr int kSampleSize = 4;

InitReport Base(const PreparedMatches& m, int rows_total, const InitOptions& o) {
  InitReport r;
  r.method = o.method;
  r.solver = o.method == InitMethod::kErode   ? "none"
             : o.method == InitMethod::kViso2 ? "gauss_newton_3"
                                              : ToString(o.solver);
  r.residual_noise = o.EffectiveResidualNoise();
  r.rows_used = m.size();
  r.rows_rejected = rows_total - m.size();
  return r;
}

// A rigid motion is fixed by its rows' 3D points only when they span more than a line: one or two distinct
// points, or points on one line, leave the rotation about that line free. Every minimal sample of such rows is
// degenerate, so the hypothesise-and-test scorers already fail them; ERODE and LIBVISO2 fit from all rows and
// must be stopped here. Relative to the spread, so that the scene's scale does not matter.
bool SpansMoreThanALine(const PreparedMatches& m, const std::vector<int>& rows) {
  // Both m.row and `rows` ascend (the caller's indices): one merge walk finds each inlier's usable row.
  const auto for_each_point = [&](auto&& f) {
    size_t j = 0;
    for (int i = 0; i < m.size() && j < rows.size(); ++i) {
      while (j < rows.size() && rows[j] < m.row[i]) ++j;
      if (j < rows.size() && rows[j] == m.row[i]) f(m.point_prev[i]);
    }
  };
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for_each_point([&](const Eigen::Vector3d& p) { mean += p, ++n; });
  if (n < 3) return false;
  mean /= n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for_each_point([&](const Eigen::Vector3d& p) { scatter.noalias() += (p - mean) * (p - mean).transpose(); });
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter, Eigen::EigenvaluesOnly)
                                     .eigenvalues();  // ascending
  return lambda(2) > 0 && lambda(1) > 1e-10 * lambda(2);
}

void FillInliers(const PreparedMatches& m, const std::vector<char>& mask, InitReport* r) {
  r->inliers.clear();
  r->inliers.reserve(std::count(mask.begin(), mask.end(), 1));
  for (int i = 0; i < m.size(); ++i)
    if (mask[i]) r->inliers.push_back(m.row[i]);
  std::sort(r->inliers.begin(), r->inliers.end());
}

constexpr int kProbeRows = 128;

// Rows 0, step, 2 step, ... of m into *out (unwhitened, as m is), its vectors' capacity kept.
void SelectEvery(const PreparedMatches& m, int step, PreparedMatches* out) {
  out->rig = m.rig;
  out->weighted = m.weighted;
  out->whitened = false;
  const auto pick = [&](const auto& from, auto* to) {
    to->clear();
    for (int i = 0; i < m.size(); i += step) to->push_back(from[i]);
  };
  pick(m.row, &out->row);
  pick(m.X, &out->X), pick(m.Y, &out->Y), pick(m.Z, &out->Z);
  pick(m.ul, &out->ul), pick(m.ur, &out->ur), pick(m.v, &out->v);
  pick(m.bearing, &out->bearing), pick(m.point_prev, &out->point_prev), pick(m.point_curr, &out->point_curr);
  pick(m.weight, &out->weight);
  out->distance.clear();  // PROSAC's ranking: not the probe's business, and never a stale one
  if (!m.distance.empty()) pick(m.distance, &out->distance);
}

template <typename Solver, typename Scorer>
InitReport RunWith(const PreparedMatches& prepared, InitReport r, const InitOptions& o, Scorer& scorer) {
  // The propagated residual noise: the rows whitened at the prior (robust/residual_noise.h). One copy of the
  // rows per pair, outside the hypothesis loop. Without a prior the prior is the identity, where M = I and
  // W = I exactly: the loop runs on the rows as they are (the isotropic loop, without the rounding of I).
  // The copy and the residual buffers are this thread's, kept between calls (their capacity: no allocation in
  // steady state, issue 38); Initialise never calls itself, and every value read is written first.
  const bool propagated = o.EffectiveResidualNoise() == ResidualNoise::kPropagated;
  thread_local PreparedMatches whitened_rows;
  PreparedMatches* whitened = nullptr;
  if (propagated) {
    whitened_rows = prepared;
    whitened = &whitened_rows;
    if (o.motion_prior) SetPropagatedWhitening(whitened, *o.motion_prior);
  }
  const PreparedMatches& m = whitened ? *whitened : prepared;
  std::vector<int> order;  // PROSAC's ranking
  if (o.sampling == Sampling::kProsac) {
    order = ProsacOrder(m);
    if (order.empty()) {
      r.failure =
          "prosac needs a descriptor distance on every row (the matches file's distance column, or the "
          "scenario's match_distance block)";
      return r;
    }
  }
  const SampleSequence samples = o.sampling == Sampling::kProsac
                                     ? ProsacSequence(o.seed, order, Solver::kSampleSize, o.Iterations())
                                     : SampleSequence(o.seed, m.size(), Solver::kSampleSize, o.Iterations());
  thread_local ResidualBuffers buffers(0);
  buffers.Resize(m.size());
  LoopOptions loop;
  loop.prosac_order = order.empty() ? nullptr : &order;
  loop.sprt = o.sprt;
  loop.sprt_threshold_px = o.threshold_px;
  loop.adaptive = o.adaptive;
  loop.stopping = o.stopping;
  loop.confidence = o.confidence;
  loop.orsa = o.orsa && o.method == InitMethod::kAcRansac;
  loop.lo.enabled = o.local_optimisation;
  loop.seed = o.seed;
  // Without a prior, under LO: the whitening re-evaluated at each locally optimised best (the identity's is the
  // isotropic model's). With the VO's prior it stays at the prior, which an early best is no closer to than.
  if (propagated && o.local_optimisation && !o.motion_prior)
    loop.rewhiten = [&whitened](const Rigid3& best) { SetPropagatedWhitening(&*whitened, best); };
  // Without a prior and without LO, and with a re-classifying refinement to follow
  // (InitOptions::reclassified_after), the adaptive stop of RANSAC and MSAC counts the best's inliers under the
  // whitening at the best, on a probe of every (n / kProbeRows)-th row (every row below 2 kProbeRows): the loop's
  // own support, counted at the identity's whitening, calls near points outliers, and it ran 185 samples on the
  // benchmark pair (30% outliers) where 4-point samples of 70% inliers need 25. Only the stop moves; the refined
  // motion came out the same (adaptive_cost.yaml: 122 -> 61 samples at 30%, 438 -> 225 at 50%, every refined error
  // the same; issue 38). The probe is this thread's, as the rows are.
  thread_local PreparedMatches probe;
  thread_local ResidualBuffers probe_buffers(0);
  if constexpr (std::is_base_of_v<ThresholdScorer, Scorer>) {
    if (propagated && !o.motion_prior && !o.local_optimisation && o.adaptive && o.reclassified_after &&
        m.size() >= 16) {
      SelectEvery(prepared, std::max(1, m.size() / kProbeRows), &probe);
      probe_buffers.Resize(probe.size());
      loop.trusted_ratio = [&scorer](const Rigid3& best) {
        SetPropagatedWhitening(&probe, best);
        Residuals<Scorer>(probe, best, &probe_buffers);
        int inliers = 0;
        for (int i = 0; i < probe.size(); ++i) inliers += probe_buffers.sq[i] < scorer.threshold_sq();
        return static_cast<double>(inliers) / probe.size();
      };
    }
  }
  LoopResult<Scorer> result = HypothesiseAndTest<Solver>(m, samples, scorer, loop, &buffers);
  if (propagated && result.found) {
    // Re-evaluated at the best hypothesis, which is far closer to the motion than the prior: its score, the
    // classification and the fitted noise model under the rows' whitening there. (A second local optimisation
    // here was measured to change nothing after motion-only refinement, which re-evaluates the whitening
    // itself, at 40% more time.)
    SetPropagatedWhitening(&*whitened, result.best);
    Residuals<Scorer>(m, result.best, &buffers);
    scorer.OnNewBest(typename Scorer::Support{});  // no best yet: the scorers' pruning bounds reset
    result.support = scorer.Score(buffers.View(m));
    scorer.OnNewBest(result.support);
  }
  r.iterations = result.iterations;
  r.hypotheses = result.hypotheses;
  r.lo_runs = result.lo_runs;
  r.sprt_rejections = result.sprt_rejections;
  r.early_exits = result.early_exits;
  if constexpr (std::is_same_v<Scorer, MagsacPlusPlusScorer>) {
    if (result.found) PolishMagsac(m, scorer, o.magsac_irls_iterations, &result.best, &result.support);
  }
  r.sample_hash = result.sample_hash;
  if (!result.found) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "no hypothesis survived: SPRT rejected all %d hypotheses of %d samples (a row is consistent within "
                  "the threshold, %g px)",
                  result.sprt_rejections, result.iterations, o.threshold_px);
    r.failure = o.method == InitMethod::kAcRansac ? "no meaningful model: log10 NFA >= 0 for every hypothesis"
                : result.sprt_rejections > 0      ? buf
                                                  : "no hypothesis: every minimal sample was degenerate";
    return r;
  }
  Residuals<Scorer>(m, result.best, &buffers);
  std::vector<char> mask;
  r.threshold_px = scorer.Classify(buffers.View(m), result.support, &mask);
  FillInliers(m, mask, &r);
  scorer.Describe(result.support, &r);
  r.noise_model = scorer.Fitted(result.support, r.threshold_px);
  r.curr_from_prev = result.best;
  // A best model that fewer rows support than a minimal sample holds is no estimate (it is not even
  // consistent with the sample that made it).
  if (static_cast<int>(r.inliers.size()) < Solver::kSampleSize) {
    r.failure = "no consensus: the best hypothesis has " + std::to_string(r.inliers.size()) +
                " inliers (a minimal sample has " + std::to_string(Solver::kSampleSize) + ")";
    return r;
  }
  r.success = true;
  return r;
}

template <typename Scorer>
InitReport RunScorer(const PreparedMatches& m, const InitReport& r, const InitOptions& o, Scorer scorer) {
  switch (o.solver) {
    case MinimalSolver::kGaoP3P:
      return RunWith<GaoP3PSolver>(m, r, o, scorer);
    case MinimalSolver::kLambdaTwist:
      return RunWith<LambdaTwistSolver>(m, r, o, scorer);
    case MinimalSolver::kStereo3D:
      return RunWith<Stereo3DSolver>(m, r, o, scorer);
  }
  return r;
}

InitReport RunErode(const PreparedMatches& m, InitReport r, const InitOptions& o) {
  const PseudoHuberResult ph =
      MinimisePseudoHuber(m, Rigid3::Identity(), o.erode_b_px, o.iterations ? *o.iterations : o.erode_max_iterations);
  std::vector<double> sq(m.size());
  ComputeResiduals<false>(m, ph.curr_from_prev, sq.data());
  std::vector<char> mask(m.size());
  const double t2 = o.threshold_px * o.threshold_px;
  int count = 0;
  for (int i = 0; i < m.size(); ++i) count += (mask[i] = sq[i] < t2);
  FillInliers(m, mask, &r);
  r.curr_from_prev = ph.curr_from_prev;
  r.threshold_px = o.threshold_px;
  r.noise_model = PseudoHuber{o.erode_b_px};
  r.score = ph.cost;
  r.iterations = ph.iterations;
  r.hypotheses = 1;
  r.success = count >= kSampleSize;
  if (!r.success)
    r.failure = "no consensus: " + std::to_string(count) + " rows within the threshold at the minimum";
  return r;
}

}  // namespace


// Each message starts with the option's key (its name in sweep files and Python, with '_'; the command line's
// flag is the same with '-'), so that every front end can name the option.
std::string InitOptions::Check() const {
  // Each range is its constant's (initialise.h), so the message prints what is tested.
  const auto outside = [](const ValueRange& r, double v) { return !r.Contains(v); };  // NaN is outside
  if (outside(kIterationsRange, Iterations())) return kIterationsRange.Message("iterations");
  if (outside(kThresholdRange, threshold_px)) return kThresholdRange.Message("threshold");
  if (outside(kConfidenceRange, confidence)) return kConfidenceRange.Message("confidence");
  if (outside(kMlesacSigmaRange, mlesac_sigma_px)) return kMlesacSigmaRange.Message("sigma");
  if (mlesac_covariance) {
    Eigen::LLT<Eigen::Matrix3d> llt(*mlesac_covariance);
    if (llt.info() != Eigen::Success || !mlesac_covariance->allFinite())
      return "covariance: must be positive definite";
  }
  if (outside(kEmIterationsRange, mlesac_em_iterations)) return kEmIterationsRange.Message("mlesac_em_iterations");
  if (outside(kEmIterationsRange, amlesac_em_iterations)) return kEmIterationsRange.Message("amlesac_em_iterations");
  if (outside(kAmlesacMinSigmaRange, amlesac_min_sigma_px))
    return kAmlesacMinSigmaRange.Message("amlesac_min_sigma");
  if (outside(kMinDepthRange, min_depth_m)) return kMinDepthRange.Message("min_depth");
  if (outside(kAcransacMaxThresholdRange, acransac_max_threshold_px))
    return kAcransacMaxThresholdRange.Message("acransac_max_threshold");
  if (outside(kErodeBRange, erode_b_px)) return kErodeBRange.Message("erode_b");
  if (outside(kErodeIterationsRange, erode_max_iterations))
    return kErodeIterationsRange.Message("erode_max_iterations");
  if (outside(kSigmaMaxRange, magsac_sigma_max_px)) return kSigmaMaxRange.Message("sigma_max");
  if (outside(kMagsacIrlsIterationsRange, magsac_irls_iterations))
    return kMagsacIrlsIterationsRange.Message("magsac_irls_iterations");
  // Combinations the library would run undefined, refused with the option table's words (robust/init_method.h's
  // sets; the table's Applicability, checked by every front end first, refuses every option given where it has
  // no effect).
  const InitOptions defaults;
  const bool sampled = IsOneOf(method, kSamplingMethods);
  if (!sampled && solver != defaults.solver) return NotForMethod("solver", kSamplingMethods, method);
  if (!sampled && sprt) return NotForMethod("sprt", kSamplingMethods, method);
  if (!sampled && sampling != defaults.sampling) return NotForMethod("sampling", kSamplingMethods, method);
  if (local_optimisation && !IsOneOf(method, kLocalOptimisationMethods))
    return NotForMethod("lo", kLocalOptimisationMethods, method);
  // ERODE draws no samples: its iterations are its optimiser's (the report's `iterations` too), so --iterations
  // sets them, as erode_max_iterations does; given both, they must not disagree.
  if (method == InitMethod::kErode && iterations && erode_max_iterations != defaults.erode_max_iterations &&
      *iterations != erode_max_iterations)
    return "iterations: with erode it is the optimiser's cap, as erode_max_iterations; give one of them";
  if (method == InitMethod::kErode && iterations && outside(kErodeIterationsRange, *iterations))
    return "iterations: with erode (the optimiser's cap) must be in " + kErodeIterationsRange.Text();
  if (residual_noise == ResidualNoise::kPropagated && !sampled)
    return std::string("residual_noise: propagated applies to the hypothesise-and-test scorers, not ") +
           ToString(method);
  if (motion_prior && !(motion_prior->translation.allFinite() && motion_prior->rotation.coeffs().allFinite()))
    return "motion_prior: must be finite";
  return "";
}

double OutlierVolume(const StereoRig& rig, double min_depth_m) {
  return static_cast<double>(rig.width) * rig.height * rig.DisparityAtDepth(min_depth_m);
}

InitReport Initialise(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                      const InitOptions& options) {
  return Initialise(PrepareMatches(matches, rig, options.viso2_weights), static_cast<int>(matches.size()),
                    options);
}

namespace {

InitReport Dispatch(const PreparedMatches& m, int rows_total, const InitOptions& o) {
  InitReport r = Base(m, rows_total, o);
  const std::string why = o.Check();
  if (!why.empty()) {
    r.failure = "invalid options: " + why;
    return r;
  }
  if (m.size() < kSampleSize) {
    r.failure = "too few points: " + std::to_string(m.size()) + " usable rows (need " +
                std::to_string(kSampleSize) + "), " + std::to_string(r.rows_rejected) + " rejected";
    return r;
  }
  if (o.method == InitMethod::kErode) return RunErode(m, r, o);
  if (o.method == InitMethod::kViso2) {
    Viso2Options v;
    v.iterations = o.Iterations();
    v.threshold_px = o.threshold_px;
    v.weights = o.viso2_weights;
    v.seed = o.seed;
    return EstimateViso2(m, rows_total, v);
  }
  const double nu = OutlierVolume(m.rig, o.min_depth_m);
  const Eigen::Matrix3d sigma =
      o.mlesac_covariance
          ? *o.mlesac_covariance
          : Eigen::Matrix3d(o.mlesac_sigma_px * o.mlesac_sigma_px * Eigen::Matrix3d::Identity());
  switch (o.method) {
    case InitMethod::kRansac:
      return RunScorer(m, r, o, RansacScorer(o.threshold_px));
    case InitMethod::kMsac:
      return RunScorer(m, r, o, MsacScorer(o.threshold_px));
    case InitMethod::kMlesac:
      return RunScorer(m, r, o, MlesacScorer(sigma, nu, o.mlesac_em_iterations, m.size()));
    case InitMethod::kAmlesac:
      return RunScorer(m, r, o,
                       AmlesacScorer(sigma, nu, o.amlesac_em_iterations, o.amlesac_min_sigma_px, m.size()));
    case InitMethod::kAcRansac:
      return RunScorer(
          m, r, o,
          AcRansacScorer(m.size(), kSampleSize, 4.0 * M_PI / (3.0 * nu), o.acransac_max_threshold_px));
    case InitMethod::kMagsacPlusPlus:
      return RunScorer(m, r, o, MagsacPlusPlusScorer(o.magsac_sigma_max_px));
    case InitMethod::kErode:
    case InitMethod::kViso2:
      break;
  }
  return r;
}

}  // namespace

InitReport Initialise(const PreparedMatches& m, int rows_total, const InitOptions& o) {
  InitReport r = Dispatch(m, rows_total, o);
  if (r.success && !SpansMoreThanALine(m, r.inliers)) {
    r.success = false;
    r.curr_from_prev = Rigid3::Identity();
    r.failure = "degenerate consensus: the " + std::to_string(r.inliers.size()) +
                " inliers' points lie on one line or fewer than 3 distinct points (the motion is not determined)";
  }
  return r;
}

}  // namespace noisevo
