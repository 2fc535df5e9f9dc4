# The calibrated KITTI-like scene of the reproduction (docs/reproduction.md): everything measured that can be, the
# rest stated.
#   noise: what the twin of the real KITTI 06 frames fitted (noisevo twin, docs/real-sequences.md#the-twin): a
#     gaussian_mixture of s 0.103 px at the centre, 10% of the measurements at 6x, growing toward the corners
#     (radial gain 3.3). It replaces the mixture fitted to vL - vR of the KITTI 00 pair (scenarios/kitti_measured.yaml:
#     s 0.311 px, 13.9% at 10.1x), which is every mutual stereo match's spread, not that of the rows the estimators see;
#   calibration bias: the realistic one of scenarios/kitti_realistic_bias.yaml (measured right-camera roll and pitch,
#     bounds for yaw, k1, focal and baseline), and the border disparity error the real 06 rows measure, 1.38 px
#     [1.31, 1.44] (noisevo twin's physical calibration, each pair's motion free: 1.46 and 1.31 px on its halves; a
#     right-camera yaw of 0.15 deg with its constant part in the principal point; docs/real-sequences.md#the-physical-
#     calibration). It was 1.0 px, the step-ratio grid's fit. 01, of another calibration day, measures 2.8 px. The
#     baseline error is the twin's step scale under that border term (0.994 against 06's ground truth: +3.0 mm),
#     in place of the realistic bias's bound (+1.07 mm): the rows cannot see a scale, and without it the border
#     term's longer steps are not taken back;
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
  baseline_m: 0.0030
  k1: -0.00057
  right_rotation_deg: [0.0239, 0.01, -0.0442]
  border_disparity_px: 1.38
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
