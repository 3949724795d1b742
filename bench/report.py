#!/usr/bin/env python3
"""Reads Google Benchmark JSON (bench/results/latest.json) and prints the table, the ratios
against the baselines, and the scaling exponent of forward dynamics; optionally writes the
scaling data for gnuplot. Usage: report.py RESULTS.json [MORE.json ...] [SCALING.dat]; with
several results (launches of the same binary), each case's time is the median over them."""
import json
import math
import re
import sys


def load(path):
    with open(path) as f:
        data = json.load(f)
    rows = {}
    for b in data["benchmarks"]:
        name = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        unit = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
        rows[name] = {"ns": b["real_time"] * unit, "allocs": b.get("allocs_per_call"), **b}
    return data.get("context", {}), rows


def load_all(paths):
    """Each case's median time over the launches in `paths` (the other fields from the first)."""
    loaded = [load(p) for p in paths]
    context, rows = loaded[0]
    for name, r in rows.items():
        times = sorted(other[name]["ns"] for _, other in loaded if name in other)
        mid = len(times) // 2
        r["ns"] = times[mid] if len(times) % 2 else 0.5 * (times[mid - 1] + times[mid])
        r["launches"] = len(times)
    return context, rows


def main():
    results = [a for a in sys.argv[1:] if a.endswith(".json")]
    scaling = [a for a in sys.argv[1:] if a.endswith(".dat")]
    sys.argv[1:] = results[:1] + scaling  # (below: argv[2] is the scaling file)
    context, rows = load_all(results)
    if len(results) > 1:
        print(f"medians over {len(results)} launches")
    print(f"host: {context.get('host_name', '?')}, {context.get('num_cpus', '?')} CPUs @ "
          f"{context.get('mhz_per_cpu', '?')} MHz, library build: {context.get('library_build_type', '?')}")
    print()
    print("| case | median time | allocs/call | extra |")
    print("|---|---:|---:|---|")
    for name, r in rows.items():
        t = r["ns"]
        shown = f"{t:.1f} ns" if t < 1e4 else (f"{t / 1e3:.1f} us" if t < 1e7 else f"{t / 1e6:.2f} ms")
        allocs = "" if r["allocs"] is None else f"{r['allocs']:.2f}"
        extra = []
        for key in ("N", "rhs_evaluations", "realtime_factor"):
            if key in r:
                extra.append(f"{key}={r[key]:.4g}")
        print(f"| {name} | {shown} | {allocs} | {' '.join(extra)} |")
    print()

    def ratio(a, b):
        return rows[a]["ns"] / rows[b]["ns"] if a in rows and b in rows else float("nan")

    print("| ratio | measured | target |")
    print("|---|---:|---|")
    print(f"| B: general / explicit | {ratio('BM_Inertia_2x2', 'BM_Inertia_2x2_Explicit'):.2f} | <= 1.3 |")
    print(f"| h: general / explicit | {ratio('BM_Bias_2x2', 'BM_Bias_2x2_Explicit'):.2f} | <= 1.3 |")
    print(f"| forward dynamics: general / explicit | {ratio('BM_ForwardDynamics_2x2', 'BM_ForwardDynamics_2x2_Explicit'):.2f} | <= 1.3 |")
    print(f"| B: coefficient table / generated kernel | {ratio('BM_Inertia_2x2_Table', 'BM_Inertia_2x2'):.2f} | |")
    print(f"| h: coefficient table / generated kernel | {ratio('BM_Bias_2x2_Table', 'BM_Bias_2x2'):.2f} | |")
    print(f"| forward dynamics: coefficient table / generated kernel | {ratio('BM_ForwardDynamics_2x2_Table', 'BM_ForwardDynamics_2x2'):.2f} | |")
    print(f"| h: finite-difference Christoffel / analytic | {ratio('BM_Bias_2x2_FiniteDifferenceChristoffel', 'BM_Bias_2x2'):.1f} | >= 20 |")
    print(f"| h (3x3, N = 12): finite-difference Christoffel / analytic | {ratio('BM_Bias_3x3_FiniteDifferenceChristoffel', 'BM_Bias_3x3'):.1f} | >= 20 |")
    print(f"| 6x6 solve: L D L^T / last-link elimination | {ratio('BM_CholeskySolve_6x6', 'BM_EliminationSolve_6x6'):.2f} | |")
    print(f"| forward dynamics 2x2 / fixed-size 6x6 LDL^T factor + solve | {ratio('BM_ForwardDynamics_2x2', 'BM_CholeskySolve_6x6'):.2f} | |")
    print(f"| forward dynamics 2x2: run-time sizes (ArmData) / fixed | {ratio('BM_ForwardDynamics_2x2_DynamicWorkspace', 'BM_ForwardDynamics_2x2'):.2f} | <= 1.5 |")
    print(f"| forward dynamics 2x2: nonlinear / first-order model | {ratio('BM_ForwardDynamics_2x2_Nonlinear', 'BM_ForwardDynamics_2x2'):.2f} | <= 3 |")
    if "BM_ForwardDynamics_2x2_Nonlinear_DynamicWorkspace" in rows:
        print(f"| nonlinear forward dynamics 2x2: run-time sizes (ArmData) / fixed | {ratio('BM_ForwardDynamics_2x2_Nonlinear_DynamicWorkspace', 'BM_ForwardDynamics_2x2_Nonlinear'):.2f} | |")
    print(f"| forward dynamics 2x2, run-time sizes: table / kernel | {ratio('BM_ForwardDynamics_2x2_DynamicWorkspace_Table', 'BM_ForwardDynamics_2x2_DynamicWorkspace'):.2f} | |")
    print(f"| forward dynamics 2x2 / Pinocchio ABA (6 joints) | {ratio('BM_ForwardDynamics_2x2', 'BM_Pinocchio_ABA_Planar6'):.2f} | <= 0.5 |")
    if "BM_RK4_PaperRun" in rows:
        rk = rows["BM_RK4_PaperRun"]["ns"]
        print(f"| paper run (2 s, RK4 1 ms): faster than real time | {2e9 / rk:.0f}x ({rk / 1e6:.3f} ms) | >= 2000x (< 1 ms) |")
    if "BM_CLI_Fig9" in rows:
        print(f"| Fig. 9 through the CLI's runner (BM_CLI_Fig9) / library (BM_RK4_PaperRun) | {ratio('BM_CLI_Fig9', 'BM_RK4_PaperRun'):.2f} | <= 1.3 |")
    if "BM_CLI_Process_Fig9_20s" in rows and "BM_RK4_PaperRun" in rows:
        ten = 10 * rows["BM_RK4_PaperRun"]["ns"] / 1e6
        cli = rows["BM_CLI_Process_Fig9_20s"]
        print(f"| the CLI as a process, 20 s of Fig. 9: best integration wall time / 10 x BM_RK4_PaperRun | {cli['best_integration_ms'] / ten:.2f} ({cli['best_integration_ms']:.2f} ms) | <= 1.3 |")
        print(f"| the same, the whole process (start, arm file, setup, run, exit) / 10 x BM_RK4_PaperRun | {cli['ns'] / 1e6 / ten:.2f} ({cli['ns'] / 1e6:.2f} ms) | |")
    if "BM_ForwardDynamics_2x2_ElasticJoints" in rows:
        print(f"| forward dynamics 2x2 with elastic joints / rigid joints | {ratio('BM_ForwardDynamics_2x2_ElasticJoints', 'BM_ForwardDynamics_2x2'):.2f} | <= 1.5 |")
    print(f"| coriolisMatrix (workspace) / bias, 2x2 | {ratio('BM_Coriolis_2x2_Workspace', 'BM_Bias_2x2'):.2f} | <= 2 |")
    print(f"| coriolisMatrix 2x2: table blocks / generated kernel | {ratio('BM_Coriolis_2x2_Workspace_Table', 'BM_Coriolis_2x2_Workspace'):.2f} | |")
    if "BM_TipJacobian_2x2" in rows:
        print(f"| tipJacobian 2x2 | {rows['BM_TipJacobian_2x2']['ns']:.1f} ns | <= 100 ns |")
    if "BM_Setup_3x5" in rows:
        print(f"| setup 3x5 | {rows['BM_Setup_3x5']['ns'] / 1e6:.2f} ms | < 20 ms |")
    if "BM_CVODE_Stiff2x10" in rows and "BM_RK4_Stiff2x10" in rows:
        print(f"| stiff 2x10: RK4 (25 us) / CVODE BDF (rtol 1e-6) wall time | {ratio('BM_RK4_Stiff2x10', 'BM_CVODE_Stiff2x10'):.1f} | |")
    allocs = [r["allocs"] for n, r in rows.items() if r["allocs"] is not None and "Dynamic" not in n and "Pinocchio" not in n]
    print(f"| max allocs/call over fixed-size real-time cases | {max(allocs) if allocs else float('nan'):.2f} | 0 |")

    # scaling: the default plan (kernel, table or composite bodies), composite bodies alone,
    # the table alone, and Pinocchio's rigid chains, as "N time_ns series name" rows
    series = {"default": r"BM_ForwardDynamics_(\d)x(\d)", "structured": r"BM_ForwardDynamics_(\d)x(\d)_Structured",
              "table": r"BM_ForwardDynamics_(\d)x(\d)_TableOnly"}
    points = []
    for label, pattern in series.items():
        for name, r in rows.items():
            m = re.fullmatch(pattern, name)
            if m:
                links, modes = int(m.group(1)), int(m.group(2))
                points.append((links * (1 + modes), r["ns"], label, name))
    for joints in (6, 12):
        name = f"BM_Pinocchio_ABA_Planar{joints}"
        if name in rows:
            points.append((joints, rows[name]["ns"], "pinocchio-aba-rigid", name))

    def fit(label):
        xs = [math.log(p[0]) for p in points if p[2] == label]
        ys = [math.log(p[1]) for p in points if p[2] == label]
        if len(xs) < 3:
            return float("nan")
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)

    print(f"| forward dynamics cost ~ N^k over 1x1..6x5 (log-log fit), default plan | k = {fit('default'):.2f} | <= 2.2 |")
    print(f"| the same, composite bodies only | k = {fit('structured'):.2f} | |")
    print(f"| the same, coefficient table only | k = {fit('table'):.2f} | |")
    for case, target in (("3x5", 3e3), ("4x5", 5e3), ("6x5", 10e3)):
        name = f"BM_ForwardDynamics_{case}"
        if name in rows:
            print(f"| forward dynamics {case} (default plan) | {rows[name]['ns'] / 1e3:.2f} us | <= {target / 1e3:.0f} us |")
    if len(sys.argv) > 2 and points:
        with open(sys.argv[2], "w") as f:
            f.write("# N time_ns series name\n")
            for n, t, label, name in sorted(points, key=lambda p: (p[2], p[0])):
                f.write(f"{n} {t:.3f} {label} {name}\n")
        for label in ("default", "structured", "table", "pinocchio-aba-rigid"):
            with open(f"{sys.argv[2][:-4]}-{label}.dat", "w") as f:
                for n, t, lab, name in sorted(points, key=lambda p: p[0]):
                    if lab == label:
                        f.write(f"{n} {t:.3f} {name}\n")

if __name__ == "__main__":
    main()
