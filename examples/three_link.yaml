# A three-link flexible arm, three modes per link; link tip bodies at a folded reference pose
# with the exact first moment (MD) of the distal chain.
name: three-link flexible arm, 3 modes per link
links:
  - {length: 0.6, density: 0.3, rigidity: 4.0, modes: 3, hub_mass: 1.5, hub_inertia: 0.15}
  - {length: 0.5, density: 0.25, rigidity: 2.0, modes: 3, hub_mass: 0.8, hub_inertia: 0.08}
  - {length: 0.4, density: 0.2, rigidity: 1.0, modes: 3, hub_mass: 0.4, hub_inertia: 0.03}
payload: {mass: 0.1, inertia: 0.0005}
boundary_conditions:
  first_moment: exact
  reference_angles: [0.0, 1.5707963267948966, 0.0]
default_scenario: bang_bang
scenarios:
  bang_bang:
    description: bang-bang torques on all three joints with modal damping, CVODE BDF
    torque: {type: bang_bang, amplitude: [0.3, 0.15, 0.05], switch_time: 0.4, stop_time: 0.8}
    damping: {joint: [0.0, 0.0, 0.0], structural: modal_ratio, value: 0.02}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-7, atol: 1.0e-9}
    duration: 2.0
    output_step: 0.002
  free:
    # 1 cm of the first mode (1.7% of the link): with 5 cm the first-order model's B(q)
    # loses positive definiteness within 0.25 s and CVODE stops.
    description: free vibration from a deformed first link
    initial: {q: [0, 1.5707963267948966, 0, 0.01, 0, 0, 0, 0, 0, 0, 0, 0]}
    integrator: {type: cvode, method: adams, rtol: 1.0e-9, atol: 1.0e-11}
    duration: 2.0
    output_step: 0.002
