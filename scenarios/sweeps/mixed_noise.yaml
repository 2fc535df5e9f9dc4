# BA + inlier noise where its model holds: scenarios/mixed_noise.yaml (anisotropic, correlated, 25% of the
# measurements at 5x), 200 pair-trials. AC-RANSAC and MSAC initialisations, each refined by motion-only, BA and
# BA + inlier noise. docs/refinement.md ("Measured: efficiency and mixed noise") has the table and the command.
name: mixed_noise
base: ../mixed_noise.yaml
seed: 7
trials: 200
configurations:
  grid:
    residual_noise: [isotropic]  # the paper's model (the default is auto)
    init: [acransac, msac]
    refine: [motion, ba, ba_noise]
  list:
    - {name: "acransac/ba_noise(nu=fit)", init: acransac, refine: ba_noise, noise_dof: 0, residual_noise: isotropic}
