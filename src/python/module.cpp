// The Python extension flexlink._flexlink: pybind11 bindings of the library and the arm-file
// reader. The Python package (python/flexlink/__init__.py) re-exports these with docstrings
// of its own and adds sweeps; names follow the C++ API in snake_case.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "animation.hpp"
#if FLEXLINK_WITH_FMU
#include "fmu_writer.hpp"
#endif
#include "flexlink/arm/derivatives.hpp"
#include "flexlink/simulate/paper_runs.hpp"
#include "flexlink/simulate/rk4_linearization.hpp"
#include "loaded_arm.hpp"
#include "sweep.hpp"

namespace py = pybind11;
using namespace flexlink;
using namespace flexlink::tools;

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRows = Eigen::Ref<const RowMatrix>;

/// A 1-D array of N, or a 2-D array of rows of N, as rows: the numpy buffer itself when it holds
/// C-contiguous doubles, else a converted copy (kept alive by `array`).
struct Rows {
  py::array_t<double, py::array::c_style | py::array::forcecast> array;
  Eigen::Map<const RowMatrix> data{nullptr, 0, 0};
  bool batch = false;
  /// Row r of the batch (batchRows): one row, 1-D or 2-D, serves every r.
  auto row(long r) const { return data.row(data.rows() == 1 ? 0 : r).transpose(); }
};

Rows asRows(const py::handle& value, long width, const char* name) {
  Rows r;
  r.array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!r.array) {
    if (PyErr_ExceptionMatches(PyExc_MemoryError)) throw py::error_already_set();
    PyErr_Clear();
    throw DimensionMismatch(std::string(name) + ": expected an array of numbers");
  }
  const auto& a = r.array;
  if (a.ndim() == 1) {
    flexlink::detail::requireSize(name, static_cast<long>(a.shape(0)), width);
    new (&r.data) Eigen::Map<const RowMatrix>(a.data(), 1, width);  // Eigen's way to rebind
  } else if (a.ndim() == 2) {
    flexlink::detail::requireSize(std::string(name) + " columns", static_cast<long>(a.shape(1)),
                                  width);
    new (&r.data) Eigen::Map<const RowMatrix>(a.data(), a.shape(0), width);
    r.batch = true;
  } else {
    throw DimensionMismatch(std::string(name) + ": expected a 1-D or 2-D array, got " +
                            std::to_string(a.ndim()) + " dimensions");
  }
  return r;
}

Eigen::VectorXd asVector(const py::handle& value, long size, const char* name) {
  const Rows r = asRows(value, size, name);
  if (r.batch) throw DimensionMismatch(std::string(name) + ": expected a 1-D array");
  return r.data.row(0).transpose();
}

/// The row count of a row-wise call, NumPy's broadcasting over the rows: a 1-D argument and a
/// 2-D one of one row serve every row; the other 2-D arguments have the same number of rows R
/// (0 included), whatever their order. The result is 2-D if any argument is.
long batchRows(std::initializer_list<const Rows*> args) {
  long rows = 1;
  for (const Rows* a : args) {
    const long r = a->data.rows();
    if (!a->batch || r == 1) continue;
    if (rows != 1 && r != rows) {
      throw DimensionMismatch("row-wise arguments have " + std::to_string(rows) + " and " +
                              std::to_string(r) +
                              " rows (each is 1-D, one row, or the same number of rows)");
    }
    rows = r;
  }
  return rows;
}

bool anyBatch(std::initializer_list<const Rows*> args) {
  for (const Rows* a : args)
    if (a->batch) return true;
  return false;
}

py::object rowsResult(RowMatrix&& m, bool batch) {
  if (batch) return py::cast(std::move(m));
  return py::cast(Eigen::VectorXd(m.row(0).transpose()));
}

/// f(q, qd, third) row by row into `out` (rows x width), the GIL released.
template <class F>
py::object rowwise(const LoadedArm& arm, const py::handle& q, const py::handle& qd,
                   const py::handle& third, long thirdWidth, const char* thirdName, long width,
                   F&& f) {
  const long N = arm.coordinates();
  const Rows Q = asRows(q, N, "q"), V = asRows(qd, N, "qd"),
             T = asRows(third, thirdWidth, thirdName);
  const long rows = batchRows({&Q, &V, &T});
  RowMatrix out(rows, width);
  {
    py::gil_scoped_release release;
    f(Q, V, T, rows, out);
  }
  return rowsResult(std::move(out), anyBatch({&Q, &V, &T}));
}

/// A Python callable u = controller(t, q, qd) as an input of the integrators. An exception in
/// the callable is kept and the input made NaN, which ends the run; simulate re-raises it.
struct PythonController {
  py::function function;
  int links;
  std::shared_ptr<std::exception_ptr> error = std::make_shared<std::exception_ptr>();

