# Outlier rate from 0 to 80% (uniform and near-miss outliers, 1:1), sigma = 0.5 px, KITTI-like.
name: outlier_rate
base: ../kitti_like.yaml
seed: 1
trials: 30
overrides:
  outliers.weights: {uniform: 1, near_miss: 1}
axes:
  - key: outliers.rate
    values: [0.0, 0.2, 0.4, 0.6, 0.8]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [ransac, msac, mlesac, amlesac, acransac, erode]
    refine: [motion, ba, ba_noise]
  list:
    - {init: viso2, refine: none, protocol: paper_noise}
