# KITTI-like with the real noise of scenarios/kitti_measured.yaml and a calibration bias of realistic size, the
# alternative to kitti_border_bias's stress-test k1 = -0.08 (docs/real-data.md, "A calibration bias of realistic
# size"). Each magnitude and where it comes from:
#   right-camera roll -0.044 deg, pitch 0.024 deg: measured, the row offset of the real KITTI 00 pair
#     (noisevo fit-noise; 0.30 px + 0.77 px per 1000 columns);
#   right-camera yaw 0.01 deg (a 0.13 px disparity offset): not observable from one pair; a bound of the size of the
#     measured roll's quarter, "hundredths of a degree";
#   k1 = -5.7e-4: residual barrel distortion of 0.3 px at the image corners (r = 0.90 in normalised coordinates),
#     the size of a good calibration's reprojection error;
#   focal +0.1% (0.72 px) and baseline +0.2% (1.1 mm): bounds of "a few tenths of a percent".
name: kitti_realistic_bias
description: KITTI-like, real noise, calibration bias of realistic size (measured roll and pitch)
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
  sigma_px: 0.3109
  mixture_fraction: 0.1390
  mixture_factor: 10.08
outliers:
  rate: 0.0593
  weights: {uniform: 1}
