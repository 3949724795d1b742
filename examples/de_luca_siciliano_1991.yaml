# The two-link flexible arm of De Luca & Siciliano (1991), Sec. VII, nominal payload,
# two assumed modes per link. Coordinates q = (theta1, theta2, delta1_1, delta1_2, delta2_1, delta2_2).
name: De Luca & Siciliano 1991, Sec. VII (nominal payload)
links:
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
payload: {mass: 0.1, inertia: 0.0005}
boundary_conditions:
  first_moment: zero          # the paper's choice, (MD)_1 = 0 (eq. 28 at theta2 = +-pi/2)
default_scenario: fig9
scenarios:
  fig5:
    description: extended arm, link 2 deformed, free evolution
    initial: {q: [0, 0, 0, 0, 0.1, 0.002]}
    integrator: {type: rk4, step: 0.001}
    duration: 2.0
    output_step: 0.001
  fig6:
    description: link 2 at a right angle, link 1 deformed, free evolution
    initial: {q: [0, 1.5707963267948966, 0.1, 0.002, 0, 0]}
    integrator: {type: rk4, step: 0.001}
    duration: 2.0
    output_step: 0.001
  fig7:
    description: as fig5 with structural damping D_i = 0.1 sqrt(K_i)
    initial: {q: [0, 0, 0, 0, 0.1, 0.002]}
    damping: {structural: sqrt_stiffness, value: 0.1}
    integrator: {type: rk4, step: 0.001}
    duration: 2.0
    output_step: 0.001
  fig8:
    description: as fig6 with structural damping D_i = 0.1 sqrt(K_i)
    initial: {q: [0, 1.5707963267948966, 0.1, 0.002, 0, 0]}
    damping: {structural: sqrt_stiffness, value: 0.1}
    integrator: {type: rk4, step: 0.001}
    duration: 2.0
    output_step: 0.001
  fig9:
    description: symmetric bang-bang torque of 0.2 N m at both joints (switch at 0.5 s, off at 1 s)
    torque: {type: bang_bang, amplitude: [0.2, 0.2], switch_time: 0.5, stop_time: 1.0}
    integrator: {type: rk4, step: 0.001}
    duration: 2.0
    output_step: 0.001
  fig10:
    description: as fig9 with structural damping D_i = 0.1 sqrt(K_i)
    torque: {type: bang_bang, amplitude: [0.2, 0.2], switch_time: 0.5, stop_time: 1.0}
    damping: {structural: sqrt_stiffness, value: 0.1}
    integrator: {type: rk4, step: 0.001}
    duration: 2.0
    output_step: 0.001
