# KITTI-like with a calibration bias: the images still hold radial distortion the nominal calibration does not model
# (k1 = -0.08, barrel) and the right camera is yawed by 0.02 deg (a rectification error). Under the true motion the
# inlier reprojection errors then grow toward the left and right image borders (about 2.7x the centre's), the effect
# the paper finds on KITTI. The estimators are given the nominal (unbiased) calibration, as on KITTI.
name: kitti_border_bias
description: KITTI-like with residual radial distortion and a rectification error (the border bias)
seed: 1
rig:
  preset: kitti
calibration_bias:
  k1: -0.08
  right_rotation_deg: [0, 0.02, 0]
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
  distribution: gaussian
  sigma_px: 0.5
outliers:
  rate: 0.3
  weights: {uniform: 1}
