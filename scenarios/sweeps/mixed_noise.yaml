# BA + inlier noise where its model holds: scenarios/mixed_noise.yaml (anisotropic, correlated, 25% of the
# measurements at 5x), 200 pair-trials. AC-RANSAC and MSAC initialisations, each refined by motion-only, BA and
# BA + inlier noise. docs/refinement.md ("Measured: efficiency and mixed noise") has the table and the command.
name: mixed_noise
base: ../mixed_noise.yaml
seed: 7
trials: 200
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [acransac, msac]
    refine: [motion, ba, ba_noise]
  list:
    - {name: "acransac/ba_noise(nu=fit)", init: acransac, refine: ba_noise, noise_dof: 0, protocol: paper_noise}
