"""flexlink's FMUs under FMPy (from PyPI, in the virtual environment tests/fmu/run creates):
schema and consistency, Model Exchange under FMPy's CVODE and Co-Simulation against
`flexlink simulate`, directional derivatives against central differences, instances of two arms
in one process, their lifecycle without growth, and a bad call sequence.

Environment (set by ctest `fmu`): FLEXLINK_CLI, FLEXLINK_EXAMPLES, FLEXLINK_FMU_BINARY."""
import ctypes
import os
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

CLI = os.environ["FLEXLINK_CLI"]
EXAMPLES = pathlib.Path(os.environ["FLEXLINK_EXAMPLES"])
PAPER = EXAMPLES / "de_luca_siciliano_1991.yaml"
ELASTIC = EXAMPLES / "elastic_joints.yaml"

# Fig. 9: 0.2 N m at both joints, -0.2 N m from 0.5 s, 0 from 1 s (times repeated at the steps)
FIG9 = np.array([(0.0, 0.2, 0.2), (0.5, 0.2, 0.2), (0.5, -0.2, -0.2), (1.0, -0.2, -0.2),
                 (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)],
                dtype=[("time", np.float64), ("u1", np.float64), ("u2", np.float64)])


def last_rows_at(times, wanted):
    """The index of the last row at each wanted time (FMPy also records the events' rows)."""
    rows = []
    for t in wanted:
        at = np.nonzero(np.abs(times - t) < 1e-9)[0]
        assert len(at), f"no sample at t = {t}"
        rows.append(at[-1])
    return np.array(rows)


def cli(*args):
    done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done


def csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {name: data[:, k] for k, name in enumerate(names)}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fmu")
    made = {}
    for name, arm, extra in [("paper", PAPER, []),
                             ("three_link", EXAMPLES / "three_link.yaml", []),
                             ("nonlinear", EXAMPLES / "nonlinear_two_link.yaml", []),
                             ("elastic", ELASTIC, [])]:
        path = tmp / f"{name}.fmu"
        cli("fmu", arm, "-o", path, *extra)
        made[name] = path
    return tmp, made


@pytest.mark.parametrize("name", ["paper", "three_link", "nonlinear", "elastic"])
def test_validate_fmu_finds_no_problem(fmus, name):
    _, made = fmus
    problems = validate_fmu(str(made[name]))
    assert problems == [], problems


def test_the_binary_needs_the_c_and_cxx_runtime_and_what_the_fmu_carries(fmus):
    tmp, made = fmus
    unpacked = pathlib.Path(extract(str(made["paper"]), unzipdir=str(tmp / "unpacked")))
    folder = unpacked / "binaries" / "linux64"
    binary = folder / "paper.so"
    needed = subprocess.run(["ldd", str(binary)], capture_output=True, text=True).stdout
    print(needed)
    runtime = ("linux-vdso", "libstdc++", "libm.", "libgcc_s", "libc.", "ld-linux")
    for line in needed.strip().splitlines():
        name = os.path.basename(line.split()[0])
        if not name.startswith(runtime):  # everything else resolves inside the FMU
            assert str(folder) in line, line
    assert "not found" not in needed


def test_co_simulation_reproduces_flexlink_simulate_with_the_same_rk4_step(fmus):
    tmp, made = fmus
    cli("simulate", PAPER, "--scenario", "fig9", "--output-step", "0.01", "-o", tmp / "rk4.csv")
    reference = csv(tmp / "rk4.csv")
    result = simulate_fmu(str(made["paper"]), fmi_type="CoSimulation", stop_time=2.0,
                          output_interval=0.01, input=FIG9, start_values={"rk4_step": 1e-3},
                          output=["theta1", "theta2", "tip_x", "tip_y"])
    rows = last_rows_at(result["time"], reference["t"])
    for name in ("theta1", "theta2", "tip_x", "tip_y"):
        np.testing.assert_allclose(result[name][rows], reference[name], rtol=0, atol=1e-9,
                                   err_msg=name)


