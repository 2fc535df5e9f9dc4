# The RANSAC/MSAC threshold T from 0.5 to 8 px at sigma = 0.5 and 1 px; AC-RANSAC (which finds its own threshold) and
# MLESAC beside them for reference.
name: threshold
base: ../kitti_like.yaml
seed: 1
trials: 30
axes:
  - key: noise.sigma_px
    values: [0.5, 1.0]
configurations:
  list:
    - {init: ransac, threshold: 0.5, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 1.0, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 2.0, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 2.79, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 4.0, refine: motion, protocol: paper_noise}
    - {init: ransac, threshold: 8.0, refine: motion, protocol: paper_noise}
    - {init: msac, threshold: 0.5, refine: motion, protocol: paper_noise}
    - {init: msac, threshold: 1.0, refine: motion, protocol: paper_noise}
    - {init: msac, threshold: 2.0, refine: motion, protocol: paper_noise}
    - {init: msac, threshold: 2.79, refine: motion, protocol: paper_noise}
    - {init: msac, threshold: 4.0, refine: motion, protocol: paper_noise}
    - {init: msac, threshold: 8.0, refine: motion, protocol: paper_noise}
    - {init: acransac, refine: motion, protocol: paper_noise}
    - {init: mlesac, refine: motion, protocol: paper_noise}
