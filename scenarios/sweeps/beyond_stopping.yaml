# Beyond the paper, the stopping rule: the standard adaptive rule k = log(1-p)/log(1-w^4) against the exact one
# (all-inlier probability without replacement, Schoenberger, Larsson & Pollefeys 2025) at the same confidence
# 0.999, where they differ: few rows. 50% outliers, 30 to 1000 rows per pair, 200 pair-trials per cell, MSAC raw
# and motion-refined; iterations_mean in summary.csv is the comparison.
name: beyond_stopping
base: ../kitti_like.yaml
seed: 13
trials: 200
overrides:
  outliers.rate: 0.5
axes:
  - key: scene.points_per_pair
    values: [30, 60, 200, 1000]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [msac]
    adaptive: [true]
    stopping: [standard, exact]
    refine: [none, motion]
