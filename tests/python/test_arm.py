"""Arms from files, text and dicts: the CLI's schema, values and error messages."""
import json

import numpy as np
import pytest

import flexlink
from conftest import EXAMPLES, NONLINEAR, PAPER, THREE_LINK, close, run_cli


def test_paper_arm_properties(paper_arm):
    assert paper_arm.links == 2 and paper_arm.coordinates == 6
    assert paper_arm.modes == [2, 2]
    assert paper_arm.model == "first_order"
    assert paper_arm.fixed_size == "Arm<2, 2>"
    assert paper_arm.default_scenario == "fig9"
    assert "fig9" in paper_arm.scenarios
    assert paper_arm.coordinate_names == ["theta1", "theta2", "delta1_1", "delta1_2",
                                          "delta2_1", "delta2_2"]
    assert "2 links" in repr(paper_arm) and "Arm<2, 2>" in repr(paper_arm)


def test_nonlinear_and_run_time_sizes(nonlinear_arm):
    assert nonlinear_arm.model == "nonlinear"
    assert nonlinear_arm.modes == [4, 4]
    assert nonlinear_arm.fixed_size == "Arm<2, 4>"  # every size with a generated kernel
    three = flexlink.load_arm(THREE_LINK)
    assert three.links == 3 and three.fixed_size == "Arm<3, 3>"
    link = {"length": 0.5, "density": 0.2, "rigidity": 1.0, "hub_mass": 1.0, "hub_inertia": 0.1}
    mixed = flexlink.arm_from_dict({"links": [dict(link, modes=2), dict(link, modes=3)]})
    assert mixed.modes == [2, 3] and mixed.fixed_size == ""  # run-time sizes
    assert not mixed.uses_generated_kernel  # (no kernel for per-link mode counts)
    dynamic = flexlink.load_arm(PAPER, fixed_size=False)
    assert dynamic.fixed_size == ""
    assert dynamic.uses_generated_kernel  # run-time sizes find the 2x2 kernel at setup
    assert not nonlinear_arm.uses_generated_kernel  # the kernels are first-order


def test_modal_table_matches_the_cli(paper_arm):
    _, out, _ = run_cli("modes", PAPER, "--format", "json")
    cli = json.loads(out)
    table = paper_arm.modal_table()
    assert len(table) == len(cli["links"]) == 2
    for ours, theirs in zip(table, cli["links"]):
        assert ours["index"] == theirs["index"]
        for key in ("mass", "inertia", "first_moment"):
            close(ours["boundary"][key], theirs["boundary"][key], 1e-14)
        assert len(ours["modes"]) == len(theirs["modes"])
        for a, b in zip(ours["modes"], theirs["modes"]):
            for key in b:
                close(a[key], b[key], 1e-14)
        close(ours["z"], np.asarray(theirs["z"]), 1e-14)
    # the paper's Table: first clamped-mass frequency of link 2 with the payload
    assert table[1]["modes"][0]["frequency_hz"] > 0


def test_dict_and_text_give_the_same_arm(paper_arm):
    spec = {
        "links": [{"length": 0.5, "density": 0.2, "rigidity": 1.0, "modes": 2, "hub_mass": 1.0,
                   "hub_inertia": 0.1}] * 2,
        "payload": {"mass": 0.1, "inertia": 0.0005},
    }
    from_dict = flexlink.arm_from_dict(spec)
    from_text = flexlink.arm_from_yaml(json.dumps(spec))
    q = np.array([0.3, -0.2, 0.01, -0.002, 0.005, 0.001])
    B = flexlink.inertia(paper_arm, q)
    assert np.array_equal(flexlink.inertia(from_dict, q), B)
    assert np.array_equal(flexlink.inertia(from_text, q), B)
    assert from_dict.fixed_size == "Arm<2, 2>"


def test_numpy_values_in_dicts():
    spec = {"links": [{"length": np.float64(1.0), "density": 0.5, "rigidity": 5.0,
                       "modes": np.int64(3), "hub_inertia": 0.2}]}
    arm = flexlink.arm_from_dict(spec)
    assert arm.modes == [3] and arm.fixed_size == "Arm<1, 3>"