@pytest.mark.parametrize("method", ["bdf", "adams"])
def test_co_simulation_by_cvode_reproduces_flexlink_simulate_by_cvode(fmus, method):
    # the torque changes at 0.5 s and 1 s, both communication points: the FMU's CVODE restarts
    # there (and only there), as `flexlink simulate` does at the profile's discontinuities
    tmp, made = fmus
    cli("simulate", PAPER, "--scenario", "fig9", "--integrator", "cvode", "--rtol", "1e-11",
        "--atol", "1e-13", "--output-step", "0.01", "-o", tmp / "cvode-cs.csv")
    reference = csv(tmp / "cvode-cs.csv")
    enumeration = {"bdf": 2, "adams": 3}[method]
    result = simulate_fmu(str(made["paper"]), fmi_type="CoSimulation", stop_time=2.0,
                          output_interval=0.01, input=FIG9, relative_tolerance=1e-10,
                          start_values={"integrator": enumeration, "cvode_atol": 1e-12},
                          output=["theta1", "theta2", "tip_x", "tip_y"])
    rows = last_rows_at(result["time"], reference["t"])
    for name in ("theta1", "theta2", "tip_x", "tip_y"):
        np.testing.assert_allclose(result[name][rows], reference[name], rtol=0, atol=1e-7,
                                   err_msg=name)


def test_co_simulation_parameters_read_back_and_refuse_bad_values(fmus):
    tmp, made = fmus
    description, _, fmu = instantiate(made["paper"], "cs", tmp, "parameters")
    refs = {v.name: v.valueReference for v in description.modelVariables}
    kinds = {v.name: v.type for v in description.modelVariables}
    assert kinds["integrator"] == "Enumeration"
    fmu.instantiate()
    assert fmu.getInteger([refs["integrator"]]) == [1]  # rk4 by default
    assert fmu.getReal([refs["cvode_rtol"]]) == [1e-8]
    fmu.setupExperiment(tolerance=1e-7, startTime=0.0)  # the importer's tolerance: CVODE's rtol
    assert fmu.getReal([refs["cvode_rtol"]]) == [1e-7]
    for bad in (0, 4, -1):
        with pytest.raises(Exception):
            fmu.setInteger([refs["integrator"]], [bad])
    for name, bad in (("cvode_rtol", 0.0), ("cvode_atol", -1e-9), ("cvode_max_step", -1.0),
                      ("rk4_step", 2.0)):
        with pytest.raises(Exception):
            fmu.setReal([refs[name]], [bad])
    with pytest.raises(Exception):
        fmu.getReal([refs["integrator"]])  # an Enumeration: Integer calls only
    fmu.setInteger([refs["integrator"]], [2])
    fmu.setReal([refs["cvode_max_step"]], [1e-3])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(Exception):
        fmu.setInteger([refs["integrator"]], [1])  # fixed after initialization
    for k in range(10):
        fmu.doStep(0.01 * k, 0.01)
    assert fmu.getInteger([refs["integrator"]]) == [2]
    fmu.terminate()
    fmu.freeInstance()


def test_model_exchange_under_fmpys_cvode_reproduces_flexlink_simulate(fmus):
    tmp, made = fmus
    cli("simulate", PAPER, "--scenario", "fig9", "--integrator", "cvode", "--rtol", "1e-11",
        "--atol", "1e-13", "--output-step", "0.01", "-o", tmp / "cvode.csv")
    reference = csv(tmp / "cvode.csv")
    result = simulate_fmu(str(made["paper"]), fmi_type="ModelExchange", solver="CVode",
                          relative_tolerance=1e-11, stop_time=2.0, output_interval=0.01,
                          input=FIG9, output=["theta1", "theta2", "tip_x", "tip_y"])
    times = np.asarray(result["time"])
    for name in ("theta1", "theta2", "tip_x", "tip_y"):
        at = np.interp(reference["t"], times, result[name])
        np.testing.assert_allclose(at, reference[name], rtol=0, atol=1e-6, err_msg=name)


