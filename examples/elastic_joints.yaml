# The arm of De Luca & Siciliano (1991), Sec. VII, driven through elastic gears: every joint has
# a motor behind a torsional spring (docs/models.md "Elastic joints and motors").
# State x = (theta1, theta2, delta1_1, delta1_2, delta2_1, delta2_2, theta_m1, theta_m2); the
# inputs u are the motor torques; the motor angle theta_m,i is r_i times the gear's output.
#
# The values, scaled to this small arm (0.5 m links, EI = 1 N m^2, first clamped link mode
# near 1 Hz) so that the gear sets a resonance next to the links', as harmonic drives do on
# lightweight arms:
# - gear_ratio 50, the low end of harmonic-drive ratios (50..160);
# - motor_inertia 2e-5 kg m^2, a rotor of a small servo motor; reflected r^2 J_m = 0.05 kg m^2,
#   half the hub's 0.1: on real lightweight arms the reflected rotor is of the link side's order;
# - stiffness 50 N m/rad: the motor against the locked link turns at sqrt(k / r^2 J_m) =
#   31.6 rad/s (5.0 Hz), the joint's twist under the paper's 0.2 N m is 4 mrad;
# - damping 0.05 N m s/rad (a damping ratio near 0.02 of that resonance, light as in gears)
#   and a little viscous and Coulomb friction at the motor (1e-5 N m s/rad; 2e-4 N m, 1% of the
#   peak motor torque 0.004 N m of Fig. 9, smoothed over 0.5 rad/s).
name: De Luca & Siciliano 1991 arm with elastic joints
links:
  - length: 0.5
    density: 0.2
    rigidity: 1.0
    modes: 2
    hub_mass: 1.0
    hub_inertia: 0.1
    joint: &gear
      stiffness: 50.0
      damping: 0.05
      motor_inertia: 2.0e-5
      gear_ratio: 50
      friction: {viscous: 1.0e-5, coulomb: 2.0e-4, smoothing: 0.5}
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1,
     joint: *gear}
payload: {mass: 0.1, inertia: 0.0005}
rotor_coupling: complete    # or reduced: the rotor's coupling with link 1's rotation neglected
default_scenario: fig9
scenarios:
  fig9:
    description: the paper's Fig. 9 through the gears, 0.2 N m at the joints (0.004 N m at the motors, r = 50)
    torque: {type: bang_bang, amplitude: [0.004, 0.004], switch_time: 0.5, stop_time: 1.0}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-8, atol: 1.0e-10}
    duration: 2.0
    output_step: 0.001
  motor_pd:
    description: PD on the motor angles to theta = (0.5, -0.3) rad (gains at the joints, referred through the gears)
    controller: {type: pd, target: [0.5, -0.3], kp: [0.4, 0.2], kd: [0.3, 0.1]}
    damping: {structural: sqrt_stiffness, value: 0.1}
    integrator: {type: cvode, method: bdf, rtol: 1.0e-8, atol: 1.0e-10}
    duration: 10.0
    output_step: 0.01