  Eigen::VectorXd operator()(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept {
    const Eigen::VectorXd nan = Eigen::VectorXd::Constant(links, std::nan(""));
    if (*error) return nan;
    try {
      py::gil_scoped_acquire gil;
      py::object u = function(t, Eigen::VectorXd(q), Eigen::VectorXd(qd));
      return asVector(u, links, "controller(t, q, qd)");
    } catch (...) {
      *error = std::current_exception();
      return nan;
    }
  }
};

/// A keepRunning poll for runs with the GIL released: checks Python's signals (on the main
/// thread; elsewhere a no-op), keeping the exception a handler raised (KeyboardInterrupt) in
/// `error` and saying stop. Never throws.
std::function<bool()> signalPoll(std::exception_ptr& error) {
  return [&error]() noexcept {
    if (error) return false;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return true;
    try {
      throw py::error_already_set();
    } catch (...) {
      error = std::current_exception();
    }
    return false;
  };
}

py::dict trajectoryDict(RunResult&& r) {
  const long rows = static_cast<long>(r.time.size());
  auto matrix = [rows](std::vector<double>& v, long width) {
    return py::cast(RowMatrix(Eigen::Map<RowMatrix>(v.data(), rows, width)));
  };
  py::dict d;
  d["t"] = py::cast(Eigen::VectorXd(Eigen::Map<Eigen::VectorXd>(r.time.data(), rows)));
  d["q"] = matrix(r.q, r.coordinates);
  d["qd"] = matrix(r.qd, r.coordinates);
  d["u"] = matrix(r.u, r.links);
  d["tip"] = matrix(r.tip, 2);
  d["tip_deflection"] = matrix(r.tipDeflection, r.links);
  d["energy"] = py::cast(Eigen::VectorXd(Eigen::Map<Eigen::VectorXd>(r.energy.data(), rows)));
  d["steps"] = r.stats.steps;
  d["rhs_evaluations"] = r.stats.rhsEvaluations;
  d["wall_seconds"] = r.wallSeconds;
  d["failure"] = r.failure;
  d["failure_time"] = r.failureTime;
  d["integrator"] = r.integrator;
  d["scenario"] = r.scenario;
  d["fixed_size"] = r.fixedSize;
  return d;
}

std::vector<tools::Override> asOverrides(
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::vector<tools::Override> out;
  for (const auto& [key, value] : pairs) out.push_back({key, value});
  return out;
}

/// The link model of an arm with rigid joints; `what` (a function's name) is refused for an arm
/// with elastic joints, which the functions of onArm serve.
const DynamicArm& rigid(const LoadedArm& a, const char* what) {
  if (a.elastic())
    throw InvalidParameter(std::string(what) +
                           ": a function of the rigid-joint model; this arm has elastic joints "
                           "(links[i].joint), for which flexlink has forward_dynamics, "
                           "inverse_dynamics, inertia, tip_position, tip_deflections, the "
                           "energies, holding_equilibrium, linearize, arm_modes, the regressor "
                           "and simulate");
  return a.dynamic();
}

/// f(arm) on the arm with elastic joints if it has them, else on its link model.
template <class F>
auto onArm(const LoadedArm& a, F&& f) {
  return a.elastic() ? f(*a.elastic()) : f(a.dynamic());
}

/// The clamped-mass modes of every link, as `flexlink modes --format json` prints them.
py::list modalTable(const LoadedArm& a) {
  py::list links;
  const DynamicArm& arm = a.dynamic();
  for (int i = 0; i < arm.links(); ++i) {
    const TipBody& tip = arm.boundary(i);
    py::dict link;
    link["index"] = i + 1;
    link["boundary"] = py::dict(py::arg("mass") = tip.mass, py::arg("inertia") = tip.inertia,
                                py::arg("first_moment") = tip.firstMoment);
    py::list modes;
    Eigen::MatrixXd z(0, 0);
    if (arm.isFlexible(i)) {
      const DynamicModeSet& set = arm.modeSet(i);
      for (int j = 0; j < set.count(); ++j) {
        modes.append(py::dict(py::arg("beta") = set.beta()(j), py::arg("omega") = set.omega()(j),
                              py::arg("frequency_hz") = set.omega()(j) / (2 * M_PI),
                              py::arg("phi_tip") = set.tipValue()(j),
                              py::arg("dphi_tip") = set.tipSlope()(j), py::arg("v") = set.v()(j),
                              py::arg("w") = set.w()(j),
                              py::arg("stiffness") = set.stiffness()(j, j)));
      }
      z = set.z();
    }
    link["modes"] = modes;
    link["z"] = z;
    links.append(link);
  }
  return links;
}

}  // namespace

