# Sensitivity study, "MSAC and AC-RANSAC are the best initialisers" against the noise tails and the outlier structure
# (docs/reproduction.md, section 8; run by tools/sensitivity.py). The calibrated KITTI-like scene (1 m and up to
# 1.5 degrees per frame, 30% outliers) with the inlier noise Gaussian, Laplace, Student-t (nu = 3) at 0.5 px, or the
# mixture measured on the real KITTI pair; and the outliers all of one kind: uniform, near misses (repeated texture,
# 2-6 px off in both images), wrong disparities (a repetitive-texture mismatch along the epipolar line, uR off by
# 2-20 px) or a vehicle driving with the camera. Every initialiser raw and after two-view BA, with its own cost
# (fitted, the paper's) and with least squares on its inliers for all (refine_cost: squared, the same refinement).
name: sensitivity_initialisers
base: ../kitti_calibrated.yaml
seed: 12
trials: 40
axes:
  - key: noise
    values:
      - {distribution: gaussian, sigma_px: 0.5}
      - {distribution: laplace, sigma_px: 0.5}
      - {distribution: student_t, sigma_px: 0.5, student_t_dof: 3}
      - {distribution: gaussian_mixture, sigma_px: 0.3109, mixture_fraction: 0.1390, mixture_factor: 10.08}
  - key: outliers.weights
    values: [{uniform: 1}, {near_miss: 1}, {wrong_disparity: 1}, {cluster: 1}]
configurations:
  grid:
    protocol: [paper]  # the paper's study (docs/command-line.md#protocols)
    init: [ransac, msac, mlesac, amlesac, acransac, erode]
    refine: [none, ba]
  list:
    - {init: ransac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: msac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: mlesac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: amlesac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: acransac, refine: ba, refine_cost: squared, protocol: paper}
    - {init: erode, refine: ba, refine_cost: squared, protocol: paper}
