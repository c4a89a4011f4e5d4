coarse:
  blur_px: 2
restarts: {count: 3}
error.weights.range: 2
