# The calibrated KITTI-like scene of the reproduction (docs/reproduction.md): everything measured that can be, the
# rest stated.
#   noise: the gaussian_mixture that noisevo fit-noise fitted to the real KITTI 00 pair (scenarios/kitti_measured.yaml:
#     s 0.311 px, 13.9% of the measurements at 10.1x);
#   calibration bias: the realistic one of scenarios/kitti_realistic_bias.yaml (measured right-camera roll and pitch,
#     bounds for yaw, k1, focal and baseline);
#   tracks: consecutive pairs share features, mean length 5.2 frames (A-KAZE on real KITTI 07, tools/measure_tracks.py);
#   outliers: 30%, uniform and near misses (repeated texture) 2:1, and a vehicle driving with the camera. The 5.9% of
#     kitti_measured is the stereo matches' gross share only; temporal matching adds its own (9% on rendered frames,
#     docs/real-data.md), and the paper's initialisers are compared where outliers matter. The rate is one of the
#     factors of the sensitivity study (docs/reproduction.md, section 8).
name: kitti_calibrated
description: KITTI-like, measured noise, realistic calibration bias, feature tracks, 30% outliers
seed: 1
rig:
  preset: kitti
calibration_bias:
  focal_px: 0.72
  baseline_m: 0.00107
  k1: -0.00057
  right_rotation_deg: [0.0239, 0.01, -0.0442]
trajectory:
  type: car
  frames: 400
  speed_mps: 10
  yaw_rate_amplitude_deg_s: 15
scene:
  type: street
noise:
  distribution: gaussian_mixture
  sigma_px: 0.3109
  mixture_fraction: 0.1390
  mixture_factor: 10.08
outliers:
  rate: 0.3
  weights: {uniform: 2, near_miss: 1, cluster: 1}
  cluster_translation_m: [0, 0, 1]
  cluster_rotation_deg: 0
  cluster_radius_px: 120
tracks:
  mean_length: 5.2
