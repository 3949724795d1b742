# The paper's two-link arm under the nonlinear model (docs/models.md): exact end rotations,
# axial foreshortening and the full kinetic energy, valid for large deflections. Four modes per
# link; the first-order model (model: first_order) stops on fig9 with these modes because its
# B(q) loses positive definiteness.
name: De Luca & Siciliano 1991 arm, nonlinear model, 4 modes per link
model: nonlinear
links:
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 4, hub_mass: 1.0, hub_inertia: 0.1}
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 4, hub_mass: 1.0, hub_inertia: 0.1}
payload: {mass: 0.1, inertia: 0.0005}
default_scenario: fig9
scenarios:
  fig9:
    description: the paper's bang-bang 0.2 N m at both joints (switch at 0.5 s, off at 1 s)
    torque: {type: bang_bang, amplitude: [0.2, 0.2], switch_time: 0.5, stop_time: 1.0}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-8, atol: 1.0e-10}
    duration: 2.0
    output_step: 0.01
  fig9_1Nm:
    description: five times the paper's torque; link-1 tip deflections of about 0.36 m
    torque: {type: bang_bang, amplitude: [1.0, 1.0], switch_time: 0.5, stop_time: 1.0}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-8, atol: 1.0e-10}
    duration: 2.0
    output_step: 0.01
  move:
    description: prescribed rest-to-rest joint motion (cycloidal, 1 s); the CSV's u columns are the torques that realise it
    joint_motion: {type: rest_to_rest, start: [0, 0], amplitude: [1.0, -0.5], duration: 1.0}
    integrator: {type: rk4, step: 0.0005}
    duration: 1.5
    output_step: 0.01
  move_cvode:
    description: the same motion under CVODE (error-controlled deflections)
    joint_motion: {type: rest_to_rest, start: [0, 0], amplitude: [1.0, -0.5], duration: 1.0}
    integrator: {type: cvode, rtol: 1.0e-9, atol: 1.0e-11}
    duration: 1.5
    output_step: 0.01
  move_table:
    description: a minimum-jerk move from a table of joint samples (quintic Hermite between rows)
    joint_motion:
      type: table
      times: [0.0, 0.5, 1.0]
      positions: [[0, 0], [0.5, -0.25], [1.0, -0.5]]
      rates: [[0, 0], [1.875, -0.9375], [0, 0]]
      accelerations: [[0, 0], [0, 0], [0, 0]]
    integrator: {type: rk4, step: 0.0005}
    duration: 1.0
    output_step: 0.01
