"""Every fenced example (a block with a language) of the README, docs/ and CONTRIBUTING is compiled or run, as its marker
says, so that an example cannot rot. The marker is an HTML comment on the line before the fence:

  <!-- doctest: cli -->          each command run (`flexlink` is the built CLI), no shell
  <!-- doctest: python -->       run by the package's interpreter
  <!-- doctest: cpp-main -->     its #includes kept, the rest the body of main(); built and run
  <!-- doctest: cpp-main state --> the same after a prelude: the paper's Arm<2, 2> `arm` and
                                 a state q, qd, qdd, q0, u, thetaDDot (below)
  <!-- doctest: cpp-unit -->     compiled as a translation unit
  <!-- doctest: file PATH -->    the same YAML as the repository's file PATH
  <!-- doctest: skip REASON -->  not run, for the reason given (e.g. run by another ctest)

A block without a marker fails. Run by ctest (doc_examples) from the source tree, in a scratch
directory where `examples` is the repository's."""
import os
import pathlib
import re
import shlex
import subprocess
import sys

import pytest
import yaml

ROOT = pathlib.Path(os.environ.get("FLEXLINK_SOURCE", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("FLEXLINK_CLI", "")
CXX = os.environ.get("FLEXLINK_CXX", "c++")
EIGEN = os.environ.get("FLEXLINK_EIGEN", "/usr/include/eigen3")
FILES = ["README.md", "CONTRIBUTING.md"] + sorted(
    str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md"))
# (indented fences too, as in list items; untagged blocks are text, not examples)
FENCE = re.compile(r"^( *)```([a-z]*)\n(.*?)^\1```", re.S | re.M)
MARKER = re.compile(r"<!-- doctest: ([a-z-]+)\s*(.*?)\s*-->\s*$")

STATE = """
const flexlink::Arm<2, 2> arm(flexlink::deLucaSiciliano1991Arm());
using V = flexlink::Arm<2, 2>::Vector;
const V q = V::Constant(0.01), qd = V::Constant(0.02), qdd = V::Constant(0.1), q0 = V::Zero();
const Eigen::Vector2d u(0.1, -0.1), thetaDDot(0.5, -0.5);
"""


def blocks():
    found = []
    for name in FILES:
        text = (ROOT / name).read_text()
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
            marker = MARKER.search(before)
            if not m.group(2):
                continue
            indent = len(m.group(1))
            code = "".join(l[indent:] if l.startswith(m.group(1)) else l
                           for l in m.group(3).splitlines(keepends=True))
            found.append(pytest.param(m.group(2), code, marker, id=f"{name}:{line}"))
    return found


def scratch(tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    return tmp_path


def run_cli_block(code, where):
    assert CLI, "FLEXLINK_CLI is not set (run through ctest)"
    for command in code.replace("\\\n", " ").splitlines():
        words = shlex.split(command, comments=True)
        if not words:
            continue
        assert words[0] == "flexlink", f"a cli block runs flexlink only: {command}"
        done = subprocess.run([CLI] + words[1:], cwd=where, capture_output=True, text=True,
                              timeout=600)
        assert done.returncode == 0, f"{command}\n{done.stderr}"


def build_and_run(code, where, prelude, main=True):
    includes = [l for l in code.splitlines() if l.startswith("#")]
    body = "\n".join(l for l in code.splitlines() if not l.startswith("#"))
    source = where / "example.cpp"
    if main:
        source.write_text("\n".join(["#include <cstdio>", "#include <flexlink/flexlink.hpp>"]
                                    + includes + [prelude, "int main() {", body,
                                                  "  return 0;", "}", ""]))
    else:
        source.write_text(code)
    command = [CXX, "-std=c++17", "-O0", "-I", str(ROOT / "include"), "-I", EIGEN, str(source)]
    command += ["-o", str(where / "example")] if main else ["-c", "-o", str(where / "example.o")]
    built = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert built.returncode == 0, source.read_text() + "\n" + built.stderr
    if main:
        ran = subprocess.run([str(where / "example")], capture_output=True, text=True, timeout=300)
        assert ran.returncode == 0, ran.stderr


@pytest.mark.parametrize("language, code, marker", blocks())
def test_example(language, code, marker, tmp_path):
    assert marker, "an example without a <!-- doctest: ... --> marker on the line before it"
    kind, argument = marker.group(1), marker.group(2)
    where = scratch(tmp_path)
    if kind == "skip":
        assert argument, "a skipped example says why"
    elif kind == "cli":
        assert language == "sh"
        run_cli_block(code, where)
    elif kind == "python":
        assert language == "python"
        done = subprocess.run([sys.executable, "-c", code], cwd=where, capture_output=True,
                              text=True, timeout=600)
        assert done.returncode == 0, done.stderr
    elif kind == "cpp-main":
        assert language == "cpp"
        build_and_run(code, where, STATE if argument == "state" else "")
    elif kind == "cpp-unit":
        assert language == "cpp"
        build_and_run(code, where, "", main=False)
    elif kind == "file":
        assert yaml.safe_load(code) == yaml.safe_load((ROOT / argument).read_text())
    else:
        pytest.fail(f"unknown doctest marker {kind!r}")
