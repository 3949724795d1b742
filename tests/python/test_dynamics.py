"""Every model binding against the C++ CLI's numbers and against each other (all three models)."""
import numpy as np
import pytest

import flexlink
from conftest import EXACT, NONLINEAR, PAPER, THREE_LINK, VERTICAL, cli_eval, close, random_states

ARMS = [PAPER, NONLINEAR, EXACT, THREE_LINK, VERTICAL]


@pytest.fixture(scope="module", params=ARMS, ids=lambda p: p.stem)
def arm(request):
    return flexlink.load_arm(request.param)


@pytest.mark.parametrize("path", ARMS, ids=lambda p: p.stem)
def test_against_cli_eval(path):
    arm = flexlink.load_arm(path)
    q, qd, _ = random_states(arm, 3, seed=1)
    for k in range(3):
        ref = cli_eval(path, q[k], qd[k])
        close(flexlink.inertia(arm, q[k]), ref["B"], 1e-14)
        close(flexlink.bias(arm, q[k], qd[k]), ref["h"], 1e-14)
        close(np.diag(flexlink.stiffness(arm)), ref["K"], 1e-14)
        close(flexlink.damping(arm), ref["D"], 1e-14)
        close(flexlink.tip_position(arm, q[k]), ref["tip"], 1e-14)
        close(flexlink.total_energy(arm, q[k], qd[k]), ref["energy"], 1e-14)


def test_batch_rows_equal_single_calls(arm):
    q, qd, u = random_states(arm, 50, seed=2)
    fd = flexlink.forward_dynamics(arm, q, qd, u)
    h = flexlink.bias(arm, q, qd)
    e = flexlink.total_energy(arm, q, qd)
    tips = flexlink.tip_position(arm, q)
    assert fd.shape == q.shape and h.shape == q.shape and e.shape == (50,) and tips.shape == (50, 2)
    for k in (0, 17, 49):
        assert np.array_equal(fd[k], flexlink.forward_dynamics(arm, q[k], qd[k], u[k]))
        assert np.array_equal(h[k], flexlink.bias(arm, q[k], qd[k]))
        assert e[k] == flexlink.total_energy(arm, q[k], qd[k])
        assert np.array_equal(tips[k], flexlink.tip_position(arm, q[k]))
    # a 1-D argument is broadcast over the rows
    same_u = flexlink.forward_dynamics(arm, q, qd, u[0])
    assert np.array_equal(same_u[3], flexlink.forward_dynamics(arm, q[3], qd[3], u[0]))
    with pytest.raises(flexlink.DimensionMismatch, match="rows"):
        flexlink.forward_dynamics(arm, q, qd[:10], u)


def test_forward_inverse_and_the_equation_of_motion(arm):
    q, qd, u = random_states(arm, 20, seed=3)
    qdd = flexlink.forward_dynamics(arm, q, qd, u)
    tau = flexlink.inverse_dynamics(arm, q, qd, qdd)
    n = arm.links
    close(tau[:, :n], u, 1e-10)
    close(tau[:, n:], np.zeros_like(tau[:, n:]), 1e-10)
    K, D, Q = flexlink.stiffness(arm), flexlink.damping(arm), flexlink.input_matrix(arm)
    for k in range(3):
        B = flexlink.inertia(arm, q[k])
        rhs = (Q @ u[k] - flexlink.bias(arm, q[k], qd[k]) - K @ q[k] - D @ qd[k]
               - flexlink.generalized_gravity(arm, q[k]))
        close(B @ qdd[k], rhs, 1e-10)


def test_fixed_size_and_run_time_paths_agree():
    fixed = flexlink.load_arm(PAPER)
    dynamic = flexlink.load_arm(PAPER, fixed_size=False)
    assert fixed.fixed_size and not dynamic.fixed_size
    q, qd, u = random_states(fixed, 200, seed=4)
    close(flexlink.forward_dynamics(fixed, q, qd, u),
          flexlink.forward_dynamics(dynamic, q, qd, u), 1e-12)
    close(flexlink.bias(fixed, q, qd), flexlink.bias(dynamic, q, qd), 1e-12)


