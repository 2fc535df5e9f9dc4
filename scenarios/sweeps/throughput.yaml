# Throughput of the sweep runner: MSAC + motion-only at N = 1000, 400 pair-trials (docs/performance.md).
name: throughput
base: ../kitti_like.yaml
seed: 1
trials: 400
configurations:
  list:
    - {init: msac, refine: motion, protocol: paper_noise}
