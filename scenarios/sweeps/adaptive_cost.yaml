# What the adaptive default (confidence 0.999, at most 1000 samples) costs each scorer of the study against the
# paper's 1000 fixed hypotheses: the initialiser alone, + motion-only, + BA; 30% and 50% outliers, 100 pair-trials a
# cell, 30 s on 2 cores (docs/performance.md#the-defaults-adaptive-stop). The library's other defaults (the
# propagated residual noise, the two-view classification).
name: adaptive_cost
base: ../kitti_like.yaml
seed: 5
trials: 100
axes:
  - key: outliers.rate
    values: [0.3, 0.5]
configurations:
  grid:
    init: [ransac, msac, mlesac, amlesac, acransac, magsacpp]
    refine: [none, motion, ba]
    adaptive: [false, true]
