links:
  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1}
scenarios:
  a:
    torque: {type: table, times: [0, 0, -1], values: [[1], [2, 3]]}
    initial: {q: [1, 2, 3], qd: x}
    damping: {joint: [-1], structural: bogus}
