// The KITTI odometry metric, exactly as the official devkit (evaluate_odometry.cpp) computes it.
//
// Path distances accumulate along the ground truth. Segments start every 10 frames; a segment of length L
// starting at frame f ends at the first frame l whose distance exceeds dist[f] + L (no such frame: no
// segment). Error pose E = (P_f^-1 P_l)^-1 (G_f^-1 G_l); rotation error acos(clamp((tr(R_E) - 1)/2, -1, 1))
// and translation error |t_E|, both divided by L. The reported figure is the mean over ALL segments of all
// lengths (x 100 for %, x 180/pi for deg/m).
//
// Beyond the devkit: a length shorter than the ground truth's longest step is not evaluated (its segments end
// up to a whole step past L, and t_err / L then reads up to (step / L) times too high: a 1-pair sequence gave
// 1.33% for a 0.30% error). On KITTI's 100-800 m lengths this never applies.
#pragma once

#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"

namespace noisevo::eval {

// Length sets: kitti = 100, 200, ..., 800 m (the devkit's); paper = 100, 150, ..., 800 m (what the paper
// states); tsukuba = 0.05, 0.10, 0.50, 1.0, 1.5, ..., 4.0 m (the paper's 5, 10, 50, 100, 150, ..., 400 cm).
std::vector<double> KittiLengths();
std::vector<double> PaperLengths();
std::vector<double> TsukubaLengths();
// "kitti", "paper", "tsukuba" or a comma-separated list of positive lengths in metres; false when malformed.
bool ParseLengths(const std::string& text, std::vector<double>* lengths);

struct SegmentError {
  int first_frame = 0;
  double length = 0;  // nominal L, m
  double r_err = 0;   // rad per m
  double t_err = 0;   // m per m
};

struct KittiResult {
  double t_err_percent = 0;    // mean over all segments x 100
  double r_err_deg_per_m = 0;  // mean over all segments x 180/pi
  int segments = 0;
  struct PerLength {
    double length = 0;
    int segments = 0;
    double t_err_percent = 0;
    double r_err_deg_per_m = 0;
    bool shorter_than_a_step = false;  // not evaluated (segments = 0): see above
  };
  std::vector<PerLength> per_length;  // one per requested length (segments = 0 when the path is shorter)
  std::vector<SegmentError> errors;
};

// gt and est: poses T_k (world_from_cam), same count. Throws std::invalid_argument when the counts differ.
KittiResult KittiOdometryError(const std::vector<Rigid3>& gt, const std::vector<Rigid3>& est,
                               const std::vector<double>& lengths);

// Cumulative path length along poses (dist[0] = 0), and the devkit's segment end rule (-1: none).
std::vector<double> TrajectoryDistances(const std::vector<Rigid3>& poses);
int LastFrameFromSegmentLength(const std::vector<double>& dist, int first_frame, double length);
// The longest distance between two consecutive poses (0 for fewer than 2).
double LongestStep(const std::vector<Rigid3>& poses);
// Whether a segment length is evaluated: at least the longest step (to 1e-9 relative).
bool SpansAStep(double length, double longest_step);

}  // namespace noisevo::eval
