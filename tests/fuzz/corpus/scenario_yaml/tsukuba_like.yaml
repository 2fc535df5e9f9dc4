# New-Tsukuba-like: the 640x480 rig (f = 615, B = 0.10 m), a hand-held camera moving about 1 cm and 0.2 deg per frame
# through a room-sized random scene (1-8 m), Gaussian noise sigma = 0.5 px, 30% outliers. No calibration bias: the
# dataset is rendered, so its calibration is exact.
name: tsukuba_like
description: New Tsukuba rig, small hand-held motion, exact calibration
seed: 1
rig:
  preset: tsukuba
trajectory:
  type: handheld
  frames: 50
  frame_rate_hz: 30
  step_m: 0.01
  rot_step_deg: 0.2
scene:
  type: random
  points_per_pair: 1000
  min_depth_m: 1
  max_depth_m: 8
  depth_distribution: inverse_uniform
noise:
  distribution: gaussian
  sigma_px: 0.5
outliers:
  rate: 0.3
  weights: {uniform: 1}
