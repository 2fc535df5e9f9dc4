# Beyond the paper, noise level: MAGSAC++ (threshold-free, its default sigma_max = 8 px) against MSAC's fixed
# T = 2 px, LO-MSAC and AC-RANSAC's adaptive threshold, sigma from 0.25 to 3 px on the KITTI-like scenario (30%
# uniform outliers), 100 pair-trials per cell; each raw (refine: none) and motion-refined. magsacpp with
# sigma_max = 3 px (the 10-px maximum threshold of the MAGSAC++ reference code) shows the one knob's sensitivity.
# docs/noise-models.md ("Beyond the paper") has the table; tools/reproduce.py runs it for docs/reproduction.md.
name: beyond_noise
base: ../kitti_like.yaml
seed: 11
trials: 100
axes:
  - key: noise.sigma_px
    values: [0.25, 0.5, 1.0, 2.0, 3.0]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [msac, acransac, magsacpp]
    refine: [none, motion]
  list:
    - {init: msac, lo: true, refine: none, protocol: paper_noise}
    - {init: msac, lo: true, refine: motion, protocol: paper_noise}
    - {init: magsacpp, sigma_max: 3, refine: motion, protocol: paper_noise}