def test_coriolis_and_inertia_rate(arm):
    q, qd, _ = random_states(arm, 3, seed=5)
    for k in range(3):
        C = flexlink.coriolis_matrix(arm, q[k], qd[k])
        close(C @ qd[k], flexlink.bias(arm, q[k], qd[k]), 1e-12)
        Bdot = flexlink.inertia_rate(arm, q[k], qd[k])
        close(Bdot, C + C.T, 1e-12)
        # Bdot against central differences of B along qd
        eps = 1e-6
        fd = (flexlink.inertia(arm, q[k] + eps * qd[k])
              - flexlink.inertia(arm, q[k] - eps * qd[k])) / (2 * eps)
        close(Bdot, fd, 1e-7)


def test_jacobians_against_finite_differences(arm):
    q, qd, _ = random_states(arm, 2, seed=6)
    eps = 1e-6
    for k in range(2):
        J = flexlink.tip_jacobian(arm, q[k])
        fd = np.column_stack([
            (flexlink.tip_position(arm, q[k] + eps * e) - flexlink.tip_position(arm, q[k] - eps * e))
            / (2 * eps) for e in np.eye(arm.coordinates)])
        close(J, fd, 1e-8)
        close(flexlink.tip_velocity(arm, q[k], qd[k]), J @ qd[k], 1e-12)
        link, x = arm.links - 1, 0.3
        P = flexlink.point_jacobian(arm, link, x, q[k])
        fdp = np.column_stack([
            (flexlink.point_position(arm, link, x, q[k] + eps * e)
             - flexlink.point_position(arm, link, x, q[k] - eps * e)) / (2 * eps)
            for e in np.eye(arm.coordinates)])
        close(P, fdp, 1e-8)
        joints = flexlink.joint_positions(arm, q[k])
        assert joints.shape == (2, arm.links + 1)
        close(joints[:, -1], flexlink.tip_position(arm, q[k]), 1e-15)
        close(flexlink.point_position(arm, arm.links - 1, flexlink_length(arm), q[k]),
              flexlink.tip_position(arm, q[k]), 1e-14)
    with pytest.raises(flexlink.InvalidParameter, match="x = 5"):
        flexlink.point_position(arm, 0, 5.0, q[0])
    with pytest.raises(flexlink.InvalidParameter, match="link = 9"):
        flexlink.point_position(arm, 9, 0.1, q[0])


def flexlink_length(arm):
    """The last link's length: where its tip is (from the joint positions at q = 0)."""
    joints = flexlink.joint_positions(arm, np.zeros(arm.coordinates))
    return float(np.linalg.norm(joints[:, -1] - joints[:, -2]))


def test_energies_and_gravity(arm):
    q, qd, _ = random_states(arm, 3, seed=7)
    for k in range(3):
        B = flexlink.inertia(arm, q[k])
        close(flexlink.kinetic_energy(arm, q[k], qd[k]), 0.5 * qd[k] @ B @ qd[k], 1e-13)
        K = flexlink.stiffness(arm)
        close(flexlink.elastic_energy(arm, q[k]), 0.5 * q[k] @ K @ q[k], 1e-13)
        total = (flexlink.kinetic_energy(arm, q[k], qd[k]) + flexlink.elastic_energy(arm, q[k])
                 + flexlink.gravitational_energy(arm, q[k]))
        close(flexlink.total_energy(arm, q[k], qd[k]), total, 1e-13)
        eps = 1e-6
        g_fd = np.array([(flexlink.gravitational_energy(arm, q[k] + eps * e)
                          - flexlink.gravitational_energy(arm, q[k] - eps * e)) / (2 * eps)
                         for e in np.eye(arm.coordinates)])
        close(flexlink.generalized_gravity(arm, q[k]), g_fd, 1e-7)
        G = flexlink.gravity_stiffness(arm, q[k])
        G_fd = np.column_stack([(flexlink.generalized_gravity(arm, q[k] + eps * e)
                                 - flexlink.generalized_gravity(arm, q[k] - eps * e)) / (2 * eps)
                                for e in np.eye(arm.coordinates)])
        close(G, G_fd, 1e-6)


def test_joint_space_inverse_dynamics(arm):
    q, qd, _ = random_states(arm, 5, seed=8)
    rng = np.random.default_rng(9)
    for k in range(5):
        theta_ddot = rng.uniform(-2, 2, arm.links)
        u, qdd = flexlink.joint_space_inverse_dynamics(arm, q[k], qd[k], theta_ddot)
        close(qdd[:arm.links], theta_ddot, 1e-15)
        close(flexlink.forward_dynamics(arm, q[k], qd[k], u), qdd, 1e-9)


