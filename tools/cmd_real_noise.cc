// Real noise fed back into the simulator: `noisevo euroc-stats` measures it on the EuRoC pairs (with known
// calibration errors injected at rectification), `noisevo fit-noise` fits the simulator's noise model to measured
// differences and writes a scenario (docs/real-data.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <sstream>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/noise_fit.h"
#include "sim/true_camera.h"
#include "tools/commands.h"
#include "tools/frontend/euroc_dataset.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/io/atomic_file.h"
#include "tools/io/csv_columns.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

// One stereo match of a rectified EuRoC pair, with the raw pixels behind it (for re-rectifying the same
// detections under an injected calibration error).
struct EurocMatch {
  int pair;
  double ul, ur, vl, vr;
  cv::Point2d raw_left, raw_right;
  int octave;
  float response;
};

// The side and centre columns, as the simulator's border/centre ratio takes them (tools/io/sequence_folder.cc).
bool IsBorder(double u, int width) { return u < 0.1 * width || u > 0.9 * width; }
bool IsCentre(double u, int width) { return u > 0.4 * width && u < 0.6 * width; }

// A temporal match of two rectified stereo features, kept as the raw pixels behind its four image points so that
// VO can be rerun under an injected calibration error without detecting again.
struct RawTemporalMatch {
  int pair;
  cv::Point2d prev_left, prev_right, curr_left, curr_right;
};

// One VO configuration on the real pairs: the per-frame motion (the rig barely moves, so it is mostly jitter),
// the path length and the first-to-last motion.
struct VoRow {
  std::string injection, config;
  int pairs = 0, failed = 0;
  double median_step_mm = 0, median_step_deg = 0, path_mm = 0, end_mm = 0, end_deg = 0;
};

// Statistics of vL - vR and of the disparity under one calibration, over the same detections.
struct InjectionRow {
  std::string injection;
  int matches = 0;
  eval::DifferenceStatistics dv;
  double border_over_centre = 0;     // mean |dv - median| at the side columns over the centre columns
  double disparity_change_median = 0;  // median change of the disparity against the calibration as given
  double disparity_change_border = 0, disparity_change_centre = 0;  // mean change, side and centre columns
  double dv_change_border = 0, dv_change_centre = 0;  // mean change of dv, side and centre columns
  // What the simulator's calibration-bias model predicts for the same detections (same bands).
  double predicted_disparity_change_border = 0, predicted_disparity_change_centre = 0;
  double predicted_dv_change_border = 0, predicted_dv_change_centre = 0;
  // The median vL - vR in the left 20%, the central 60% and the right 20% of the columns (a side's own sign,
  // which the two-sided means above average away), measured and as the simulator predicts it: each detection's
  // vL - vR as given plus the model's change.
  double dv_median_band[3] = {0, 0, 0}, predicted_dv_median_band[3] = {0, 0, 0};
};

int ThirdBand(double u, int width) { return u < 0.2 * width ? 0 : u > 0.8 * width ? 2 : 1; }

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The radial error that rectifying with k1 + d leaves when the lens has (k1, k2): the undistorted radius r'
// solves r' (1 + (k1 + d) r'^2 + k2 r'^4) = r (1 + k1 r^2 + k2 r^4), and the simulator's model of what is left,
// r' = r (1 + a r^2 + b r^4), is fitted to it by least squares over the image's radii (weight r: uniform over
// the image area). To first order a = -d, but on a strongly distorted lens (EuRoC's k1 = -0.28) the lens's own
// slope g' = 1 + 3 k1 r^2 + 5 k2 r^4 makes the error at the corners about half as large again.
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

