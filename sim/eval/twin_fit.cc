#include "sim/eval/twin_fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "estimators/geometry/two_view_point.h"
#include "sim/simulator.h"
#include "sim/trajectory.h"

namespace noisevo::eval {
namespace {

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}

double RobustSigma(std::vector<double> v) {
  const double m = Quantile(v, 0.5);
  for (double& x : v) x = std::abs(x - m);
  return 1.4826 * Quantile(v, 0.5);
}

// The world point of a track seen at z[j] in frames frame[j]: least squares on the stereo reprojection error
// under the ground-truth poses, Gauss-Newton from the first frame's triangulation. False when it leaves a camera.
bool FitTrackPoint(const StereoRig& rig, const std::vector<Rigid3>& cam_from_world, const std::vector<int>& frame,
                   const std::vector<Eigen::Vector3d>& z, Eigen::Vector3d* world) {
  Eigen::Vector3d Y;
  if (!rig.Triangulate(z[0], &Y)) return false;
  Eigen::Vector3d W = cam_from_world[frame[0]].Inverse() * Y;
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < z.size(); ++j) {
      const Rigid3& T = cam_from_world[frame[j]];
      const Eigen::Vector3d C = T * W;
      if (!(C.z() > 0.1)) return false;
      const Eigen::Matrix3d J = rig.ProjectJacobian(C) * T.R();
      const Eigen::Vector3d r = z[j] - rig.Project(C);
      H += J.transpose() * J;
      g += J.transpose() * r;
    }
    const Eigen::Vector3d step = H.ldlt().solve(g);
    if (!step.allFinite()) return false;
    W += step;
    if (step.norm() < 1e-10 * (1 + W.norm())) break;
  }
  for (size_t j = 0; j < z.size(); ++j)
    if (!((cam_from_world[frame[j]] * W).z() > 0.1)) return false;
  *world = W;
  return true;
}

// The residual of row i of a point fitted to both frames under a known motion has covariance sigma^2 (I - H),
// H = J (J'J)^-1 J' (J: 6 x 3, the projections' Jacobian in the point): each component divided by
// sqrt(1 - h_ii) has the variance of one detection, whatever the row's geometry (a near point moving toward the
// camera is seen better in frame k, so its frame-k residual is smaller).
Vector6d Standardised(const StereoRig& rig, const Rigid3& curr_from_prev, const TwoViewPoint& p) {
  Eigen::Matrix<double, 6, 3> J;
  J.topRows<3>() = rig.ProjectJacobian(p.point);
  J.bottomRows<3>() = rig.ProjectJacobian(curr_from_prev * p.point) * curr_from_prev.R();
  const Eigen::Matrix3d inv = (J.transpose() * J).inverse();
  Vector6d out;
  for (int i = 0; i < 6; ++i) {
    const double h = J.row(i) * inv * J.row(i).transpose();
    out(i) = h < 1 - 1e-9 ? p.residual(i) / std::sqrt(1 - h) : 0.0;
  }
  return out;
}

// The samples the noise is fitted on: d = sqrt 2 r / sqrt(1 - h) per component (the scale of a difference of two
// detections), with its frame's (r/r_max)^2 and its coordinate (0 uL, 1 uR, 2 v).
void Samples(const StereoRig& rig, const TwinGeometry& g, std::vector<double>* d, std::vector<double>* rho2,
             std::vector<int>* component = nullptr) {
  const double r_max = 0.5 * std::hypot(rig.width, rig.height);
  for (size_t i = 0; i < g.standardised.size(); ++i)
    for (int f = 0; f < 2; ++f) {
      const Eigen::Vector3d& z = f == 0 ? g.measured[i].prev : g.measured[i].curr;
      const double rho = std::hypot(z.x() - rig.cx, z.z() - rig.cy) / r_max;
      for (int c = 0; c < 3; ++c) {
        d->push_back(std::sqrt(2.0) * g.standardised[i](3 * f + c));
        rho2->push_back(rho * rho);
        if (component) component->push_back(c);
      }
    }
}

}  // namespace