def test_elastic_joints_under_both_interfaces_reproduce_flexlink_simulate(fmus):
    # the arm with elastic joints: its motor angles are states, its inputs the motor torques
    tmp, made = fmus
    description = read_model_description(str(made["elastic"]))
    names = [v.name for v in description.modelVariables]
    assert "theta_m1" in names and "dtheta_m2" in names and len(description.derivatives) == 16
    cli("simulate", ELASTIC, "--scenario", "fig9", "--rtol", "1e-11", "--atol", "1e-13",
        "--output-step", "0.01", "-o", tmp / "elastic.csv")
    reference = csv(tmp / "elastic.csv")
    motors = FIG9.copy()
    motors["u1"] /= 50.0  # the file's 0.004 N m at the motors
    motors["u2"] /= 50.0
    wanted = ["theta1", "theta2", "theta_m1", "tip_x", "tip_y"]
    cs = simulate_fmu(str(made["elastic"]), fmi_type="CoSimulation", stop_time=2.0,
                      output_interval=0.01, input=motors, relative_tolerance=1e-10,
                      start_values={"integrator": 2, "cvode_atol": 1e-12}, output=wanted)
    rows = last_rows_at(cs["time"], reference["t"])
    for name in wanted:
        scale = 50.0 if name == "theta_m1" else 1.0
        np.testing.assert_allclose(cs[name][rows], reference[name], rtol=0, atol=1e-7 * scale,
                                   err_msg=name)
    me = simulate_fmu(str(made["elastic"]), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-11, stop_time=2.0, output_interval=0.01,
                      input=motors, output=wanted)
    times = np.asarray(me["time"])
    for name in wanted:
        scale = 50.0 if name == "theta_m1" else 1.0
        at = np.interp(reference["t"], times, me[name])
        np.testing.assert_allclose(at, reference[name], rtol=0, atol=1e-6 * scale, err_msg=name)


def states_array(values):
    return (ctypes.c_double * len(values))(*values)


def initialise(fmu):
    """An instantiated FMU through initialization (start time 0)."""
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def instantiate(path, kind, tmp, label):
    description = read_model_description(str(path))
    unzipped = extract(str(path), unzipdir=str(tmp / f"unzipped-{label}"))
    cls = FMU2Model if kind == "me" else FMU2Slave
    identifier = (description.modelExchange if kind == "me" else description.coSimulation)
    fmu = cls(guid=description.guid, unzipDirectory=unzipped,
              modelIdentifier=identifier.modelIdentifier, instanceName=label)
    return description, unzipped, fmu


@pytest.mark.parametrize("name", ["paper", "elastic"])
def test_directional_derivatives_equal_central_differences(fmus, name):
    tmp, made = fmus
    description, _, fmu = instantiate(made[name], "me", tmp, "jacobian-" + name)
    refs = {v.name: v.valueReference for v in description.modelVariables}
    fmu.instantiate()
    initialise(fmu)
    fmu.enterContinuousTimeMode()
    n_states = len(description.derivatives)
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-0.5, 0.5, 2), rng.uniform(-0.01, 0.01, 4),
                        rng.uniform(-1, 1, 6)])
    if name == "elastic":  # the motors near r theta (the springs twisted a little), their rates
        x = np.concatenate([x[:6], 50 * x[:2] + rng.uniform(-0.2, 0.2, 2), x[6:12],
                            50 * x[6:8] + rng.uniform(-5, 5, 2)])
    assert len(x) == n_states
    fmu.setReal([refs["u1"], refs["u2"]], [0.13, -0.07])
    fmu.setContinuousStates(states_array(x), n_states)
    ders = [d.variable.valueReference for d in description.derivatives]
    states = [d.variable.derivative.valueReference for d in description.derivatives]
    known = states + [refs["u1"], refs["u2"]]

    def derivatives_at(xs, us):
        fmu.setReal([refs["u1"], refs["u2"]], list(us))
        fmu.setContinuousStates(states_array(xs), n_states)
        dx = states_array(np.zeros(n_states))
        fmu.getDerivatives(dx, n_states)
        return np.array(dx[:])

    u = np.array([0.13, -0.07])
    for k, ref in enumerate(known):
        direction = np.zeros(len(known))
        direction[k] = 1.0
        fmu.setReal([refs["u1"], refs["u2"]], u.tolist())
        fmu.setContinuousStates(states_array(x), n_states)
        analytic = np.array(fmu.getDirectionalDerivative(ders, [ref], [1.0]))
        # sixth-order central differences at h = 1e-3: truncation ~h^6, rounding ~1e-13 / h
        h = 1e-3
        dx, du = direction[:n_states] * h, direction[n_states:] * h
        f = {j: derivatives_at(x + j * dx, u + j * du) for j in (-3, -2, -1, 1, 2, 3)}
        central = (45 * (f[1] - f[-1]) - 9 * (f[2] - f[-2]) + (f[3] - f[-3])) / (60 * h)
        scale = max(1.0, np.abs(central).max())
        assert np.abs(analytic - central).max() < 1e-7 * scale, (k, analytic, central)
    # the outputs' directions (the FMU differences them itself) against outputs read either side
    outputs = [refs[name] for name in ("tip_x", "tip_y", "tip_deflection1", "energy")]

    def outputs_at(xs):
        fmu.setContinuousStates(states_array(xs), n_states)
        return np.array(fmu.getReal(outputs))

    for k in range(n_states):
        dx = np.zeros(n_states)
        dx[k] = 1e-3
        fmu.setContinuousStates(states_array(x), n_states)
        analytic = np.array(fmu.getDirectionalDerivative(outputs, [states[k]], [1.0]))
        f = {j: outputs_at(x + j * dx) for j in (-3, -2, -1, 1, 2, 3)}
        central = (45 * (f[1] - f[-1]) - 9 * (f[2] - f[-2]) + (f[3] - f[-3])) / (60 * 1e-3)
        assert np.abs(analytic - central).max() < 1e-6 * max(1.0, np.abs(central).max()), k
    fmu.terminate()
    fmu.freeInstance()


