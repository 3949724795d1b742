"""Fixtures of the Python package's tests: the built CLI and the example arm files (paths
from the environment ctest sets: FLEXLINK_CLI, FLEXLINK_EXAMPLES)."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import flexlink

EXAMPLES = pathlib.Path(os.environ.get(
    "FLEXLINK_EXAMPLES", pathlib.Path(__file__).resolve().parents[2] / "examples"))
CLI = os.environ.get("FLEXLINK_CLI", "")

PAPER = EXAMPLES / "de_luca_siciliano_1991.yaml"
NONLINEAR = EXAMPLES / "nonlinear_two_link.yaml"
EXACT = EXAMPLES / "geometrically_exact_two_link.yaml"
THREE_LINK = EXAMPLES / "three_link.yaml"
VERTICAL = EXAMPLES / "vertical_two_link.yaml"
ONE_LINK = EXAMPLES / "one_link.yaml"


def run_cli(*args, check=True):
    """The CLI's (returncode, stdout, stderr); arguments as a list, no shell."""
    if not CLI:
        pytest.skip("FLEXLINK_CLI is not set (run through ctest)")
    done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=300)
    if check and done.returncode != 0:
        raise AssertionError(f"flexlink {args} exited {done.returncode}: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def cli_eval(path, q, qd):
    """`flexlink eval` at (q, qd) as a dict of arrays."""
    text = ",".join(repr(float(v)) for v in q)
    rate = ",".join(repr(float(v)) for v in qd)
    _, out, _ = run_cli("eval", path, "--q", text, "--qd", rate, "--format", "json")
    return {k: np.asarray(v) for k, v in json.loads(out).items()}


def close(a, b, tol):
    """max |a - b| <= tol * max(1, max |b|)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
    err = float(np.max(np.abs(a - b))) if a.size else 0.0
    assert err <= tol * scale, f"max error {err:.3e} > {tol:.1e} x {scale:.3e}"
    return err


def random_states(arm, count, seed, deflection=0.02):
    """Joint angles in [-pi, pi], deflections up to `deflection`, rates up to 1."""
    rng = np.random.default_rng(seed)
    n, N = arm.links, arm.coordinates
    q = np.empty((count, N))
    q[:, :n] = rng.uniform(-np.pi, np.pi, (count, n))
    q[:, n:] = rng.uniform(-deflection, deflection, (count, N - n))
    qd = rng.uniform(-1.0, 1.0, (count, N))
    u = rng.uniform(-0.5, 0.5, (count, n))
    return q, qd, u


@pytest.fixture(scope="session")
def paper_arm():
    return flexlink.load_arm(PAPER)


@pytest.fixture(scope="session")
def nonlinear_arm():
    return flexlink.load_arm(NONLINEAR)
