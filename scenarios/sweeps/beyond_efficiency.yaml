# Beyond the paper, efficiency against the Cramer-Rao bound on kitti_like (Gaussian sigma 0.5 px, 30% uniform
# outliers), 200 pair-trials: LO-MSAC and MAGSAC++ beside MSAC and AC-RANSAC, motion-only and two-view BA.
name: beyond_efficiency
base: ../kitti_like.yaml
seed: 7
trials: 200
axes:
  - key: noise.distribution
    values: [gaussian]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [msac, acransac, magsacpp]
    refine: [motion, ba]
  list:
    - {init: msac, lo: true, refine: motion, protocol: paper_noise}
    - {init: msac, lo: true, refine: ba, protocol: paper_noise}
