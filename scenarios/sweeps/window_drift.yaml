# The sliding window against two-view and motion-only refinement, as drift over whole sequences (unit:
# sequence, docs/sweeps.md): 100 frames of the calibrated KITTI-like scene (measured noise, feature tracks of
# mean length 5.2, 30% outliers), with its realistic calibration bias and without it. Each trial is one
# Monte-Carlo sequence through `vo`; the columns are the KITTI metric on 12.5, 25, 50 m, the mean per-pair
# errors and the ATE. docs/refinement.md#the-sliding-window has the results. About 5 minutes on 2 cores.
name: window_drift
unit: sequence
base: ../kitti_calibrated.yaml
overrides:
  trajectory.frames: 101
seed: 1
trials: 10
axes:
  - key: calibration_bias
    values:
      - {focal_px: 0.72, baseline_m: 0.00107, k1: -0.00057, right_rotation_deg: [0.0239, 0.01, -0.0442], border_disparity_px: 1.0}
      - {}
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [msac]
    refine: [motion, ba, window, ba_noise, window_noise]
