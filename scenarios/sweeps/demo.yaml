# The main job (noisevo demo): the paper's noise models on the default KITTI-like scenario at two noise levels.
# 50 pair-trials per cell; every configuration sees the same pairs and the same minimal samples. About a minute on 2 cores.
name: demo
description: initialisers and refinements of the paper on the embedded kitti_like scenario, sigma 0.5 and 1 px
seed: 1
trials: 50
axes:
  - key: noise.sigma_px
    values: [0.5, 1.0]
configurations:
  list:
    - {init: ransac, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 2.79, refine: motion, protocol: paper_noise}
    - {init: msac, refine: motion, protocol: paper_noise}
    - {init: mlesac, refine: motion, protocol: paper_noise}
    - {init: amlesac, refine: motion, protocol: paper_noise}
    - {init: acransac, refine: motion, protocol: paper_noise}
    - {init: erode, refine: motion, protocol: paper_noise}
    - {init: msac, refine: ba, protocol: paper_noise}
    - {init: acransac, refine: ba, protocol: paper_noise}
    - {init: viso2, refine: none, protocol: paper_noise}