TwinGeometry BuildTwinGeometry(const StereoRig& rig, const std::vector<Rigid3>& world_from_cam_truth,
                               const std::vector<std::vector<StereoMatch>>& pairs,
                               const std::vector<Rigid3>& estimated_curr_from_prev, const TwinOptions& options) {
  const size_t n = pairs.size();
  if (world_from_cam_truth.size() != n + 1 || estimated_curr_from_prev.size() != n)
    throw std::invalid_argument("BuildTwinGeometry: one pose a frame and one estimated motion a pair are needed");
  std::vector<Rigid3> cam_from_world;
  for (const Rigid3& T : world_from_cam_truth) cam_from_world.push_back(T.Inverse());
  TwinGeometry g;
  // Per pair and row: inlier under the estimated motion, and its residual.
  std::vector<std::vector<char>> inlier(n);
  std::vector<std::vector<Vector6d>> residual(n), standardised(n);
  std::vector<double> est_norms, truth_norms;
  for (size_t p = 0; p < n; ++p) {
    const Rigid3 truth_motion = cam_from_world[p + 1] * world_from_cam_truth[p];
    for (const StereoMatch& m : pairs[p]) {
      const TwoViewPoint e = RefinePointTwoView(rig, estimated_curr_from_prev[p], m);
      const bool in = e.ok && e.residual.allFinite() && e.residual.norm() < options.cut_px;
      inlier[p].push_back(in);
      residual[p].push_back(e.ok ? e.residual : Vector6d::Constant(NAN));
      standardised[p].push_back(in ? Standardised(rig, estimated_curr_from_prev[p], e) : Vector6d::Constant(NAN));
      if (in) {
        est_norms.push_back(e.residual.norm());
        const TwoViewPoint t = RefinePointTwoView(rig, truth_motion, m);
        if (t.ok) truth_norms.push_back(t.residual.norm());
      }
    }
  }
  g.median_residual_estimated_px = Quantile(est_norms, 0.5);
  g.median_residual_truth_px = Quantile(truth_norms, 0.5);

  // Tracks: row i of pair k continues row j of pair k - 1 when both are inliers of the same track id and
  // pair k - 1's curr is pair k's prev exactly. chain[p][i] indexes `chains`, each a list of (pair, row).
  std::vector<std::vector<int>> chain(n);
  std::vector<std::vector<std::pair<int, int>>> chains;
  for (size_t p = 0; p < n; ++p) {
    std::map<std::int64_t, int> prev_row;  // track id -> row of pair p - 1
    if (p > 0)
      for (size_t j = 0; j < pairs[p - 1].size(); ++j)
        if (pairs[p - 1][j].track >= 0) prev_row.emplace(pairs[p - 1][j].track, static_cast<int>(j));
    chain[p].assign(pairs[p].size(), -1);
    for (size_t i = 0; i < pairs[p].size(); ++i) {
      if (!inlier[p][i]) continue;
      const StereoMatch& m = pairs[p][i];
      int c = -1;
      if (p > 0 && m.track >= 0) {
        const auto it = prev_row.find(m.track);
        if (it != prev_row.end() && inlier[p - 1][it->second] && pairs[p - 1][it->second].curr == m.prev)
          c = chain[p - 1][it->second];
      }
      if (c < 0) {
        c = static_cast<int>(chains.size());
        chains.emplace_back();
      }
      chain[p][i] = c;
      chains[c].emplace_back(static_cast<int>(p), static_cast<int>(i));
    }
  }
  // One world point per track of two or more pairs; -1 when its fit fails (its rows then stand alone).
  std::vector<Eigen::Vector3d> chain_point(chains.size());
  std::vector<std::int64_t> chain_id(chains.size(), -1);
  std::int64_t next_id = 0;
  double track_frames = 0;
  for (size_t c = 0; c < chains.size(); ++c) {
    if (chains[c].size() < 2) continue;
    std::vector<int> frame{chains[c][0].first};
    std::vector<Eigen::Vector3d> z{pairs[chains[c][0].first][chains[c][0].second].prev};
    for (const auto& [p, i] : chains[c]) frame.push_back(p + 1), z.push_back(pairs[p][i].curr);
    if (!FitTrackPoint(rig, cam_from_world, frame, z, &chain_point[c])) continue;
    chain_id[c] = next_id++;
    ++g.tracks;
    g.tracked_rows += static_cast<int>(chains[c].size());
    track_frames += static_cast<double>(frame.size());
  }
  g.mean_track_frames = g.tracks > 0 ? track_frames / g.tracks : 0;

  std::vector<double> near_miss_norms, wrong_disparity_norms;
  for (size_t p = 0; p < n; ++p) {
    const Rigid3 truth_motion = cam_from_world[p + 1] * world_from_cam_truth[p];
    for (size_t i = 0; i < pairs[p].size(); ++i) {
      ++g.rows;
      const StereoMatch& m = pairs[p][i];
      sim::ScenePoint sp;
      sp.pair = static_cast<int>(p) + 1;
      Eigen::Vector3d Y;  // in frame k-1
      const Eigen::Vector3d* world = nullptr;  // a track's one point (not moved to frame k-1 and back: rounding)
      if (inlier[p][i]) {
        const int c = chain[p][i];
        if (chain_id[c] >= 0) {
          sp.track = chain_id[c];
          world = &chain_point[c];
          Y = cam_from_world[p] * chain_point[c];
        } else {
          const TwoViewPoint t = RefinePointTwoView(rig, truth_motion, m);
          if (!t.ok) {
            ++g.dropped;
            continue;
          }
          Y = t.point;
        }
      } else {
        if (!rig.Triangulate(m.prev, &Y)) {
          ++g.dropped;
          continue;
        }
        const Vector6d& r = residual[p][i];
        const double norm = r.norm();
        if (!std::isfinite(norm)) {
          sp.kind = sim::OutlierKind::kUniform;
        } else if (r(1) * r(1) + r(4) * r(4) > 0.7 * norm * norm) {
          sp.kind = sim::OutlierKind::kWrongDisparity;
          wrong_disparity_norms.push_back(norm);
        } else if (norm < options.near_miss_max_px) {
          sp.kind = sim::OutlierKind::kNearMiss;
          near_miss_norms.push_back(norm);
        } else {
          sp.kind = sim::OutlierKind::kUniform;
        }
      }
      if (!(Y.z() > 0.1) || !((truth_motion * Y).z() > 0.1)) {
        ++g.dropped;
        continue;
      }
      sp.world = world ? *world : world_from_cam_truth[p] * Y;
      g.points.push_back(sp);
      if (sp.kind == sim::OutlierKind::kNone) {
        ++g.inliers;
        g.standardised.push_back(standardised[p][i]);
        g.measured.push_back(m);
      } else if (sp.kind == sim::OutlierKind::kUniform) {
        ++g.uniform;
      } else if (sp.kind == sim::OutlierKind::kNearMiss) {
        ++g.near_miss;
      } else {
        ++g.wrong_disparity;
      }
    }
  }
  // The residual of a fitted point is about half the displacement (the point absorbs the rest): twice it is
  // the displacement's scale. A range needs two distinct, positive ends.
  const auto range = [](const std::vector<double>& norms, std::array<double, 2>* out) {
    if (norms.size() < 5) return;
    const double lo = std::max(0.5, 2 * Quantile(norms, 0.1)), hi = 2 * Quantile(norms, 0.9);
    *out = {lo, std::max(lo, hi)};
  };
  range(near_miss_norms, &g.near_miss_px);
  range(wrong_disparity_norms, &g.wrong_disparity_px);
  return g;
}

