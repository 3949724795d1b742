grid:
  payload.mass: [0.1]
---
runs: [{}]
