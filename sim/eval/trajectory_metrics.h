// Trajectory errors as evo reports them (evo_ape / evo_rpe), for users who compare with evo.
//   ATE: the estimate aligned to the ground truth by the SE(3) Umeyama fit of their positions (evo's `-a`, no
//   scale:
//        stereo has metric scale), then the RMSE / mean / max of the position differences.
//   RPE: per frame pair (delta = 1 frame), E_k = (G_{k-1}^-1 G_k)^-1 (P_{k-1}^-1 P_k); RMSE of |t_E| and of
//   the rotation
//        angle of E in degrees.
#pragma once

#include <vector>

#include "estimators/geometry/rigid3.h"

namespace noisevo::eval {

struct TrajectoryErrors {
  double ate_rmse_m = 0, ate_mean_m = 0, ate_max_m = 0;
  double rpe_trans_rmse_m = 0, rpe_rot_rmse_deg = 0;
  Rigid3 alignment;  // gt_from_est
};

// Same count required (throws std::invalid_argument otherwise).
TrajectoryErrors CompareTrajectories(const std::vector<Rigid3>& gt, const std::vector<Rigid3>& est);

// Each pair's error against a ground truth: pair k's estimated curr_from_prev against the truth's
// G_k^-1 G_{k-1} (world_from_cam poses), the errors `vo`'s against_truth (and so a sweep's `unit: sequence`
// rows), the twin and tools/real_study.py report (Python: noisevo.pair_errors). Pairs up to the shorter of the
// two.
struct PairErrors {
  std::vector<double> trans_mm;     // |t_est - t_true| in mm
  std::vector<double> rot_deg;      // angle of R_est R_true^T
  std::vector<double> step_ratio;   // |t_est| / |t_true| (inf or NaN for a true step of 0)
  std::vector<double> true_step_m;  // |t_true|
};
PairErrors ErrorsAgainstTruth(const std::vector<Rigid3>& world_from_cam_truth,
                              const std::vector<Rigid3>& curr_from_prev);

}  // namespace noisevo::eval
