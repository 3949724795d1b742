"""Sweeps: the same table serially, sharded, on a dask LocalCluster and from the CLI."""
import numpy as np
import pytest

import flexlink
from conftest import EXAMPLES, PAPER, run_cli

# 2 models x 4 payloads x 4 torque amplitudes x 2 durations = 64 runs of Fig. 9; the
# first-order model stops on some of them (B not positive definite), the nonlinear one on none.
SPEC = {
    "scenario": "fig9",
    "grid": {
        "model": ["first_order", "nonlinear"],
        "payload.mass": [0.0, 0.05, 0.1, 0.2],
        "scenarios.fig9.torque.amplitude": [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.5, 0.5]],
        "scenarios.fig9.duration": [1.0, 2.0],
    },
}


@pytest.fixture(scope="module")
def serial():
    return flexlink.sweep(PAPER, SPEC, scheduler="serial")


def test_serial_table(serial):
    assert len(serial) == 64
    assert serial.columns[:6] == ["index", "model", "payload.mass",
                                  "scenarios.fig9.torque.amplitude", "scenarios.fig9.duration",
                                  "status"]
    assert serial.columns[-1] == "message"
    assert list(serial.column("index")) == list(range(64))
    status = serial.column("status")
    model = serial.column("model")
    # a diverging run is a row, not a crash: the first-order model fails on the larger loads
    failed = (status == "failed")
    assert failed.any() and np.all(model[failed] == "first_order")
    assert set(status[model == "nonlinear"]) <= {"ok", "outside_model"}
    # outside_model: completed beyond the model's limit of 0.2 (first order) / 0.3 (nonlinear)
    # of the 0.5 m links (docs/models.md "Where each model holds")
    peak = serial.column("peak_tip_deflection")
    limit = np.where(model == "first_order", 0.2, 0.3) * 0.5
    assert np.all(peak[status == "outside_model"] > limit[status == "outside_model"])
    assert np.all(peak[status == "ok"] <= limit[status == "ok"])
    assert "outside_model" in set(status)
    for row in np.flatnonzero(failed):
        assert "B(q) is not positive definite" in serial.rows[row]["message"]
        assert np.isnan(serial.column("final_theta1")[row])
        assert serial.column("end_time")[row] < duration_of(serial)[row]  # where it stopped
    # the last grid key varies fastest; values are the overrides' YAML text
    assert list(serial.column("scenarios.fig9.duration")[:2]) == ["1.0", "2.0"]
    ok = np.isin(status, ["ok", "outside_model"])  # completed
    end = serial.column("end_time")[ok]
    duration = serial.column("scenarios.fig9.duration")[ok].astype(float)
    assert np.allclose(end, duration, rtol=0, atol=1e-12)
    # a heavier payload lowers the arm's first frequency, whatever the model
    f1 = serial.column("f1_hz")
    mass = serial.column("payload.mass").astype(float)
    for m in ("first_order", "nonlinear"):
        rows = model == m
        per_mass = [f1[rows & (mass == v)][0] for v in (0.0, 0.05, 0.1, 0.2)]
        assert np.all(np.diff(per_mass) < 0)
    # a larger torque, a larger peak deflection (nonlinear model, 2 s runs)
    peak = serial.column("peak_tip_deflection")
    amp = np.array([float(v.strip("[]").split(",")[0])
                    for v in serial.column("scenarios.fig9.torque.amplitude")])
    rows = (model == "nonlinear") & (mass == 0.1) & (duration_of(serial) == 2.0)
    assert np.all(np.diff(peak[rows][np.argsort(amp[rows])]) > 0)


def duration_of(table):
    return table.column("scenarios.fig9.duration").astype(float)


def test_shards_concatenate_to_the_table(serial):
    parts = [flexlink.sweep(PAPER, SPEC, scheduler="serial", shard=(i, 4)) for i in range(4)]
    assert [len(p) for p in parts] == [16, 16, 16, 16]
    assert "".join(p.csv for p in parts) == serial.csv
    assert parts[1].csv.splitlines()[0].startswith("16,")  # no header after shard 0
    with pytest.raises(ValueError, match="shard"):
        flexlink.sweep(PAPER, SPEC, scheduler="serial", shard=(4, 4))


def test_local_cluster_gives_the_same_table(serial):
    table = flexlink.sweep(PAPER, SPEC, workers=4)
    assert table.csv == serial.csv