PYBIND11_MODULE(_flexlink, m) {
  m.doc() = "flexlink C++ core (use the package flexlink, which documents every function)";

  // Exceptions: flexlink.Error is a RuntimeError; parameter and size errors also ValueErrors.
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::object valueBase =
      py::reinterpret_borrow<py::object>(py::make_tuple(error, py::handle(PyExc_ValueError)));
  static py::exception<InvalidParameter> invalid(m, "InvalidParameter", valueBase.ptr());
  static py::exception<DimensionMismatch> dimension(m, "DimensionMismatch", valueBase.ptr());
  static py::exception<NumericalFailure> numerical(m, "NumericalFailure", error.ptr());
  static py::exception<tools::InputError> input(m, "InputError", valueBase.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const tools::InputError& e) {
      PyErr_SetString(input.ptr(), e.what());
    } catch (const InvalidParameter& e) {
      PyErr_SetString(invalid.ptr(), e.what());
    } catch (const DimensionMismatch& e) {
      PyErr_SetString(dimension.ptr(), e.what());
    } catch (const NumericalFailure& e) {
      PyErr_SetString(numerical.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  m.attr("__version__") = kVersion;
  // How this extension was compiled (flexlink.build_info()): a debug or test build is many
  // times slower than the Release build the docs measure, and the package says so on import.
  m.attr("_build_type") = FLEXLINK_PYTHON_BUILD_TYPE;
#ifdef __OPTIMIZE__
  m.attr("_optimized") = true;
#else
  m.attr("_optimized") = false;
#endif
#ifdef NDEBUG
  m.attr("_assertions") = false;
#else
  m.attr("_assertions") = true;
#endif
  m.attr("_compiler") = FLEXLINK_PYTHON_COMPILER;
  m.attr("_compile_flags") = FLEXLINK_PYTHON_FLAGS;  // FLEXLINK_NATIVE's, e.g. -march=native
  // The NumPy major versions this build's pybind11 reads arrays of (NumPy 2 changed the array
  // descriptor's layout; pybind11 before 2.12 then reads garbage): the package checks it first.
  m.attr("_pybind11_version") = std::to_string(PYBIND11_VERSION_MAJOR) + "." +
                                std::to_string(PYBIND11_VERSION_MINOR) + "." +
                                std::to_string(PYBIND11_VERSION_PATCH);
  m.attr("_numpy_major_supported") =
      (PYBIND11_VERSION_MAJOR > 2 || (PYBIND11_VERSION_MAJOR == 2 && PYBIND11_VERSION_MINOR >= 12))
          ? 2
          : 1;

  py::class_<LoadedArm, std::shared_ptr<LoadedArm>>(m, "Arm")
      .def_property_readonly("links", &LoadedArm::links)
      .def_property_readonly("coordinates", &LoadedArm::coordinates)
      .def_property_readonly("modes", &LoadedArm::modes)
      .def_property_readonly("model", &LoadedArm::modelName)
      .def_property_readonly("name", [](const LoadedArm& a) { return a.file().name; })
      .def_property_readonly("description", [](const LoadedArm& a) { return a.file().description; })
      .def_property_readonly("path", [](const LoadedArm& a) { return a.file().path; })
      .def_property_readonly("text", [](const LoadedArm& a) { return a.file().text; })
      .def_property_readonly("overrides",
                             [](const LoadedArm& a) {
                               std::vector<std::pair<std::string, std::string>> out;
                               for (const auto& o : a.file().overrides)
                                 out.emplace_back(o.key, o.value);
                               return out;
                             })
      .def_property_readonly("scenarios",
                             [](const LoadedArm& a) {
                               std::vector<std::string> names;
                               for (const auto& s : a.file().scenarios) names.push_back(s.name);
                               return names;
                             })
      .def_property_readonly("default_scenario",
                             [](const LoadedArm& a) { return a.file().defaultScenario; })
      .def_property_readonly("coordinate_names", &LoadedArm::coordinateNames)
      .def_property_readonly("fixed_size", &LoadedArm::fixedSizeName)
      .def_property_readonly("uses_generated_kernel",
                             [](const LoadedArm& a) { return a.dynamic().usesGeneratedKernel(); })
      .def_property_readonly("gravity_vector",
                             [](const LoadedArm& a) {
                               return Eigen::Vector2d(a.dynamic().gravity().real(),
                                                      a.dynamic().gravity().imag());
                             })
      .def("modal_table", &modalTable)
      .def("with_scenario_damping", &LoadedArm::withScenarioDamping, py::arg("name") = "")
      .def("__repr__", [](const LoadedArm& a) {
        std::string modes;
        for (int m : a.modes()) modes += (modes.empty() ? "" : ", ") + std::to_string(m);
        return "<flexlink.Arm '" + a.file().name + "': " + std::to_string(a.links()) +
               " links, modes [" + modes + "], model " + a.modelName() +
               (a.fixedSizeName().empty() ? std::string(", run-time sizes")
                                          : ", fixed size " + a.fixedSizeName()) +
               ">";
      });

  m.def("load_arm", [](const std::string& path, bool fixedSize, const std::string& scenario,
                       const std::vector<std::pair<std::string, std::string>>& overrides) {
    return LoadedArm::fromFile(path, fixedSize, scenario, asOverrides(overrides));
  });
  m.def("arm_from_text", [](const std::string& text, const std::string& name, bool fixedSize,
                            const std::string& scenario,
                            const std::vector<std::pair<std::string, std::string>>& overrides) {
    return LoadedArm::fromText(text, name, fixedSize, scenario, asOverrides(overrides));
  });

  // Model matrices at one state.
  m.def("inertia", [](const LoadedArm& a, const py::handle& q) {
    const Eigen::VectorXd qv = asVector(q, a.coordinates(), "q");
    return onArm(a, [&](const auto& arm) { return Eigen::MatrixXd(inertia(arm, qv)); });
  });
  m.def("coriolis_matrix", [](const LoadedArm& a, const py::handle& q, const py::handle& qd) {
    return Eigen::MatrixXd(coriolisMatrix(rigid(a, "coriolis_matrix"),
                                          asVector(q, a.coordinates(), "q"),
                                          asVector(qd, a.coordinates(), "qd")));
  });
  m.def("inertia_rate", [](const LoadedArm& a, const py::handle& q, const py::handle& qd) {
    return Eigen::MatrixXd(inertiaRate(rigid(a, "inertia_rate"), asVector(q, a.coordinates(), "q"),
                                       asVector(qd, a.coordinates(), "qd")));
  });
  m.def("stiffness", [](const LoadedArm& a) {
    return Eigen::MatrixXd(rigid(a, "stiffness").stiffness().asDiagonal());
  });
  m.def("damping",
        [](const LoadedArm& a) { return Eigen::MatrixXd(rigid(a, "damping").damping()); });
  m.def("input_matrix",
        [](const LoadedArm& a) { return Eigen::MatrixXd(rigid(a, "input_matrix").inputMatrix()); });
  m.def("gravity_stiffness", [](const LoadedArm& a, const py::handle& q) {
    return Eigen::MatrixXd(
        gravityStiffness(rigid(a, "gravity_stiffness"), asVector(q, a.coordinates(), "q")));
  });
  m.def("tip_jacobian", [](const LoadedArm& a, const py::handle& q) {
    return Eigen::MatrixXd(
        tipJacobian(rigid(a, "tip_jacobian"), asVector(q, a.coordinates(), "q")));
  });
  m.def("point_position", [](const LoadedArm& a, int link, double x, const py::handle& q) {
    a.checkPoint(link, x);
    return Eigen::Vector2d(
        pointPosition(rigid(a, "point_position"), link, x, asVector(q, a.coordinates(), "q")));
  });
  m.def("point_jacobian", [](const LoadedArm& a, int link, double x, const py::handle& q) {
    a.checkPoint(link, x);
    Eigen::MatrixXd J(2, a.coordinates());
    pointJacobian(rigid(a, "point_jacobian"), link, x, asVector(q, a.coordinates(), "q"), J);
    return J;
  });
  m.def("link_deflection", [](const LoadedArm& a, int link, const py::handle& x,
                              const py::handle& q) {
    const Eigen::VectorXd qv = asVector(q, a.coordinates(), "q");
    const py::array_t<double, py::array::c_style | py::array::forcecast> xs =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(x);
    if (!xs) throw DimensionMismatch("x: expected a number or an array of numbers");
    py::array_t<double> out(std::vector<py::ssize_t>(xs.shape(), xs.shape() + xs.ndim()));
    for (py::ssize_t k = 0; k < xs.size(); ++k) {
      a.checkPoint(link, xs.data()[k]);
      out.mutable_data()[k] = linkDeflection(rigid(a, "link_deflection"), link, xs.data()[k], qv);
    }
    return out;
  });
  m.def("joint_positions", [](const LoadedArm& a, const py::handle& q) {
    return Eigen::MatrixXd(
        jointPositions(rigid(a, "joint_positions"), asVector(q, a.coordinates(), "q")));
  });
  m.def("tip_velocity", [](const LoadedArm& a, const py::handle& q, const py::handle& qd) {
    return Eigen::Vector2d(tipVelocity(rigid(a, "tip_velocity"), asVector(q, a.coordinates(), "q"),
                                       asVector(qd, a.coordinates(), "qd")));
  });

  // Row-wise functions of states: 1-D in, 1-D out; 2-D (rows of states) in, 2-D out.
  m.def("bias", [](const LoadedArm& a, const py::handle& q, const py::handle& qd) {
    rigid(a, "bias");
    const long N = a.coordinates();
    const Rows Q = asRows(q, N, "q"), V = asRows(qd, N, "qd");
    RowMatrix out(batchRows({&Q, &V}), N);
    {
      py::gil_scoped_release release;
      a.biasRows(Q.data, V.data, out);
    }
    return rowsResult(std::move(out), anyBatch({&Q, &V}));
  });
  m.def("forward_dynamics",
        [](const LoadedArm& a, const py::handle& q, const py::handle& qd, const py::handle& u) {
          return rowwise(a, q, qd, u, a.links(), "u", a.coordinates(),
                         [&](const Rows& Q, const Rows& V, const Rows& U, long, RowMatrix& out) {
                           a.forwardDynamicsRows(Q.data, V.data, U.data, out);
                         });
        });
  m.def("inverse_dynamics",
        [](const LoadedArm& a, const py::handle& q, const py::handle& qd, const py::handle& qdd) {
          return rowwise(
              a, q, qd, qdd, a.coordinates(), "qdd", a.coordinates(),
              [&](const Rows& Q, const Rows& V, const Rows& A, long rows, RowMatrix& out) {
                for (long r = 0; r < rows; ++r)
                  out.row(r) =
                      onArm(a, [&](const auto& arm) {
                        return Eigen::VectorXd(inverseDynamics(arm, Q.row(r), V.row(r), A.row(r)));
                      }).transpose();
              });
        });
  m.def("joint_space_inverse_dynamics", [](const LoadedArm& a, const py::handle& q,
                                           const py::handle& qd, const py::handle& thetaDDot) {
    const Eigen::VectorXd qv = asVector(q, a.coordinates(), "q"),
                          v = asVector(qd, a.coordinates(), "qd"),
                          t = asVector(thetaDDot, a.links(), "theta_ddot");
    const auto r = jointSpaceInverseDynamics(rigid(a, "joint_space_inverse_dynamics"), qv, v, t);
    if (!r.positiveDefinite) {
      throw NumericalFailure(
          std::string("joint_space_inverse_dynamics: the deflection block of "
                      "B(q) is not positive definite: ") +
          flexlink::detail::indefiniteInertiaReason(rigid(a, "joint_space_inverse_dynamics")));
    }
    return py::make_tuple(Eigen::VectorXd(r.torque), Eigen::VectorXd(r.acceleration));
  });
  m.def("generalized_gravity", [](const LoadedArm& a, const py::handle& q) {
    const long N = a.coordinates();
    const Rows Q = asRows(q, N, "q");
    RowMatrix out(Q.data.rows(), N);
    for (long r = 0; r < Q.data.rows(); ++r)
      out.row(r) = generalizedGravity(rigid(a, "generalized_gravity"), Q.data.row(r).transpose())
                       .transpose();
    return rowsResult(std::move(out), Q.batch);
  });
  m.def("tip_position", [](const LoadedArm& a, const py::handle& q) {
    const Rows Q = asRows(q, a.coordinates(), "q");
    RowMatrix out(Q.data.rows(), 2);
    for (long r = 0; r < Q.data.rows(); ++r)
      out.row(r) =
          tipPosition(a.dynamic(), Q.data.row(r).head(a.linkCoordinates()).transpose()).transpose();
    return rowsResult(std::move(out), Q.batch);
  });
  m.def("tip_deflections", [](const LoadedArm& a, const py::handle& q) {
    const Rows Q = asRows(q, a.coordinates(), "q");
    RowMatrix out(Q.data.rows(), a.links());
    for (long r = 0; r < Q.data.rows(); ++r)
      out.row(r) = tipDeflections(a.dynamic(), Q.data.row(r).head(a.linkCoordinates()).transpose())
                       .transpose();
    return rowsResult(std::move(out), Q.batch);
  });
  auto energy = [&m](const char* name, auto f) {
    m.def(name, [f](const LoadedArm& a, const py::handle& q, const py::handle& qd) -> py::object {
      const long N = a.coordinates();
      const Rows Q = asRows(q, N, "q"), V = asRows(qd, N, "qd");
      const long rows = batchRows({&Q, &V});
      Eigen::VectorXd out(rows);
      for (long r = 0; r < rows; ++r)
        out(r) = onArm(a, [&](const auto& arm) { return f(arm, Q.row(r), V.row(r)); });
      if (anyBatch({&Q, &V})) return py::cast(out);
      return py::float_(out(0));
    });
  };
  energy("kinetic_energy", [](const auto& arm, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& qd) { return kineticEnergy(arm, q, qd); });
  energy("total_energy", [](const auto& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    return totalEnergy(arm, q, qd);
  });
  m.def("elastic_energy", [](const LoadedArm& a, const py::handle& q) {
    const Eigen::VectorXd qv = asVector(q, a.coordinates(), "q");
    return onArm(a, [&](const auto& arm) { return elasticEnergy(arm, qv); });
  });
  m.def("gravitational_energy", [](const LoadedArm& a, const py::handle& q) {
    const Eigen::VectorXd qv = asVector(q, a.coordinates(), "q");
    return gravitationalEnergy(a.dynamic(), qv.head(a.linkCoordinates()));
  });

  // Equilibria, linearisation, arm-level modes, validity.
  m.def("holding_equilibrium", [](const LoadedArm& a, const py::handle& theta) {
    const Eigen::VectorXd t = asVector(theta, a.links(), "theta");
    return onArm(a, [&](const auto& arm) {
      const auto eq = holdingEquilibrium(arm, t);
      return py::make_tuple(Eigen::VectorXd(eq.q), Eigen::VectorXd(eq.u));
    });
  });
  m.def("static_equilibrium", [](const LoadedArm& a, const py::handle& u, const py::handle& start) {
    const auto eq = staticEquilibrium(rigid(a, "static_equilibrium"), asVector(u, a.links(), "u"),
                                      asVector(start, a.coordinates(), "start"));
    return py::make_tuple(Eigen::VectorXd(eq.q), Eigen::VectorXd(eq.u));
  });
  m.def("linearize", [](const LoadedArm& a, const py::handle& q0, const py::handle& u0) {
    const Eigen::VectorXd x = asVector(q0, a.coordinates(), "q0"),
                          u = asVector(u0, a.links(), "u0");
    return onArm(a, [&](const auto& arm) {
      const auto lin = linearize(arm, x, u);
      return py::make_tuple(Eigen::MatrixXd(lin.A), Eigen::MatrixXd(lin.Bu));
    });
  });
  m.def("inverse_dynamics_derivatives",
        [](const LoadedArm& a, const py::handle& q, const py::handle& qd, const py::handle& qdd) {
          const Eigen::VectorXd qv = asVector(q, a.coordinates(), "q"),
                                v = asVector(qd, a.coordinates(), "qd"),
                                acc = asVector(qdd, a.coordinates(), "qdd");
          Eigen::MatrixXd dq, dqd;
          inverseDynamicsDerivatives(rigid(a, "inverse_dynamics_derivatives"), qv, v, acc, dq, dqd);
          return py::make_tuple(
              dq, dqd, Eigen::MatrixXd(inertia(rigid(a, "inverse_dynamics_derivatives"), qv)));
        });
  m.def("forward_dynamics_derivatives",
        [](const LoadedArm& a, const py::handle& q, const py::handle& qd, const py::handle& u) {
          ForwardDynamicsDerivatives<DynamicArm> d;
          if (!forwardDynamicsDerivatives(
                  rigid(a, "forward_dynamics_derivatives"), asVector(q, a.coordinates(), "q"),
                  asVector(qd, a.coordinates(), "qd"), asVector(u, a.links(), "u"), d)) {
            throw NumericalFailure(std::string("forward_dynamics_derivatives: B(q) is not positive "
                                               "definite") +
                                   flexlink::detail::indefiniteInertiaReason(
                                       rigid(a, "forward_dynamics_derivatives")));
          }
          return py::make_tuple(Eigen::VectorXd(d.qdd), Eigen::MatrixXd(d.dqddDq),
                                Eigen::MatrixXd(d.dqddDqd), Eigen::MatrixXd(d.dqddDu));
        });
  m.def("rk4_linearization", [](const LoadedArm& a, double dt, const py::handle& q,
                                const py::handle& qd, const py::handle& u) {
    if (!(dt > 0.0) || !std::isfinite(dt)) {
      throw InvalidParameter("dt = " + flexlink::detail::formatValue(dt) + " must be positive");
    }
    Rk4Linearization<DynamicArm> lin;
    if (!rk4Linearization(rigid(a, "rk4_linearization"), dt, asVector(q, a.coordinates(), "q"),
                          asVector(qd, a.coordinates(), "qd"), asVector(u, a.links(), "u"), lin)) {
      throw NumericalFailure(
          std::string("rk4_linearization: B(q) is not positive definite at a "
                      "stage of the step") +
          flexlink::detail::indefiniteInertiaReason(rigid(a, "rk4_linearization")));
    }
    return py::make_tuple(Eigen::VectorXd(lin.q), Eigen::VectorXd(lin.qd), Eigen::MatrixXd(lin.A),
                          Eigen::MatrixXd(lin.Bu));
  });
  m.def("arm_modes", [](const LoadedArm& a, const py::handle& q0, bool jointsClamped) {
    const Eigen::VectorXd x = asVector(q0, a.coordinates(), "q0");
    const ArmModes modes =
        onArm(a, [&](const auto& arm) { return armModes(arm, x, jointsClamped); });
    return py::make_tuple(modes.frequencyHz, modes.shapes);
  });
  m.def("model_validity", [](const LoadedArm& a, const py::handle& q) {
    const ModelValidity v =
        modelValidity(rigid(a, "model_validity"), asVector(q, a.coordinates(), "q"));
    py::dict d;
    d["positive_definite"] = v.positiveDefinite();
    d["min_eigenvalue"] = v.minEigenvalue;
    d["max_eigenvalue"] = v.maxEigenvalue;
    d["eigenvalue_ratio"] = v.eigenvalueRatio();
    d["max_relative_deflection"] = v.maxRelativeDeflection;
    d["worst_link"] = v.worstLink;
    return d;
  });

  // The regressor Y(q, qd, qdd) pi = B qdd + h + K q + D qd (first-order model; with elastic
  // joints also the joints' parameters).
  m.def("regressor",
        [](const LoadedArm& a, const py::handle& q, const py::handle& qd, const py::handle& qdd) {
          const long N = a.coordinates();
          return onArm(a, [&](const auto& arm) {
            const auto layout = regressorLayout(arm);  // (first: it names a model without one)
            const Eigen::VectorXd qv = asVector(q, N, "q"), v = asVector(qd, N, "qd"),
                                  acc = asVector(qdd, N, "qdd");
            Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(N, static_cast<long>(layout.size()));
            regressor(arm, qv, v, acc, Y);
            return Y;
          });
        });
  m.def("regressor_parameters", [](const LoadedArm& a) {
    return onArm(a, [](const auto& arm) { return Eigen::VectorXd(regressorParameters(arm)); });
  });
  m.def("regressor_names", [](const LoadedArm& a) {
    return onArm(a, [](const auto& arm) {
      std::vector<std::string> names;
      for (const auto& p : regressorLayout(arm)) names.push_back(p.description);
      return names;
    });
  });

  // Simulation.
  m.def(
      "simulate",
      [](const LoadedArm& a, const RunRequest& request, const py::object& controller) {
        RunRequest r = request;
        std::unique_ptr<PythonController> callback;
        if (!controller.is_none()) {
          callback = std::make_unique<PythonController>(
              PythonController{py::reinterpret_borrow<py::function>(controller), a.links()});
          r.controller = [c = callback.get()](double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                              const Eigen::Ref<const Eigen::VectorXd>& qd) {
            return (*c)(t, q, qd);
          };
        }
        RunResult result;
        std::exception_ptr signal;  // e.g. KeyboardInterrupt, raised after the run stopped
        {
          py::gil_scoped_release release;
          result = a.simulate(r, signalPoll(signal));  // lets Ctrl-C stop a long run
        }
        if (signal) std::rethrow_exception(signal);
        if (callback && *callback->error) std::rethrow_exception(*callback->error);
        const std::string outside = runner::validityWarning(a.dynamic().model(), result);
        py::dict d = trajectoryDict(std::move(result));
        d["outside_model"] = outside;
        return d;
      },
      py::arg("arm"), py::arg("request"), py::arg("controller") = py::none());

  // Animation (animation.hpp): runs as (arm, label, t, q) or (arm, label, CSV path).
  m.def(
      "animation_page",
      [](const py::list& runs, const std::string& title, int points) {
        if (runs.size() == 0 || runs.size() > static_cast<std::size_t>(AnimationLimits::maxRuns))
          throw InvalidParameter("runs: expected 1.." + std::to_string(AnimationLimits::maxRuns) +
                                 " runs, got " + std::to_string(runs.size()));
        std::vector<ArmFrames> frames;
        for (const py::handle item : runs) {
          const auto run = item.cast<py::tuple>();
          const auto& a = run[0].cast<const LoadedArm&>();
          const auto label = run[1].cast<std::string>();
          RecordedRun recorded;
          if (run.size() == 3) {
            recorded = readRecordedRun(run[2].cast<std::string>(), a.coordinateNames());
          } else {
            const Rows q = asRows(run[3], a.coordinates(), "q");
            const Eigen::VectorXd t = asRows(run[2], q.data.rows(), "t").data.row(0).transpose();
            recorded = recordedRun(label, t, Eigen::MatrixXd(q.data));
          }
          recorded.q = a.linkColumns(recorded.q);
          frames.push_back(armFrames(a.dynamic(), recorded, label, points));
        }
        return animationPage(frames, title);
      },
      py::arg("runs"), py::arg("title"), py::arg("points"));

  // FMUs (fmu_writer.hpp): the arm with its overrides, to a zip the caller moves into place.
  m.def("export_fmu", [](const LoadedArm& a, const std::string& path, const std::string& zip) {
#if FLEXLINK_WITH_FMU
    const fmu::Written w =
        fmu::writeFmu(a.file(), a.file().overrides, fmu::identifierOf(path), fmu::fmuBinary(), zip);
    return py::make_tuple(w.modelIdentifier, w.guid);
#else
    (void)a, (void)path, (void)zip;
    throw Error("this flexlink was built without FMU support (libzip and a static yaml-cpp)");
    return py::make_tuple();
#endif
  });

  // Sweeps (sweep.hpp): the spec, and one case at a time (a worker's unit of work).
  py::class_<SweepSpec>(m, "SweepSpec")
      .def_property_readonly("cases", &SweepSpec::cases)
      .def_readonly("keys", &SweepSpec::keys)
      .def_readonly("outputs", &SweepSpec::outputs)
      .def_readonly("scenario", &SweepSpec::scenario)
      .def("overrides",
           [](const SweepSpec& s, std::size_t index) {
             if (index >= s.cases()) throw InvalidParameter("case index out of range");
             std::vector<std::pair<std::string, std::string>> out;
             for (const auto& o : s.overrides(index)) out.emplace_back(o.key, o.value);
             return out;
           })
      .def("columns", &sweepColumns)
      .def("csv_header", &sweepCsvHeader);
  m.def(
      "read_sweep_text",
      [](const std::string& text, const std::string& path,
         const std::vector<std::pair<std::string, std::string>>& base) {
        SweepSpec spec = readSweepText(text, path);
        spec.base = asOverrides(base);
        return spec;
      },
      py::arg("text"), py::arg("path"),
      py::arg("base") = std::vector<std::pair<std::string, std::string>>{});
  m.def("shard_range", &shardRange);
  m.def(
      "sweep_cases",
      [](const std::string& armText, const std::string& armPath, const SweepSpec& spec,
         const std::vector<std::size_t>& indices, int links) {
        for (std::size_t i : indices)
          if (i >= spec.cases()) throw InvalidParameter("case index out of range");
        std::vector<SweepRow> rows;
        std::exception_ptr signal;
        {
          py::gil_scoped_release release;
          const std::function<bool()> poll = signalPoll(signal);
          for (std::size_t i : indices) {
            rows.push_back(runSweepCase(armText, armPath, spec, i, links, poll));
            if (signal || !poll()) break;
          }
        }
        if (signal) std::rethrow_exception(signal);
        py::list out;
        for (const SweepRow& r : rows) {
          py::dict d;
          d["index"] = r.index;
          d["values"] = r.values;
          d["status"] = r.status;
          d["message"] = r.message;
          d["results"] = r.results;
          d["csv"] = sweepCsvRow(r);
          out.append(d);
        }
        return out;
      },
      py::arg("arm_text"), py::arg("arm_path"), py::arg("spec"), py::arg("indices"),
      py::arg("links"));

  // Reference timings for bench/python_bench.py: the C++ work without Python around it, in the
  // same process as the Python calls they are compared with (best of `repeats`, seconds).
  m.def("_time_forward_dynamics_loop", [](const LoadedArm& a, const RowsIn& Q, const RowsIn& V,
                                          const RowsIn& U, int repeats) {
    RowMatrix out(Q.rows(), a.coordinates());
    py::gil_scoped_release release;
    double best = 1e300;
    for (int k = 0; k < repeats; ++k) {
      const auto start = std::chrono::steady_clock::now();
      a.forwardDynamicsRows(Q, V, U, out);
      best = std::min(
          best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
  });
  m.def("_time_library_paper_run", [](int repeats) {  // = bench/ BM_RK4_PaperRun
    const Arm<2, 2> arm(deLucaSiciliano1991Arm());
    const PaperRun run = paperRuns()[4];  // fig9
    const auto input = run.input();
    Trajectory<Arm<2, 2>> out;
    Rk4Options o;
    o.outputStep = 1e-2;
    py::gil_scoped_release release;
    double best = 1e300;
    for (int k = 0; k < repeats; ++k) {
      const auto start = std::chrono::steady_clock::now();
      simulateRk4(arm, run.q0, Eigen::Matrix<double, 6, 1>::Zero(), input, o, out);
      best = std::min(
          best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
  });

  py::class_<RunRequest>(m, "RunRequest")
      .def(py::init<>())
      .def_readwrite("scenario", &RunRequest::scenario)
      .def_readwrite("integrator", &RunRequest::integrator)
      .def_readwrite("dt", &RunRequest::dt)
      .def_readwrite("duration", &RunRequest::duration)
      .def_readwrite("output_step", &RunRequest::outputStep)
      .def_readwrite("rtol", &RunRequest::rtol)
      .def_readwrite("atol", &RunRequest::atol)
      .def_readwrite("q0", &RunRequest::q0)
      .def_readwrite("qd0", &RunRequest::qd0)
      .def_readwrite("hold_input", &RunRequest::holdInput)
      .def_readwrite("fixed_size", &RunRequest::fixedSize);
}
