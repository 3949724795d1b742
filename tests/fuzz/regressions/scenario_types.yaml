links:
  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1}
scenarios:
  [x]: {}
  ? {y: 1}
  : {}