def test_equilibria_linearisation_and_modes():
    vertical = flexlink.load_arm(VERTICAL)
    theta = np.array([0.4, -0.3])
    q, u = flexlink.holding_equilibrium(vertical, theta)
    n = vertical.links
    K = flexlink.stiffness(vertical)
    residual = K @ q + flexlink.generalized_gravity(vertical, q)
    close(residual[:n], u, 1e-10)
    close(residual[n:], np.zeros(len(q) - n), 1e-10)
    A, Bu = flexlink.linearize(vertical, q, u)
    N = vertical.coordinates
    assert A.shape == (2 * N, 2 * N) and Bu.shape == (2 * N, n)
    # A against finite differences of forward dynamics at the equilibrium
    eps = 1e-6
    x0 = np.concatenate([q, np.zeros(N)])
    def f(x, v):
        return np.concatenate([x[N:], flexlink.forward_dynamics(vertical, x[:N], x[N:], v)])
    A_fd = np.column_stack([(f(x0 + eps * e, u) - f(x0 - eps * e, u)) / (2 * eps)
                            for e in np.eye(2 * N)])
    close(A, A_fd, 1e-6)
    B_fd = np.column_stack([(f(x0, u + eps * e) - f(x0, u - eps * e)) / (2 * eps)
                            for e in np.eye(n)])
    close(Bu, B_fd, 1e-6)
    with pytest.raises(flexlink.InvalidParameter, match="equilibrium"):
        flexlink.linearize(vertical, np.full(N, 0.1))
    # arm-level modes: clamped joints give N - n frequencies, ascending, positive
    freq, shapes = flexlink.arm_modes(vertical, q, True)
    assert freq.shape == (N - n,) and np.all(np.diff(freq) > 0) and freq[0] > 0
    paper = flexlink.load_arm(PAPER)
    free, _ = flexlink.arm_modes(paper, np.zeros(6), False)
    assert free.shape == (6,)


def test_validity_and_indefinite_rows():
    arm = flexlink.load_arm(PAPER)
    ok = flexlink.model_validity(arm, np.zeros(6))
    assert ok["positive_definite"] and ok["min_eigenvalue"] > 0
    assert 0 < ok["eigenvalue_ratio"] < 1 and ok["max_relative_deflection"] == 0.0
    # deflections far beyond the first-order model's range: B(q) is not positive definite at
    # some of them, and exactly there forward dynamics gives NaN; the nonlinear B always is
    q, qd, u = random_states(arm, 300, seed=12, deflection=0.5)
    definite = np.array([flexlink.model_validity(arm, x)["positive_definite"] for x in q])
    assert 0 < np.count_nonzero(~definite) < len(q)
    rows = flexlink.forward_dynamics(arm, q, qd, u)
    assert np.array_equal(np.isnan(rows).any(axis=1), ~definite)
    assert np.all(np.isfinite(rows[definite]))
    bad = flexlink.model_validity(arm, q[~definite][0])
    assert bad["min_eigenvalue"] <= 0 and bad["eigenvalue_ratio"] == 0
    assert bad["max_relative_deflection"] > 0.1 and bad["worst_link"] in (0, 1)
    for model in ("nonlinear", "geometrically_exact"):
        other = flexlink.load_arm(PAPER, overrides={"model": model})
        assert other.model == model
        assert all(flexlink.model_validity(other, x)["positive_definite"] for x in q)


def test_regressor():
    arm = flexlink.load_arm(PAPER, scenario="fig10")  # with damping
    q, qd, _ = random_states(arm, 3, seed=10)
    rng = np.random.default_rng(11)
    pi = flexlink.regressor_parameters(arm)
    names = flexlink.regressor_names(arm)
    assert len(names) == len(pi)
    for k in range(3):
        qdd = rng.uniform(-1, 1, arm.coordinates)
        Y = flexlink.regressor(arm, q[k], qd[k], qdd)
        close(Y @ pi, flexlink.inverse_dynamics(arm, q[k], qd[k], qdd), 1e-11)
    with pytest.raises(flexlink.InvalidParameter, match="nonlinear"):
        flexlink.regressor(flexlink.load_arm(NONLINEAR), np.zeros(10), np.zeros(10), np.zeros(10))
    with pytest.raises(flexlink.InvalidParameter, match="geometrically_exact"):
        flexlink.regressor(flexlink.load_arm(EXACT), np.zeros(14), np.zeros(14), np.zeros(14))


