#include "sim/eval/kitti_metric.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace noisevo::eval {

std::vector<double> KittiLengths() { return {100, 200, 300, 400, 500, 600, 700, 800}; }

std::vector<double> PaperLengths() {
  std::vector<double> l;
  for (double x = 100; x <= 800 + 1e-9; x += 50) l.push_back(x);
  return l;
}

std::vector<double> TsukubaLengths() {
  std::vector<double> l = {0.05, 0.10, 0.50};
  for (double x = 1.0; x <= 4.0 + 1e-9; x += 0.5) l.push_back(x);
  return l;
}

bool ParseLengths(const std::string& text, std::vector<double>* lengths) {
  if (text == "kitti")
    *lengths = KittiLengths();
  else if (text == "paper")
    *lengths = PaperLengths();
  else if (text == "tsukuba")
    *lengths = TsukubaLengths();
  else {
    lengths->clear();
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != '\0' || !(v > 0) || !std::isfinite(v)) return false;
      lengths->push_back(v);
    }
    if (lengths->empty()) return false;
  }
  return true;
}

std::vector<double> TrajectoryDistances(const std::vector<Rigid3>& poses) {
  std::vector<double> dist(poses.size(), 0.0);
  for (size_t i = 1; i < poses.size(); ++i)
    dist[i] = dist[i - 1] + (poses[i].translation - poses[i - 1].translation).norm();
  return dist;
}

double LongestStep(const std::vector<Rigid3>& poses) {
  double longest = 0;
  for (size_t i = 1; i < poses.size(); ++i)
    longest = std::max(longest, (poses[i].translation - poses[i - 1].translation).norm());
  return longest;
}

bool SpansAStep(double length, double longest_step) {
  return length > 0 && length >= longest_step * (1 - 1e-9);  // a length of exactly one step is one (round-off)
}

int LastFrameFromSegmentLength(const std::vector<double>& dist, int first_frame, double length) {
  for (size_t i = first_frame; i < dist.size(); ++i)
    if (dist[i] > dist[first_frame] + length) return static_cast<int>(i);
  return -1;
}

KittiResult KittiOdometryError(const std::vector<Rigid3>& gt, const std::vector<Rigid3>& est,
                               const std::vector<double>& lengths) {
  if (gt.size() != est.size())
    throw std::invalid_argument("the estimate has " + std::to_string(est.size()) +
                                " poses, the ground truth " + std::to_string(gt.size()));
  constexpr int kStepSize = 10;  // the devkit evaluates every 10th frame
  KittiResult result;
  const std::vector<double> dist = TrajectoryDistances(gt);
  const double longest_step = LongestStep(gt);
  for (double length : lengths) {
    KittiResult::PerLength pl;
    pl.length = length;
    pl.shorter_than_a_step = !SpansAStep(length, longest_step);
    result.per_length.push_back(pl);
  }
  for (int first = 0; first < static_cast<int>(gt.size()); first += kStepSize) {
    for (size_t li = 0; li < lengths.size(); ++li) {
      if (result.per_length[li].shorter_than_a_step) continue;
      const double len = lengths[li];
      const int last = LastFrameFromSegmentLength(dist, first, len);
      if (last == -1) continue;
      const Rigid3 delta_gt = gt[first].Inverse() * gt[last];
      const Rigid3 delta_est = est[first].Inverse() * est[last];
      const Rigid3 error = delta_est.Inverse() * delta_gt;
      const Eigen::Matrix3d R = error.R();
      const double r_err = std::acos(std::max(std::min(0.5 * (R.trace() - 1.0), 1.0), -1.0));
      const double t_err = error.translation.norm();
      result.errors.push_back({first, len, r_err / len, t_err / len});
      auto& pl = result.per_length[li];
      ++pl.segments;
      pl.t_err_percent += t_err / len;
      pl.r_err_deg_per_m += r_err / len;
    }
  }
  double t = 0, r = 0;
  for (const SegmentError& e : result.errors) t += e.t_err, r += e.r_err;
  result.segments = static_cast<int>(result.errors.size());
  if (result.segments > 0) {
    result.t_err_percent = 100.0 * t / result.segments;
    result.r_err_deg_per_m = 180.0 / M_PI * r / result.segments;
  }
  for (auto& pl : result.per_length) {
    if (pl.segments == 0) continue;
    pl.t_err_percent = 100.0 * pl.t_err_percent / pl.segments;
    pl.r_err_deg_per_m = 180.0 / M_PI * pl.r_err_deg_per_m / pl.segments;
  }
  return result;
}

}  // namespace noisevo::eval