// The simulator's bias (sim/true_camera.h) that the injected rectification error amounts to: the residual
// distortion above for k1; turning the believed right camera by T turns the rectified right camera by T^-1
// against the left (R_cam1_from_cam0 is nearly the identity on this rig); a right principal point believed
// Delta px off moves the right image by -Delta f_rect / f_raw px, which is the right camera turned by
// -Delta / fu about y (cx) or +Delta / fv about x (cy). The baseline changes no pixel, only the metric scale
// (depth by 1 + baseline_rel): it has no pixel prediction.
sim::CalibrationBias SimulatorEquivalent(const frontend::CalibrationError& e, const frontend::EurocSequence& seq,
                                         const StereoRig& rig) {
  sim::CalibrationBias b;
  const double r_max = std::hypot(0.5 * rig.width, 0.5 * rig.height) / rig.f;
  // k1 + d on a lens (k1, k2): the residual (k1, k2) the simulator leaves in the images; nothing for d = 0.
  const auto residual = [&](double k1, double k2, double d, double* out_k1, double* out_k2) {
    if (d == 0) return;
    const Eigen::Vector2d ab = ResidualDistortion(k1, k2, d, r_max);
    *out_k1 = ab[0], *out_k2 = ab[1];
  };
  // Both cameras (the mean lens), and each camera's own k1 on its own lens (sim::CameraBias).
  residual(0.5 * (seq.cam0.k1 + seq.cam1.k1), 0.5 * (seq.cam0.k2 + seq.cam1.k2), e.k1, &b.k1, &b.k2);
  residual(seq.cam0.k1, seq.cam0.k2, e.k1_left, &b.left.k1, &b.left.k2);
  residual(seq.cam1.k1, seq.cam1.k2, e.k1_right, &b.right.k1, &b.right.k2);
  b.right_rotation_deg = -Eigen::Vector3d(e.pitch_deg, e.yaw_deg, e.roll_deg) +
                         Eigen::Vector3d(e.cy_px / seq.cam1.fv, -e.cx_px / seq.cam1.fu, 0.0) * (180.0 / M_PI);
  return b;
}

void Predict(const std::vector<EurocMatch>& base, const StereoRig& rig, const sim::CalibrationBias& bias,
             double cut, InjectionRow* r) {
  const sim::TrueStereoCamera camera(rig, bias);
  double bd = 0, cd = 0, bdv = 0, cdv = 0;
  int bn = 0, cn = 0;
  std::vector<double> band[3];
  for (const auto& m : base) {
    const double disparity = m.ul - m.ur;
    if (!(disparity > 0.5) || std::abs(m.vl - m.vr) >= cut) continue;
    // The point behind the detection (rectified left frame), projected exactly and through the biased camera.
    const double z = rig.f * rig.baseline / disparity;
    const Eigen::Vector3d Y((m.ul - rig.cx) * z / rig.f, (m.vl - rig.cy) * z / rig.f, z);
    const Eigen::Vector4d biased = camera.ProjectBoth(Y);
    const Eigen::Vector3d exact = rig.Project(Y);
    const double change = (biased[0] - biased[1]) - (exact[0] - exact[1]);
    const double dv_change = biased[2] - biased[3];  // exact: vL = vR
    if (IsBorder(m.ul, rig.width)) bd += change, bdv += dv_change, ++bn;
    if (IsCentre(m.ul, rig.width)) cd += change, cdv += dv_change, ++cn;
    band[ThirdBand(m.ul, rig.width)].push_back(m.vl - m.vr + dv_change);
  }
  for (int k = 0; k < 3; ++k) r->predicted_dv_median_band[k] = MedianOf(band[k]);
  if (bn) r->predicted_disparity_change_border = bd / bn, r->predicted_dv_change_border = bdv / bn;
  if (cn) r->predicted_disparity_change_centre = cd / cn, r->predicted_dv_change_centre = cdv / cn;
}

InjectionRow Measure(const std::string& name, const std::vector<EurocMatch>& base,
                     const std::vector<EurocMatch>& now, int width, double cut) {
  InjectionRow r;
  r.injection = name;
  r.matches = static_cast<int>(now.size());
  std::vector<double> dv, ddisp;
  for (const auto& m : now) dv.push_back(m.vl - m.vr);
  r.dv = eval::MeasureDifferences(dv, cut);
  double bs = 0, cs = 0, bd = 0, cd = 0, bdv = 0, cdv = 0;
  int bn = 0, cn = 0;
  std::vector<double> band[3];
  for (size_t i = 0; i < now.size(); ++i) {
    const double d = dv[i] - r.dv.median;
    const double change = (now[i].ul - now[i].ur) - (base[i].ul - base[i].ur);
    const double dv_change = dv[i] - (base[i].vl - base[i].vr);
    if (std::abs(d) < cut) ddisp.push_back(change);
    if (std::abs(d) >= cut) continue;
    // Banded by the detection's column as given, as Predict does (the injection moves uL a little).
    if (std::abs(base[i].vl - base[i].vr) < cut) band[ThirdBand(base[i].ul, width)].push_back(dv[i]);
    if (IsBorder(now[i].ul, width)) bs += std::abs(d), bd += change, bdv += dv_change, ++bn;
    if (IsCentre(now[i].ul, width)) cs += std::abs(d), cd += change, cdv += dv_change, ++cn;
  }
  for (int k = 0; k < 3; ++k) r.dv_median_band[k] = MedianOf(band[k]);
  if (bn && cn && cs > 0) r.border_over_centre = (bs / bn) / (cs / cn);
  if (bn) r.disparity_change_border = bd / bn, r.dv_change_border = bdv / bn;
  if (cn) r.disparity_change_centre = cd / cn, r.dv_change_centre = cdv / cn;
  if (!ddisp.empty()) {
    std::nth_element(ddisp.begin(), ddisp.begin() + static_cast<long>(ddisp.size() / 2), ddisp.end());
    r.disparity_change_median = ddisp[ddisp.size() / 2];
  }
  return r;
}

