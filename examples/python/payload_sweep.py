"""A payload sweep of the paper's arm: its lowest natural frequencies (joints clamped, Sec. VI)
and the peak tip deflection of the Fig. 9 manoeuvre, on a dask.distributed LocalCluster.

    python3 examples/python/payload_sweep.py [OUTPUT_DIR]   (writes payload_sweep.png/.csv)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flexlink  # noqa: E402

PAPER = pathlib.Path(__file__).resolve().parents[1] / "de_luca_siciliano_1991.yaml"
MASSES = [round(0.025 * k, 3) for k in range(17)]  # 0 .. 0.4 kg


def main(out: pathlib.Path) -> None:
    spec = {"scenario": "fig9",
            "grid": {"payload.mass": MASSES},
            "runs": [{"model": "first_order"}, {"model": "nonlinear"}],
            "outputs": ["peak_tip_deflection", "frequencies"]}
    table = flexlink.sweep(PAPER, spec, workers=2)
    table.to_csv(out / "payload_sweep.csv")
    model = table.column("model")
    mass = table.column("payload.mass").astype(float)
    status = table.column("status")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    first = model == "first_order"
    for k in (1, 2, 3):
        axes[0].plot(mass[first], table.column(f"f{k}_hz")[first], "o-", label=f"mode {k}")
    axes[0].set(xlabel="payload mass [kg]", ylabel="[Hz]",
                title="arm frequencies, joints clamped at theta = 0")
    axes[0].legend()
    for m, style in (("first_order", "o-"), ("nonlinear", "s--")):
        rows = model == m
        ok = rows & np.isin(status, ["ok", "outside_model"])  # completed
        axes[1].plot(mass[ok], table.column("peak_tip_deflection")[ok] * 1e3, style, label=m)
        stopped = rows & (status == "failed")
        if stopped.any():
            axes[1].plot(mass[stopped], table.column("peak_tip_deflection")[stopped] * 1e3, "x",
                         color="red", ms=9, label=f"{m}: run stopped (B not positive definite)")
    axes[1].set(xlabel="payload mass [kg]", ylabel="[mm]",
                title="Fig. 9: peak tip deflection")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "payload_sweep.png", dpi=110)

    f1 = table.column("f1_hz")[first]
    print(f"{len(table)} runs: f1 from {f1[0]:.4f} Hz (no payload) to {f1[-1]:.4f} Hz "
          f"({MASSES[-1]} kg); first-order runs that stopped: "
          f"{int(np.count_nonzero(first & (status == 'failed')))}, nonlinear: "
          f"{int(np.count_nonzero(~first & (status == 'failed')))}")
    assert np.all(np.diff(f1) < 0)  # a heavier payload, a lower frequency
    assert np.all(np.isin(status[~first], ["ok", "outside_model"]))  # the nonlinear runs complete


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    target.mkdir(parents=True, exist_ok=True)
    main(target)
