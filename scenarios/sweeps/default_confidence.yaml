# The measurement for the default a user gets (issue 38): MSAC + motion-only (and + BA) with the library's defaults
# (the propagated residual noise), 1000 fixed hypotheses against the adaptive stop at p = 0.99, 0.999 and 0.9999
# (OpenCV's and PoseLib's defaults are 0.99 and 0.9999), and LO at 0.999; 30% and 50% outliers, N = 1000 rows,
# 200 pair-trials per cell (3 s on 2 cores). Compare efficiency_trans, recall_mean, iterations_mean and the
# timings in summary.csv (docs/performance.md#the-defaults-adaptive-stop).
name: default_confidence
base: ../kitti_like.yaml
seed: 21
trials: 200
axes:
  - key: outliers.rate
    values: [0.3, 0.5]
configurations:
  list:
    - {init: msac, refine: motion, adaptive: false}
    - {init: msac, refine: motion, adaptive: true, confidence: 0.99}
    - {init: msac, refine: motion, adaptive: true, confidence: 0.999}
    - {init: msac, refine: motion, adaptive: true, confidence: 0.9999}
    - {init: msac, lo: true, refine: motion, adaptive: true, confidence: 0.999}
    - {init: msac, refine: ba, adaptive: false}
    - {init: msac, refine: ba, adaptive: true, confidence: 0.999}
