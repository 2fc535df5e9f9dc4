# BA + inlier noise with outliers left inside the inlier set (issue 10: "no worse than BA"). kitti_like (Gaussian
# 0.5 px) whose outliers are all near misses of 2-4 px in both images (repeated texture: residuals of 2-5.7 px), at
# 10% and 20% of the rows, and an initialiser threshold of T = 6 px that keeps them: the inlier set holds about 5% and
# 10% outliers (the precision column of summary.csv says how many). BA is least squares on that set; BA + inlier
# noise's Cauchy with full Sigma is itself robust to them. docs/refinement.md has the table and the command.
name: contaminated_inliers
base: ../kitti_like.yaml
seed: 9
trials: 200
overrides:
  outliers.weights: {near_miss: 1}
  outliers.near_miss_px: [2, 4]
axes:
  - key: outliers.rate
    values: [0.1, 0.2]
configurations:
  grid:
    protocol: [paper_noise]  # the paper's noise model (docs/command-line.md#protocols)
    init: [ransac, msac]
    threshold: [6]
    refine: [ba, ba_noise]
