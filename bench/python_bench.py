"""Python against C++ in one process (issue targets: a Fig. 9 RK4 run <= 1.3x the C++ run,
10^5 batched forward-dynamics evaluations <= 1.5x the C++ loop), and sweep throughput against
the number of Dask workers.

    PYTHONPATH=build/bench-python/python python3 bench/python_bench.py   (./scripts/bench --python)

Each time is the best of several repetitions; ratios are taken within this process.
"""
import os
import pathlib
import sys
import time

import numpy as np

import flexlink
from flexlink import _flexlink as core

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "de_luca_siciliano_1991.yaml"


def best(f, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    arm = flexlink.load_arm(PAPER)
    dynamic = flexlink.load_arm(PAPER, fixed_size=False)
    rows = []

    # the paper's Fig. 9 run (RK4, 1 ms, samples every 10 ms), as bench/ BM_RK4_PaperRun
    library = core._time_library_paper_run(20)
    python = best(lambda: flexlink.simulate(arm, "fig9", output_step=0.01), 20)
    python_dynamic = best(lambda: flexlink.simulate(dynamic, "fig9", output_step=0.01), 5)
    rows.append(("Fig. 9 RK4 run, C++ (simulateRk4, Arm<2, 2>)", library, 1.0))
    rows.append(("Fig. 9 RK4 run, flexlink.simulate (Arm<2, 2>)", python, python / library))
    rows.append(("Fig. 9 RK4 run, flexlink.simulate (run-time sizes)", python_dynamic,
                 python_dynamic / library))

    # 10^5 forward-dynamics evaluations
    rng = np.random.default_rng(1)
    count = 100000
    Q = np.zeros((count, 6))
    Q[:, :2] = rng.uniform(-np.pi, np.pi, (count, 2))
    Q[:, 2:] = rng.uniform(-0.02, 0.02, (count, 4))
    QD = rng.uniform(-1, 1, (count, 6))
    U = rng.uniform(-0.5, 0.5, (count, 2))
    loop = core._time_forward_dynamics_loop(arm, Q, QD, U, 5)
    batch = best(lambda: flexlink.forward_dynamics(arm, Q, QD, U), 5)
    single = best(lambda: [flexlink.forward_dynamics(arm, Q[k], QD[k], U[k])
                           for k in range(10000)], 3) * (count / 10000)
    rows.append(("10^5 forward dynamics, C++ loop (Arm<2, 2>)", loop, 1.0))
    rows.append(("10^5 forward dynamics, one batched call", batch, batch / loop))
    rows.append(("10^5 forward dynamics, one Python call each", single, single / loop))

    print(f"{'case':58s} {'time':>12s} {'ratio':>8s}")
    for name, seconds, ratio in rows:
        unit = f"{seconds * 1e3:9.3f} ms"
        print(f"{name:58s} {unit:>12s} {ratio:8.2f}")
    print(f"(per evaluation: C++ {loop / count * 1e9:.0f} ns, batched {batch / count * 1e9:.0f} ns, "
          f"single calls {single / count * 1e9:.0f} ns)")

    if "--no-sweep" in sys.argv:
        return
    # sweep throughput: 64 Fig. 9 runs (both models) on 1 and 2 Dask workers, and serially
    spec = {"scenario": "fig9", "grid": {
        "model": ["first_order", "nonlinear"], "payload.mass": [0.0, 0.05, 0.1, 0.2],
        "scenarios.fig9.torque.amplitude": [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.5, 0.5]],
        "scenarios.fig9.duration": [1.0, 2.0]}}
    serial = best(lambda: flexlink.sweep(PAPER, spec, scheduler="serial"), 3)
    print(f"\nsweep of 64 runs: serial {serial:.3f} s ({64 / serial:.0f} runs/s)")
    from dask.distributed import Client, LocalCluster
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            flexlink.sweep(PAPER, spec, client=client)  # warm the workers (imports)
            seconds = best(lambda: flexlink.sweep(PAPER, spec, client=client), 3)
            print(f"  {workers} worker{'s' if workers > 1 else ' '}: {seconds:.3f} s "
                  f"({64 / seconds:.0f} runs/s, {serial / seconds:.2f}x serial)")
    print(f"(machine: {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