def test_argument_errors(paper_arm):
    with pytest.raises(flexlink.DimensionMismatch, match="q"):
        flexlink.inertia(paper_arm, np.zeros(5))
    with pytest.raises(flexlink.DimensionMismatch):
        flexlink.forward_dynamics(paper_arm, np.zeros((2, 2, 6)), np.zeros(6), np.zeros(2))
    with pytest.raises(flexlink.DimensionMismatch, match="u"):
        flexlink.forward_dynamics(paper_arm, np.zeros(6), np.zeros(6), np.zeros(3))
    with pytest.raises(ValueError, match="expected an array of numbers"):
        flexlink.inertia(paper_arm, "not numbers")


def test_mode_shapes_are_the_modal_table(paper_arm):
    table = paper_arm.modal_table()
    length = 0.5
    for link in range(2):
        x = np.linspace(0.0, length, 11)
        phi = flexlink.mode_shapes(paper_arm, link, x)
        assert phi.shape == (11, 2)
        close(phi[0], np.zeros(2), 1e-15)  # clamped at the hub
        close(phi[-1], [m["phi_tip"] for m in table[link]["modes"]], 1e-12)
        # the slope at the tip against a one-sided difference
        h = 1e-6
        slope = (flexlink.mode_shapes(paper_arm, link, [length])[0]
                 - flexlink.mode_shapes(paper_arm, link, [length - h])[0]) / h
        close(slope, [m["dphi_tip"] for m in table[link]["modes"]], 1e-5)
    q = np.array([0.0, 0.0, 0.01, -0.002, 0.003, 0.001])
    close(flexlink.link_deflection(paper_arm, 1, 0.5, q), flexlink.tip_deflections(paper_arm, q)[1],
          1e-15)


def test_derivatives_against_differences_and_the_rk4_step(arm):
    q, qd, _ = random_states(arm, 1, seed=17)
    q, qd = q[0], qd[0]
    u = np.full(arm.links, 0.1)
    qdd, dq, dqd, du = flexlink.forward_dynamics_derivatives(arm, q, qd, u)
    # (forward_dynamics runs on the fixed-size type, the derivatives on run-time sizes)
    close(qdd, flexlink.forward_dynamics(arm, q, qd, u), 1e-10)
    h = 1e-5

    def central(f, x):
        return np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h)
                                for e in np.eye(x.size)])
    scale = lambda m: np.max(np.abs(m))  # noqa: E731
    for analytic, numeric in (
            (dq, central(lambda x: flexlink.forward_dynamics(arm, x, qd, u), q)),
            (dqd, central(lambda x: flexlink.forward_dynamics(arm, q, x, u), qd)),
            (du, central(lambda x: flexlink.forward_dynamics(arm, q, qd, x), u))):
        assert np.max(np.abs(analytic - numeric)) < 1e-6 * scale(numeric)
    dtau_dq, dtau_dqd, B = flexlink.inverse_dynamics_derivatives(arm, q, qd, qdd)
    close(B, flexlink.inertia(arm, q), 1e-15)
    close(-np.linalg.solve(B, dtau_dq), dq, 1e-9)
    close(-np.linalg.solve(B, dtau_dqd), dqd, 1e-9)
    # the step equals the integrator's; A_d against differences of the step
    dt = 1e-3
    qn, qdn, A, Bu = flexlink.rk4_linearization(arm, dt, q, qd, u)
    run = flexlink.simulate(arm, integrator="rk4", q0=q, qd0=qd, dt=dt, duration=dt, output_step=dt,
                            controller=lambda t, x, v: u, hold_input=True)
    close(np.concatenate([qn, qdn]), np.concatenate([run.q[-1], run.qd[-1]]), 1e-10)
    N = arm.coordinates

    def step(x):
        a, b, _, _ = flexlink.rk4_linearization(arm, dt, x[:N], x[N:], u)
        return np.concatenate([a, b])
    numeric = central(step, np.concatenate([q, qd]))
    assert np.max(np.abs(A - numeric)) < 1e-6 * scale(numeric)
    assert Bu.shape == (2 * N, arm.links)
    with pytest.raises(flexlink.InvalidParameter, match="dt = -1"):
        flexlink.rk4_linearization(arm, -1.0, q, qd, u)
    with pytest.raises(flexlink.DimensionMismatch, match="qd has size"):
        flexlink.forward_dynamics_derivatives(arm, q, qd[:-1], u)