nlohmann::json StatsJson(const eval::DifferenceStatistics& s) {
  return {{"n", s.n},           {"core", s.core}, {"median", s.median}, {"robust_sigma", s.robust_sigma},
          {"q95", s.q95},       {"q99", s.q99},   {"gross_rate", s.gross_rate}};
}

nlohmann::json FitJson(const eval::NoiseFit& f) {
  return {{"family", f.Name()},         {"sigma_px", f.sigma_px},
          {"mixture_fraction", f.mixture_fraction}, {"mixture_factor", f.mixture_factor},
          {"core", f.core}, {"mass_beyond_cut", f.mass_beyond_cut},
          {"model", {{"robust_sigma", f.model_robust_sigma}, {"q95", f.model_q95}, {"q99", f.model_q99}}},
          {"misfit", f.misfit},         {"reproduces", f.reproduces}, {"converged", f.converged}};
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double MedianValue(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// "INIT/REFINE" (e.g. msac/ba) into estimator options; a bad name is an InputError naming --vo.
VoConfig ParseVoConfig(const std::string& text) {
  const size_t slash = text.find('/');
  EstimatorFlags f;
  VoConfig config;
  try {
    f.Set("init", text.substr(0, slash));
    f.Set("refine", slash == std::string::npos ? "none" : text.substr(slash + 1));
    config.init = ToInitOptions(f);
    config.refine = ToRefineOptions(f);
  } catch (const io::InputError& e) {
    throw io::InputError("--vo '" + text + "': " + FlagMessage(e.what()));
  }
  return config;
}

// Checked before any file is read: a positive, finite number of px.
void CheckCut(double cut_px) {
  if (!(cut_px > 0 && cut_px <= 1000)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "--cut: must be a number of px in (0, 1000], got %g", cut_px);
    throw io::InputError(buf);
  }
}

// Each configuration ("init/refine") on every pair, with the rows rectified by `rectifier` (the calibration as
// given or with an injected error) and its rig (the baseline an injected error believes).
void RunVoOnPairs(const std::vector<RawTemporalMatch>& temporal, const frontend::EurocRectifier& rectifier,
                  const std::string& injection, const std::vector<std::string>& configs, int first, int last,
                  std::vector<VoRow>* out) {
  std::map<int, std::vector<StereoMatch>> pairs;
  for (const auto& m : temporal) {
    const cv::Point2d pl = rectifier.RectifiedFromRaw(m.prev_left, true), pr = rectifier.RectifiedFromRaw(m.prev_right, false);
    const cv::Point2d cl = rectifier.RectifiedFromRaw(m.curr_left, true), cr = rectifier.RectifiedFromRaw(m.curr_right, false);
    StereoMatch s;
    s.prev = Eigen::Vector3d(pl.x, pr.x, pl.y);
    s.curr = Eigen::Vector3d(cl.x, cr.x, cl.y);
    pairs[m.pair].push_back(s);
  }
  for (const std::string& text : configs) {
    const VoConfig config = ParseVoConfig(text);
    VoRow r;
    r.injection = injection;
    r.config = text;
    std::vector<double> steps_mm, steps_deg;
    Rigid3 curr_from_first;
    for (int k = first + 1; k <= last; ++k) {
      const auto it = pairs.find(k);
      static const std::vector<StereoMatch> none;
      const PairEstimate e = EstimatePair(it == pairs.end() ? none : it->second, rectifier.rig(), config, k);
      ++r.pairs;
      if (!e.success) ++r.failed;
      const Rigid3& step = e.curr_from_prev;
      steps_mm.push_back(1000 * step.translation.norm());
      steps_deg.push_back(RotationDistance(step, Rigid3()) * 180.0 / M_PI);
      r.path_mm += steps_mm.back();
      curr_from_first = step * curr_from_first;
    }
    r.median_step_mm = MedianValue(steps_mm);
    r.median_step_deg = MedianValue(steps_deg);
    r.end_mm = 1000 * curr_from_first.translation.norm();
    r.end_deg = RotationDistance(curr_from_first, Rigid3()) * 180.0 / M_PI;
    out->push_back(r);
  }
}

}  // namespace

