"""Runs from Python: the CLI's trajectories, controllers in the loop, failures, options."""
import io

import numpy as np
import pytest

import flexlink
from conftest import NONLINEAR, ONE_LINK, PAPER, close, run_cli


def cli_csv(tmp_path, path, *args):
    out = tmp_path / "run.csv"
    run_cli("simulate", path, "-o", out, *args)
    text = out.read_text()
    header = text.splitlines()[0].split(",")
    return header, np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)


@pytest.mark.parametrize("scenario", ["fig9", "fig10"])
def test_rk4_run_matches_the_cli(tmp_path, paper_arm, scenario):
    header, data = cli_csv(tmp_path, PAPER, "--scenario", scenario)
    for fixed in (True, False):
        run = flexlink.simulate(paper_arm, scenario, fixed_size=fixed)
        assert run.fixed_size == ("Arm<2, 2>" if fixed else "")
        assert run.integrator == "rk4" and run.scenario == scenario and run.failure is None
        N, n = paper_arm.coordinates, paper_arm.links
        assert header[1:1 + N] == paper_arm.coordinate_names
        close(run.t, data[:, 0], 1e-15)
        # the CLI runs on the same fixed-size type: the same operations, the same numbers; the
        # run-time-sized arm (coefficient table) sums in another order: 7e-12 relative in qd
        # after 2000 steps
        tol = 1e-15 if fixed else 1e-10
        close(run.q, data[:, 1:1 + N], tol)
        close(run.qd, data[:, 1 + N:1 + 2 * N], tol)
        close(run.tip, data[:, 1 + 2 * N:3 + 2 * N], tol)
        close(run.energy, data[:, 3 + 2 * N], tol)
        close(run.u, data[:, 4 + 2 * N:4 + 2 * N + n], 0.0)
        close(run.tip_deflection, flexlink.tip_deflections(paper_arm, run.q), 1e-15)
        assert run.steps == 2000 and run.rhs_evaluations == 8000


def test_cvode_run_matches_the_cli(tmp_path, nonlinear_arm):
    _, data = cli_csv(tmp_path, NONLINEAR, "--scenario", "fig9", "--duration", "0.5")
    run = flexlink.simulate(nonlinear_arm, "fig9", duration=0.5)
    assert run.integrator == "cvode"
    close(run.q, data[:, 1:11], 1e-15)
    close(run.energy, data[:, 21 + 2], 1e-15)


def test_trajectory_arrays(paper_arm):
    run = flexlink.simulate(paper_arm, "fig9", output_step=0.01, duration=1.0)
    assert run.t.shape == (101,) and run.q.shape == (101, 6) and run.qd.shape == (101, 6)
    assert run.u.shape == (101, 2) and run.tip.shape == (101, 2)
    assert run.tip_deflection.shape == (101, 2) and run.energy.shape == (101,)
    assert run.theta.shape == (101, 2) and run.delta.shape == (101, 4)
    close(run.t[-1], 1.0, 1e-15)
    close(run.u[0], [0.2, 0.2], 0.0)  # bang-bang: +0.2 N m first
    close(run.u[60], [-0.2, -0.2], 0.0)
    close(run.tip, flexlink.tip_position(paper_arm, run.q), 1e-15)
    close(run.energy, flexlink.total_energy(paper_arm, run.q, run.qd), 1e-15)


def test_undamped_free_run_conserves_energy(paper_arm):
    q0 = np.array([0.0, 0.0, 0.05, 0.0, -0.03, 0.0])
    run = flexlink.simulate(paper_arm, "fig5", q0=q0, qd0=np.zeros(6), dt=2e-4, duration=0.5)
    close(run.q[0], q0, 0.0)
    assert run.relative_energy_drift() < 1e-8


def test_python_controller_in_the_loop(paper_arm):
    calls = []
    target = np.array([0.2, -0.1])

    def pd(t, q, qd):
        calls.append(t)
        return 0.5 * (target - q[:2]) - 0.3 * qd[:2]

    run = flexlink.simulate(paper_arm, "fig9", controller=pd, duration=1.0, output_step=0.01)
    # RK4 with the input held: one call per step plus one per sample (the recorded u)
    assert len(calls) == 1000 + 101
    assert calls[0] == 0.0 and calls[1] == 0.0
    close(run.u[0], 0.5 * target, 1e-15)
    close(run.u, 0.5 * (target - run.q[:, :2]) - 0.3 * run.qd[:, :2], 1e-12)
    # the same run through the library's run-time path
    again = flexlink.simulate(paper_arm, "fig9", controller=pd, duration=1.0, output_step=0.01,
                              fixed_size=False)
    close(again.q, run.q, 1e-12)
    # evaluated at every stage instead
    calls.clear()
    flexlink.simulate(paper_arm, "fig9", controller=pd, duration=0.1, hold_input=False)
    assert len(calls) == 4 * 100 + 101
    # and under CVODE
    cv = flexlink.simulate(paper_arm, "fig9", controller=pd, integrator="cvode", duration=1.0,
                           output_step=0.01, rtol=1e-10, atol=1e-12)
    close(cv.q[:, :2], run.q[:, :2], 1e-4)