TwinNoise FitTwinNoise(const StereoRig& rig, const TwinGeometry& geometry, double cut_px) {
  if (geometry.standardised.size() < 100)
    throw std::invalid_argument("FitTwinNoise: fewer than 100 inlier rows (" + std::to_string(geometry.standardised.size()) + ")");
  std::vector<double> d, rho2;
  std::vector<int> component;
  Samples(rig, geometry, &d, &rho2, &component);
  TwinNoise out;
  out.samples = static_cast<int>(d.size());
  // 1. The radial growth: 6 bands of equal counts in rho^2, sigma_b = a + c rho_b^2 by weighted least squares.
  constexpr int kBands = 6;
  std::vector<size_t> order(d.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return rho2[a] < rho2[b]; });
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (int band = 0; band < kBands; ++band) {
    const size_t lo = order.size() * band / kBands, hi = order.size() * (band + 1) / kBands;
    std::vector<double> values;
    double mean_rho2 = 0;
    for (size_t j = lo; j < hi; ++j) values.push_back(d[order[j]]), mean_rho2 += rho2[order[j]];
    mean_rho2 /= static_cast<double>(hi - lo);
    const double sigma = RobustSigma(values) / std::sqrt(2.0);
    out.band_rho2.push_back(mean_rho2);
    out.band_sigma_px.push_back(sigma);
    const Eigen::Vector2d x(1.0, mean_rho2);
    A += static_cast<double>(hi - lo) * x * x.transpose();
    b += static_cast<double>(hi - lo) * x * sigma;
  }
  const Eigen::Vector2d ac = A.ldlt().solve(b);
  const double gain = ac(0) > 0 ? std::clamp(ac(1) / ac(0), 0.0, 100.0) : 0.0;
  // 2. The family, on the samples brought to the centre's scale.
  std::vector<double> centred(d.size());
  std::array<std::vector<double>, 3> by_component;
  for (size_t i = 0; i < d.size(); ++i) {
    centred[i] = d[i] / (1 + gain * rho2[i]);
    by_component[component[i]].push_back(centred[i]);
  }
  const std::vector<NoiseFit> fits = FitDifferenceNoise(centred, 2 * cut_px);
  out.family = fits.front();
  // 3. Each coordinate's share.
  const double pooled = RobustSigma(centred);
  for (int c = 0; c < 3; ++c) out.component_sigma_px[c] = RobustSigma(by_component[c]) / std::sqrt(2.0);
  sim::NoiseOptions& noise = out.noise;
  noise.distribution = out.family.distribution;
  noise.sigma_px = out.family.sigma_px;
  noise.mixture_fraction = out.family.mixture_fraction > 0 ? out.family.mixture_fraction : noise.mixture_fraction;
  noise.mixture_factor = out.family.mixture_factor > 0 ? out.family.mixture_factor : noise.mixture_factor;
  noise.radial_gain = gain;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int c = 0; c < 3; ++c) {
    const double ratio = pooled > 0 ? out.component_sigma_px[c] * std::sqrt(2.0) / pooled : 1.0;
    C(c, c) = std::pow(out.family.sigma_px * ratio, 2);
  }
  noise.covariance_px2 = C;
  return out;
}

