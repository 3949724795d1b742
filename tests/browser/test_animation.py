"""`flexlink animate` in a real browser: headless Chromium (Debian's `chromium`) loads the page
at two times, the screenshots differ, the tip each run draws is where its CSV puts it (to a pixel)
and in its colour, and the page reports no error.

Run by ctest (animation_in_browser) with FLEXLINK_CLI and FLEXLINK_EXAMPLES set."""
import html
import json
import os
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest
from matplotlib import image

CLI = os.environ.get("FLEXLINK_CLI", "")
EXAMPLES = pathlib.Path(os.environ.get(
    "FLEXLINK_EXAMPLES", pathlib.Path(__file__).resolve().parents[2] / "examples"))
COLOURS = [(0x1F, 0x77, 0xB4), (0xD6, 0x27, 0x28)]  # the page's first two run colours
WINDOW = (900, 1100)


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    raise AssertionError("no chromium on PATH: scripts/test installs Debian's chromium")


def cli(*args):
    done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done


def browse(page, t, tmp, name):
    """Screenshot (RGB array) and the page's state at #t=T, and Chromium's log."""
    url = page.resolve().as_uri() + f"#t={t}"
    common = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
              "--force-device-scale-factor=1", f"--window-size={WINDOW[0]},{WINDOW[1]}",
              "--virtual-time-budget=5000", "--enable-logging=stderr", "--v=0",
              f"--user-data-dir={tmp / ('profile-' + name)}"]
    shot = tmp / f"{name}.png"
    taken = subprocess.run(common + [f"--screenshot={shot}", url], capture_output=True, text=True,
                           timeout=120)
    assert shot.exists(), taken.stderr
    dom = subprocess.run(common + ["--dump-dom", url], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr
    for log in (taken.stderr, dom.stderr):
        assert "Uncaught" not in log and "SEVERE:CONSOLE" not in log, log
    body = re.search(r"<body([^>]*)>", dom.stdout).group(1)
    assert "data-errors" not in body, html.unescape(body)
    state = json.loads(html.unescape(re.search(r'data-state="([^"]*)"', body).group(1)))
    pixels = image.imread(str(shot))[:, :, :3]
    return (np.round(pixels * 255).astype(int) if pixels.dtype != np.uint8 else pixels), state


def csv_tip_at(path, t):
    """The tip (tip_x, tip_y) of the last CSV sample at or before t."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = np.loadtxt(f, delimiter=",")
    k = np.searchsorted(rows[:, 0], t + 1e-12, side="right") - 1
    return rows[k, 0], np.array([rows[k, header.index("tip_x")], rows[k, header.index("tip_y")]])


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    if not CLI:
        pytest.fail("FLEXLINK_CLI is not set (run through ctest)")
    tmp = tmp_path_factory.mktemp("animation")
    # two runs far apart: the paper's arm (first order) and the nonlinear arm driven the other way
    cli("simulate", EXAMPLES / "de_luca_siciliano_1991.yaml", "--scenario", "fig9",
        "-o", tmp / "first_order.csv")
    cli("simulate", EXAMPLES / "nonlinear_two_link.yaml", "--scenario", "fig9", "--set",
        "scenarios.fig9.torque.amplitude=[-0.2, -0.2]", "-o", tmp / "nonlinear.csv")
    view = tmp / "view.html"
    cli("animate", EXAMPLES / "de_luca_siciliano_1991.yaml", tmp / "first_order.csv",
        EXAMPLES / "nonlinear_two_link.yaml", tmp / "nonlinear.csv", "-o", view)
    return tmp, view


def test_the_page_is_self_contained(page):
    _, view = page
    text = view.read_text()
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?:)?//", text)
    assert "<script src" not in text and "@import" not in text


@pytest.mark.parametrize("t", [0.3, 1.2])
def test_each_run_draws_its_tip_where_its_csv_puts_it(page, t):
    tmp, view = page
    pixels, state = browse(view, t, tmp, f"at{t}")
    assert abs(state["t"] - t) < 1e-9
    scale, x0, y0 = state["view"]["scale"], state["view"]["x0"], state["view"]["y0"]
    left, top = state["canvas"]
    for r, name in enumerate(["first_order.csv", "nonlinear.csv"]):
        sample_t, tip = csv_tip_at(tmp / name, t)
        run = state["runs"][r]
        assert abs(run["t"] - sample_t) < 1e-6
        # the page's tip (its own kinematics) is the CSV's (the CLI's tipPosition) to 10 um
        assert np.abs(np.array(run["tip"]) - tip).max() < 1e-5
        expected = np.array([x0 + tip[0] * scale, y0 - tip[1] * scale])
        assert np.abs(np.array(run["tip_px"]) - expected).max() < 0.5
        # and the screenshot has the run's colour there (the payload's disc, 7 px)
        col, row = int(round(left + expected[0])), int(round(top + expected[1]))
        patch = pixels[row - 2:row + 3, col - 2:col + 3].reshape(-1, 3)
        distance = np.abs(patch - np.array(COLOURS[r])).sum(axis=1).min()
        assert distance < 40, (t, name, patch)


def test_screenshots_at_two_times_differ(page):
    tmp, view = page
    early, _ = browse(view, 0.3, tmp, "early")
    late, _ = browse(view, 1.2, tmp, "late")
    assert early.shape == late.shape
    changed = np.abs(early - late).sum(axis=2) > 30
    assert changed.mean() > 0.002  # the arms moved (thousands of pixels)


def test_a_time_outside_the_runs_shows_their_ends(page):
    tmp, view = page
    _, state = browse(view, 99, tmp, "end")
    assert abs(state["t"] - 2.0) < 1e-9
