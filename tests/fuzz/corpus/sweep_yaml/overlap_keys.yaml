trials: 1
overrides:
  noise: {sigma_px: 1}
  trajectory.frames: 3
axes:
  - {key: noise.sigma_px, values: [1, 2]}
configurations: {list: [{init: msac}]}
