// `noisevo euroc-stats`: real feature noise on the EuRoC pairs, with known calibration errors injected at
// rectification, beside the simulator's prediction for each (sim/calibration_error.h; docs/real-data.md).
#include <algorithm>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <sstream>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/noise_fit.h"
#include "sim/true_camera.h"
#include "sim/eval/statistics.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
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

// The simulator's bias for an injected error, from the raw lenses of the sequence (sim/calibration_error.h).
sim::CalibrationBias SimulatorEquivalent(const frontend::CalibrationError& e, const frontend::EurocSequence& seq,
                                         const StereoRig& rig) {
  const auto lens = [](const frontend::EurocCamera& c) { return sim::RawLens{c.k1, c.k2, c.fu, c.fv}; };
  return sim::SimulatorEquivalent(e, lens(seq.cam0), lens(seq.cam1),
                                  std::hypot(0.5 * rig.width, 0.5 * rig.height) / rig.f);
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
  for (int k = 0; k < 3; ++k) r->predicted_dv_median_band[k] = eval::Median(band[k]);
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
  for (int k = 0; k < 3; ++k) r.dv_median_band[k] = eval::Median(band[k]);
  if (bn && cn && cs > 0) r.border_over_centre = (bs / bn) / (cs / cn);
  if (bn) r.disparity_change_border = bd / bn, r.dv_change_border = bdv / bn;
  if (cn) r.disparity_change_centre = cd / cn, r.dv_change_centre = cdv / cn;
  if (!ddisp.empty()) {
    std::nth_element(ddisp.begin(), ddisp.begin() + static_cast<long>(ddisp.size() / 2), ddisp.end());
    r.disparity_change_median = ddisp[ddisp.size() / 2];
  }
  return r;
}

// A configuration name as results write it (ParseConfigurationName, e.g. msac+propagated/ba); a bad name is an
// InputError naming --vo.
VoConfig ParseVoConfig(const std::string& text) {
  EstimatorFlags f;
  f.SetConfigurationName("--vo", text);
  try {
    return ToPairConfig(f);  // its messages name the flag already
  } catch (const io::InputError& e) {
    throw io::InputError("--vo '" + text + "': " + e.what());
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
    r.median_step_mm = eval::Median(steps_mm);
    r.median_step_deg = eval::Median(steps_deg);
    r.end_mm = 1000 * curr_from_first.translation.norm();
    r.end_deg = RotationDistance(curr_from_first, Rigid3()) * 180.0 / M_PI;
    out->push_back(r);
  }
}

}  // namespace

int RunEurocStats(const EurocStatsFlags& flags) {
  const std::string why = flags.options.Check();
  if (!why.empty()) throw io::InputError(why);
  CheckCutPx(flags.cut_px);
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

Command AddEurocStatsCommand(CLI::App* app) {
  auto f = std::make_shared<EurocStatsFlags>();
  EurocStatsFlags& es = *f;
  CLI::App* cmd = app->add_subcommand(
      "euroc-stats",
      "real feature noise on EuRoC (ASL layout) stereo pairs, rectified from sensor.yaml, with "
      "known calibration errors injected");
  cmd->add_option("--euroc", es.root, "the folder holding mav0/")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--first", es.first, "first pair")->capture_default_str();
  cmd->add_option("--last", es.last, "last pair (-1: the last)")->capture_default_str();
  cmd->add_option("--inject", es.inject,
                  "a calibration error to rectify with, e.g. k1=0.01 or roll_deg=0.05,cx_px=0.5 "
                  "(keys k1, k1_left, k1_right, pitch_deg, yaw_deg, roll_deg, baseline_rel, cx_px, cy_px); repeatable");
  cmd->add_option("--csv", es.csv, "write every mutual stereo match (calibration as given) here");
  cmd->add_option("--temporal-csv", es.temporal_csv, "write the temporal repeated measurements here");
  cmd->add_option("--injection-csv", es.injection_csv, "write the table of injected errors here");
  cmd->add_option("--vo", es.vo,
                  "run VO with this configuration, named as results name it (e.g. msac+propagated/ba; "
                  "msac/ba is the isotropic model) under each calibration; repeatable");
  cmd->add_option("--vo-csv", es.vo_csv, "write the VO table here");
  cmd->add_option("--cut", es.cut_px, "|dv| beyond this is a gross error (px)")->capture_default_str();
  AddFrontendFlags(cmd, &es.options);
  return {cmd, [f] { return RunEurocStats(*f); }};
}

}  // namespace noisevo::cli
