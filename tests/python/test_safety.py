"""The Python package under careless or hostile use: one broadcasting rule for every row-wise
function (against single calls), the CLI's limits and messages, sweeps that keep an Arm's
overrides, runs that say when they leave their model, interrupts between samples far apart,
and a NumPy ABI mismatch refused at import."""
import itertools
import json
import os
import pathlib
import signal
import subprocess
import sys
import re
import textwrap
import time

import numpy as np
import pytest

import flexlink
from conftest import PAPER, random_states, run_cli

# name -> (arguments' widths as "N" or "n", result per row: "N", "n", "2" or "scalar")
ROW_WISE = {
    "forward_dynamics": ("NNn", "N"),
    "inverse_dynamics": ("NNN", "N"),
    "bias": ("NN", "N"),
    "kinetic_energy": ("NN", "scalar"),
    "total_energy": ("NN", "scalar"),
    "generalized_gravity": ("N", "N"),
    "tip_position": ("N", "2"),
    "tip_deflections": ("N", "n"),
}


@pytest.fixture(scope="module")
def arm():
    return flexlink.load_arm(PAPER)


def _states(arm, rows, widths, seed):
    q, qd, u = random_states(arm, rows, seed=seed)
    qdd = np.random.default_rng(seed + 1).uniform(-1, 1, q.shape)
    pool = {"N": [q, qd, qdd], "n": [u]}
    used = {"N": 0, "n": 0}
    out = []
    for w in widths:
        out.append(pool[w][used[w]])
        used[w] += 1
    return out


def _layouts(full, rows):
    """An argument of `rows` rows as a 1-D row, one 2-D row, all rows (C, Fortran, strided,
    float32, int), or a list."""
    yield "1-D", full[0]
    yield "one row", full[:1]
    yield "rows", full
    yield "fortran", np.asfortranarray(full)
    doubled = np.repeat(full, 2, axis=0)[::2]  # a strided view
    yield "strided", doubled
    yield "float32", full.astype(np.float32)
    yield "list", full.tolist()


@pytest.mark.parametrize("name", sorted(ROW_WISE))
def test_row_wise_functions_broadcast_one_way_against_single_calls(arm, name):
    widths, result = ROW_WISE[name]
    f = getattr(flexlink, name)
    rows = 5
    full = _states(arm, rows, widths, seed=len(name))
    per_argument = [list(_layouts(a, rows)) for a in full]
    for choice in itertools.product(*per_argument):
        labels = [c[0] for c in choice]
        args = [c[1] for c in choice]
        batch = any(label != "1-D" for label in labels)
        many = any(label not in ("1-D", "one row") for label in labels)
        out = np.asarray(f(arm, *args))
        expect_rows = rows if many else 1
        if not batch:
            assert out.ndim == (0 if result == "scalar" else 1), labels
        else:
            assert out.shape[0] == expect_rows, labels
        for r in range(expect_rows):
            single = []
            for label, a, whole in zip(labels, args, full):
                index = 0 if label in ("1-D", "one row") else r
                single.append(np.asarray(whole[index], dtype=float)
                              if label != "float32" else
                              np.asarray(whole.astype(np.float32)[index], dtype=float))
            expected = np.asarray(f(arm, *single))
            got = out if not batch else out[r]
            np.testing.assert_array_equal(got, expected, err_msg=f"{name} {labels} row {r}")


@pytest.mark.parametrize("name", sorted(n for n, (w, _) in ROW_WISE.items() if len(w) > 1))
def test_row_counts_that_do_not_broadcast_are_refused_in_any_order(arm, name):
    widths, _ = ROW_WISE[name]
    f = getattr(flexlink, name)
    full = _states(arm, 6, widths, seed=3)
    for k in range(len(full)):  # one argument with 4 rows against 6, in every position
        args = [a if i != k else a[:4] for i, a in enumerate(full)]
        with pytest.raises(flexlink.DimensionMismatch, match="rows"):
            f(arm, *args)
    # one row broadcasts in every position (before: read out of bounds where it came first)
    for k in range(len(full)):
        args = [a if i != k else a[:1] for i, a in enumerate(full)]
        assert np.asarray(f(arm, *args)).shape[0] == 6
    # zero rows: an empty batch
    assert np.asarray(f(arm, *[a[:0] for a in full])).shape[0] == 0


def test_bad_arguments_are_errors_not_crashes(arm):
    with pytest.raises(flexlink.DimensionMismatch, match="q: expected an array of numbers"):
        flexlink.forward_dynamics(arm, "abc", np.zeros(6), np.zeros(2))
    with pytest.raises(flexlink.DimensionMismatch, match="3 dimensions"):
        flexlink.bias(arm, np.zeros((2, 2, 6)), np.zeros(6))
    with pytest.raises(flexlink.DimensionMismatch):
        flexlink.tip_position(arm, np.zeros(5))


