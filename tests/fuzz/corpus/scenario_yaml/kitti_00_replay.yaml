# The real trajectory of KITTI Odometry sequence 00 (its first 200 frames) through a synthetic street scene.
# The poses file path is relative to this file: ../../shared/data/kitti/poses/00.txt.
name: kitti_00_replay
description: KITTI sequence 00 ground-truth motion, synthetic street, Gaussian noise, 30% outliers
seed: 1
rig:
  preset: kitti
trajectory:
  type: replay
  poses_file: ../../shared/data/kitti/poses/00.txt
  first_frame: 0
  last_frame: 199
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
