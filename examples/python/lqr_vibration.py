"""A tip-tracking controller that moves the paper's arm rest to rest and damps its vibration:
discrete LQR on the full state (joint angles, deflections and their rates) about the goal,
designed on the exact Jacobians of the 1 ms RK4 step (flexlink.rk4_linearization) and fed a
cycloidal reference. Compared with the joint PD of pd_controller.py on the same reference:
the links of the paper's arm are undamped, so under the PD they ring on after the move.

    python3 examples/python/lqr_vibration.py [OUTPUT_DIR]   (writes lqr_vibration.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flexlink  # noqa: E402

PAPER = pathlib.Path(__file__).resolve().parents[1] / "de_luca_siciliano_1991.yaml"
TARGET = np.array([0.3, -0.2])  # [rad]
MOVE, DURATION, DT = 2.0, 5.0, 1e-3
# pd_controller.py's gains; in a scan, derivative gains from (1, 0.5) N m s/rad up made the loop
# sampled at 1 kHz unstable (the hub of joint 2 is light)
KP, KD = np.array([1.0, 0.5]), np.array([0.8, 0.3])
TIP_WEIGHT, RATE_WEIGHT, INPUT_WEIGHT = 1e4, 10.0, 1.0  # [1/m^2], [1/J], [1/(N m)^2]
TOLERANCE = 1e-3  # settled: tip within 1 mm of the goal's tip from then on [m]


def reference(t):
    """(theta, theta') from 0 to TARGET in MOVE seconds, zero velocity and acceleration at the
    ends."""
    s = np.clip(t / MOVE, 0.0, 1.0)
    theta = TARGET * (s - np.sin(2 * np.pi * s) / (2 * np.pi))
    rate = TARGET * (1 - np.cos(2 * np.pi * s)) / MOVE if t < MOVE else np.zeros(2)
    return theta, rate


def lqr_gain(arm, goal):
    """K of the discrete LQR about (goal, 0, u = 0) by iterating the Riccati equation; the state
    weight is the squared tip position error plus the kinetic energy (which damps every mode)."""
    _, _, A, B = flexlink.rk4_linearization(arm, DT, goal, np.zeros(6), np.zeros(2))
    J = flexlink.tip_jacobian(arm, goal)
    Q = np.zeros((12, 12))
    Q[:6, :6] = TIP_WEIGHT * J.T @ J
    Q[6:, 6:] = RATE_WEIGHT * flexlink.inertia(arm, goal)  # kinetic energy
    R = INPUT_WEIGHT * np.eye(2)
    P = Q.copy()
    for _ in range(20000):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P_next = Q + A.T @ P @ (A - B @ K)
        P_next = 0.5 * (P_next + P_next.T)
        if np.max(np.abs(P_next - P)) < 1e-10 * np.max(np.abs(P)):
            break
        P = P_next
    closed = np.abs(np.linalg.eigvals(A - B @ K))
    assert closed.max() < 1.0, "LQR design failed"
    return K, closed.max()


def settling_time(t, tip, goal_tip):
    outside = np.nonzero(np.linalg.norm(tip - goal_tip, axis=1) > TOLERANCE)[0]
    return float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < t.size else (
        0.0 if not outside.size else float("inf"))


def main(out: pathlib.Path) -> None:
    arm = flexlink.load_arm(PAPER)
    goal = np.concatenate([TARGET, np.zeros(4)])
    K, radius = lqr_gain(arm, goal)

    def pd(t, q, qd):
        theta, rate = reference(t)
        return KP * (theta - q[:2]) + KD * (rate - qd[:2])

    def lqr(t, q, qd):
        theta, rate = reference(t)
        error = np.concatenate([q - np.r_[theta, np.zeros(4)], qd - np.r_[rate, np.zeros(4)]])
        return -K @ error

    runs = {name: flexlink.simulate(arm, "fig5", q0=np.zeros(6), qd0=np.zeros(6), dt=DT,
                                    output_step=DT, duration=DURATION, hold_input=True,
                                    controller=law)
            for name, law in (("joint PD", pd), ("LQR", lqr))}
    goal_tip = flexlink.tip_position(arm, goal)
    stats = {}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for name, run in runs.items():
        late = run.t >= DURATION - 1.0
        stats[name] = {
            "settling": settling_time(run.t, run.tip, goal_tip),
            "residual": float(np.ptp(run.tip_deflection[late], axis=0).max()),
            "peak_torque": float(np.abs(run.u).max()),
            "final_tip_error": float(np.linalg.norm(run.tip[-1] - goal_tip)),
        }
        error = np.linalg.norm(run.tip - goal_tip, axis=1)
        axes[0].semilogy(run.t, np.maximum(error, 1e-7) * 1e3, label=name)
        axes[1].plot(run.t, run.tip_deflection[:, 1] * 1e3, label=name)
        axes[2].plot(run.t, run.u[:, 0], label=f"u1, {name}")
        axes[2].plot(run.t, run.u[:, 1], "--", label=f"u2, {name}")
    axes[0].axhline(TOLERANCE * 1e3, color="0.6", lw=0.8)
    axes[0].set(xlabel="t [s]", ylabel="[mm]", title="tip distance from the goal")
    axes[1].set(xlabel="t [s]", ylabel="[mm]", title="link 2 tip deflection")
    axes[2].set(xlabel="t [s]", ylabel="[N m]", title="joint torques")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle(f"Rest to rest (0.3, -0.2) rad on a {MOVE:g} s cycloidal reference: joint PD "
                 "vs full-state LQR from the RK4 linearisation")
    fig.tight_layout()
    fig.savefig(out / "lqr_vibration.png", dpi=110)

    print(f"LQR closed-loop spectral radius {radius:.6f}")
    print("controller  settling [s]  residual vibration [mm p-p]  peak torque [N m]  "
          "final tip error [mm]")
    for name, s in stats.items():
        print(f"{name:10s}  {s['settling']:11.3f}  {s['residual'] * 1e3:27.4f}  "
              f"{s['peak_torque']:17.3f}  {s['final_tip_error'] * 1e3:20.4f}")
    pd_stats, lqr_stats = stats["joint PD"], stats["LQR"]
    ratio = pd_stats["residual"] / lqr_stats["residual"]
    print(f"residual vibration: PD / LQR = {ratio:.0f}")
    assert lqr_stats["settling"] < DURATION - 1.0
    assert ratio > 100
    assert lqr_stats["peak_torque"] < 3 * pd_stats["peak_torque"]


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    target.mkdir(parents=True, exist_ok=True)
    main(target)