def test_simulate_applies_the_cli_limits(arm):
    for option, value in (("rtol", 1e-20), ("rtol", 2.0), ("atol", 1e-300), ("atol", 1e9)):
        with pytest.raises(flexlink.InvalidParameter,
                           match=f"{option} = .*docs/cli.md: limits of arm files"):
            flexlink.simulate(arm, "fig9", integrator="cvode", duration=0.01, **{option: value})


def test_sweep_keeps_an_arms_overrides_and_takes_arms_from_text(tmp_path):
    spec = {"grid": {"payload.mass": [0.0]}, "outputs": ["link_frequencies"]}
    plain = flexlink.sweep(PAPER, spec, scheduler="serial")
    stiff = flexlink.load_arm(PAPER, overrides={"links[0].rigidity": 4.0})
    # before: the file was re-read and the override dropped
    table = flexlink.sweep(stiff, spec, scheduler="serial")
    f_plain, f_stiff = plain.column("link1_f1_hz")[0], table.column("link1_f1_hz")[0]
    assert f_stiff == pytest.approx(2.0 * f_plain, rel=1e-12)  # omega ~ sqrt(EI)
    from_text = flexlink.arm_from_yaml(PAPER.read_text(), overrides={"links[0].rigidity": 4.0})
    assert flexlink.sweep(from_text, spec, scheduler="serial").column("link1_f1_hz")[0] == f_stiff
    assert stiff.overrides == [("links[0].rigidity", "4.0")]


def test_runs_outside_their_model_warn_and_say_so(tmp_path):
    path = tmp_path / "thrown.yaml"
    path.write_text(textwrap.dedent("""\
        links:
          - {length: 0.5, density: 0.2, rigidity: 0.001, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
        scenarios:
          throw:
            joint_motion: {type: rest_to_rest, amplitude: [20.0], duration: 0.1}
            duration: 0.5
            output_step: 0.01
        """))
    arm = flexlink.load_arm(path)
    with pytest.warns(flexlink.OutsideModelWarning, match="outside the first_order model"):
        run = flexlink.simulate(arm)
    assert "try model: geometrically_exact" in run.outside_model
    assert np.max(np.abs(run.tip_deflection)) > 0.2 * 0.5
    table = flexlink.sweep(arm, {"grid": {"scenarios.throw.joint_motion.amplitude": [[20.0], [0.01]]}},
                           scheduler="serial")
    assert list(table.column("status")) == ["outside_model", "ok"]
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert flexlink.simulate(flexlink.load_arm(PAPER), "fig9").outside_model is None


def _python(code, **kwargs):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [kwargs.pop("first", "")] + [p for p in sys.path if p]).strip(os.pathsep))
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def test_ctrl_c_stops_a_run_between_samples_far_apart():
    # 20000 s of Fig. 9 in one output step (before: Ctrl-C was seen only at a sample)
    child = _python(textwrap.dedent(f"""\
        import flexlink, sys
        arm = flexlink.load_arm({str(PAPER)!r})
        print("started", flush=True)
        try:
            flexlink.simulate(arm, "fig9", duration=20000, output_step=20000)
        except KeyboardInterrupt:
            print("KeyboardInterrupt", flush=True)
            sys.exit(3)
        """))
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.0)
    start = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert child.returncode == 3, err
    assert "KeyboardInterrupt" in out
    assert time.monotonic() - start < 5


def test_a_numpy_it_was_not_built_for_is_refused_at_import(tmp_path):
    fake = tmp_path / "numpy"
    fake.mkdir()
    (fake / "__init__.py").write_text("__version__ = '2.1.0'\n")
    child = _python("import flexlink", first=str(tmp_path))
    _, err = child.communicate(timeout=60)
    if flexlink._flexlink._numpy_major_supported >= 2:
        pytest.skip("this build's pybind11 reads NumPy 2 arrays")
    assert child.returncode != 0
    assert "ImportError" in err
    assert "reads NumPy 1.x arrays only, but this interpreter has NumPy 2.1.0" in err


@pytest.mark.parametrize("shard", [(0,), (1, 2, 3), "0/1", (0.0, 1), (True, 2), (-1, 2), (2, 2),
                                   (0, 10**6)])
def test_bad_shards_are_value_errors_that_state_the_rule(shard):
    spec = {"grid": {"payload.mass": [0.0]}, "outputs": ["link_frequencies"]}
    with pytest.raises(ValueError, match=r"shard: expected \(i, n\), whole numbers"):
        flexlink.sweep(PAPER, spec, scheduler="serial", shard=shard)


