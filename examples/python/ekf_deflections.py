"""An extended Kalman filter that estimates the link deflections of the paper's arm, which no
sensor measures, from joint encoders and a tip position sensor, over the Fig. 9 manoeuvre.

The truth is the same model (no model error: this shows the filter and its Jacobians) driven by the Fig. 9 torques plus a random actuator disturbance
(the filter only knows its covariance) and starting with link 2 bent (the filter starts from
the undeformed arm). The filter's prediction is one RK4 step with its exact Jacobian
(flexlink.rk4_linearization); the measurement Jacobian is the tip Jacobian.

    python3 examples/python/ekf_deflections.py [OUTPUT_DIR]   (writes ekf_deflections.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flexlink  # noqa: E402

PAPER = pathlib.Path(__file__).resolve().parents[1] / "de_luca_siciliano_1991.yaml"
DT, DURATION = 1e-3, 2.0
TORQUE_NOISE = 0.01    # actuator disturbance, standard deviation per 1 ms step [N m]
ENCODER_NOISE = 1e-4   # [rad]
TIP_NOISE = 1e-3       # tip position sensor (e.g. a camera) [m]


def fig9_torque(t):
    """The paper's Fig. 9 input: 0.2 N m at both joints, reversed at 0.5 s, off at 1 s."""
    return np.full(2, 0.2 if t < 0.5 else (-0.2 if t < 1.0 else 0.0))


def measure(arm, q):
    return np.concatenate([q[:2], flexlink.tip_position(arm, q)])


def measurement_jacobian(arm, q):
    H = np.zeros((4, 12))
    H[0, 0] = H[1, 1] = 1.0
    H[2:, :6] = flexlink.tip_jacobian(arm, q)
    return H


def main(out: pathlib.Path) -> None:
    arm = flexlink.load_arm(PAPER)
    rng = np.random.default_rng(1991)
    steps = int(round(DURATION / DT))
    times = DT * np.arange(steps + 1)
    # the profile above is the file's fig9 scenario
    nominal = flexlink.simulate(arm, "fig9")
    assert np.allclose(nominal.u[:-1], [fig9_torque(t) for t in nominal.t[:-1]])

    # truth: link 2 bent at t = 0, disturbed torques held over each step
    disturbance = TORQUE_NOISE * rng.standard_normal((steps + 1, 2))
    q0 = np.array([0.0, 0.0, 0.0, 0.0, 0.05, 0.001])
    truth = flexlink.simulate(
        arm, "fig9", q0=q0, qd0=np.zeros(6), dt=DT, output_step=DT, hold_input=True,
        controller=lambda t, q, qd: fig9_torque(t) + disturbance[int(round(t / DT))])
    noise = np.diag([ENCODER_NOISE, ENCODER_NOISE, TIP_NOISE, TIP_NOISE]) ** 2
    y = np.array([measure(arm, q) for q in truth.q])
    y += rng.standard_normal(y.shape) @ np.sqrt(noise)

    # filter: starts from the undeformed arm at rest
    x = np.zeros(12)
    P = np.diag([1e-6, 1e-6, 1e-2, 1e-4, 1e-2, 1e-4] + [1e-4] * 6)
    estimates = [x.copy()]
    for k in range(steps):
        u = fig9_torque(times[k])
        qn, qdn, A, Bu = flexlink.rk4_linearization(arm, DT, x[:6], x[6:], u)
        x = np.concatenate([qn, qdn])
        P = A @ P @ A.T + TORQUE_NOISE ** 2 * (Bu @ Bu.T) + 1e-14 * np.eye(12)
        H = measurement_jacobian(arm, x[:6])
        S = H @ P @ H.T + noise
        gain = np.linalg.solve(S, H @ P).T
        x = x + gain @ (y[k + 1] - measure(arm, x[:6]))
        P = (np.eye(12) - gain @ H) @ P
        P = 0.5 * (P + P.T)
        estimates.append(x.copy())
    estimates = np.array(estimates)

    # the model alone (no measurements) from the same initial guess, for comparison
    open_loop = flexlink.simulate(arm, "fig9", q0=np.zeros(6), dt=DT, output_step=DT)
    true_tip = np.array([flexlink.tip_deflections(arm, q) for q in truth.q])
    ekf_tip = np.array([flexlink.tip_deflections(arm, q) for q in estimates[:, :6]])
    model_tip = np.array([flexlink.tip_deflections(arm, q) for q in open_loop.q])
    late = times >= 0.2  # after the initial transient of the filter
    rms = lambda e: float(np.sqrt(np.mean(e[late] ** 2)))  # noqa: E731
    deflection_rms = rms(true_tip)
    ekf_error = rms(ekf_tip - true_tip)
    model_error = rms(model_tip - true_tip)
    modal_error = rms(estimates[:, 2:6] - truth.q[:, 2:6])

    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for link in range(2):
        ax = axes[0, link]
        ax.plot(times, true_tip[:, link] * 1e3, label="truth", lw=1.6)
        ax.plot(times, ekf_tip[:, link] * 1e3, "--", label="EKF estimate")
        ax.plot(times, model_tip[:, link] * 1e3, ":", label="model alone (no measurements)")
        ax.set(ylabel="[mm]", title=f"link {link + 1} tip deflection")
        ax.legend(fontsize=8)
        ax = axes[1, link]
        ax.plot(times, (ekf_tip[:, link] - true_tip[:, link]) * 1e3, label="EKF error")
        ax.plot(times, (model_tip[:, link] - true_tip[:, link]) * 1e3, ":",
                label="model-alone error")
        ax.set(xlabel="t [s]", ylabel="[mm]", title=f"link {link + 1}: estimation error")
        ax.legend(fontsize=8)
    fig.suptitle("EKF on the paper's arm, Fig. 9 torques + 0.01 N m actuator noise; "
                 "encoders 1e-4 rad, tip sensor 1 mm")
    fig.tight_layout()
    fig.savefig(out / "ekf_deflections.png", dpi=110)

    print(f"tip deflections after 0.2 s: RMS {deflection_rms * 1e3:.2f} mm; EKF error "
          f"{ekf_error * 1e3:.3f} mm RMS ({ekf_error / deflection_rms:.1%}), the model alone "
          f"{model_error * 1e3:.2f} mm RMS; modal amplitudes error {modal_error:.2e} RMS")
    assert ekf_error < 0.01 * deflection_rms
    assert ekf_error < model_error / 50


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    target.mkdir(parents=True, exist_ok=True)
    main(target)
