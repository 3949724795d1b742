# The paper's two-link arm under the geometrically exact model (docs/models.md): each link an
# inextensible rod described by its rotation field, valid at any deflection. Four modes per
# link: Fig. 9 at 0.2 N m is within 3e-5 rad and 0.02 mm of 6 modes; at 1.0 N m take 6 or 8
# (--set 'links[0].modes=8' --set 'links[1].modes=8'; 4 -> 6 moves theta1 by 7e-3 rad, 6 -> 8
# by 3e-4 rad at 1 s). The same file with `model: nonlinear` or `model: first_order` runs the
# other two models.
name: De Luca & Siciliano 1991 arm, geometrically exact model, 4 modes per link
model: geometrically_exact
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
    description: five times the paper's torque; link slopes beyond 1 rad
    torque: {type: bang_bang, amplitude: [1.0, 1.0], switch_time: 0.5, stop_time: 1.0}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-8, atol: 1.0e-10}
    duration: 2.0
    output_step: 0.01
