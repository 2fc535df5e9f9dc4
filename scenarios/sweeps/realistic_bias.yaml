# How large a calibration bias the border effect needs: kitti_realistic_bias (real noise, measured roll and pitch)
# with its residual distortion k1 grown from the realistic -5.7e-4 (0.3 px at the corners) to kitti_border_bias's
# -0.08 (about 40 px); BA against motion-only, and the LIBVISO2 weights, at each size (docs/real-data.md).
name: realistic_bias
base: ../kitti_realistic_bias.yaml
seed: 5
trials: 40
axes:
  - key: calibration_bias.k1
    values: [0.0, -0.00057, -0.005, -0.01, -0.02, -0.04, -0.08]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [msac, acransac]
    refine: [motion, ba]
    weights: [none, viso2]
  list:
    - {init: viso2, refine: none, weights: viso2, protocol: paper_noise}
    - {init: viso2, refine: none, weights: none, protocol: paper_noise}
