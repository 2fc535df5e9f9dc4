# Beyond the paper, outlier rate: how many samples and how much time adaptive termination needs (confidence
# 0.999, at most 1000 samples) with uniform sampling and the standard rule, the exact rule, SPRT, PROSAC (ranked
# by the simulated descriptor distance, match_distance: the front end's measured Hamming distances), PROSAC +
# SPRT, LO-MSAC and MAGSAC++; outlier rate 0 to 80% on the KITTI-like scenario (sigma 0.5 px), 100 pair-trials
# per cell, every configuration refined motion-only. Run it with --threads 1 for the timings.
name: beyond_outliers
base: ../kitti_like.yaml
overrides:
  match_distance: {enabled: true}
seed: 12
trials: 100
axes:
  - key: outliers.rate
    values: [0.0, 0.2, 0.4, 0.5, 0.6, 0.8]
configurations:
  list:
    - {init: msac, adaptive: true, refine: motion, protocol: paper_noise}
    - {init: msac, adaptive: true, stopping: exact, refine: motion, protocol: paper_noise}
    - {init: msac, adaptive: true, sprt: true, refine: motion, protocol: paper_noise}
    - {init: msac, adaptive: true, sampling: prosac, refine: motion, protocol: paper_noise}
    - {init: msac, adaptive: true, sampling: prosac, sprt: true, refine: motion, protocol: paper_noise}
    - {init: msac, adaptive: true, lo: true, refine: motion, protocol: paper_noise}
    - {init: magsacpp, adaptive: true, refine: motion, protocol: paper_noise}
    - {init: msac, refine: motion, protocol: paper_noise}
