# The residual's propagated noise model against the paper's isotropic one (issue 25; docs/refinement.md#residual-noise):
# every scorer + motion-only refinement, and MSAC + BA for reference, at kitti_like's sigma = 0.5 px and 30% outliers,
# N = 1000, 200 pairs. Each configuration gives its model explicitly (the default is auto).
name: residual_noise
base: ../kitti_like.yaml
seed: 1
trials: 200
configurations:
  grid:
    init: [ransac, msac, mlesac, amlesac, acransac, magsacpp]
    refine: [motion]
    residual_noise: [isotropic, propagated]
    adaptive: [false]  # the paper's fixed 1000 hypotheses (the default stops adaptively)
  list:
    - {init: msac, lo: true, adaptive: true, refine: motion, protocol: paper_noise}
    - {init: msac, lo: true, adaptive: true, refine: motion, residual_noise: propagated}
    - {init: msac, refine: ba, protocol: paper_noise}
    - {init: msac, refine: ba, residual_noise: propagated, adaptive: false}
