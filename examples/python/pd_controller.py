"""A joint PD controller in the loop (a Python function called by the C++ integrator) moving the
paper's arm rest to rest, with a step reference and with a smooth (cycloidal) one: the smooth
reference bends the links about half as much with a fifth of the peak torque.

    python3 examples/python/pd_controller.py [OUTPUT_DIR]   (writes pd_controller.png)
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
MOVE = 2.5                      # duration of the smooth reference [s]
KP, KD = np.array([1.0, 0.5]), np.array([0.8, 0.3])


def cycloidal(t):
    """Reference from 0 to TARGET in MOVE seconds with zero velocity and acceleration at both ends."""
    s = np.clip(t / MOVE, 0.0, 1.0)
    return TARGET * (s - np.sin(2 * np.pi * s) / (2 * np.pi))


def pd(reference):
    def controller(t, q, qd):
        return KP * (reference(t) - q[:2]) - KD * qd[:2]
    return controller


def main(out: pathlib.Path) -> None:
    arm = flexlink.load_arm(PAPER)
    runs = {
        "step reference": flexlink.simulate(arm, "fig5", q0=np.zeros(6), duration=8.0,
                                            output_step=0.005, controller=pd(lambda t: TARGET)),
        "cycloidal reference": flexlink.simulate(arm, "fig5", q0=np.zeros(6), duration=8.0,
                                                 output_step=0.005, controller=pd(cycloidal)),
    }
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    peak, torque, ripple = {}, {}, {}
    for label, run in runs.items():
        axes[0].plot(run.t, run.theta[:, 0], label=f"theta1, {label}")
        axes[0].plot(run.t, run.theta[:, 1], "--", label=f"theta2, {label}")
        axes[1].plot(run.t, run.tip_deflection[:, 1] * 1e3, label=label)
        axes[2].plot(run.t, run.u[:, 0], label=f"u1, {label}")
        peak[label] = float(np.max(np.abs(run.tip_deflection)))
        torque[label] = float(np.max(np.abs(run.u)))
        late = run.tip_deflection[run.t >= 6.0, 1]  # link 2 in the last 2 s (undamped links)
        ripple[label] = float(np.ptp(late))
    axes[0].axhline(TARGET[0], color="0.6", lw=0.8)
    axes[0].axhline(TARGET[1], color="0.6", lw=0.8)
    axes[0].set(xlabel="t [s]", ylabel="[rad]", title="joint angles")
    axes[1].set(xlabel="t [s]", ylabel="[mm]", title="link 2 tip deflection")
    axes[2].set(xlabel="t [s]", ylabel="[N m]", title="joint 1 torque")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle("Joint PD, rest to rest (Kp = 1, 0.5 N m/rad; Kd = 0.8, 0.3 N m s/rad)")
    fig.tight_layout()
    fig.savefig(out / "pd_controller.png", dpi=110)

    step, smooth = peak["step reference"], peak["cycloidal reference"]
    final = runs["cycloidal reference"].theta[-1]
    print(f"peak tip deflection: step {step * 1e3:.2f} mm, cycloidal {smooth * 1e3:.2f} mm "
          f"({step / smooth:.1f}x less); peak torque {torque['step reference']:.3f} vs "
          f"{torque['cycloidal reference']:.3f} N m; link 2 vibration over the last 2 s "
          f"{ripple['step reference'] * 1e3:.2f} vs {ripple['cycloidal reference'] * 1e3:.2f} mm "
          f"peak to peak; final theta {final.round(4)}")
    assert np.max(np.abs(final - TARGET)) < 0.02
    assert smooth < step / 1.5 and torque["cycloidal reference"] < torque["step reference"] / 3
    assert ripple["cycloidal reference"] < ripple["step reference"] / 3


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    target.mkdir(parents=True, exist_ok=True)
    main(target)
