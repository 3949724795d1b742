# A one-link flexible arm with a tip payload (the classical slewing beam), three modes.
name: one-link flexible arm
links:
  - {length: 1.0, density: 0.5, rigidity: 5.0, modes: 3, hub_mass: 0.0, hub_inertia: 0.2}
payload: {mass: 0.2, inertia: 0.001}
default_scenario: sine
scenarios:
  sine:
    description: sinusoidal joint torque, CVODE BDF
    torque: {type: sinusoid, amplitude: [0.1], frequency: 0.5, phase: 0.0}
    damping: {joint: [0.01], structural: modal_ratio, value: 0.02}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-8, atol: 1.0e-10}
    duration: 4.0
    output_step: 0.002
  step:
    description: torque table (rest-to-rest push)
    torque:
      type: table
      times: [0.0, 0.3, 0.6]
      values: [[0.2], [-0.2], [0.0]]
    integrator: {type: rk4, step: 0.0005}
    duration: 3.0
    output_step: 0.001
