"""flexlink: closed-form dynamics of planar multilink flexible (lightweight) robot arms.

The model of De Luca & Siciliano (1991): links as Euler-Bernoulli beams clamped at the hub,
assumed modes with the mass boundary conditions of the distal chain, and the equations of
motion (eq. 25)

    B(q) qdd + h(q, qd) + K q + D qd + g(q) = Q u,   q = (theta_1..theta_n, delta_11..delta_nm),

in the paper's first-order form (model "first_order", the default), with exact end rotations,
axial foreshortening and the full kinetic energy (model "nonlinear"), or as geometrically exact
inextensible rods valid at any deflection (model "geometrically_exact"). SI units throughout:
angles in rad, deflection coordinates in m (mode shapes normalised as in the paper), torques in
N m, times in s.

Arms come from YAML arm files (the CLI's schema, docs/cli.md "YAML arm files") or Python dicts::

    import flexlink
    arm = flexlink.load_arm("examples/de_luca_siciliano_1991.yaml")
    B = flexlink.inertia(arm, q)                     # (N, N)
    qdd = flexlink.forward_dynamics(arm, Q, QD, U)   # rows of states -> rows of accelerations
    run = flexlink.simulate(arm, scenario="fig9")    # run.t, run.q, run.qd, run.u, run.tip

Functions of one state take 1-D arrays; those marked "row-wise" also take 2-D arrays (one
state per row; 1-D arguments are broadcast over the rows) and loop in C++ without the GIL.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _flexlink as _core

if int(np.__version__.split(".")[0]) > _core._numpy_major_supported:
    # (arrays would be read with the wrong layout: wrong numbers, then a crash)
    raise ImportError(
        f"flexlink's extension was built with pybind11 {_core._pybind11_version}, which reads "
        f"NumPy {_core._numpy_major_supported}.x arrays only, but this interpreter has NumPy "
        f"{np.__version__} ({np.__file__}). Use the interpreter it was built for (Debian's "
        "/usr/bin/python3 with python3-numpy), or rebuild it with pybind11 >= 2.12.")
from ._flexlink import (  # noqa: F401  (re-exported)
    Arm,
    DimensionMismatch,
    Error,
    InputError,
    InvalidParameter,
    NumericalFailure,
)

__version__ = _core.__version__


class SlowBuildWarning(RuntimeWarning):
    """The extension is not a Release build: evaluations are many times slower than measured."""


def build_info() -> dict:
    """How the extension was built: version, build_type (CMake's: "Release" for `pip install .`
    and the README's CMake install), optimized (-O1 or more), assertions, compiler, flags (the
    processor flags of FLEXLINK_NATIVE, "-march=native" by default, "" for a portable build),
    pybind11, numpy_major (the NumPy major version its arrays are read for)."""
    return {"version": _core.__version__, "build_type": _core._build_type,
            "optimized": bool(_core._optimized), "assertions": bool(_core._assertions),
            "compiler": _core._compiler, "flags": _core._compile_flags,
            "pybind11": _core._pybind11_version,
            "numpy_major": int(_core._numpy_major_supported)}


if _core._build_type != "Release":  # (once: a module's body runs at its first import only)
    warnings.warn(
        f"flexlink's extension is a {_core._build_type} build ({os.path.dirname(_core.__file__)}"
        "), many times slower than the Release build the docs measure; install with "
        "`pip install .` or the README's CMake route for a Release build", SlowBuildWarning,
        stacklevel=2)

__all__ = [
    "Arm", "Error", "InputError", "InvalidParameter", "DimensionMismatch", "NumericalFailure",
    "IntegrationError", "OutsideModelWarning", "SlowBuildWarning", "Trajectory", "build_info",
    "load_arm", "arm_from_yaml", "arm_from_dict",
    "inertia", "bias", "coriolis_matrix", "inertia_rate", "stiffness", "damping",
    "input_matrix", "generalized_gravity", "gravity_stiffness",
    "forward_dynamics", "inverse_dynamics", "joint_space_inverse_dynamics",
    "kinetic_energy", "elastic_energy", "gravitational_energy", "total_energy",
    "tip_position", "tip_velocity", "tip_jacobian", "tip_deflections", "point_position",
    "point_jacobian", "joint_positions", "link_deflection", "mode_shapes",
    "holding_equilibrium", "static_equilibrium", "linearize", "arm_modes", "model_validity",
    "inverse_dynamics_derivatives", "forward_dynamics_derivatives", "rk4_linearization",
    "regressor", "regressor_parameters", "regressor_names",
    "simulate", "sweep", "SweepTable", "animate", "export_fmu",
]

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Optional[Mapping[str, Any]]


def _override_pairs(overrides: Overrides):
    """{key path: value} as (key, YAML text) pairs; JSON is YAML, so values are JSON-encoded."""
    if not overrides:
        return []
    pairs = []
    for key, value in overrides.items():
        if isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, np.generic):
            value = value.item()
        pairs.append((str(key), json.dumps(value)))
    return pairs


# ----------------------------------------------------------------------------------- arms

def load_arm(path: PathLike, *, overrides: Overrides = None, scenario: str = "",
             fixed_size: bool = True) -> Arm:
    """The arm of a YAML arm file (docs/cli.md "YAML arm files"), validated as `flexlink simulate` does.

    overrides:  {key path: value} applied to the file before it is read, e.g.
                {"payload.mass": 0.2, "links[1].rigidity": 2.0} (the CLI's
                --set); the changed file is validated as a whole.
    scenario:   whose damping D the arm gets (default: the file's default scenario, as
                `flexlink eval`); simulate() always uses the damping of the scenario it runs.
    fixed_size: dispatch the hot paths to a compiled fixed-size arm type when one exists for
                these sizes (Arm.fixed_size names it); False: the run-time-sized arm only.

    Raises InputError ("FILE:LINE:COL: key: message") for a bad file.
    """
    return _core.load_arm(os.fspath(path), fixed_size, scenario, _override_pairs(overrides))


def arm_from_yaml(text: str, *, name: str = "<yaml>", overrides: Overrides = None,
                  scenario: str = "", fixed_size: bool = True) -> Arm:
    """The arm of YAML text in the arm-file schema; `name` stands for the file in messages."""
    return _core.arm_from_text(text, name, fixed_size, scenario, _override_pairs(overrides))


def arm_from_dict(spec: Mapping[str, Any], *, name: str = "<dict>", overrides: Overrides = None,
                  scenario: str = "", fixed_size: bool = True) -> Arm:
    """The arm of a dict in the arm-file schema (the same keys, checks and messages), e.g.

        flexlink.arm_from_dict({"links": [{"length": 0.5, "density": 0.2, "rigidity": 1.0,
                                           "modes": 2, "hub_mass": 1.0, "hub_inertia": 0.1}]})
    """
    def plain(value):
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, np.generic):
            return value.item()
        if hasattr(value, "__dataclass_fields__"):
            import dataclasses
            return plain(dataclasses.asdict(value))
        if isinstance(value, Mapping):
            return {str(k): plain(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [plain(v) for v in value]
        return value
    text = json.dumps(plain(spec), indent=1)  # JSON is YAML; one key per line for locations
    return arm_from_yaml(text, name=name, overrides=overrides, scenario=scenario,
                         fixed_size=fixed_size)


# ------------------------------------------------------------------------ model at a state

def inertia(arm: Arm, q) -> np.ndarray:
    """B(q), the (N, N) inertia matrix (eq. 25; first-order model: eqs. 30-34)."""
    return _core.inertia(arm, q)


def bias(arm: Arm, q, qd) -> np.ndarray:
    """h(q, qd), Coriolis and centrifugal forces (eq. 26); row-wise."""
    return _core.bias(arm, q, qd)


def coriolis_matrix(arm: Arm, q, qd) -> np.ndarray:
    """C(q, qd) with C qd = h and Bdot - 2C skew-symmetric (Christoffel symbols of B)."""
    return _core.coriolis_matrix(arm, q, qd)


def inertia_rate(arm: Arm, q, qd) -> np.ndarray:
    """dB/dt along qd, = C + C^T."""
    return _core.inertia_rate(arm, q, qd)


def stiffness(arm: Arm) -> np.ndarray:
    """K = diag(0, .., omega_ij^2 m_i) [N/m per unit deflection] (eq. 35), as an (N, N) matrix."""
    return _core.stiffness(arm)


def damping(arm: Arm) -> np.ndarray:
    """D, joint viscous friction and structural damping (diagonal, (N, N))."""
    return _core.damping(arm)


def input_matrix(arm: Arm) -> np.ndarray:
    """Q = [I_n 0]^T, (N, n): the joint torques act on the joint angles (eq. 25)."""
    return _core.input_matrix(arm)


def generalized_gravity(arm: Arm, q) -> np.ndarray:
    """g(q) = dU/dq of the gravitational potential [N m, N]; zero for the horizontal arm;
    row-wise."""
    return _core.generalized_gravity(arm, q)


def gravity_stiffness(arm: Arm, q) -> np.ndarray:
    """dg/dq (N, N)."""
    return _core.gravity_stiffness(arm, q)


def forward_dynamics(arm: Arm, q, qd, u) -> np.ndarray:
    """qdd = B^-1 (Q u - h - K q - D qd - g) (eq. 25); row-wise (2-D: one state per row, the
    loop in C++ on the fixed-size type when there is one, without the GIL). A state where B(q)
    is not positive definite (the first-order model at large deflections) gives a row of NaN;
    model_validity() says why."""
    return _core.forward_dynamics(arm, q, qd, u)


def inverse_dynamics(arm: Arm, q, qd, qdd) -> np.ndarray:
    """B qdd + h + K q + D qd + g (N entries); the first n are the joint torques, the rest
    must vanish for a motion the arm can make; row-wise."""
    return _core.inverse_dynamics(arm, q, qd, qdd)


def joint_space_inverse_dynamics(arm: Arm, q, qd, theta_ddot):
    """(u, qdd): the joint torques that give joint accelerations theta_ddot (n entries) with
    the deflections free, and the accelerations that follow (the flexible arm's computed
    torque). Raises NumericalFailure if the deflection block of B is not positive definite."""
    return _core.joint_space_inverse_dynamics(arm, q, qd, theta_ddot)


def kinetic_energy(arm: Arm, q, qd):
    """T = 1/2 qd^T B(q) qd [J]; row-wise (a float for one state)."""
    return _core.kinetic_energy(arm, q, qd)


def elastic_energy(arm: Arm, q) -> float:
    """1/2 q^T K q [J]."""
    return _core.elastic_energy(arm, q)


def gravitational_energy(arm: Arm, q) -> float:
    """U_g(q) [J] (zero for the horizontal arm)."""
    return _core.gravitational_energy(arm, q)


def total_energy(arm: Arm, q, qd):
    """Kinetic + elastic + gravitational energy [J]; row-wise."""
    return _core.total_energy(arm, q, qd)


# ------------------------------------------------------------------------------ kinematics

def tip_position(arm: Arm, q) -> np.ndarray:
    """r_{n+1}, the tip in the base frame [m] (eq. 2); row-wise ((rows, 2) for 2-D q)."""
    return _core.tip_position(arm, q)


def tip_velocity(arm: Arm, q, qd) -> np.ndarray:
    """d r_{n+1}/dt [m/s]."""
    return _core.tip_velocity(arm, q, qd)


def tip_jacobian(arm: Arm, q) -> np.ndarray:
    """d r_{n+1}/dq, (2, N)."""
    return _core.tip_jacobian(arm, q)


def tip_deflections(arm: Arm, q) -> np.ndarray:
    """y_i(l_i), each link's transverse tip deflection [m] (n entries); row-wise."""
    return _core.tip_deflections(arm, q)


