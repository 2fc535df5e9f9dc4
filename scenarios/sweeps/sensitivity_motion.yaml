# Sensitivity study, "ERODE fails at large motion" and "MSAC and AC-RANSAC are the best initialisers" against the
# motion per frame (docs/reproduction.md, section 8; run by tools/sensitivity.py). The calibrated KITTI-like scene with
# a constant motion per frame: 0.1 to 3 m forward (speed x 0.1 s) and 0 to 15 degrees of yaw (yaw rate x 0.1 s), at
# the measured stereo outlier rate (6%) and at 30%. Every initialiser raw and after the same two-view BA, with the
# paper's classification (the reproduction's protocol): BA with each initialiser's own cost (fitted, the paper's) and
# with least squares on its inliers for all (refine_cost: squared, the same refinement).
name: sensitivity_motion
base: ../kitti_calibrated.yaml
seed: 11
trials: 40
overrides:
  trajectory.yaw_rate_amplitude_deg_s: 0
axes:
  - key: trajectory.speed_mps
    values: [1, 5, 10, 20, 30]
  - key: trajectory.yaw_rate_mean_deg_s
    values: [0, 50, 100, 150]
  - key: outliers.rate
    values: [0.06, 0.3]
configurations:
  grid:
    protocol: [paper]  # the paper's study (docs/command-line.md#protocols)
    init: [ransac, msac, mlesac, acransac, erode]
    refine: [none, ba]
  list:
    - {init: ransac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: msac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: mlesac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: acransac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: erode, refine: ba, refine_cost: squared, protocol: paper}
