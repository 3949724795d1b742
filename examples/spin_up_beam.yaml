# The spin-up beam of Kane, Ryan and Banerjee (J. Guidance, Control, and Dynamics 10(2), 1987):
# a uniform cantilever, 10 m long, rho A = 1.2 kg/m, EI = 14000 N m^2 (E = 7e10 Pa, I = 2e-7 m^4),
# on a hub driven from rest to 6 rad/s in 15 s by
#   theta'' = (Omega / T) (1 - cos(2 pi t / T)),  then at constant rate.
# The nonlinear model carries the centrifugal stiffening that makes this case well behaved;
# change `model` to first_order to see the paper's model on it.
name: spin-up beam (Kane, Ryan and Banerjee 1987)
model: nonlinear
links:
  - {length: 10.0, density: 1.2, rigidity: 14000.0, modes: 4, hub_mass: 1.0, hub_inertia: 1.0}
scenarios:
  spin_up:
    joint_motion: {type: spin_up, rate: [6.0], duration: 15.0}
    integrator: {type: rk4, step: 0.001}
    duration: 30.0
    output_step: 0.01
