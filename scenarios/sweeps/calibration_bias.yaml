# Calibration-bias size: residual radial distortion k1 from 0 to -0.12 (with the 0.02 deg right-camera yaw of
# kitti_border_bias), with and without the LIBVISO2 weights; every initialiser with the three refinements.
name: calibration_bias
base: ../kitti_border_bias.yaml
seed: 1
trials: 30
axes:
  - key: calibration_bias.k1
    values: [0.0, -0.02, -0.04, -0.08, -0.12]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [ransac, msac, mlesac, amlesac, acransac, erode]
    refine: [motion, ba, ba_noise]
    weights: [none, viso2]
  list:
    - {init: viso2, refine: none, weights: viso2, protocol: paper_noise}
    - {init: viso2, refine: none, weights: none, protocol: paper_noise}
