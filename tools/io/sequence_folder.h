// The sequence folder of CONVENTIONS.md, written by `noisevo simulate`:
//   calib.txt      the nominal calibration (what the estimators are given)
//   poses.txt      exact poses T_k, KITTI format
//   matches/NNNNNN.csv  pair k-1 -> k in file k, with the truth columns (docs/file-formats.md)
//   scenario.yaml  the scenario with every default filled in
// The folder is staged and renamed into place only when complete.
#pragma once

#include <filesystem>
#include <string>

#include "sim/simulator.h"

namespace noisevo::io {

struct SequenceSummary {
  int frames = 0;
  long rows = 0;
  long inliers = 0;
  double path_length_m = 0;
  double mean_rotation_deg_per_frame = 0;
  double inlier_noise_rms_px = 0;     // over every inlier measurement, measured - clean
  double reprojection_median_px = 0;  // inliers: |residual| of the two-view point under the true motion
  double reprojection_border_over_centre =
      0;  // mean of that in the outer 20% of columns / in the central 20%
};

SequenceSummary WriteSequence(const sim::SequenceSimulator& simulator, const std::filesystem::path& out);

// Reading one back (vo --sequence, twin --sequence): the rig of calib.txt with scenario.yaml's image size when
// the folder has one (calib.txt has none; noisevo simulate and matches write it), and the number of pairs, the
// files matches/000001.csv, 000002.csv, ... without a gap. InputError naming the file.
StereoRig ReadSequenceRig(const std::filesystem::path& dir);
int CountSequencePairs(const std::filesystem::path& dir);

// The reprojection error of each row under the true motion and the nominal rig: the norm of the 6-vector
// residual of the row's best point given that motion (RefinePointTwoView), in px; NaN where z_prev cannot be
// triangulated.
std::vector<double> TrueMotionReprojectionErrors(const sim::SimulatedPair& pair, const StereoRig& nominal);

}  // namespace noisevo::io