def test_two_arms_in_one_process_and_a_thousand_lifecycles_without_growth(fmus):
    tmp, made = fmus
    _, _, paper = instantiate(made["paper"], "cs", tmp, "paper")
    _, _, three = instantiate(made["three_link"], "cs", tmp, "three")

    def rss_kb():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024

    def cycle(fmu):
        fmu.instantiate()
        initialise(fmu)
        fmu.doStep(0.0, 0.01)
        fmu.reset()
        fmu.fmi2FreeInstance(fmu.component)  # (FMPy's freeInstance also unloads the library)

    for _ in range(50):  # warm up the allocator
        cycle(paper), cycle(three)
    before = rss_kb()
    for _ in range(1000):
        cycle(paper), cycle(three)
    grown = rss_kb() - before
    assert grown < 2048, f"resident memory grew by {grown} kB over 1000 lifecycles"
    # both at once: the three-link arm has 3 inputs, the paper's 2
    paper.instantiate(), three.instantiate()
    for fmu in (paper, three):
        initialise(fmu)
        fmu.doStep(0.0, 0.1)
    paper.freeInstance(), three.freeInstance()


def test_a_bad_call_sequence_returns_errors_and_logs_why(fmus):
    tmp, made = fmus
    description, _, fmu = instantiate(made["paper"], "cs", tmp, "bad")
    fmu.instantiate(loggingOn=True)
    with pytest.raises(Exception, match="status 3"):
        fmu.doStep(0.0, 0.01)  # before initialization
    fmu.reset()
    initialise(fmu)
    with pytest.raises(Exception):
        fmu.doStep(1.0, 0.01)  # not the FMU's time
    with pytest.raises(Exception):
        fmu.setReal([0], [float("nan")])
    with pytest.raises(Exception):
        fmu.setReal([999999], [1.0])
    fmu.doStep(0.0, 0.01)  # still usable after refused calls
    fmu.terminate()
    with pytest.raises(Exception):
        fmu.doStep(0.01, 0.01)  # after terminate
    fmu.freeInstance()


def test_a_state_outside_the_model_is_an_error_not_nan(fmus):
    tmp, made = fmus
    description, _, fmu = instantiate(made["paper"], "me", tmp, "indefinite")
    refs = {v.name: v.valueReference for v in description.modelVariables}
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    # a metre of deflection on a 0.5 m link, link 2 at 1.5 rad: B(q) is indefinite there
    fmu.setReal([refs["theta2"], refs["delta1_1"]], [1.5, 1.0])
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    with pytest.raises(Exception):
        fmu.getDerivatives(states_array(np.zeros(12)), 12)
    fmu.freeInstance()


def test_errors_reach_the_importer_through_the_fmi_logger(fmus, capsys):
    tmp, made = fmus
    # an FMU whose arm file was changed after it was written: instantiation names the key
    import zipfile
    broken = tmp / "broken.fmu"
    with zipfile.ZipFile(made["paper"]) as source, zipfile.ZipFile(broken, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "resources/arm.yaml":
                data = data.replace(b"density: 0.2", b"density: -0.2", 1)
            target.writestr(item, data)
    description, _, fmu = instantiate(broken, "cs", tmp, "broken")
    with pytest.raises(Exception):
        fmu.instantiate()
    logged = capsys.readouterr().out
    assert "[ERROR]" in logged and "arm.yaml:" in logged and "density" in logged, logged
    # a call out of sequence says which rule it broke
    _, _, fmu = instantiate(made["paper"], "cs", tmp, "sequence")
    fmu.instantiate()
    with pytest.raises(Exception):
        fmu.doStep(0.0, 0.01)
    logged = capsys.readouterr().out
    assert "fmi2DoStep: not allowed in instantiated" in logged, logged
    fmu.freeInstance()
