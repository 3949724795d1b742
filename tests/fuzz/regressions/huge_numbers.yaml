links:
  - {length: 1e308, density: 1e308, rigidity: 1e308, modes: 1e308, hub_mass: -1e308}
payload: {mass: .nan, inertia: .inf}
gravity: [1e400, -1e400]
scenarios:
  a: {duration: 1e308, output_step: 1e-308, integrator: {type: rk4, step: 5e-324}}