namespace {

struct ResidualStats {
  std::vector<double> band_sigma;  // robust sigma of d / sqrt 2 per band
  double q95 = NAN, q99 = NAN;     // of |d - median| / (sqrt 2 band sigma) over the core
};

// `edges`: the inner band edges in rho^2.
ResidualStats StatsOf(const StereoRig& rig, const TwinGeometry& g, const std::vector<double>& edges, double cut_px) {
  std::vector<double> d, rho2;
  Samples(rig, g, &d, &rho2);
  const size_t bands = edges.size() + 1;
  std::vector<std::vector<double>> in_band(bands);
  std::vector<int> band_of(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    band_of[i] = static_cast<int>(std::upper_bound(edges.begin(), edges.end(), rho2[i]) - edges.begin());
    in_band[band_of[i]].push_back(d[i]);
  }
  ResidualStats s;
  std::vector<double> median(bands);
  for (size_t b = 0; b < bands; ++b) {
    s.band_sigma.push_back(in_band[b].size() >= 10 ? RobustSigma(in_band[b]) / std::sqrt(2.0) : NAN);
    median[b] = in_band[b].empty() ? 0 : Quantile(in_band[b], 0.5);
  }
  std::vector<double> z;
  for (size_t i = 0; i < d.size(); ++i) {
    const double dev = std::abs(d[i] - median[band_of[i]]);
    const double sigma = std::sqrt(2.0) * s.band_sigma[band_of[i]];
    if (dev < 2 * cut_px && sigma > 0) z.push_back(dev / sigma);
  }
  s.q95 = Quantile(z, 0.95);
  s.q99 = Quantile(z, 0.99);
  return s;
}

// The noise of a shape at (sigma, gain), each coordinate keeping its share of the start's covariance.
sim::NoiseOptions WithScale(sim::NoiseOptions n, const std::array<double, 3>& shares, double sigma, double gain) {
  n.sigma_px = sigma;
  n.radial_gain = gain;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int c = 0; c < 3; ++c) C(c, c) = std::pow(sigma * shares[c], 2);
  n.covariance_px2 = C;
  return n;
}

}  // namespace

