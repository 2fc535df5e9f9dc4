name: bad
noise:
  sigma_px: -1