int RunEurocStats(const EurocStatsFlags& flags) {
  const std::string why = flags.options.Check();
  if (!why.empty()) throw io::InputError(why);
  CheckCut(flags.cut_px);
  for (const std::string& text : flags.vo) ParseVoConfig(text);
  std::vector<frontend::CalibrationError> injections = {{}};  // options first: a bad one is named before any file
  for (const auto& text : flags.inject) injections.push_back(frontend::ParseCalibrationError(text));
  const frontend::EurocSequence seq = frontend::OpenEurocSequence(flags.root);
  const int count = static_cast<int>(seq.left.size());
  const int a = flags.first, b = flags.last < 0 ? count - 1 : flags.last;
  if (a < 0 || b >= count || a >= b)
    throw io::InputError("--first/--last: need 0 <= first < last < " + std::to_string(count) + ", got " +
                         std::to_string(a) + ".." + std::to_string(b));
  const frontend::EurocRectifier rectifier(seq);
  const StereoRig& rig = rectifier.rig();
  std::printf("euroc: %s, pairs %d..%d of %d; rectified rig f %.3f px, (cx, cy) (%.3f, %.3f), baseline %.5f m, %dx%d\n",
              seq.root.c_str(), a, b, count, rig.f, rig.cx, rig.cy, rig.baseline, rig.width, rig.height);

  // Stereo matches (every mutual match, before the epipolar test) and temporal matches of consecutive frames.
  std::vector<EurocMatch> matches;
  std::string temporal_csv = "pair,ul,v,du,dv,octave\n";
  std::vector<double> temporal_du, temporal_dv;
  std::vector<RawTemporalMatch> temporal;
  frontend::StereoFrame prev;
  Progress progress("euroc-stats", b - a + 1);
  for (int k = a; k <= b; ++k) {
    cv::Mat left, right;
    rectifier.Rectify(frontend::ReadGrayImage(seq.left[k]), frontend::ReadGrayImage(seq.right[k]), &left, &right);
    std::vector<frontend::StereoFeature> all;
    frontend::StereoFrame frame = frontend::DetectStereo(left, right, flags.options, &all);
    for (const auto& f : all)
      matches.push_back({k, f.ul, f.ur, f.vl, f.vr, rectifier.RawFromRectified({f.ul, f.vl}, true),
                         rectifier.RawFromRectified({f.ur, f.vr}, false), f.octave, f.response});
    if (k > a) {
      // The same feature in two frames of a rig that barely moves: after the frame-to-frame homography (the
      // small rotation; the translation's parallax is under 0.01 px here) the residual is two detections' error.
      std::vector<int> curr_index;
      const std::vector<StereoMatch> t = frontend::MatchTemporal(prev, frame, flags.options, &curr_index);
      // The previous feature of each match, found by its (uL, vL): MatchTemporal returns the feature's own values.
      std::map<std::pair<double, double>, const frontend::StereoFeature*> prev_by_position;
      for (const auto& f : prev.features) prev_by_position[{f.ul, f.vl}] = &f;
      for (size_t i = 0; i < t.size(); ++i) {
        const auto it = prev_by_position.find({t[i].prev.x(), t[i].prev.z()});
        if (it == prev_by_position.end()) continue;
        const frontend::StereoFeature& p = *it->second;
        const frontend::StereoFeature& c = frame.features[static_cast<size_t>(curr_index[i])];
        temporal.push_back({k, rectifier.RawFromRectified({p.ul, p.vl}, true),
                            rectifier.RawFromRectified({p.ur, p.vr}, false),
                            rectifier.RawFromRectified({c.ul, c.vl}, true),
                            rectifier.RawFromRectified({c.ur, c.vr}, false)});
      }
      if (t.size() >= 8) {
        std::vector<cv::Point2d> p0, p1;
        for (const auto& m : t) p0.emplace_back(m.prev.x(), m.prev.z()), p1.emplace_back(m.curr.x(), m.curr.z());
        const cv::Mat H = cv::findHomography(p0, p1, cv::RANSAC, 1.0);
        if (!H.empty()) {
          std::vector<cv::Point2d> mapped;
          cv::perspectiveTransform(p0, mapped, H);
          char buf[128];
          for (size_t i = 0; i < t.size(); ++i) {
            const double du = p1[i].x - mapped[i].x, dv = p1[i].y - mapped[i].y;
            temporal_du.push_back(du), temporal_dv.push_back(dv);
            std::snprintf(buf, sizeof buf, "%d,%.4f,%.4f,%.4f,%.4f,%d\n", k, p1[i].x, p1[i].y, du, dv,
                          frame.features[static_cast<size_t>(curr_index[i])].octave);
            temporal_csv += buf;
          }
        }
      }
    }
    prev = std::move(frame);
    progress.Update(k - a + 1);
  }
  progress.Finish();

  // The same detections under each calibration: the raw pixels rectified with the injected error.
  std::vector<InjectionRow> rows;
  std::vector<VoRow> vo_rows;
  for (const auto& e : injections) {
    std::vector<EurocMatch> now = matches;
    // The calibration as given is the rectifier already built; only an injected error needs its own.
    std::optional<frontend::EurocRectifier> own;
    if (!e.IsZero()) own.emplace(seq, e, &rectifier);
    const frontend::EurocRectifier& injected = own ? *own : rectifier;
    if (!flags.vo.empty()) RunVoOnPairs(temporal, injected, e.Describe(), flags.vo, a, b, &vo_rows);
    if (!e.IsZero()) {
      for (auto& m : now) {
        const cv::Point2d l = injected.RectifiedFromRaw(m.raw_left, true);
        const cv::Point2d r = injected.RectifiedFromRaw(m.raw_right, false);
        m.ul = l.x, m.vl = l.y, m.ur = r.x, m.vr = r.y;
      }
    }
    rows.push_back(Measure(e.Describe(), matches, now, rig.width, flags.cut_px));
    Predict(matches, rig, SimulatorEquivalent(e, seq, rig), flags.cut_px, &rows.back());
  }
  std::printf("stereo matches (mutual, before the epipolar test): %zu over %d pairs\n", matches.size(), b - a + 1);
  std::printf("vL - vR of the same detections under each calibration, and the change of the disparity and of "
              "vL - vR at the side (b) and centre (c) columns: real | simulator's prediction (px)\n");
  std::printf("%-22s %7s %9s %8s %8s %15s %15s %15s %15s\n", "injected error", "median", "robust sd", "gross",
              "bord/ctr", "d_disp b", "d_disp c", "d_dv b", "d_dv c");
  for (const auto& r : rows)
    std::printf("%-22s %7.3f %9.3f %7.2f%% %8.2f %7.3f|%-7.3f %7.3f|%-7.3f %7.3f|%-7.3f %7.3f|%-7.3f\n",
                r.injection.c_str(), r.dv.median, r.dv.robust_sigma, 100 * r.dv.gross_rate, r.border_over_centre,
                r.disparity_change_border, r.predicted_disparity_change_border, r.disparity_change_centre,
                r.predicted_disparity_change_centre, r.dv_change_border, r.predicted_dv_change_border,
                r.dv_change_centre, r.predicted_dv_change_centre);
  std::printf("median vL - vR by column band (left 20%%, centre 60%%, right 20%%): real | simulator's prediction (px)\n");
  for (const auto& r : rows)
    std::printf("%-22s %7.3f|%-7.3f %7.3f|%-7.3f %7.3f|%-7.3f\n", r.injection.c_str(), r.dv_median_band[0],
                r.predicted_dv_median_band[0], r.dv_median_band[1], r.predicted_dv_median_band[1], r.dv_median_band[2],
                r.predicted_dv_median_band[2]);
  if (!vo_rows.empty()) {
    std::printf("VO on the real pairs (the rig barely moves: the per-frame motion is mostly jitter):\n");
    std::printf("%-22s %-18s %6s %6s %12s %13s %10s %12s %11s\n", "injected error", "configuration", "pairs", "failed",
                "median step", "median step", "path", "first->last", "first->last");
    for (const auto& r : vo_rows)
      std::printf("%-22s %-18s %6d %6d %9.3f mm %9.4f deg %7.2f mm %9.2f mm %7.3f deg\n", r.injection.c_str(),
                  r.config.c_str(), r.pairs, r.failed, r.median_step_mm, r.median_step_deg, r.path_mm, r.end_mm,
                  r.end_deg);
  }
  const eval::DifferenceStatistics tu = eval::MeasureDifferences(temporal_du, flags.cut_px);
  const eval::DifferenceStatistics tv = eval::MeasureDifferences(temporal_dv, flags.cut_px);
  std::printf("temporal (same feature, consecutive frames, after the homography): %zu matches; du robust sd %.3f px, "
              "dv robust sd %.3f px (two detections each)\n",
              temporal_du.size(), tu.robust_sigma, tv.robust_sigma);

  if (!flags.csv.empty()) {
    std::string csv = "pair,ul,ur,vl,vr,dv,disparity,octave,response\n";
    char buf[192];
    for (const auto& m : matches) {
      std::snprintf(buf, sizeof buf, "%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.6g\n", m.pair, m.ul, m.ur, m.vl, m.vr,
                    m.vl - m.vr, m.ul - m.ur, m.octave, m.response);
      csv += buf;
    }
    io::WriteFileAtomic(flags.csv, csv);
    std::printf("  wrote %s\n", flags.csv.c_str());
  }
  if (!flags.temporal_csv.empty()) {
    io::WriteFileAtomic(flags.temporal_csv, temporal_csv);
    std::printf("  wrote %s\n", flags.temporal_csv.c_str());
  }
  if (!flags.vo_csv.empty()) {
    std::string csv = "injection,config,pairs,failed,median_step_mm,median_step_deg,path_mm,end_mm,end_deg\n";
    char buf[256];
    for (const auto& r : vo_rows) {
      std::snprintf(buf, sizeof buf, "\"%s\",%s,%d,%d,%.5f,%.6f,%.4f,%.4f,%.5f\n", r.injection.c_str(),
                    r.config.c_str(), r.pairs, r.failed, r.median_step_mm, r.median_step_deg, r.path_mm, r.end_mm,
                    r.end_deg);
      csv += buf;
    }
    io::WriteFileAtomic(flags.vo_csv, csv);
    std::printf("  wrote %s\n", flags.vo_csv.c_str());
  }
  if (!flags.injection_csv.empty()) {
    std::string csv =
        "injection,matches,dv_median,dv_robust_sigma,dv_q95,dv_q99,dv_gross_rate,border_over_centre,"
        "disparity_change_median,disparity_change_border,disparity_change_centre,dv_change_border,"
        "dv_change_centre,predicted_disparity_change_border,predicted_disparity_change_centre,"
        "predicted_dv_change_border,predicted_dv_change_centre,dv_median_left20,dv_median_centre60,"
        "dv_median_right20,predicted_dv_median_left20,predicted_dv_median_centre60,predicted_dv_median_right20\n";
    char buf[640];
    for (const auto& r : rows) {
      std::snprintf(buf, sizeof buf,
                    "\"%s\",%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
                    "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n",
                    r.injection.c_str(), r.matches, r.dv.median, r.dv.robust_sigma, r.dv.q95, r.dv.q99,
                    r.dv.gross_rate, r.border_over_centre, r.disparity_change_median, r.disparity_change_border,
                    r.disparity_change_centre, r.dv_change_border, r.dv_change_centre,
                    r.predicted_disparity_change_border, r.predicted_disparity_change_centre,
                    r.predicted_dv_change_border, r.predicted_dv_change_centre, r.dv_median_band[0],
                    r.dv_median_band[1], r.dv_median_band[2], r.predicted_dv_median_band[0],
                    r.predicted_dv_median_band[1], r.predicted_dv_median_band[2]);
      csv += buf;
    }
    io::WriteFileAtomic(flags.injection_csv, csv);
    std::printf("  wrote %s\n", flags.injection_csv.c_str());
  }
  return 0;
}

