# The paper's two-link geometry in a vertical plane (y up), stiffened to EI = 50 N m^2: held
# horizontal, link 1's tip sags 1.2 cm (2.4% of its length) under the arm's weight; with
# EI = 1 it would sag 0.60 m, far outside the first-order model's range. Coordinates q = (theta1, theta2, delta1_1, delta1_2,
# delta2_1, delta2_2); theta1 = 0 is horizontal.
name: vertical two-link flexible arm (paper geometry, EI = 50)
links:
  - {length: 0.5, density: 0.2, rigidity: 50.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
  - {length: 0.5, density: 0.2, rigidity: 50.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
payload: {mass: 0.1, inertia: 0.0005}
gravity: [0.0, -9.81]        # m/s^2 in the base frame
default_scenario: release
scenarios:
  release:
    description: released at rest from the horizontal, undamped; energy (with U_g) is conserved
    integrator: {type: cvode, method: adams, rtol: 1.0e-10, atol: 1.0e-12}
    duration: 2.0
    output_step: 0.002
  damped_swing:
    description: released from the horizontal with joint friction and 2% modal damping
    damping: {joint: [0.2, 0.05], structural: modal_ratio, value: 0.02}
    integrator: {type: rk4, step: 0.0005}
    duration: 5.0
    output_step: 0.002
