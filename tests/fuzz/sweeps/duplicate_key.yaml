grid:
  payload.mass: [0.1]
grid:
  payload.mass: [0.2]