def test_cli_gives_the_same_table(serial, tmp_path):
    spec = tmp_path / "sweep.yaml"
    import json
    spec.write_text(json.dumps(SPEC))
    out = tmp_path / "results.csv"
    _, _, err = run_cli("sweep", PAPER, spec, "-o", out, "--jobs", "2")
    assert "64 rows" in err
    # the CLI names the sweep file where Python says <sweep dict>: only messages could differ,
    # and these hold no file names
    assert out.read_text() == serial.csv
    pieces = []
    for i in range(3):
        shard = tmp_path / f"shard{i}.csv"
        run_cli("sweep", PAPER, spec, "-o", shard, "--shard", f"{i}/3")
        pieces.append(shard.read_text())
    assert "".join(pieces) == serial.csv
    code, _, err = run_cli("sweep", PAPER, spec, "--shard", "3/3", check=False)
    assert code == 2 and "--shard: expected I/N, whole numbers of at most 6 digits with 0 <= I < N, got '3/3'" in err


def test_invalid_cases_and_bad_sweep_files(tmp_path):
    spec = {"runs": [{"links[0].modes": 2}, {"links[0].modes": 2.5}, {"links[0].rigidity": -1}],
            "outputs": ["frequencies", "link_frequencies"]}
    table = flexlink.sweep(PAPER, spec, scheduler="serial")
    assert list(table.column("status")) == ["ok", "invalid", "invalid"]
    assert "links[0].modes: expected a whole number" in table.rows[1]["message"]
    assert "(override)" in table.rows[1]["message"]
    assert table.result_columns == ["f1_hz", "f2_hz", "f3_hz", "link1_f1_hz", "link2_f1_hz"]
    assert np.all(np.isnan(table.rows[2]["results"]))
    # frequencies alone need no run
    assert table.rows[0]["results"][3] == pytest.approx(
        flexlink.load_arm(PAPER).modal_table()[0]["modes"][0]["frequency_hz"], rel=1e-15)
    bad = tmp_path / "bad.yaml"
    for text, message in [
        ("grid: {payload.mass: []}\n", "bad.yaml:1:22: grid.payload.mass: expected a non-empty list"),
        ("grid: {a: [1]}\noutputs: [speed]\n", "bad.yaml:2:11: outputs: unknown output"),
        ("colour: red\n", "bad.yaml:1:1: colour: unknown key"),
        ("scenario: fig9\n", "a sweep needs grid: or runs:"),
        ("grid: {a: [1], b: [1]}\nruns: [{a: 2}]\n", "grid.a: also set by runs"),
        # (read without complaint before: the second grid replaced the first, the second
        # document was dropped)
        ("grid: {payload.mass: [0.1]}\ngrid: {payload.mass: [0.2]}\n",
         "bad.yaml:2:1: grid: duplicate key"),
        ("grid: {payload.mass: [0.1]}\n---\ngrid: {payload.mass: [0.2]}\n",
         "bad.yaml:2:1: a second YAML document; a sweep file holds exactly one"),
    ]:
        bad.write_text(text)
        with pytest.raises(flexlink.InputError) as error:
            flexlink.sweep(PAPER, bad, scheduler="serial")
        assert message in str(error.value)
        code, _, err = run_cli("sweep", PAPER, bad, check=False)
        assert code == 2 and str(error.value) in err


def test_example_sweep_file(tmp_path):
    table = flexlink.sweep(PAPER, EXAMPLES / "sweeps" / "fig9_payload_torque.yaml",
                           scheduler="serial")
    assert len(table) == 32
    status, model = table.column("status"), table.column("model")
    assert "failed" in set(status[model == "first_order"])
    assert set(status[model == "nonlinear"]) <= {"ok", "outside_model"}


@pytest.mark.parametrize("argument, value", [
    ("workers", 0), ("workers", -1), ("workers", 2.5), ("workers", "2"), ("workers", True),
    ("workers", 10**6), ("chunk_size", 0), ("chunk_size", -1), ("chunk_size", 1.5)])
def test_nonsensical_worker_counts_and_chunk_sizes_are_refused(argument, value):
    # (workers=-1 never returned; chunk_size=-1 gave an empty table)
    spec = {"grid": {"payload.mass": [0.0, 0.1]}, "outputs": ["frequencies"]}
    with pytest.raises(ValueError, match=argument):
        flexlink.sweep(PAPER, spec, scheduler="local", **{argument: value})
