# Efficiency against the Cramer-Rao bound of each distribution's own Fisher information: the KITTI-like scenario
# (30% uniform outliers) with Gaussian (sigma 0.5 px), Laplace and Student-t (nu = 3) inlier noise of the same
# scale, 200 pair-trials per cell; every sampling initialiser with motion-only, BA and BA + inlier noise.
# docs/refinement.md ("Measured: efficiency and mixed noise") has the table and the command.
name: efficiency
base: ../kitti_like.yaml
seed: 7
trials: 200
axes:
  - key: noise.distribution
    values: [gaussian, laplace, student_t]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [ransac, msac, mlesac, amlesac, acransac]
    refine: [motion, ba, ba_noise]
  list:
    - {name: "acransac/ba_noise(nu=fit)", init: acransac, refine: ba_noise, noise_dof: 0, protocol: paper_noise}
    - {name: "msac/ba_noise(nu=fit)", init: msac, refine: ba_noise, noise_dof: 0, protocol: paper_noise}
