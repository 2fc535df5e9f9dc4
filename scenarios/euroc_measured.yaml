# Made by noisevo fit-noise (docs/real-data.md):
#   noisevo fit-noise --stereo results/real_noise/euroc_vdiff.csv --temporal results/real_noise/euroc_temporal.csv --base scenarios/euroc_like.yaml --name euroc_measured --note "CSVs: noisevo euroc-stats on ../shared/data/euroc/V1_01_micro, all 95 pairs (scripts/fit_real_noise.sh)" --report results/real_noise/euroc_measured.json --out scenarios/euroc_measured.yaml
# CSVs: noisevo euroc-stats on ../shared/data/euroc/V1_01_micro, all 95 pairs (scripts/fit_real_noise.sh)
# Measured vL - vR (52108 matches): median 0.025 px, robust sd 0.176 +- 0.001, q95 1.092, q99 2.355, beyond 5.0 px 9.12%
# About the row offset: robust sd 0.175, q95 1.083, q99 2.348 px (what the noise below reproduces)
# Families (per-image scale s; largest relative misfit of the three): gaussian_mixture(f=0.117;k=8.89) s=0.109 0.0%; laplace s=0.311 113.6%; gaussian s=0.315 154.4%;
# Row offset: 0.046 px + -0.1067 px per 1000 columns from cx -> right_rotation_deg [pitch, 0, roll]
# Repeated detections (8283 temporal matches): robust sd du 0.040 px, dv 0.033 px (the detector's jitter alone; not in the scenario)
# Robust sd of vL - vR by A-KAZE octave (the scenario has one scale for all): 0: 0.160 (43705) 1: 0.304 (8017) 2: 0.704 (386)
name: euroc_measured
description: noise fitted by noisevo fit-noise to euroc_vdiff.csv and euroc_temporal.csv
seed: 1
rig:
  preset: custom
  f: 436.235
  cx: 364.441
  cy: 256.952
  baseline_m: 0.11008
  width: 752
  height: 480
calibration_bias:
  focal_px: 0
  cx_px: 0
  cy_px: 0
  baseline_m: 0
  k1: 0
  k2: 0
  right_rotation_deg: [0.006082549785355664, 0, 0.006111286770159955]
trajectory:
  type: handheld
  frames: 50
  frame_rate_hz: 20
  speed_mps: 10
  yaw_rate_mean_deg_s: 0
  yaw_rate_amplitude_deg_s: 15
  yaw_period_s: 8
  pitch_jitter_deg: 0.05
  roll_jitter_deg: 0.05
  step_m: 2e-04
  rot_step_deg: 0.01
scene:
  type: random
  points_per_pair: 300
  min_depth_m: 1
  max_depth_m: 8
  depth_distribution: inverse_uniform
  camera_height_m: 1.65
  left_facade_m: 8
  right_facade_m: 8
  facade_height_m: 12
noise:
  distribution: gaussian_mixture
  sigma_px: 0.10874905138885926
  student_t_dof: 3
  mixture_fraction: 0.11687501250294564
  mixture_factor: 8.888790771399364
  radial_gain: 0
  episode_probability: 0
  episode_factor: 4
outliers:
  rate: 0.0931471660520032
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
