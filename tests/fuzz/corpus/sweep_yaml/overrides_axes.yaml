name: overrides_axes
seed: 2
trials: 1
overrides:
  trajectory.frames: 3
  scene.points_per_pair: 30
  match_distance.enabled: true
axes:
  - key: noise.sigma_px
    values: [0.5, 1.0]
  - key: outliers.rate
    values: [0.1]
configurations:
  grid:
    init: [msac, ransac]
    sampling: [prosac]
  list:
    - {init: acransac, refine: ba, threshold: 2.0}
