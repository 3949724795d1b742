"""Arms with elastic joints from Python: the CLI's run, a motor-side PD controller in the
loop, the functions that serve them and those that refuse by name."""
import io

import numpy as np
import pytest

import flexlink
from conftest import EXAMPLES, close, run_cli

ELASTIC = EXAMPLES / "elastic_joints.yaml"


@pytest.fixture(scope="module")
def elastic_arm():
    return flexlink.load_arm(ELASTIC)


def test_the_run_matches_the_cli(tmp_path, elastic_arm):
    out = tmp_path / "run.csv"
    run_cli("simulate", ELASTIC, "--scenario", "fig9", "-o", out)
    text = out.read_text()
    header = text.splitlines()[0].split(",")
    data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    run = flexlink.simulate(elastic_arm, "fig9")
    N = elastic_arm.coordinates
    assert N == 8 and elastic_arm.coordinate_names[-2:] == ["theta_m1", "theta_m2"]
    assert header[1:1 + N] == elastic_arm.coordinate_names
    close(run.q, data[:, 1:1 + N], 1e-15)
    close(run.theta_m, data[:, 7:9], 1e-15)
    assert run.delta.shape == (2001, 4) and run.theta.shape == (2001, 2)
    close(run.energy, flexlink.total_energy(elastic_arm, run.q, run.qd), 1e-15)
    close(run.tip, flexlink.tip_position(elastic_arm, run.q), 1e-15)


def test_motor_side_pd_in_the_loop(elastic_arm):
    # a Python controller on the motor angles (the gear output theta_m / r to the target)
    # against the arm file's pd block, which is the same law: the same run
    target, kp, kd, r = np.array([0.5, -0.3]), np.array([0.4, 0.2]), np.array([0.3, 0.1]), 50.0

    def pd(t, q, qd):
        return (kp * (target - q[6:] / r) - kd * qd[6:] / r) / r

    ours = flexlink.simulate(elastic_arm, "motor_pd", controller=pd)
    block = flexlink.simulate(elastic_arm, "motor_pd")
    close(ours.q, block.q, 1e-9)
    # the Coulomb friction leaves a dead band: the joints stop within a few mrad of the target
    error = np.abs(ours.theta[-1] - target)
    assert np.all(error < 0.02), error
    assert np.all(np.abs(ours.qd[-1, :2]) < 1e-2)


def test_functions_on_elastic_joints(elastic_arm):
    x = np.zeros(8)
    M = flexlink.inertia(elastic_arm, x)
    assert M.shape == (8, 8)
    close(M[6:, 6:], np.diag([2e-5, 2e-5]), 1e-15)
    xd = np.linspace(0.1, 0.8, 8)
    close(flexlink.kinetic_energy(elastic_arm, x, xd), 0.5 * xd @ M @ xd, 1e-12)
    # forward dynamics: M x'' equals the forces (a motor torque, no state forces at rest)
    acc = flexlink.forward_dynamics(elastic_arm, x, np.zeros(8), [0.004, 0.0])
    close(M @ acc, [0, 0, 0, 0, 0, 0, 0.004, 0], 1e-12)
    freqs, _ = flexlink.arm_modes(elastic_arm, x, joints_clamped=False)
    assert np.all(freqs[:2] == 0.0) and freqs[2] > 0.0  # the two rigid-body modes
    # inverse dynamics at forward dynamics' x'': zero on the links, the motor torques
    close(flexlink.inverse_dynamics(elastic_arm, x, np.zeros(8), acc),
          [0, 0, 0, 0, 0, 0, 0.004, 0], 1e-12)
    # the regressor, with the joints' five parameters each
    rng = np.random.default_rng(3)
    xs, vs, accs = rng.uniform(-0.1, 0.1, 8), rng.uniform(-1, 1, 8), rng.uniform(-2, 2, 8)
    Y, pi = flexlink.regressor(elastic_arm, xs, vs, accs), flexlink.regressor_parameters(elastic_arm)
    names = flexlink.regressor_names(elastic_arm)
    assert names[-5:] == [f"{p} of joint 2" for p in
                          ("J_m", "k", "d", "friction viscous", "friction coulomb")]
    close(Y @ pi, flexlink.inverse_dynamics(elastic_arm, xs, vs, accs), 1e-11)
    with pytest.raises(flexlink.InvalidParameter, match="coriolis_matrix: .*elastic joints"):
        flexlink.coriolis_matrix(elastic_arm, x, x)
    with pytest.raises(flexlink.InvalidParameter, match="bias: .*elastic joints"):
        flexlink.bias(elastic_arm, x, x)
