x: &x [1,1,1,1,1,1,1,1,1,1]
grid:
  payload.mass: [*x, *x, *x, *x, *x, *x, *x, *x, *x, *x]