@pytest.mark.parametrize("text, message", [
    ("links:\n  - {length: -1, density: 0.2, rigidity: 1.0, modes: 2}\n",
     "bad.yaml:2:14: links[0].length: expected a number in [0.0001, 1000]"),
    ("links:\n  - {length: 1, density: 0.2, rigidity: 1.0, modes: 2, colour: red}\n",
     "bad.yaml:2:56: links[0].colour: unknown key"),
    ("links: []\n", "bad.yaml:1:8: links: expected a non-empty list of links"),
    ("name: [unclosed\n", "bad.yaml:2:1: malformed YAML"),
])
def test_file_errors_are_the_clis(tmp_path, text, message):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(flexlink.InputError) as error:
        flexlink.load_arm(bad)
    assert message in str(error.value)
    assert isinstance(error.value, ValueError) and isinstance(error.value, flexlink.Error)
    code, _, err = run_cli("simulate", bad, "-o", tmp_path / "out.csv", check=False)
    assert code == 2
    assert str(error.value) in err  # the same message, word for word
    with pytest.raises(flexlink.InputError) as from_text:
        flexlink.arm_from_yaml(text, name=str(bad))
    assert str(from_text.value) == str(error.value)


def test_dict_errors_name_the_key():
    with pytest.raises(flexlink.InputError, match=r"links\[0\]\.modes: expected a whole number"):
        flexlink.arm_from_dict({"links": [{"length": 1, "density": 1, "rigidity": 1,
                                           "modes": 2.5}]})
    with pytest.raises(flexlink.InputError, match="missing required key 'links'"):
        flexlink.arm_from_dict({"name": "no links"})


def test_overrides():
    heavy = flexlink.load_arm(PAPER, overrides={"payload.mass": 0.5})
    light = flexlink.load_arm(PAPER)
    f_heavy = heavy.modal_table()[1]["modes"][0]["frequency_hz"]
    f_light = light.modal_table()[1]["modes"][0]["frequency_hz"]
    assert f_heavy < f_light  # a heavier payload lowers link 2's first frequency
    assert flexlink.load_arm(PAPER, overrides={"model": "nonlinear"}).model == "nonlinear"
    lists = flexlink.load_arm(PAPER, overrides={"scenarios.fig5.initial.q": np.zeros(6),
                                                "links[1].rigidity": 2.0})
    assert lists.modes == [2, 2]


@pytest.mark.parametrize("overrides, message", [
    ({"links[0].modes": 0.5}, "(override): links[0].modes: expected a whole number"),
    ({"links[7].modes": 1}, "override links[7].modes: links has 2 entries, no [7]"),
    ({"name.first": 1}, "override name.first: name is a value, not a mapping"),
    ({"links.0.modes": 4}, "override links.0.modes: links is a list: write links[0].modes "
                           "(lists take [index], links has 2 entries)"),
    ({"links.modes": 4}, "links is a list: write links[i].modes (lists take [index]"),
    ({"links[x]": 1}, "expected a list index in [], got 'x'"),
    ({"payload.colour": "red"}, "payload.colour: unknown key"),
    ({"links[0].modes": 4}, "scenarios.fig5.initial.q: expected 8 numbers, got 6"),
])
def test_override_errors(overrides, message):
    with pytest.raises(flexlink.InputError) as error:
        flexlink.load_arm(PAPER, overrides=overrides)
    assert message in str(error.value)


def test_scenario_damping():
    # fig10 is the damped run: its arm has a nonzero D, the default (fig9) none
    plain = flexlink.load_arm(PAPER)
    damped = flexlink.load_arm(PAPER, scenario="fig10")
    assert np.all(flexlink.damping(plain) == 0)
    assert np.any(flexlink.damping(damped) != 0)
    assert np.array_equal(flexlink.damping(plain.with_scenario_damping("fig10")),
                          flexlink.damping(damped))
    with pytest.raises(flexlink.InputError, match=r"unknown scenario 'nope' \(the file defines: fig5, fig6"):
        flexlink.load_arm(PAPER, scenario="nope")


def test_the_readme_set_example_runs():
    # the README's own --set example (it once named links[1].payload, which does not exist)
    import re
    import shlex
    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    line = next(m.group(1) for m in re.finditer(r"`(--set [^`]*)`", readme)
                if "--set" in m.group(1).split()[0] and m.group(1).count("--set") > 1)
    code, _, err = run_cli("modes", PAPER, *shlex.split(line), check=False)
    assert code == 0, err
