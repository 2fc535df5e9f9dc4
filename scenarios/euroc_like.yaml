# EuRoC-like: the rectified rig of EuRoC MAV's VI-Sensor as noisevo euroc-stats rectifies V1_01 (752x480, f = 436.2 px,
# B = 0.110 m: OpenCV stereoRectify of the dataset's sensor.yaml, zero disparity at infinity, alpha 0), a rig that
# barely moves (0.2 mm and 0.01 deg per frame at 20 Hz: what an OpenCV PnP check measures between most consecutive
# pairs of ../shared/data/euroc/V1_01_micro) in a room-sized random scene (1-8 m), 300 rows a pair (about what
# the front end keeps after bucketing). The noise here is a placeholder: scenarios/euroc_measured.yaml is this
# scenario with the noise fitted to the real pairs by noisevo fit-noise.
name: euroc_like
description: EuRoC VI-Sensor rectified rig, nearly static, room-sized scene
seed: 1
rig:
  preset: custom
  f: 436.235
  cx: 364.441
  cy: 256.952
  baseline_m: 0.11008
  width: 752
  height: 480
trajectory:
  type: handheld
  frames: 50
  frame_rate_hz: 20
  step_m: 0.0002
  rot_step_deg: 0.01
scene:
  type: random
  points_per_pair: 300
  min_depth_m: 1
  max_depth_m: 8
  depth_distribution: inverse_uniform
noise:
  distribution: gaussian
  sigma_px: 0.15
outliers:
  rate: 0.1
  weights: {uniform: 1}
