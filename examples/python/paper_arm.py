"""The paper's arm from Python: its clamped-mass mode shapes (Sec. VII) and the Fig. 9 run
under both models, drawn with matplotlib.

    python3 examples/python/paper_arm.py [OUTPUT_DIR]      (writes paper_modes.png, fig9.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flexlink  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
PAPER = HERE.parent / "de_luca_siciliano_1991.yaml"


def main(out: pathlib.Path) -> None:
    arm = flexlink.load_arm(PAPER)
    table = arm.modal_table()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for link, ax in enumerate(axes):
        x = np.linspace(0.0, 0.5, 201)
        phi = flexlink.mode_shapes(arm, link, x)
        for j in range(phi.shape[1]):
            f = table[link]["modes"][j]["frequency_hz"]
            ax.plot(x / 0.5, phi[:, j], label=f"mode {j + 1}: {f:.3f} Hz")
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_title(f"link {link + 1} (tip mass {table[link]['boundary']['mass']:.3f} kg)")
        ax.set_xlabel("x / l")
        ax.legend()
    axes[0].set_ylabel("phi(x)")
    fig.suptitle("Clamped-mass mode shapes of the paper's arm")
    fig.tight_layout()
    fig.savefig(out / "paper_modes.png", dpi=110)

    first = flexlink.simulate(arm, "fig9")
    nonlinear = flexlink.simulate(flexlink.load_arm(PAPER, overrides={"model": "nonlinear"}),
                                  "fig9")
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for run, label in ((first, "first order"), (nonlinear, "nonlinear")):
        axes[0].plot(run.t, run.theta[:, 0], label=f"theta1, {label}")
        axes[0].plot(run.t, run.theta[:, 1], "--", label=f"theta2, {label}")
        axes[1].plot(run.t, run.tip_deflection[:, 0] * 1e3, label=f"link 1, {label}")
        axes[1].plot(run.t, run.tip_deflection[:, 1] * 1e3, "--", label=f"link 2, {label}")
        axes[2].plot(run.tip[:, 0], run.tip[:, 1], label=label)
    axes[0].set(xlabel="t [s]", ylabel="[rad]", title="joint angles")
    axes[1].set(xlabel="t [s]", ylabel="[mm]", title="tip deflections y_i(l_i)")
    axes[2].set(xlabel="x [m]", ylabel="y [m]", title="tip path")
    axes[2].set_aspect("equal", adjustable="datalim")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 9: bang-bang 0.2 N m at both joints")
    fig.tight_layout()
    fig.savefig(out / "fig9.png", dpi=110)

    # headline numbers (checked when ctest runs this example)
    gap = np.max(np.abs(first.theta - nonlinear.theta))
    print(f"link 2 first frequency {table[1]['modes'][0]['frequency_hz']:.4f} Hz; Fig. 9 final "
          f"theta = {first.theta[-1].round(4)} (first order), {nonlinear.theta[-1].round(4)} "
          f"(nonlinear), largest joint-angle difference {gap:.4f} rad")
    # the paper's Sec. VII table: link 2's first clamped-mass mode, beta = 2.4741 1/m
    assert abs(table[1]["modes"][0]["beta"] - 2.4741) < 1e-4
    # both models with 2 modes per link part by 0.127 rad over the 2 s (docs/models.md: the
    # first-order model's error grows with the deflections)
    assert 0.05 < gap < 0.2
    assert np.max(np.hypot(*nonlinear.tip.T)) <= 1.0 + 1e-9  # the nonlinear tip stays in reach


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    target.mkdir(parents=True, exist_ok=True)
    main(target)
