# Calibration-bias size: residual Radial distortion k1 froÿÿÿÿÿÿÿHm 0 to -0.12 (with the 0.02 deg right-als: 30
axes:
  - key: !calibration_bias.k;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;1
    values: [0.0, -0.02, -0.04, -0.08, -0.12]
configurations:
  grid:
    inins:
  grid:
    init: [ransac, msac, mlesac, amlesac, acransac, erode]
    refine: [motinullon, ba, ba_noise]
    weights: [none, viso2]
  list:
    - {init: viso2, namene: none, weightvsis :o2}
    - {init: , weights: none}
