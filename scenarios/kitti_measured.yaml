# Made by noisevo fit-noise (docs/real-data.md):
#   noisevo fit-noise --stereo results/real_noise/kitti00_vdiff.csv --base scenarios/kitti_like.yaml --name kitti_measured --note "CSV: noisevo stereo-stats on ../shared/data/kitti/seq00_stereo_pair (scripts/fit_real_noise.sh)" --report results/real_noise/kitti_measured.json --out scenarios/kitti_measured.yaml
# CSV: noisevo stereo-stats on ../shared/data/kitti/seq00_stereo_pair (scripts/fit_real_noise.sh)
# Measured vL - vR (973 matches): median 0.189 px, robust sd 0.584 +- 0.029, q95 2.317, q99 4.373, beyond 5.0 px 9.15%
# About the row offset: robust sd 0.493, q95 2.290, q99 4.330 px (what the noise below reproduces)
# Families (per-image scale s; largest relative misfit of the three): gaussian_mixture(f=0.139;k=10.1) s=0.311 0.0%; laplace s=0.689 68.0%; gaussian s=0.699 100.8%;
# Row offset: 0.299 px + 0.7706 px per 1000 columns from cx -> right_rotation_deg [pitch, 0, roll]
# Robust sd of vL - vR by A-KAZE octave (the scenario has one scale for all): 0: 0.455 (829) 1: 0.835 (141)
name: kitti_measured
description: noise fitted by noisevo fit-noise to kitti00_vdiff.csv
seed: 1
rig:
  preset: custom
  f: 718.856
  cx: 607.1928
  cy: 185.2157
  baseline_m: 0.5371657188644179
  width: 1241
  height: 376
calibration_bias:
  focal_px: 0
  cx_px: 0
  cy_px: 0
  baseline_m: 0
  k1: 0
  k2: 0
  right_rotation_deg: [0.023864940513451855, 0, -0.04414953422198295]
trajectory:
  type: car
  frames: 50
  frame_rate_hz: 10
  speed_mps: 10
  yaw_rate_mean_deg_s: 0
  yaw_rate_amplitude_deg_s: 15
  yaw_period_s: 8
  pitch_jitter_deg: 0.05
  roll_jitter_deg: 0.05
  step_m: 0.01
  rot_step_deg: 0.2
scene:
  type: street
  points_per_pair: 1000
  min_depth_m: 2
  max_depth_m: 60
  depth_distribution: inverse_uniform
  camera_height_m: 1.65
  left_facade_m: 8
  right_facade_m: 8
  facade_height_m: 12
noise:
  distribution: gaussian_mixture
  sigma_px: 0.3108357769384548
  student_t_dof: 3
  mixture_fraction: 0.1391470312305025
  mixture_factor: 10.050215754271902
  radial_gain: 0
  episode_probability: 0
  episode_factor: 4
outliers:
  rate: 0.05931019944452691
  weights:
    uniform: 1
    near_miss: 0
    wrong_disparity: 0
    cluster: 0
  near_miss_px: [2, 6]
  wrong_disparity_px: [2, 20]
  cluster_translation_m: [0.5, 0, 1]
  cluster_rotation_deg: 2
  cluster_radius_px: 80
