#include "sim/testing/known_answers.h"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "estimators/geometry/random.h"
#include "sim/eval/pair_metrics.h"

namespace noisevo::testing {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// Two-sided Student-t quantile at `level` with n - 1 degrees of freedom.
double StudentQuantile(int n, double level) {
  if (n < 2) return std::numeric_limits<double>::infinity();
  return boost::math::quantile(boost::math::students_t_distribution<double>(n - 1), 0.5 + 0.5 * level);
}

class PoseNearMatcher : public ::testing::MatcherInterface<const Rigid3&> {
 public:
  PoseNearMatcher(const Rigid3& truth, double rot_tol_deg, double trans_tol_m)
      : truth_(truth), rot_(rot_tol_deg), trans_(trans_tol_m) {}
  bool MatchAndExplain(const Rigid3& x, ::testing::MatchResultListener* listener) const override {
    const double r = RotationDistance(x, truth_) * kDeg, t = TranslationDistance(x, truth_);
    *listener << "is " << r << " deg and " << t << " m from the truth";
    return r <= rot_ && t <= trans_;  // false for NaN
  }
  void DescribeTo(std::ostream* os) const override {
    *os << "is within " << rot_ << " deg and " << trans_ << " m of the true motion";
  }
  void DescribeNegationTo(std::ostream* os) const override {
    *os << "is not within " << rot_ << " deg and " << trans_ << " m of the true motion";
  }

 private:
  Rigid3 truth_;
  double rot_, trans_;
};

}  // namespace

std::vector<int> KnownAnswerCase::TrueInliers() const {
  std::vector<int> in;
  for (size_t i = 0; i < truth.size(); ++i)
    if (truth[i].inlier) in.push_back(static_cast<int>(i));
  return in;
}

KnownAnswerCase CaseAt(const sim::Scenario& scenario, int frame, int trial) {
  const sim::SequenceSimulator simulator(scenario);
  const sim::SimulatedPair pair = simulator.SimulatePair(frame, static_cast<std::uint64_t>(trial));
  KnownAnswerCase c;
  c.trial = trial;
  c.frame = frame;
  c.rig = scenario.rig;
  c.matches = pair.matches;
  c.truth = pair.truth;
  c.curr_from_prev = pair.curr_from_prev;
  c.crlb = eval::PairCramerRaoBound(scenario, pair);
  c.sample_seed = HashKey(scenario.seed, static_cast<std::uint64_t>(frame), static_cast<std::uint64_t>(trial),
                          static_cast<std::uint64_t>(RngPurpose::kSampler));
  return c;
}

std::vector<KnownAnswerCase> Cases(const sim::Scenario& scenario, int count) {
  const std::string why = sim::CheckScenario(scenario);
  if (!why.empty()) throw std::invalid_argument("scenario: " + why);
  const sim::SequenceSimulator simulator(scenario);
  if (simulator.num_frames() < 2) throw std::invalid_argument("scenario: fewer than 2 frames");
  std::vector<KnownAnswerCase> cases;
  cases.reserve(count);
  for (int t = 0; t < count; ++t) cases.push_back(CaseAt(scenario, 1 + t % (simulator.num_frames() - 1), t));
  return cases;
}

