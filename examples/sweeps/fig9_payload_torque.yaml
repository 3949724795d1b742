# The paper's Fig. 9 manoeuvre over payload mass and torque amplitude (16 cases):
#   flexlink sweep examples/de_luca_siciliano_1991.yaml examples/sweeps/fig9_payload_torque.yaml
scenario: fig9
grid:
  payload.mass: [0.0, 0.05, 0.1, 0.2]
  scenarios.fig9.torque.amplitude: [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.5, 0.5]]
outputs: [peak_tip_deflection, settling_time, final_theta, energy_change, frequencies]
