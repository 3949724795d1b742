# The paper's Fig. 9 manoeuvre over payload mass and torque amplitude, under both models
# (2 x 4 x 4 = 32 cases; the first-order model stops on the larger loads, the nonlinear one runs
# them all):
#   flexlink sweep examples/de_luca_siciliano_1991.yaml examples/sweeps/fig9_payload_torque.yaml
scenario: fig9
grid:
  payload.mass: [0.0, 0.05, 0.1, 0.2]
  scenarios.fig9.torque.amplitude: [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.5, 0.5]]
runs:
  - {model: first_order}
  - {model: nonlinear}
outputs: [peak_tip_deflection, settling_time, final_theta, energy_change, frequencies]