def test_controller_errors_are_raised(paper_arm):
    def broken(t, q, qd):
        if t > 0.05:
            raise KeyError("the controller failed")
        return np.zeros(2)

    with pytest.raises(KeyError, match="the controller failed"):
        flexlink.simulate(paper_arm, "fig9", controller=broken)
    with pytest.raises(KeyError):
        flexlink.simulate(paper_arm, "fig9", controller=broken, integrator="cvode")
    with pytest.raises(flexlink.DimensionMismatch, match=r"controller\(t, q, qd\)"):
        flexlink.simulate(paper_arm, "fig9", controller=lambda t, q, qd: np.zeros(3))


def test_a_failing_run_keeps_its_samples():
    four = flexlink.load_arm(NONLINEAR, overrides={"model": "first_order"})
    with pytest.raises(flexlink.IntegrationError) as error:
        flexlink.simulate(four, "fig9", integrator="rk4", dt=1e-3)
    message = str(error.value)
    assert "B(q) is not positive definite" in message and "try model: " in message
    assert "geometrically_exact" in message
    run = error.value.trajectory
    assert 0.2 < error.value.time < 0.5 and run.t[-1] <= error.value.time
    assert np.all(np.isfinite(run.q))
    quiet = flexlink.simulate(four, "fig9", integrator="rk4", dt=1e-3, check=False)
    assert quiet.failure == message and quiet.failure_time == error.value.time
    # the nonlinear model runs it
    ok = flexlink.simulate(flexlink.load_arm(NONLINEAR), "fig9", integrator="rk4", dt=1e-3)
    assert ok.failure is None and np.all(np.hypot(*ok.tip.T) <= 1.0 + 1e-12)


@pytest.mark.parametrize("options, message", [
    ({"integrator": "euler"}, "integrator: expected 'rk4' or 'cvode', got 'euler'"),
    ({"integrator": "cvode", "dt": 1e-3}, "dt: the RK4 step; this run integrates with cvode"),
    ({"rtol": 1e-6}, "rtol / atol: CVODE tolerances; this run integrates with rk4"),
    ({"output_step": 0.0015}, "output_step"),
    ({"duration": -1.0}, "duration"),
    ({"q0": np.zeros(4)}, "q0"),
    ({"q0": np.full(6, np.nan)}, "q0[0]"),
])
def test_option_errors(paper_arm, options, message):
    with pytest.raises(ValueError) as error:
        flexlink.simulate(paper_arm, "fig9", **options)
    assert message in str(error.value)


def test_scenarios_and_free_runs():
    with pytest.raises(flexlink.InputError, match="unknown scenario"):
        flexlink.simulate(flexlink.load_arm(PAPER), "nope")
    bare = flexlink.arm_from_dict({"links": [{"length": 1.0, "density": 0.5, "rigidity": 5.0,
                                              "modes": 3, "hub_inertia": 0.2}]})
    run = flexlink.simulate(bare, q0=[0.0, 0.01, 0.0, 0.0], duration=0.2)
    assert run.scenario == "free" and run.t.shape == (201,) and np.all(run.u == 0)
    one = flexlink.load_arm(ONE_LINK)
    assert one.fixed_size == "Arm<1, 3>"
    sine = flexlink.simulate(one, "sine", duration=0.3)
    assert sine.fixed_size == "Arm<1, 3>" and sine.failure is None


def test_joint_motion_scenario():
    spin = flexlink.load_arm(pathlib_examples("spin_up_beam.yaml"))
    run = flexlink.simulate(spin, duration=2.0)
    assert run.fixed_size == ""  # prescribed joint motion runs on run-time sizes
    # the joint follows the prescribed motion; the torque realises it
    assert np.all(np.diff(run.theta[:, 0]) >= 0)
    with pytest.raises(flexlink.InvalidParameter, match="joint_motion"):
        flexlink.simulate(spin, controller=lambda t, q, qd: np.zeros(1))


def pathlib_examples(name):
    from conftest import EXAMPLES
    return EXAMPLES / name
