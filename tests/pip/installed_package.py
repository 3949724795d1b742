"""The package as `pip install .` installs it (run by tests/pip/run from the clone, with the
virtual environment's python): imported from site-packages, a Release build that does not warn,
the README's Python example as written, and the batched call on the fixed-size path.

    installed_package.py README.md"""
import pathlib
import re
import sys
import sysconfig

import warnings

import numpy as np

warnings.filterwarnings("error", message="flexlink's extension is a")  # a non-Release build
import flexlink  # noqa: E402

readme = pathlib.Path(sys.argv[1]).read_text()

where = pathlib.Path(flexlink.__file__).resolve()
site = pathlib.Path(sysconfig.get_paths()["purelib"]).resolve()
assert site in where.parents, f"flexlink imported from {where}, not from {site}"
info = flexlink.build_info()
print("pip_install: flexlink", info)
assert info["build_type"] == "Release" and info["optimized"] and not info["assertions"], info

# the README's Python example, as written (the first ```python block of "## Python")
section = readme[readme.index("\n## Python"):]
example = re.search(r"```python\n(.*?)```", section, re.S).group(1)
namespace = {}
exec(compile(example, "README.md (Python)", "exec"), namespace)
run, table = namespace["run"], namespace["table"]
assert run.t[-1] == 2.0 and np.all(np.isfinite(run.q)), "the Fig. 9 run"
assert len(table) == 3 and all(s == "ok" for s in table.column("status")), table.csv

# the batched path answers what single calls answer, on Arm<2, 2>
arm = namespace["arm"]
assert arm.fixed_size == "Arm<2, 2>", arm.fixed_size
rng = np.random.default_rng(7)
Q = np.zeros((100, 6))
Q[:, :2] = rng.uniform(-1, 1, (100, 2))
QD, U = rng.uniform(-1, 1, (100, 6)), rng.uniform(-0.5, 0.5, (100, 2))
batch = flexlink.forward_dynamics(arm, Q, QD, U)
single = np.array([flexlink.forward_dynamics(arm, Q[k], QD[k], U[k]) for k in range(100)])
np.testing.assert_array_equal(batch, single)
print("pip_install: the README's example ran through the installed package")