TwinNoiseCalibration CalibrateTwinNoise(const sim::Scenario& twin, const TwinGeometry& real, const TwinNoise& start,
                                        const TwinOptions& options, int trials, double tolerance) {
  const StereoRig& rig = twin.rig;
  // Fixed band edges: the real samples' sextiles in rho^2.
  std::vector<double> d, rho2;
  Samples(rig, real, &d, &rho2);
  std::vector<double> edges;
  for (int b = 1; b < 6; ++b) edges.push_back(Quantile(rho2, b / 6.0));
  std::vector<double> band_rho2(6, 0.0);
  std::vector<int> band_count(6, 0);
  for (double r : rho2) {
    const int b = static_cast<int>(std::upper_bound(edges.begin(), edges.end(), r) - edges.begin());
    band_rho2[b] += r, ++band_count[b];
  }
  for (int b = 0; b < 6; ++b) band_rho2[b] /= std::max(1, band_count[b]);
  const ResidualStats target = StatsOf(rig, real, edges, options.cut_px);
  // Each coordinate's share of the spread, from the closed-form fit.
  std::array<double, 3> shares{1, 1, 1};
  const double mean_component = (start.component_sigma_px[0] + start.component_sigma_px[1] + start.component_sigma_px[2]) / 3;
  for (int c = 0; c < 3; ++c) shares[c] = mean_component > 0 ? start.component_sigma_px[c] / mean_component : 1.0;

  const auto simulate = [&](const sim::NoiseOptions& noise) {
    sim::Scenario s = twin;
    s.noise = noise;
    const sim::SequenceSimulator simulator(s);
    TwinGeometry pooled;
    for (int t = 0; t < trials; ++t) {
      std::vector<std::vector<StereoMatch>> pairs;
      std::vector<Rigid3> motions;
      for (int k = 1; k < simulator.num_frames(); ++k) {
        pairs.push_back(simulator.SimulatePair(k, 5000 + t).matches);
        motions.push_back(sim::CurrFromPrev(simulator.world_from_cam(), k));
      }
      TwinGeometry g = BuildTwinGeometry(rig, simulator.world_from_cam(), pairs, motions, options);
      pooled.standardised.insert(pooled.standardised.end(), g.standardised.begin(), g.standardised.end());
      pooled.measured.insert(pooled.measured.end(), g.measured.begin(), g.measured.end());
    }
    return StatsOf(rig, pooled, edges, options.cut_px);
  };

  // The candidates, simplest first.
  std::vector<std::pair<std::string, sim::NoiseOptions>> shapes;
  sim::NoiseOptions base = start.noise;
  base.distribution = sim::NoiseDistribution::kGaussian;
  shapes.emplace_back("gaussian", base);
  base.distribution = sim::NoiseDistribution::kLaplace;
  shapes.emplace_back("laplace", base);
  for (double nu : {3.0, 5.0, 10.0}) {
    base.distribution = sim::NoiseDistribution::kStudentT;
    base.student_t_dof = nu;
    shapes.emplace_back("student_t(nu=" + std::to_string(static_cast<int>(nu)) + ")", base);
  }
  for (double f : {0.05, 0.1, 0.15, 0.2, 0.3})
    for (double k : {2.0, 3.0, 4.5, 6.0}) {
      base.distribution = sim::NoiseDistribution::kGaussianMixture;
      base.mixture_fraction = f;
      base.mixture_factor = k;
      char name[64];
      std::snprintf(name, sizeof name, "gaussian_mixture(f=%g;k=%g)", f, k);
      shapes.emplace_back(name, base);
    }

  TwinNoiseCalibration out;
  out.real_q95 = target.q95;
  out.real_q99 = target.q99;
  for (const auto& [name, shape] : shapes) {
    double sigma = start.noise.sigma_px > 0 ? start.noise.sigma_px : 0.3, gain = start.noise.radial_gain;
    ResidualStats got;
    for (int round = 0; round < 3; ++round) {
      got = simulate(WithScale(shape, shares, sigma, gain));
      // sigma' (1 + g' rho_b^2) = sigma (1 + g rho_b^2) real_b / sim_b, least squares over the bands.
      Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      for (int band = 0; band < 6; ++band) {
        if (!(got.band_sigma[band] > 0) || !(target.band_sigma[band] > 0)) continue;
        const double want = sigma * (1 + gain * band_rho2[band]) * target.band_sigma[band] / got.band_sigma[band];
        const Eigen::Vector2d x(1.0, band_rho2[band]);
        A += x * x.transpose();
        b += x * want;
      }
      const Eigen::Vector2d ac = A.ldlt().solve(b);
      if (!(ac(0) > 0) || !ac.allFinite()) break;
      sigma = ac(0);
      gain = std::clamp(ac(1) / ac(0), 0.0, 100.0);
    }
    got = simulate(WithScale(shape, shares, sigma, gain));
    TwinNoiseCandidate c{name, WithScale(shape, shares, sigma, gain), got.q95 / target.q95, got.q99 / target.q99, 0};
    double sum = 0;
    int used = 0;
    for (int band = 0; band < 6; ++band)
      if (got.band_sigma[band] > 0 && target.band_sigma[band] > 0)
        sum += std::pow(std::log(got.band_sigma[band] / target.band_sigma[band]), 2), ++used;
    c.band_rms_log_ratio = used ? std::sqrt(sum / used) : NAN;
    out.candidates.push_back(c);
  }
  // The simplest that reproduces the tails; else the closest. A tail quantile is known to about
  // 1 / sqrt(samples beyond it) (relative), on top of the tolerance; the components come in pairs of opposite
  // sign (a row's two frames), so half the samples count.
  const double n = static_cast<double>(d.size()) / 2;
  const double allowed95 = tolerance + 1 / std::sqrt(0.05 * n), allowed99 = tolerance + 1 / std::sqrt(0.01 * n);
  const auto tail_misfit = [&](const TwinNoiseCandidate& c) {
    return std::max(std::abs(c.q95_ratio - 1) / allowed95, std::abs(c.q99_ratio - 1) / allowed99);
  };
  const TwinNoiseCandidate* best = nullptr;
  for (const TwinNoiseCandidate& c : out.candidates)
    if (tail_misfit(c) <= 1) {
      best = &c;
      break;
    }
  if (!best)
    for (const TwinNoiseCandidate& c : out.candidates)
      if (!best || tail_misfit(c) < tail_misfit(*best)) best = &c;
  out.chosen = start;
  out.chosen.noise = best->noise;
  out.chosen.family.distribution = best->noise.distribution;
  out.chosen.family.sigma_px = best->noise.sigma_px;
  out.chosen.family.mixture_fraction = best->noise.distribution == sim::NoiseDistribution::kGaussianMixture ? best->noise.mixture_fraction : 0;
  out.chosen.family.mixture_factor = best->noise.distribution == sim::NoiseDistribution::kGaussianMixture ? best->noise.mixture_factor : 1;
  out.chosen.family.misfit = tail_misfit(*best);
  out.chosen.family.reproduces = tail_misfit(*best) <= 1;
  return out;
}

}  // namespace noisevo::eval