def point_position(arm: Arm, link: int, x: float, q) -> np.ndarray:
    """The point at distance x [m] along link `link` (0-based), in the base frame [m]."""
    return _core.point_position(arm, link, x, q)


def point_jacobian(arm: Arm, link: int, x: float, q) -> np.ndarray:
    """d point_position / dq, (2, N)."""
    return _core.point_jacobian(arm, link, x, q)


def link_deflection(arm: Arm, link: int, x, q) -> np.ndarray:
    """y_i(x) = sum_j phi_ij(x) delta_ij, the transverse deflection of link `link` (0-based) at
    distance x [m] from its hub (x: a number or an array), in the link's frame [m] (eq. 12)."""
    return _core.link_deflection(arm, link, x, q)


def mode_shapes(arm: Arm, link: int, x) -> np.ndarray:
    """phi_ij(x) of link `link` (0-based) at the points x [m]: an array (len(x), m_i), the
    clamped-mass mode shapes normalised as in the paper (eq. 30)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    first = arm.links + sum(arm.modes[:link])
    shapes = np.empty((x.size, arm.modes[link]))
    for j in range(arm.modes[link]):
        q = np.zeros(arm.coordinates)
        q[first + j] = 1.0
        shapes[:, j] = link_deflection(arm, link, x, q)
    return shapes


def joint_positions(arm: Arm, q) -> np.ndarray:
    """Joint positions r_1 (= 0) .. r_n and the tip r_{n+1} as columns, (2, n + 1) [m]."""
    return _core.joint_positions(arm, q)


# -------------------------------------------------------- equilibria, linearisation, modes

def holding_equilibrium(arm: Arm, theta):
    """(q, u): the deflections at rest with the joints held at theta under gravity
    (K delta + g_delta = 0, Newton) and the holding torques u = g_theta. With elastic joints
    q also holds the motor angles theta_m = r (theta + tau / k) and u the motor torques
    tau / r."""
    return _core.holding_equilibrium(arm, theta)


def static_equilibrium(arm: Arm, u, start):
    """(q, u): the rest configuration under constant torques u with the joints free (Newton
    from `start`); raises NumericalFailure without gravity (the joints have no rest)."""
    return _core.static_equilibrium(arm, u, start)


def linearize(arm: Arm, q0, u0=None):
    """(A, B_u) of x = (q, qd) about the equilibrium (q0, 0, u0) (default u0 = 0):
    A = [[0, I], [-B^-1 (K + dg/dq), -B^-1 D]], B_u = [[0], [B^-1 Q]]. Raises InvalidParameter
    if (q0, u0) is not an equilibrium."""
    if u0 is None:
        u0 = np.zeros(arm.links)
    return _core.linearize(arm, q0, u0)


def inverse_dynamics_derivatives(arm: Arm, q, qd, qdd):
    """(dtau/dq, dtau/dqd, dtau/dqdd = B) of tau = B qdd + h + K q + D qd + g at any state
    (N x N each). First-order model in closed form; nonlinear and geometrically exact models
    dtau/dq exact, by forward-mode automatic differentiation of their recursion; dtau/dqd =
    2 C + D."""
    return _core.inverse_dynamics_derivatives(arm, q, qd, qdd)


def forward_dynamics_derivatives(arm: Arm, q, qd, u):
    """(qdd, dqdd/dq, dqdd/dqd, dqdd/du) at any state: dqdd/dq = -B^-1 dtau/dq,
    dqdd/dqd = -B^-1 dtau/dqd, dqdd/du = B^-1 Q. Raises NumericalFailure if B(q) is not
    positive definite."""
    return _core.forward_dynamics_derivatives(arm, q, qd, u)


def rk4_linearization(arm: Arm, dt: float, q, qd, u):
    """(q_next, qd_next, A_d, B_d): one RK4 step of length dt [s] with u held (as
    simulate(..., integrator="rk4")) and its exact Jacobians in x = (q, qd): x_next ~
    A_d x + B_d u near the step, for MPC, iLQR and extended Kalman filters."""
    return _core.rk4_linearization(arm, dt, q, qd, u)


def arm_modes(arm: Arm, q0, joints_clamped: bool = True):
    """(frequencies [Hz], mode vectors as columns) of the arm linearised at the equilibrium q0
    (the paper's Sec. VI): joints clamped (deflections only) or free. With elastic joints
    `joints_clamped` clamps the motors (theta_m held, the links swing on the joint springs)."""
    return _core.arm_modes(arm, q0, joints_clamped)


def model_validity(arm: Arm, q) -> dict:
    """A check a controller can call each cycle: B(q) positive definite (min/max eigenvalue,
    their ratio) and the largest tip deflection relative to its link's length."""
    return _core.model_validity(arm, q)


def regressor(arm: Arm, q, qd, qdd) -> np.ndarray:
    """Y(q, qd, qdd) with Y @ regressor_parameters(arm) = B qdd + h + K q + D qd + g
    (first-order model; for identification)."""
    return _core.regressor(arm, q, qd, qdd)


def regressor_parameters(arm: Arm) -> np.ndarray:
    """The parameter vector pi of the regressor (table coefficients, K, D, first moments)."""
    return _core.regressor_parameters(arm)


def regressor_names(arm: Arm) -> list:
    """What each regressor parameter is."""
    return _core.regressor_names(arm)


# ------------------------------------------------------------------------------- simulation

@dataclass
class Trajectory:
    """Samples of a run on its output grid (rows: samples).

    t (S,) [s]; q, qd (S, N); u (S, n) the joint torques applied from each sample on; tip (S, 2)
    [m]; tip_deflection (S, n) [m]; energy (S,) [J]. `failure` is None for a completed run, else
    the reason (the samples up to `failure_time` are kept). `outside_model` is None, or what the
    run reached beyond its model's deflection limit (docs/models.md "Where each model holds";
    simulate also warns with OutsideModelWarning).
    """
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    tip: np.ndarray
    tip_deflection: np.ndarray
    energy: np.ndarray
    steps: int = 0
    rhs_evaluations: int = 0
    wall_seconds: float = 0.0
    integrator: str = ""
    scenario: str = ""
    fixed_size: str = ""
    failure: Optional[str] = None
    failure_time: Optional[float] = None
    coordinate_names: Sequence[str] = field(default_factory=list)
    outside_model: Optional[str] = None

    @property
    def theta(self) -> np.ndarray:
        """Joint angles (S, n) [rad]."""
        return self.q[:, : self.u.shape[1]]

    @property
    def delta(self) -> np.ndarray:
        """Deflection coordinates (S, N - n)."""
        n = self.u.shape[1]
        return self.q[:, n:self.q.shape[1] - self._motors()]

    @property
    def theta_m(self) -> np.ndarray:
        """Motor angles (S, n) [rad] of an arm with elastic joints; (S, 0) with rigid joints."""
        return self.q[:, self.q.shape[1] - self._motors():]

    def _motors(self) -> int:
        return sum(1 for name in self.coordinate_names if name.startswith("theta_m"))

    def relative_energy_drift(self) -> float:
        """max |E(t) - E(0)| / |E(0)| (|E - E0| if E0 = 0)."""
        if len(self.energy) == 0:
            return 0.0
        worst = float(np.max(np.abs(self.energy - self.energy[0])))
        return worst / abs(self.energy[0]) if self.energy[0] != 0 else worst


class OutsideModelWarning(UserWarning):
    """A run went beyond the deflections its model is meant for (Trajectory.outside_model)."""


class IntegrationError(Error):
    """A run could not go on (e.g. B(q) not positive definite: the first-order model at large
    deflections); `.trajectory` holds the samples up to `.time`."""

    def __init__(self, message: str, trajectory: Trajectory):
        super().__init__(message)
        self.trajectory = trajectory
        self.time = trajectory.failure_time


def simulate(arm: Arm, scenario: str = "", *, integrator: Optional[str] = None,
             dt: Optional[float] = None, duration: Optional[float] = None,
             output_step: Optional[float] = None, rtol: Optional[float] = None,
             atol: Optional[float] = None, q0=None, qd0=None,
             controller: Optional[Callable[[float, np.ndarray, np.ndarray], Any]] = None,
             hold_input: Optional[bool] = None, fixed_size: bool = True,
             check: bool = True) -> Trajectory:
    """Runs a scenario of the arm's file, as `flexlink simulate` does, and returns the samples.

    scenario:    its name (default: the file's default scenario; an arm without scenarios
                 moves freely from rest for 2 s with RK4, dt = 1 ms).
    integrator:  "rk4" or "cvode" (default: the scenario's); dt [s] is RK4's step, rtol / atol
                 CVODE's tolerances (an option the integrator does not have is an error).
    duration, output_step [s], q0, qd0 (N entries): override the scenario's.
    controller:  u = controller(t, q, qd) (n torques [N m]) replaces the scenario's torque: a
                 Python function in the loop (RK4 calls it once per step with hold_input, the
                 default, or at every stage). An exception in it ends the run and is re-raised.
    check:       True: raise IntegrationError if the run fails; False: return the samples so
                 far with `failure` set.
    The run uses the damping of its scenario; Ctrl-C stops it (KeyboardInterrupt), also between
    samples far apart.
    """
    request = _core.RunRequest()
    request.scenario = scenario or ""
    request.integrator = integrator or ""
    request.dt = dt
    request.duration = duration
    request.output_step = output_step
    request.rtol = rtol
    request.atol = atol
    request.q0 = None if q0 is None else np.asarray(q0, dtype=float)
    request.qd0 = None if qd0 is None else np.asarray(qd0, dtype=float)
    request.hold_input = hold_input
    request.fixed_size = fixed_size
    raw = _core.simulate(arm, request, controller)
    failure = raw.pop("failure") or None
    failure_time = raw.pop("failure_time")
    failure_time = failure_time if failure else None
    outside = raw.pop("outside_model") or None
    run = Trajectory(**raw, failure=failure, failure_time=failure_time,
                     coordinate_names=list(arm.coordinate_names), outside_model=outside)
    if outside:
        warnings.warn(outside, OutsideModelWarning, stacklevel=2)
    if failure and check:
        raise IntegrationError(failure, run)
    return run


# ----------------------------------------------------------------------------------- views

def animate(path: PathLike, *runs, title: Optional[str] = None, points: int = 24) -> str:
    """Writes the deformed arm of runs, overlaid, as one self-contained HTML page (no network):
    links drawn from the mode shapes and the recorded coordinates, hubs and payload marked, a
    time slider, play / pause and speed, a legend, the time and the tip deflections (as
    `flexlink animate`, docs/cli.md "Animations"). PATH#t=0.5 opens the page at t = 0.5 s.

    runs:   each (arm, trajectory), (arm, "run.csv") (a `flexlink simulate` CSV), or either with
            a label as third item; 1 to 8 runs, each shown at up to 2000 evenly spaced samples.
    points: points drawn per link (2..100).
    Returns the path written (replaced atomically if it exists; never one of the runs' CSVs).
    """
    path = os.fspath(path)
    if not path.endswith((".html", ".htm")):
        raise ValueError(f"path: {path!r}: the page must end in .html")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) \
            or not 2 <= points <= 100:
        raise ValueError(f"points: expected a whole number in 2..100, got {points!r}")
    items = []
    for k, run in enumerate(runs):
        if not isinstance(run, (tuple, list)) or len(run) not in (2, 3) \
                or not isinstance(run[0], Arm):
            raise TypeError(f"runs[{k}]: expected (arm, trajectory or CSV path[, label])")
        arm, data = run[0], run[1]
        if isinstance(data, Trajectory):
            label = run[2] if len(run) == 3 else (data.scenario or f"run {k + 1}")
            items.append((arm, str(label), np.asarray(data.t, float), np.asarray(data.q, float)))
        elif isinstance(data, (str, os.PathLike)):
            csv = os.fspath(data)
            if os.path.exists(path) and os.path.samefile(csv, path):
                raise ValueError(f"path: {path!r} is the input {csv!r}; refusing to overwrite it")
            label = run[2] if len(run) == 3 else os.path.basename(csv)
            items.append((arm, str(label), csv))
        else:
            raise TypeError(f"runs[{k}]: expected a Trajectory or a CSV path, got "
                            f"{type(data).__name__}")
    page = _core.animation_page(items, title if title is not None else "flexlink", int(points))

    def write(temporary):
        with open(temporary, "w", encoding="utf-8") as out:
            out.write(page)
    return _replace_atomically(path, write)


def _replace_atomically(path: str, write: Callable[[str], None]) -> str:
    """Calls write(temporary) on a new file beside `path`, then renames it over `path` with the
    mode of the file it replaces (else the umask's); the temporary is removed on any failure."""
    import tempfile
    directory = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".flexlink-", suffix=os.path.splitext(path)[1],
                                         dir=directory)
    os.close(handle)
    try:
        write(temporary)
        if os.path.exists(path):
            mode = os.stat(path).st_mode & 0o777
        else:
            mask = os.umask(0o022)
            os.umask(mask)
            mode = 0o666 & ~mask
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def export_fmu(arm: Arm, path: PathLike) -> str:
    """Writes `arm` (with the overrides it was loaded with) as an FMI 2.0 FMU for Model Exchange
    and Co-Simulation, as `flexlink fmu` (docs/fmu.md); the file's stem is the model identifier.
    Returns the path (replaced atomically if it exists)."""
    path = os.fspath(path)
    if not path.endswith(".fmu"):
        raise ValueError(f"path: {path!r}: an FMU's file ends in .fmu")
    return _replace_atomically(path, lambda temporary: _core.export_fmu(arm, path, temporary))


from .sweep import SweepTable, sweep  # noqa: E402  (after simulate: it runs cases in C++)
