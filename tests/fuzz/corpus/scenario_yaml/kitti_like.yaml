# KITTI-like: the KITTI 00-02 rig, a car driving a street at 10 m/s (1 m per frame at 10 Hz, up to ~2 deg/frame of
# yaw), 1000 putative correspondences per pair, Gaussian inlier noise sigma = 0.5 px and 30% uniform outliers.
# Every key is documented in docs/scenarios.md.
name: kitti_like
description: KITTI-sized rig and car motion through a street, Gaussian noise, 30% uniform outliers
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
  distribution: gaussian
  sigma_px: 0.5
outliers:
  rate: 0.3
  weights: {uniform: 1}
