"""Motor-side control of the paper's arm with elastic joints (examples/elastic_joints.yaml) in a
vertical plane (its links stiffened to EI = 100 N m^2, which gravity would otherwise fold): a PD
on the motor angles stops short of the target under gravity; the same PD with the motor torques
and angles of the posture held at the target (flexlink.holding_equilibrium: the springs twisted
to carry gravity) reaches it.

    python3 examples/python/elastic_joints.py [OUTPUT_DIR]   (writes elastic_joints.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flexlink  # noqa: E402

ELASTIC = pathlib.Path(__file__).resolve().parents[1] / "elastic_joints.yaml"
TARGET = np.array([0.6, -0.4])                 # link angles [rad]
KP, KD = np.array([60.0, 20.0]), np.array([6.0, 2.0])  # at the joints [N m/rad], [N m s/rad]
R = 50.0                                        # the file's gear ratio


def motor_pd(goal, offset):
    """u = offset + (kp (goal - theta_m / r) - kd theta_m' / r) / r: the gear outputs to `goal`."""
    def controller(t, x, xd):
        return offset + (KP * (goal - x[6:] / R) - KD * xd[6:] / R) / R
    return controller


def main(out: pathlib.Path) -> None:
    overrides = {"gravity": [0.0, -9.81], "links[0].rigidity": 100.0,
                 "links[1].rigidity": 100.0}
    arm = flexlink.load_arm(ELASTIC, overrides=overrides, scenario="motor_pd")
    held_x, held_u = flexlink.holding_equilibrium(arm, TARGET)
    start_x, start_u = flexlink.holding_equilibrium(arm, np.zeros(2))
    laws = {
        "motor PD": motor_pd(TARGET, np.zeros(2)),
        "motor PD + gravity": motor_pd(held_x[6:] / R, held_u),
    }
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    final = {}
    for label, law in laws.items():
        run = flexlink.simulate(arm, "motor_pd", q0=start_x, duration=10.0, output_step=0.005,
                                controller=law)
        final[label] = run.theta[-1]
        axes[0].plot(run.t, run.theta[:, 0], label=f"theta1, {label}")
        axes[0].plot(run.t, run.theta[:, 1], "--", label=f"theta2, {label}")
        axes[1].plot(run.t, run.theta_m[:, 0] / R - run.theta[:, 0], label=f"joint 1, {label}")
    for value in TARGET:
        axes[0].axhline(value, color="0.6", lw=0.8)
    axes[0].set(xlabel="t [s]", ylabel="[rad]", title="link angles")
    axes[1].set(xlabel="t [s]", ylabel="[rad]", title="twist of joint 1, theta_m1 / r - theta1")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle("Elastic joints in a vertical plane: motor-side PD with and without gravity")
    fig.tight_layout()
    fig.savefig(out / "elastic_joints.png", dpi=110)
    plain = np.abs(final["motor PD"] - TARGET).max()
    compensated = np.abs(final["motor PD + gravity"] - TARGET).max()
    print(f"after 10 s: motor PD {plain:.4f} rad from the target, with gravity compensation "
          f"{compensated:.2e} rad; the held posture's motor torques {held_u.round(5)} N m, "
          f"spring twists {(held_x[6:] / R - TARGET).round(5)} rad; rest at start {start_u.round(5)}")
    assert plain > 0.05          # gravity pulls the plain PD off the target
    assert compensated < 1e-4    # the held posture is the compensated loop's equilibrium


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    target.mkdir(parents=True, exist_ok=True)
    main(target)
