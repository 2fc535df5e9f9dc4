# The calibrated KITTI-like scene of the reproduction (docs/reproduction.md): everything measured that can be, the
# rest stated.
#   noise: what the twin of the real KITTI 06 frames fitted (noisevo twin, docs/real-sequences.md#the-twin): a
#     gaussian_mixture of s 0.103 px at the centre, 10% of the measurements at 6x, growing toward the corners
#     (radial gain 3.3). It replaces the mixture fitted to vL - vR of the KITTI 00 pair (scenarios/kitti_measured.yaml:
#     s 0.311 px, 13.9% at 10.1x), which is every mutual stereo match's spread, not that of the rows the estimators see;
#   calibration bias: the realistic one of scenarios/kitti_realistic_bias.yaml (measured right-camera roll and pitch,
#     bounds for yaw, k1, focal and baseline), and the twin's border disparity error of 1.0 px (06's fit; 01, from
#     another calibration day, needs 3 px): what the real frames' border effect and the LIBVISO2 weights' gain need;
#   tracks: consecutive pairs share features, mean length 5.2 frames (A-KAZE on real KITTI 07, tests/reference/opencv_tracks.py);
#   outliers: 30%, uniform and near misses (repeated texture) 2:1, and a vehicle driving with the camera. The 5.9% of
#     kitti_measured is the stereo matches' gross share only; temporal matching adds its own (9% on rendered frames,
#     docs/real-data.md), and the paper's initialisers are compared where outliers matter. The rate is one of the
#     factors of the sensitivity study (docs/reproduction.md, section 8).
name: kitti_calibrated
description: KITTI-like, the real frames' noise and border disparity error (noisevo twin), realistic calibration bias, feature tracks, 30% outliers
seed: 1
rig:
  preset: kitti
calibration_bias:
  focal_px: 0.72
  baseline_m: 0.00107
  k1: -0.00057
  right_rotation_deg: [0.0239, 0.01, -0.0442]
  border_disparity_px: 1.0
trajectory:
  type: car
  frames: 400
  speed_mps: 10
  yaw_rate_amplitude_deg_s: 15
scene:
  type: street
noise:
  distribution: gaussian_mixture
  sigma_px: 0.103
  mixture_fraction: 0.1
  mixture_factor: 6
  radial_gain: 3.3
outliers:
  rate: 0.3
  weights: {uniform: 2, near_miss: 1, cluster: 1}
  cluster_translation_m: [0, 0, 1]
  cluster_rotation_deg: 0
  cluster_radius_px: 120
tracks:
  mean_length: 5.2