def test_build_info_says_the_build_type_and_a_slow_build_warns_once_at_import():
    info = flexlink.build_info()
    assert info["version"] == flexlink.__version__
    expected = os.environ.get("FLEXLINK_EXPECTED_BUILD_TYPE")
    if expected is not None:  # (set by ctest: the test build's CMAKE_BUILD_TYPE)
        assert info["build_type"] == expected
    flags = os.environ.get("FLEXLINK_EXPECTED_FLAGS")
    if flags is not None:  # (set by ctest: FLEXLINK_NATIVE's flags)
        assert info["flags"] == flags
    assert isinstance(info["optimized"], bool) and info["numpy_major"] in (1, 2)
    child = _python("import warnings; warnings.simplefilter('always'); "
                    "import flexlink; import importlib; import flexlink")
    _, err = child.communicate(timeout=60)
    assert child.returncode == 0, err
    if info["build_type"] == "Release":
        assert "SlowBuildWarning" not in err
    else:
        assert err.count("SlowBuildWarning") == 1
        assert f"is a {info['build_type']} build" in err


def test_animate_writes_a_page_of_trajectories_and_csvs(tmp_path):
    arm = flexlink.load_arm(PAPER)
    run = flexlink.simulate(arm, "fig9", duration=0.5)
    code, _, _ = run_cli("simulate", PAPER, "--scenario", "fig9", "--duration", "0.5",
                         "-o", tmp_path / "fig9.csv")
    page = tmp_path / "view.html"
    assert flexlink.animate(page, (arm, run), (arm, tmp_path / "fig9.csv", "</script>"),
                            title="two runs") == str(page)
    text = page.read_text()
    assert '"label":"fig9"' in text and '"title":"two runs"' in text
    assert "</script>\"" not in text and "\\u003c/script\\u003e" in text
    data = json.loads(re.search(r'id="flexlink-data">(.*?)</script>', text, re.S).group(1))
    a, b = data["runs"]
    # the same run twice (in memory and through the CLI's CSV): the same shapes
    assert len(a["t"]) == len(b["t"]) == len(run.t)
    np.testing.assert_allclose(np.array(a["xy"]), np.array(b["xy"]), atol=2e-6)
    # the last point of every frame is the run's tip (its own kinematics)
    np.testing.assert_allclose(np.array(a["xy"])[:, -2:], run.tip, atol=2e-6)


@pytest.mark.parametrize("make, error, message", [
    (lambda arm: (), flexlink.InvalidParameter, "expected 1..8 runs"),
    (lambda arm: ("x",), TypeError, r"runs\[0\]: expected \(arm, trajectory or CSV path"),
    (lambda arm: ((arm, 3),), TypeError, r"runs\[0\]: expected a Trajectory or a CSV path, got int"),
    (lambda arm: ((arm, "missing.csv"),), flexlink.InputError, "cannot open the run's CSV"),
])
def test_animate_refuses_bad_runs(tmp_path, make, error, message):
    with pytest.raises(error, match=message):
        flexlink.animate(tmp_path / "v.html", *make(flexlink.load_arm(PAPER)))


def test_animate_refuses_bad_paths_points_and_nan(tmp_path):
    arm = flexlink.load_arm(PAPER)
    run = flexlink.simulate(arm, "fig9", duration=0.1)
    with pytest.raises(ValueError, match="must end in .html"):
        flexlink.animate(tmp_path / "v.csv", (arm, run))
    with pytest.raises(ValueError, match="points: expected a whole number in 2..100"):
        flexlink.animate(tmp_path / "v.html", (arm, run), points=1)
    run.q[3, 2] = np.nan
    with pytest.raises(flexlink.InvalidParameter, match=r"q\[3\] is not finite"):
        flexlink.animate(tmp_path / "v.html", (arm, run))
    assert not (tmp_path / "v.html").exists()


def test_export_fmu_writes_what_the_cli_writes(tmp_path):
    import zipfile
    arm = flexlink.load_arm(PAPER, overrides={"payload.mass": 0.2})
    path = flexlink.export_fmu(arm, tmp_path / "paper.fmu")
    (tmp_path / "cli").mkdir()
    run_cli("fmu", PAPER, "--set", "payload.mass=0.2", "-o", tmp_path / "cli" / "paper.fmu")
    with zipfile.ZipFile(path) as ours, zipfile.ZipFile(tmp_path / "cli" / "paper.fmu") as cli:
        assert sorted(ours.namelist()) == sorted(cli.namelist())
        for name in ("modelDescription.xml", "resources/arm.yaml", "resources/overrides.txt"):
            assert ours.read(name) == cli.read(name), name
        assert b"payload.mass=0.2" in ours.read("resources/overrides.txt")
        assert b'modelIdentifier="paper"' in ours.read("modelDescription.xml")
    with pytest.raises(ValueError, match="ends in .fmu"):
        flexlink.export_fmu(arm, tmp_path / "paper.zip")
