"""Torque tables from CSV files (hold and linear) and the scenario controller blocks."""
import numpy as np
import pytest

import flexlink
from conftest import PAPER, close, run_cli

ARM = """
links:
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
payload: {mass: 0.1, inertia: 0.0005}
scenarios:
  pd:
    controller: {type: pd, target: [0.3, -0.2], kp: [1.0, 0.5], kd: [0.8, 0.3]}
  ct:
    controller: {type: computed_torque, target: [0.3, -0.2], kp: [4.0, 4.0], kd: [4.0, 4.0]}
  hold:
    torque: {type: csv, file: torques.csv}
  linear:
    torque: {type: csv, file: torques.csv, interpolation: linear}
    duration: 1.0
"""


@pytest.fixture()
def arm_file(tmp_path):
    (tmp_path / "torques.csv").write_text("t,u1,u2\n0,0.2,0.2\n0.5,-0.2,-0.2\n1.0,0,0\n")
    path = tmp_path / "arm.yaml"
    path.write_text(ARM)
    return path


def test_csv_hold_reproduces_the_bang_bang_run(arm_file):
    arm = flexlink.load_arm(arm_file)
    csv = flexlink.simulate(arm, "hold")
    paper = flexlink.simulate(flexlink.load_arm(PAPER), "fig9", output_step=1e-3)
    close(csv.q, paper.q, 0.0)  # the same piecewise-constant input, the same run
    close(csv.u, paper.u, 0.0)


def test_csv_linear_interpolates(arm_file):
    run = flexlink.simulate(flexlink.load_arm(arm_file), "linear")
    expected = np.interp(run.t, [0.0, 0.5, 1.0], [0.2, -0.2, 0.0])
    close(run.u[:, 0], expected, 1e-15)
    close(run.u[:, 1], expected, 1e-15)


def test_computed_torque_realises_the_joint_law(arm_file):
    # theta'' = 4 (target - theta) - 4 theta': critically damped, e(t) = e0 (1 + 2t) exp(-2t)
    arm = flexlink.load_arm(arm_file)
    e0 = np.array([0.3, -0.2])
    for options in ({}, {"integrator": "cvode", "rtol": 1e-11, "atol": 1e-13}):
        run = flexlink.simulate(arm, "ct", **options)
        exact = e0 - e0 * ((1 + 2 * run.t) * np.exp(-2 * run.t))[:, None]
        close(run.theta, exact, 1e-9)
        assert np.max(np.abs(run.delta)) > 1e-4  # while the links bend
    # the same law held over each 1 ms step (a sampled controller) drifts, O(dt)
    held = flexlink.simulate(arm, "ct", hold_input=True)
    exact = e0 - e0 * ((1 + 2 * held.t) * np.exp(-2 * held.t))[:, None]
    assert 0.01 < np.max(np.abs(held.theta - exact)) < 0.1


def test_pd_block_equals_a_python_pd(arm_file):
    arm = flexlink.load_arm(arm_file)
    block = flexlink.simulate(arm, "pd")
    target, kp, kd = np.array([0.3, -0.2]), np.array([1.0, 0.5]), np.array([0.8, 0.3])
    python = flexlink.simulate(arm, "pd", hold_input=False,
                               controller=lambda t, q, qd: kp * (target - q[:2]) - kd * qd[:2])
    close(block.q, python.q, 1e-13)
    close(block.u, python.u, 1e-13)


@pytest.mark.parametrize("csv, message", [
    ("t,u1\n0,1\n", "torques.csv:1:1: the header has 2 columns, expected t and 2 torques"),
    ("0,1,2\n0.5,1,x\n", "torques.csv:2:7: expected a number, got 'x'"),
    ("0,1,2\n0,1,2\n", "torques.csv:2:1: times must increase strictly"),
    ("0,1,2\n1,1\n", "torques.csv:2:1: expected 3 numbers (t, u1..u2), got 2"),
    ("0,1,nan\n", "torques.csv:1:5: expected a finite number, got 'nan'"),
    ("t,u1,u2\n", "holds no torque rows"),
    # a first data row with a typo was taken for a header and dropped without a word
    ("0,0.2,0.2x\n0.5,-0.2,-0.2\n",
     "torques.csv:1:7: expected a number, got '0.2x' (a header row holds names only)"),
])
def test_csv_errors(tmp_path, csv, message):
    (tmp_path / "torques.csv").write_text(csv)
    path = tmp_path / "arm.yaml"
    path.write_text(ARM)
    with pytest.raises(flexlink.InputError) as error:
        flexlink.load_arm(path)
    assert message in str(error.value)
    assert "scenarios.hold.torque.file" in str(error.value)
    code, _, err = run_cli("simulate", path, "--scenario", "hold", check=False)
    assert code == 2 and str(error.value) in err


def test_controller_block_errors(tmp_path):
    for block, message in [
        ("{type: pid, target: [0, 0], kp: [1, 1], kd: [1, 1]}", "expected one of computed_torque, pd"),
        ("{type: pd, target: [0], kp: [1, 1], kd: [1, 1]}", "controller.target: expected 2 numbers"),
        ("{type: pd, target: [0, 0], kp: [1, -1], kd: [1, 1]}", "controller.kp: expected gains >= 0"),
        ("{type: pd, target: [0, 0], kp: [1, 1]}", "missing required key 'kd'"),
    ]:
        path = tmp_path / "arm.yaml"
        path.write_text(ARM.split("scenarios:")[0] + f"scenarios:\n  s:\n    controller: {block}\n")
        with pytest.raises(flexlink.InputError, match=message):
            flexlink.load_arm(path)
    path = tmp_path / "both.yaml"
    path.write_text(ARM.split("scenarios:")[0] + "scenarios:\n  s:\n    torque: {type: zero}\n"
                    "    controller: {type: pd, target: [0, 0], kp: [1, 1], kd: [1, 1]}\n")
    with pytest.raises(flexlink.InputError, match="one of torque, controller and joint_motion"):
        flexlink.load_arm(path)
    missing = tmp_path / "missing.yaml"
    missing.write_text(ARM.split("scenarios:")[0] +
                       "scenarios:\n  s:\n    torque: {type: csv, file: nothere.csv}\n")
    with pytest.raises(flexlink.InputError, match=r"missing.yaml:\d+:\d+: scenarios.s.torque.file: cannot open"):
        flexlink.load_arm(missing)