Statistics Evaluate(const std::vector<KnownAnswerCase>& cases,
                    const std::function<TrialResult(const KnownAnswerCase&)>& estimator) {
  Statistics s;
  s.trials = static_cast<int>(cases.size());
  std::vector<Vector6d> errors;
  Matrix6d crlb_sum = Matrix6d::Zero();
  int classified = 0;
  for (const KnownAnswerCase& c : cases) {
    const TrialResult r = estimator(c);
    if (!r.success) continue;
    ++s.successes;
    errors.push_back(eval::TangentError(r.curr_from_prev, c.curr_from_prev));
    crlb_sum += c.crlb;
    s.rot_err_deg_mean += RotationDistance(r.curr_from_prev, c.curr_from_prev) * kDeg;
    s.trans_err_m_mean += TranslationDistance(r.curr_from_prev, c.curr_from_prev);
    if (!r.inliers.empty()) {
      int tp = 0, positives = 0;
      for (int i : r.inliers) tp += i >= 0 && i < static_cast<int>(c.truth.size()) && c.truth[i].inlier;
      for (const auto& t : c.truth) positives += t.inlier;
      const double p = static_cast<double>(tp) / r.inliers.size(), q = positives ? double(tp) / positives : 0.0;
      s.precision += p, s.recall += q, s.f1 += p + q > 0 ? 2 * p * q / (p + q) : 0.0;
      ++classified;
    }
  }
  const int n = s.successes;
  if (n == 0) return s;
  s.rot_err_deg_mean /= n, s.trans_err_m_mean /= n;
  if (classified) s.precision /= classified, s.recall /= classified, s.f1 /= classified;
  for (const Vector6d& e : errors) s.bias += e / n;
  Matrix6d cov = Matrix6d::Zero();
  for (const Vector6d& e : errors) cov += (e - s.bias) * (e - s.bias).transpose() / std::max(1, n - 1);
  const double q = StudentQuantile(n, 0.95);
  for (int i = 0; i < 6; ++i) s.bias_ci95(i) = q * std::sqrt(cov(i, i) / n);
  const Matrix6d crlb = crlb_sum / n;
  const double cr = cov.topLeftCorner<3, 3>().trace(), ct = cov.bottomRightCorner<3, 3>().trace();
  s.efficiency_rot = cr > 0 ? crlb.topLeftCorner<3, 3>().trace() / cr : 0.0;
  s.efficiency_trans = ct > 0 ? crlb.bottomRightCorner<3, 3>().trace() / ct : 0.0;
  return s;
}

std::string Statistics::Describe() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%d/%d succeeded; mean error %.4g deg, %.4g m; bias (w) [%.3g %.3g %.3g] +- [%.3g %.3g %.3g] rad, "
                "(t) [%.3g %.3g %.3g] +- [%.3g %.3g %.3g] m; efficiency rot %.3f trans %.3f; F1 %.3f",
                successes, trials, rot_err_deg_mean, trans_err_m_mean, bias(0), bias(1), bias(2), bias_ci95(0),
                bias_ci95(1), bias_ci95(2), bias(3), bias(4), bias(5), bias_ci95(3), bias_ci95(4), bias_ci95(5),
                efficiency_rot, efficiency_trans, f1);
  return buf;
}

::testing::AssertionResult BiasCiContainsZero(const Statistics& s) {
  if (s.successes < 2) return ::testing::AssertionFailure() << "fewer than 2 successful trials: " << s.Describe();
  // Bonferroni: the 95% half-width rescaled to the 1 - 0.05/6 quantile.
  const double widen = StudentQuantile(s.successes, 1 - 0.05 / 6) / StudentQuantile(s.successes, 0.95);
  for (int i = 0; i < 6; ++i)
    if (std::abs(s.bias(i)) > widen * s.bias_ci95(i))
      return ::testing::AssertionFailure() << "component " << i << " of the signed error has mean " << s.bias(i)
                                           << ", outside +-" << widen * s.bias_ci95(i)
                                           << " (its CI at 1 - 0.05/6): " << s.Describe();
  return ::testing::AssertionSuccess() << s.Describe();
}

::testing::AssertionResult EfficiencyAtLeast(const Statistics& s, double minimum) {
  if (s.efficiency_rot >= minimum && s.efficiency_trans >= minimum) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "efficiency below " << minimum << ": " << s.Describe();
}

::testing::AssertionResult F1AtLeast(const Statistics& s, double minimum) {
  if (s.f1 >= minimum) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "F1 below " << minimum << ": " << s.Describe();
}

::testing::AssertionResult SuccessRateAtLeast(const Statistics& s, double minimum) {
  if (s.trials > 0 && s.successes >= minimum * s.trials) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "success rate below " << minimum << ": " << s.Describe();
}

::testing::Matcher<const Rigid3&> PoseNear(const Rigid3& truth, double rot_tol_deg, double trans_tol_m) {
  return ::testing::MakeMatcher(new PoseNearMatcher(truth, rot_tol_deg, trans_tol_m));
}

::testing::Matcher<const Rigid3&> PoseExact(const Rigid3& truth) { return PoseNear(truth, 1e-9, 1e-9); }

}  // namespace noisevo::testing