int RunFitNoise(const FitNoiseFlags& flags) {
  CheckCut(flags.cut_px);
  // Each is one line of the scenario's header or YAML: a line break or another control character would end it.
  for (const auto& [option, text] : {std::pair{"--name", &flags.name}, std::pair{"--note", &flags.note}})
    for (unsigned char c : *text)
      if (c < 0x20 || c == 0x7f)
        throw io::InputError(std::string(option) + ": must be one line of text (it holds a control character)");
  sim::Scenario s = flags.base.empty() ? sim::Scenario{} : io::LoadScenarioFile(flags.base);
  const auto stereo = io::ReadCsvColumns(flags.stereo_csv, {flags.column}, {"ul", "octave"});
  const std::vector<double>& dv = stereo.at(flags.column);
  // Only vL - vR has a row offset that is a rectification roll and pitch; another column (a rendered
  // sequence's e_disparity, say) is fitted for its spread alone.
  const bool row_column = flags.column == "dv";
  if (dv.size() < 20) throw io::InputError(flags.stereo_csv + ": fewer than 20 matches");
  // 1. The row offset along the columns (a rectification roll and pitch), then the spread about it.
  eval::RowOffset offset;
  std::vector<double> residual = dv;
  if (row_column && stereo.count("ul")) {
    offset = eval::FitRowOffset(dv, stereo.at("ul"), s.rig.cx, flags.cut_px);
    for (size_t i = 0; i < dv.size(); ++i) residual[i] -= offset.intercept_px + offset.slope * (stereo.at("ul")[i] - s.rig.cx);
  }
  const eval::DifferenceStatistics measured = eval::MeasureDifferences(dv, flags.cut_px);
  const eval::DifferenceStatistics measured_se = eval::BootstrapStandardErrors(dv, flags.cut_px, 200, 1);
  // The spread about the row offset: what the simulated noise must reproduce (the offset is the bias's).
  const eval::DifferenceStatistics core = eval::MeasureDifferences(residual, flags.cut_px);
  const eval::DifferenceStatistics core_se = eval::BootstrapStandardErrors(residual, flags.cut_px, 200, 2);
  // Too few rows inside the cut, or no spread, is the file's fault: said as such (exit 2), not as an invalid scenario.
  std::vector<eval::NoiseFit> fits;
  try {
    fits = eval::FitDifferenceNoise(residual, flags.cut_px);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(flags.stereo_csv + ": " + e.what());
  }
  const eval::NoiseFit& best = fits.front();
  if (!best.converged)
    throw io::InputError(flags.stereo_csv + ": no noise family's fit converged on column '" + flags.column +
                         "' (too few rows inside --cut, or a spread no family reproduces)");

  // 2. Repeated detections of a feature in consecutive frames (when given): reported, not fitted into the
  // scenario. In nearly the same image they see only the detector's jitter under sensor noise, a fraction of
  // what a change of viewpoint between two cameras does (docs/real-data.md), so they bound the noise from below.
  nlohmann::json temporal_json = nullptr;
  std::string temporal_line;
  if (!flags.temporal_csv.empty()) {
    const auto temporal = io::ReadCsvColumns(flags.temporal_csv, {"du", "dv"}, {});
    const eval::DifferenceStatistics tu = eval::MeasureDifferences(temporal.at("du"), flags.cut_px);
    const eval::DifferenceStatistics tv = eval::MeasureDifferences(temporal.at("dv"), flags.cut_px);
    temporal_json = {{"du", StatsJson(tu)}, {"dv", StatsJson(tv)}};
    temporal_line = "# Repeated detections (" + std::to_string(tu.n) + " temporal matches): robust sd du " +
                    Fixed(tu.robust_sigma, 3) + " px, dv " + Fixed(tv.robust_sigma, 3) +
                    " px (the detector's jitter alone; not in the scenario)\n";
  }

  // 3. The scenario: the base with the fitted noise (one scale for every coordinate: a stereo pair measures
  // the row only), gross share and row offset.
  s.noise.distribution = best.distribution;
  s.noise.sigma_px = best.sigma_px;
  s.noise.covariance_px2.reset();
  if (best.distribution == sim::NoiseDistribution::kGaussianMixture) {
    s.noise.mixture_fraction = best.mixture_fraction;
    s.noise.mixture_factor = best.mixture_factor;
  }
  // The share beyond the cut is what the fitted family puts there (T) and what the outliers do: a uniform
  // outlier's row lands within +-cut of the true row with probability about 2 cut / height, so
  // gross = (1 - r) T + r (1 - 2 cut / height), solved for the rate r.
  const double beyond = std::max(0.5, 1.0 - 2.0 * flags.cut_px / s.rig.height);
  s.outliers = sim::OutlierOptions{};
  s.outliers.rate = std::clamp((measured.gross_rate - best.mass_beyond_cut) / (beyond - best.mass_beyond_cut), 0.0, 1.0);
  s.outliers.weight_uniform = 1.0;
  if (row_column)
    s.bias.right_rotation_deg = Eigen::Vector3d(offset.intercept_px / s.rig.f, 0.0, -offset.slope) * (180.0 / M_PI);
  if (!flags.name.empty()) s.name = flags.name;
  s.description = "noise fitted by noisevo fit-noise to " + fs::path(flags.stereo_csv).filename().string() +
                  (flags.temporal_csv.empty() ? "" : " and " + fs::path(flags.temporal_csv).filename().string());

  std::string header = "# Made by noisevo fit-noise (docs/real-data.md):\n#   " + flags.command_line + "\n";
  if (!flags.note.empty()) header += "# " + flags.note + "\n";
  const std::string what = row_column ? "vL - vR" : flags.column;
  header += "# Measured " + what + " (" + std::to_string(measured.n) + " matches): median " + Fixed(measured.median, 3) +
            " px, robust sd " + Fixed(measured.robust_sigma, 3) + " +- " + Fixed(measured_se.robust_sigma, 3) +
            ", q95 " + Fixed(measured.q95, 3) + ", q99 " + Fixed(measured.q99, 3) + ", beyond " +
            Fixed(flags.cut_px, 1) + " px " + Fixed(100 * measured.gross_rate, 2) + "%\n";
  header += std::string(row_column ? "# About the row offset" : "# About the median") + ": robust sd " + Fixed(core.robust_sigma, 3) + ", q95 " + Fixed(core.q95, 3) +
            ", q99 " + Fixed(core.q99, 3) + " px (what the noise below reproduces)\n";
  header += "# Families (per-image scale s; largest relative misfit of the three):";
  for (const auto& f : fits) header += " " + f.Name() + " s=" + Fixed(f.sigma_px, 3) + " " + Fixed(100 * f.misfit, 1) + "%;";
  header += "\n";
  if (row_column)
    header += "# Row offset: " + Fixed(offset.intercept_px, 3) + " px + " + Fixed(offset.slope * 1000, 4) +
            " px per 1000 columns from cx -> right_rotation_deg [pitch, 0, roll]\n";
  header += temporal_line;
  if (stereo.count("octave")) {
    std::map<int, std::vector<double>> by_octave;
    for (size_t i = 0; i < residual.size(); ++i) by_octave[static_cast<int>(stereo.at("octave")[i])].push_back(residual[i]);
    header += "# Robust sd of " + what + " by A-KAZE octave (the scenario has one scale for all):";
    for (const auto& [o, v] : by_octave) {
      if (v.size() < 20) continue;
      header += " " + std::to_string(o) + ": " + Fixed(eval::MeasureDifferences(v, flags.cut_px).robust_sigma, 3) +
                " (" + std::to_string(v.size()) + ")";
    }
    header += "\n";
  }
  io::WriteFileAtomic(flags.out, header + io::ScenarioToYaml(s));
  if (!flags.report.empty()) {
    nlohmann::json fits_json = nlohmann::json::array();
    for (const auto& f : fits) fits_json.push_back(FitJson(f));
    const nlohmann::json report = {
        {"stereo_csv", flags.stereo_csv},
        {"cut_px", flags.cut_px},
        {"measured", StatsJson(measured)},
        {"measured_standard_error", StatsJson(measured_se)},
        {"about_row_offset", StatsJson(core)},
        {"about_row_offset_standard_error", StatsJson(core_se)},
        {"fits", fits_json},
        {"row_offset", {{"intercept_px", offset.intercept_px}, {"slope", offset.slope}, {"u0", offset.u0}, {"used", offset.used}}},
        {"temporal", temporal_json},
        {"outlier_rate", s.outliers.rate}};
    io::WriteFileAtomic(flags.report, report.dump(2) + "\n");
  }
  std::printf("fit-noise: %s, per-image s = %.3f px, gross %.2f%% (outlier rate %.4f), row offset %.3f px %+.4f "
              "px/1000 columns; wrote %s\n",
              best.Name().c_str(), best.sigma_px, 100 * measured.gross_rate, s.outliers.rate, offset.intercept_px, offset.slope * 1000, flags.out.c_str());
  return 0;
}

}  // namespace noisevo::cli
