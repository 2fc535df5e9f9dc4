# Throughput of the sweep runner on the residual's propagated noise model (issue 25): adaptive LO-MSAC +
# motion-only refinement at N = 1000, 400 pair-trials (docs/performance.md). The paper's fixed-budget protocol is
# throughput.yaml.
name: throughput_adaptive
base: ../kitti_like.yaml
seed: 1
trials: 400
configurations:
  list:
    - {init: msac, refine: motion, adaptive: true, lo: true, residual_noise: propagated}
