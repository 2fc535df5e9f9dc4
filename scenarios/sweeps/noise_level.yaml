# Noise level: sigma from 0.1 to 3 px on the KITTI-like scenario, 30% uniform outliers; all six initialisers (RANSAC
# with both paper thresholds) with the three refinements, and the LIBVISO2 baseline. 30 pair-trials per cell.
name: noise_level
base: ../kitti_like.yaml
seed: 1
trials: 30
axes:
  - key: noise.sigma_px
    values: [0.1, 0.25, 0.5, 1.0, 2.0, 3.0]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [ransac, msac, mlesac, amlesac, acransac, erode]
    refine: [motion, ba, ba_noise]
  list:
    - {init: ransac, threshold: 2.79, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 2.79, refine: ba, protocol: paper_noise}
    - {init: ransac, threshold: 2.79, refine: ba_noise, protocol: paper_noise}
    - {init: viso2, refine: none, protocol: paper_noise}
