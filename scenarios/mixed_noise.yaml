# Mixed-scale anisotropic noise (the case where BA + inlier noise's model is the true one): the KITTI-like rig,
# car and street; inlier noise with sigma_u = 0.3 px, sigma_v = 0.6 px, uL and uR correlated 0.5, and 25% of the
# measurements at 5x that scale (a detector's coarse octaves); 20% uniform outliers.
# Every key is documented in docs/scenarios.md; the sweep scenarios/sweeps/mixed_noise.yaml runs it.
name: mixed_noise
description: KITTI-like, anisotropic Gaussian-mixture inlier noise (25% at 5x), 20% uniform outliers
seed: 1
rig:
  preset: kitti
trajectory:
  type: car
  frames: 50
  frame_rate_hz: 10
  speed_mps: 10
  yaw_rate_amplitude_deg_s: 15
  yaw_period_s: 8
scene:
  type: street
  points_per_pair: 1000
  min_depth_m: 2
  max_depth_m: 60
noise:
  distribution: gaussian_mixture
  covariance_px2: [[0.09, 0.045, 0.0], [0.045, 0.09, 0.0], [0.0, 0.0, 0.36]]
  mixture_fraction: 0.25
  mixture_factor: 5
outliers:
  rate: 0.2
  weights: {uniform: 1}
