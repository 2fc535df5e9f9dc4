# A small sweep for the tests: 4 cells x 3 configurations x 6 trials on a light KITTI-like scenario.
name: tiny
seed: 3
trials: 6
overrides:
  scene.points_per_pair: 300
  trajectory.frames: 8
axes:
  - key: noise.sigma_px
    values: [0.3, 1.0]
  - key: outliers.rate
    values: [0.1, 0.4]
configurations:
  grid:
    init: [msac, acransac]
    refine: [motion]
  list:
    - {name: amlesac-ba, init: amlesac, refine: ba}
