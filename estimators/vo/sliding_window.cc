#include "estimators/vo/sliding_window.h"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "estimators/geometry/two_view_point.h"
#include "estimators/refine/ceres_backend.h"
#include "estimators/refine/refine.h"
#include "estimators/refine/inlier_noise_em.h"
#include "estimators/refine/refinement_cost.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {
WindowReport SlidingWindow::Add(int k, const std::vector<StereoMatch>& matches, const RefineReport& refine,
                                bool success, std::vector<Rigid3>* world_from_cam) {
  const auto start = std::chrono::steady_clock::now();
  WindowReport report;
  const bool noise = options_.strategy == RefineStrategy::kWindowNoise;
  // Pair k's rows: those its refinement refined (the inliers for the inliers-only costs), with its points.
  Pair pair;
  pair.k = k;
  // The newest pair's cost: which of its rows enter, and each observation's loss (one call for both).
  const RefinementCost cost = RefinementCostOf(refine.noise_model, options_);
  if (success) {
    std::unordered_map<int, int> refined;  // input row -> index into refine.rows / refine.points
    for (size_t i = 0; i < refine.rows.size(); ++i) refined[refine.rows[i]] = static_cast<int>(i);
    std::vector<char> inlier(matches.size(), 0);
    for (int i : refine.inliers)
      if (i >= 0 && i < static_cast<int>(matches.size())) inlier[i] = 1;
    const std::vector<int>& chosen = noise || cost.inliers_only ? refine.inliers : refine.rows;
    for (int i : chosen) {
      if (i < 0 || i >= static_cast<int>(matches.size())) continue;
      // Only an inlier continues its track: a track runs through a temporal match that may be wrong, and a
      // wrong one joins two different scene points (a robust cost's outlier row is a point of its own).
      Row row{matches[i].prev, matches[i].curr, Eigen::Vector3d::Zero(), inlier[i] ? matches[i].track : -1};
      const auto it = refined.find(i);
      if (it != refined.end() && it->second < static_cast<int>(refine.points.size()))
        row.point_prev = refine.points[it->second];
      else if (!rig_.Triangulate(row.z_prev, &row.point_prev))
        continue;
      pair.rows.push_back(row);
    }
  }
  pairs_.push_back(std::move(pair));
  int first = std::max(0, k - options_.window_frames + 1);
  // A pair with fewer than 4 rows (a failed one has none) leaves frames j-1 and j unlinked, and the window's
  // motion between them free (a gauge freedom mid-window: the solve drifts along it). The window then starts
  // after it, at frame j.
  if (pairs_.back().rows.size() < 4) unlinked_frame_ = k;
  first = std::max(first, unlinked_frame_);
  while (!pairs_.empty() && pairs_.front().k <= first) pairs_.pop_front();  // pair j spans frames j-1, j
  const int frames = k - first + 1;
  report.frames = frames;

  // The window in the frame of its oldest camera.
  WindowState state;
  const Rigid3 world_from_ref = (*world_from_cam)[first];
  for (int f = 0; f < frames; ++f)
    state.cam_from_ref.push_back((*world_from_cam)[first + f].Inverse() * world_from_ref);
  std::vector<WindowObservation> obs;
  std::vector<std::uint64_t> seen;  // per point, a bit per window frame with an observation
  struct TrackPoint {
    int point, last_frame;
    Eigen::Vector3d z_last;  // its measurement in last_frame
  };
  std::unordered_map<std::int64_t, TrackPoint> point_of_track;
  const auto observe = [&](int p, int f, const Eigen::Vector3d& z) {
    if (seen[p] >> f & 1) return;
    seen[p] |= std::uint64_t{1} << f;
    obs.push_back(WindowObservation{p, f, z, 1.0});
  };
  for (const Pair& q : pairs_) {
    const int f_prev = q.k - 1 - first;
    const Rigid3 ref_from_prev = state.cam_from_ref[f_prev].Inverse();
    for (const Row& row : q.rows) {
      // A track's point continues only from the pair just before, through the same frame-f_prev measurement
      // (the same feature: the pair before's curr is this pair's prev); a track that skipped a pair (rejected
      // there, or not matched), or an id whose measurements disagree, starts a new point.
      int p;
      const auto it = row.track >= 0 ? point_of_track.find(row.track) : point_of_track.end();
      if (it != point_of_track.end() && it->second.last_frame == f_prev &&
          (it->second.z_last - row.z_prev).squaredNorm() < 1e-12) {
        p = it->second.point;
      } else {
        p = static_cast<int>(state.points.size());
        state.points.push_back(ref_from_prev * row.point_prev);
        seen.push_back(0);
      }
      if (row.track >= 0) point_of_track[row.track] = TrackPoint{p, f_prev + 1, row.z_curr};
      observe(p, f_prev, row.z_prev);
      observe(p, f_prev + 1, row.z_curr);
    }
  }
  report.points = static_cast<int>(state.points.size());
  report.observations = static_cast<int>(obs.size());
  const auto finish = [&](const std::string& failure) {
    report.failure = failure;
    // The output: pair k - lag's motion from this window, where it sits in the middle (see the header); the
    // window's refined poses when it was solved, the pairs' own chain when not.
    if (const int j = k - OutputLag(options_.window_frames); j >= 1) Finalise(j, *world_from_cam);
    report.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return report;
  };
  if (frames < 2) return finish("pair " + std::to_string(k) + " has fewer than 4 rows: no window to solve");
  std::vector<int> per_frame(frames, 0);
  for (const WindowObservation& o : obs) ++per_frame[o.frame];
  for (int f = 1; f < frames; ++f)
    if (per_frame[f] < 4)
      return finish("frame " + std::to_string(first + f) + " has fewer than 4 observations");

  // Weights: LIBVISO2's per observation, mean-normalised over the window.
  std::vector<double> base_weight(obs.size(), 1.0);
  if (options_.viso2_weights) {
    double sum = 0;
    for (size_t i = 0; i < obs.size(); ++i) sum += base_weight[i] = Viso2Weight(obs[i].z.x(), rig_.cx);
    for (size_t i = 0; i < obs.size(); ++i) obs[i].weight = base_weight[i] *= obs.size() / sum;
  }
  Eigen::Matrix3d W = cost.whitening;
  RobustLoss loss = cost.loss;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Identity();
  double nu = 1.0;
  if (noise) {
    const CauchySigma* fitted = std::get_if<CauchySigma>(&refine.noise_model);
    if (!fitted) return finish("the newest pair has no fitted inlier noise");
    // The EM starts from the previous window's Sigma (the same noise; a few rounds from there), the first
    // window from the newest pair's.
    sigma = window_sigma_.allFinite() ? window_sigma_ : fitted->sigma;
    nu = fitted->nu;
    W = WhiteningOf(sigma);
    loss = RobustLoss::Cauchy(nu);
  }
  const auto solve = [&](WindowState* s, int max_iterations = 0) {
    RefineOptions o = options_;
    if (max_iterations > 0) o.max_iterations = std::min(o.max_iterations, max_iterations);
    return o.backend == SolverBackend::kCeres
               ? SolveWindowCeres(obs, rig_, W, loss, o, s)
               : SolveWindowLevenbergMarquardt(obs, rig_, W, loss, SettingsOf(o), s, &workspace_);
  };
  SolverSummary summary = solve(&state);
  report.initial_cost = summary.initial_cost;
  if (!summary.usable) return finish("window solve failed: " + summary.message);

  // Re-classification per observation (threshold kinds, two-view classification).
  const double threshold = ThresholdOf(refine.noise_model);
  if (!noise && cost.inliers_only && options_.classification == Classification::kTwoView &&
      std::isfinite(threshold)) {
    for (int round = 0; round < options_.max_reclassifications; ++round) {
      bool changed = false;
      for (size_t i = 0; i < obs.size(); ++i) {
        const double w =
            WindowSquaredResidual(obs[i], rig_, W, state) < threshold * threshold ? base_weight[i] : 0.0;
        changed |= w != obs[i].weight;
        obs[i].weight = w;
      }
      if (!changed) break;
      ++report.reclassifications;
      summary = solve(&state);
      if (!summary.usable) return finish("window solve failed: " + summary.message);
    }
  }
  // BA + inlier noise over the window: EM for Sigma (see the header).
  if (noise) {
    // Observations grouped by point, for the points' posterior covariances.
    std::vector<std::vector<int>> of_point(state.points.size());
    for (size_t i = 0; i < obs.size(); ++i) of_point[obs[i].point].push_back(static_cast<int>(i));
    double weight_sum = 0;
    for (const WindowObservation& o : obs) weight_sum += o.weight * o.weight;
    if (!(weight_sum > 0) || obs.size() < 2 * state.points.size() + 8)
      return finish("too few observations to fit the inlier noise");
    std::vector<Eigen::Vector3d> e(obs.size());
    std::vector<Eigen::Matrix3d> J(obs.size());  // d pi / d X
    std::vector<double> u(obs.size());
    for (int round = 0; round < kWindowEmRounds; ++round) {
      const Eigen::Matrix3d sigma_inv = sigma.inverse();
      Eigen::Matrix3d next = Eigen::Matrix3d::Zero();
      for (size_t p = 0; p < of_point.size(); ++p) {
        Eigen::Matrix3d info = Eigen::Matrix3d::Zero();  // sum_o w^2 u_o J' Sigma^-1 J
        for (int i : of_point[p]) {
          const WindowObservation& o = obs[i];
          const Rigid3& pose = state.cam_from_ref[o.frame];
          const Eigen::Vector3d Y = pose * state.points[o.point];
          e[i] = o.z - rig_.Project(Y);
          J[i] = rig_.ProjectJacobian(Y) * pose.R();
          u[i] = (nu + 3.0) / (nu + e[i].dot(sigma_inv * e[i]));
          info.noalias() += o.weight * o.weight * u[i] * J[i].transpose() * sigma_inv * J[i];
        }
        // The point's posterior covariance under the E-step's weights; u_o V is its covariance in units of
        // observation o's tau (V / tau for a point whose observations share one tau: the pair's formula).
        const Eigen::Matrix3d V = info.inverse();
        for (int i : of_point[p])
          next.noalias() +=
              obs[i].weight * obs[i].weight * u[i] * (e[i] * e[i].transpose() + J[i] * V * J[i].transpose());
      }
      next /= weight_sum;
      ++report.em_iterations;
      const double change = (next - sigma).norm() / sigma.norm();
      sigma = next;
      if (!sigma.allFinite() ||
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma).eigenvalues().minCoeff() <= 0)
        return finish("the window's inlier noise is degenerate");
      W = WhiteningOf(sigma);
      // A generalised EM: each round only improves the window under the new Sigma (a few warm-started
      // iterations; the same fixed point), and the last round solves it fully.
      const bool last = change < kWindowEmTolerance || round + 1 == kWindowEmRounds;
      summary = solve(&state, last ? 0 : kWindowEmSolveIterations);
      if (!summary.usable) return finish("window solve failed: " + summary.message);
      if (last) break;
    }
    report.sigma = window_sigma_ = sigma;
  }
  // The divergence test of Refine (docs/refinement.md#divergence), per pair of the window: under the window's
  // motion of frames k-1 -> k, a pair must keep at least half the rows that support its motion before the
  // solve (two-view residual < T; the iterated point here, from the pair's own BA point). Otherwise the poses
  // stay as the pairs gave them. As in Refine, the motion before is evaluated only when the test could fail.
  {
    const double t2 = std::pow(SupportThresholdOf(refine.noise_model, NAN), 2);
    const auto support = [&](const Pair& q, const Rigid3& curr_from_prev) {
      const Eigen::Matrix3d R = curr_from_prev.R();
      int n = 0;
      for (const Row& row : q.rows) {
        const TwoViewPoint p = RefinePointTwoView(rig_, R, curr_from_prev.translation,
                                                  StereoMatch{row.z_prev, row.z_curr}, row.point_prev);
        n += p.ok && p.residual.squaredNorm() < t2;
      }
      return n;
    };
    for (const Pair& q : pairs_) {
      const int f = q.k - first;
      const int after = support(q, state.cam_from_ref[f] * state.cam_from_ref[f - 1].Inverse());
      if (2 * after >= static_cast<int>(q.rows.size())) continue;
      const int before = support(q, (*world_from_cam)[q.k].Inverse() * (*world_from_cam)[q.k - 1]);
      if (2 * after < before)
        return finish("window diverged: pair " + std::to_string(q.k) + " keeps " + std::to_string(after) +
                      " of the " + std::to_string(before) + " rows that support its motion before the solve");
    }
  }
  for (const WindowObservation& o : obs) report.inliers += o.weight > 0;
  report.final_cost = summary.final_cost;
  report.iterations = summary.iterations;
  report.termination = ToString(summary.termination);
  for (int f = 1; f < frames; ++f)
    (*world_from_cam)[first + f] = world_from_ref * state.cam_from_ref[f].Inverse();
  report.solved = true;
  return finish("");
}

void SlidingWindow::Finalise(int j, const std::vector<Rigid3>& world_from_cam) {
  if (static_cast<int>(output_.size()) <= j) output_.resize(j + 1);
  output_[j] = world_from_cam[j].Inverse() * world_from_cam[j - 1];
}

void SlidingWindow::Finish(std::vector<Rigid3>* world_from_cam) {
  // Add(k) output pair k - lag, so pairs 1 .. last - lag are out; the last `lag` come from the last window,
  // read before the chain below rewrites the poses.
  const int last = static_cast<int>(world_from_cam->size()) - 1;
  for (int j = std::max(1, last - OutputLag(options_.window_frames) + 1); j <= last; ++j)
    Finalise(j, *world_from_cam);
  for (int j = 1; j <= last; ++j) (*world_from_cam)[j] = (*world_from_cam)[j - 1] * output_[j].Inverse();
}

}  // namespace noisevo
