/// \file
/// SUNDIALS CVODE (6.x) integration of x = (q, qd) under eq. (25): BDF with a dense linear
/// solver (stiff arms with many modes) or Adams, error-controlled, output on a uniform grid.
/// Link the `flexlink::cvode` target to use this header.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/simulate/trajectory.hpp"

namespace flexlink {

/// Options of the CVODE driver.
struct CvodeOptions {
  enum class Method { BDF, Adams };
  enum class Jacobian {
    DifferenceQuotient,  ///< CVODE's internal dense difference-quotient Jacobian
    Structured,          ///< exact [0 I] top rows, central differences of qdd below
  };
  Method method = Method::BDF;
  Jacobian jacobian = Jacobian::DifferenceQuotient;
  double relativeTolerance = 1e-8;
  double absoluteTolerance = 1e-10;
  double maxStep = 0.0;      ///< 0: no limit
  double initialStep = 0.0;  ///< 0: CVODE's estimate
  long maxSteps = 100000;    ///< per output interval
  double duration = 2.0;     ///< [s]
  double startTime = 0.0;    ///< [s]
  double outputStep = 1e-3;  ///< sample spacing [s]
};

namespace detail {

struct SundialsContextDeleter {
  void operator()(SUNContext ctx) const noexcept { SUNContext_Free(&ctx); }
};
struct NVectorDeleter {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const noexcept { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver s) const noexcept { SUNLinSolFree(s); }
};
struct CvodeMemoryDeleter {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};

using SundialsContext = std::unique_ptr<std::remove_pointer_t<SUNContext>, SundialsContextDeleter>;
using NVector = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using DenseMatrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using CvodeMemory = std::unique_ptr<void, CvodeMemoryDeleter>;

/// The free arm under an input u(t, q, qd): qdd = forward dynamics, through one workspace (no
/// allocation per call for run-time sizes beyond what the input does), evaluated by `Plan`.
template <class ArmT, class Input, class Plan = plan::Automatic>
struct DrivenArm {
  DrivenArm(const ArmT& a, Input& u) : arm(a), input(u), data(a) {}
  const ArmT& arm;
  Input& input;
  ArmData<ArmT, Plan> data;
  template <class Q, class V, class A>
  void accelerations(double t, const Q& q, const V& qd, A& qdd) {
    forwardDynamics(arm, data, q, qd, input(t, q, qd));
    qdd = data.qdd;
  }
  template <class Recorder, class Q, class V>
  void record(Recorder& out, double t, const Q& q, const V& qd) {
    out.record(arm, t, q, qd, input(t, q, qd));
  }
};

/// What the C callbacks need: the arm, its accelerations (a DrivenArm, or a prescribed joint
/// motion: joint_motion.hpp), diagnostics.
template <class ArmT, class Model>
struct CvodeProblem {
  const ArmT& arm;
  Model& model;
  std::string lastError;
  bool nonFinite = false;
  double nonFiniteTime = 0.0;
  long jacobianRhs = 0;     // rhs calls made by the structured Jacobian
  bool indefinite = false;  // an RHS call met a B(q) that is not positive definite
  double indefiniteTime = 0.0;

  using Vector = typename ArmT::Vector;

  void rhs(double t, const double* x, double* dx) noexcept {
    const int N = arm.coordinates();
    const Eigen::Map<const Vector> q(x, N), qd(x + N, N);
    Eigen::Map<Vector> dq(dx, N), dqd(dx + N, N);
    dq = qd;
    model.accelerations(t, q, qd, dqd);
  }

  /// Non-finite accelerations at a finite state: B(q) not positive definite (recorded, and
  /// recoverable for CVODE, which may retry a shorter step), or a non-finite input.
  bool indefiniteAt(double t, const double* x) noexcept {
    const int N = arm.coordinates();
    const Eigen::Map<const Vector> q(x, N);
    if (inertiaPositiveDefinite(arm, q)) return false;
    if (!indefinite) indefiniteTime = t;
    indefinite = true;
    return true;
  }

  static int rhsCallback(realtype t, N_Vector y, N_Vector ydot, void* user) noexcept {
    auto* self = static_cast<CvodeProblem*>(user);
    const double* x = N_VGetArrayPointer(y);
    const long length = N_VGetLength(y);
    for (long i = 0; i < length; ++i) {
      if (!std::isfinite(x[i])) {
        self->nonFinite = true;
        self->nonFiniteTime = t;
        return -1;  // unrecoverable
      }
    }
    double* dx = N_VGetArrayPointer(ydot);
    self->rhs(t, x, dx);
    for (long i = 0; i < length; ++i) {
      if (!std::isfinite(dx[i])) return self->indefiniteAt(t, x) ? 1 : -1;
    }
    return 0;
  }

  static int jacobianCallback(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector,
                              N_Vector, N_Vector) noexcept {
    auto* self = static_cast<CvodeProblem*>(user);
    const int N = self->arm.coordinates();
    const double* x = N_VGetArrayPointer(y);
    self->jacobianRhs += 4 * N;
    Eigen::Map<Eigen::MatrixXd> jac(SUNDenseMatrix_Data(J), 2 * N, 2 * N);  // column-major
    jac.setZero();
    for (int i = 0; i < N; ++i) jac(i, N + i) = 1.0;
    Eigen::Matrix<double, Eigen::Dynamic, 1> xp(2 * N), xm(2 * N), fp(2 * N), fm(2 * N);
    for (int k = 0; k < 2 * N; ++k) {
      xp = Eigen::Map<const Eigen::VectorXd>(x, 2 * N);
      xm = xp;
      const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
      xp(k) += h;
      xm(k) -= h;
      self->rhs(t, xp.data(), fp.data());
      self->rhs(t, xm.data(), fm.data());
      jac.block(N, k, N, 1) = (fp.tail(N) - fm.tail(N)) / (2 * h);
    }
    return 0;
  }

  static void errorCallback(int, const char* module, const char* function, char* message,
                            void* user) noexcept {
    auto* self = static_cast<CvodeProblem*>(user);
    self->lastError = std::string(module) + "::" + function + ": " + message;
  }
};

/// CVODE's name of a return flag (the C string it allocates is freed here).
inline std::string cvodeFlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string text = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  return text;
}

inline void checkSundials(int flag, const char* call) {
  if (flag < 0) {
    throw NumericalFailure(std::string("SUNDIALS: ") + call + " failed with " +
                           cvodeFlagName(flag));
  }
}

}  // namespace detail

namespace detail {
/// The CVODE driver over any Model with accelerations(t, q, qd, qdd) and record(out, t, q, qd)
/// (see simulateCvode).
template <class ArmT, class Model, class DerivedQ, class DerivedV, class Recorder>
void integrateCvode(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0,
                    const Eigen::MatrixBase<DerivedV>& qd0, Model& model,
                    const CvodeOptions& options, Recorder& out, std::vector<double> breaks) {
  arm.checkCoordinates(q0, "q0");
  arm.checkCoordinates(qd0, "qd0");
  detail::requirePositive("cvode.rtol", options.relativeTolerance);
  detail::requirePositive("cvode.atol", options.absoluteTolerance);
  detail::requirePositive("duration", options.duration);
  detail::requirePositive("output_step", options.outputStep);
  detail::requireNonNegative("cvode.max_step", options.maxStep);
  const auto wallStart = std::chrono::steady_clock::now();
  detail::CvodeProblem<ArmT, Model> problem{arm, model, {}, false, 0.0, 0};
  const int N = arm.coordinates();
  const double t0 = options.startTime, t1 = options.startTime + options.duration;

  SUNContext rawContext = nullptr;
  checkSundials(SUNContext_Create(nullptr, &rawContext), "SUNContext_Create");
  detail::SundialsContext context(rawContext);
  Eigen::VectorXd state(2 * N);  // the N_Vector wraps this storage: no copies
  state << q0, qd0;
  detail::NVector y(N_VMake_Serial(2 * N, state.data(), context.get()));
  if (!y) throw NumericalFailure("SUNDIALS: N_VMake_Serial failed");
  detail::CvodeMemory memory(
      CVodeCreate(options.method == CvodeOptions::Method::BDF ? CV_BDF : CV_ADAMS, context.get()));
  if (!memory) throw NumericalFailure("SUNDIALS: CVodeCreate failed");
  void* mem = memory.get();
  checkSundials(CVodeSetErrHandlerFn(mem, &decltype(problem)::errorCallback, &problem),
                "CVodeSetErrHandlerFn");
  checkSundials(CVodeInit(mem, &decltype(problem)::rhsCallback, t0, y.get()), "CVodeInit");
  checkSundials(CVodeSetUserData(mem, &problem), "CVodeSetUserData");
  checkSundials(CVodeSStolerances(mem, options.relativeTolerance, options.absoluteTolerance),
                "CVodeSStolerances");
  checkSundials(CVodeSetMaxNumSteps(mem, options.maxSteps), "CVodeSetMaxNumSteps");
  if (options.maxStep > 0.0)
    checkSundials(CVodeSetMaxStep(mem, options.maxStep), "CVodeSetMaxStep");
  if (options.initialStep > 0.0)
    checkSundials(CVodeSetInitStep(mem, options.initialStep), "CVodeSetInitStep");
  detail::DenseMatrix matrix(SUNDenseMatrix(2 * N, 2 * N, context.get()));
  detail::LinearSolver solver(SUNLinSol_Dense(y.get(), matrix.get(), context.get()));
  if (!matrix || !solver)
    throw NumericalFailure("SUNDIALS: dense matrix or linear solver creation failed");
  checkSundials(CVodeSetLinearSolver(mem, solver.get(), matrix.get()), "CVodeSetLinearSolver");
  if (options.jacobian == CvodeOptions::Jacobian::Structured) {
    checkSundials(CVodeSetJacFn(mem, &decltype(problem)::jacobianCallback), "CVodeSetJacFn");
  }

  // Pieces end at input discontinuities inside (t0, t1).
  std::vector<double> pieceEnds;
  for (double b : breaks) {
    if (b > t0 + 1e-12 && b < t1 - 1e-12) pieceEnds.push_back(b);
  }
  std::sort(pieceEnds.begin(), pieceEnds.end());
  pieceEnds.push_back(t1);

  const long samples = std::lround(options.duration / options.outputStep);
  out.clear();
  out.reserve(static_cast<std::size_t>(samples + 1));
  const Eigen::Map<const typename ArmT::Vector> q(state.data(), N), qd(state.data() + N, N);
  model.record(out, t0, q, qd);
  double t = t0;
  std::size_t piece = 0;
  checkSundials(CVodeSetStopTime(mem, pieceEnds[0]), "CVodeSetStopTime");
  // CVodeReInit resets CVODE's counters: add them up piece by piece.
  auto harvest = [&]() {
    using Counter = int (*)(void*, long*);
    const std::pair<Counter, long*> counters[] = {
        {CVodeGetNumSteps, &out.stats.steps},
        {CVodeGetNumRhsEvals, &out.stats.rhsEvaluations},
        {CVodeGetNumLinRhsEvals, &out.stats.rhsEvaluations},  // finite-difference Jacobians
        {CVodeGetNumJacEvals, &out.stats.jacobianEvaluations},
        {CVodeGetNumErrTestFails, &out.stats.errorTestFailures},
        {CVodeGetNumNonlinSolvIters, &out.stats.nonlinearIterations}};
    for (const auto& [get, total] : counters) {
      long value = 0;
      get(mem, &value);
      *total += value;
    }
    realtype last = 0.0;
    CVodeGetLastStep(mem, &last);
    out.stats.lastStep = last;
  };
  auto fail = [&](int flag) {
    harvest();
    out.stats.rhsEvaluations += problem.jacobianRhs;
    out.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    std::string what = "CVODE: " + detail::cvodeFlagName(flag);
    if (problem.nonFinite) {
      what += detail::allFinite(state)
                  ? " (CVODE tried a non-finite trial state although the last accepted state is "
                    "finite: tolerances too tight or the problem too stiff)"
                  : " (the state became non-finite)";
    }
    if (!problem.lastError.empty()) what += " - " + problem.lastError;
    if (problem.indefinite) {
      throw IntegrationError(
          "CVODE: B(q) is not positive definite", problem.indefiniteTime,
          detail::indefiniteInertiaReason(arm, state.head(arm.coordinates())) + " (" + what + ")");
    }
    throw IntegrationError(what, problem.nonFinite ? problem.nonFiniteTime : t);
  };
  for (long k = 1; k <= samples; ++k) {
    const double tout = (k == samples) ? t1 : t0 + k * options.outputStep;
    while (t < tout - 1e-14 * std::max(1.0, std::abs(tout))) {
      const double target = std::min(tout, pieceEnds[piece]);
      const int flag = CVode(mem, target, y.get(), &t, CV_NORMAL);
      if (flag < 0) fail(flag);
      if (flag == CV_TSTOP_RETURN || t >= pieceEnds[piece] - 1e-14) {
        t = pieceEnds[piece];
        if (piece + 1 < pieceEnds.size()) {  // restart past the discontinuity
          ++piece;
          harvest();
          checkSundials(CVodeReInit(mem, t, y.get()), "CVodeReInit");
          checkSundials(CVodeSetStopTime(mem, pieceEnds[piece]), "CVodeSetStopTime");
        }
      }
    }
    if (!detail::allFinite(state)) fail(CV_RHSFUNC_FAIL);
    model.record(out, tout, q, qd);
  }
  harvest();
  out.stats.rhsEvaluations += problem.jacobianRhs;
  out.wallSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
}
}  // namespace detail

/// Integrates from (q0, qd0) with CVODE and appends samples on the uniform output grid to
/// `out` (a Trajectory, or any recorder with its clear / reserve / record / stats / wallSeconds,
/// e.g. one that streams the samples to a file; an exception from record() ends the run). Input
/// discontinuities reported by `breaks` (e.g. TorqueProfile::discontinuities()) end an integration
/// piece, so the solver never steps across a jump in u. Throws IntegrationError (naming the CVODE
/// flag and the time reached) on failure; samples before that time are kept in `out`. `Plan`
/// (evaluation_plan.hpp) evaluates the dynamics: `simulateCvode<plan::Table>(arm, ...)`.
template <class Plan = plan::Automatic, class ArmT, class Input, class DerivedQ, class DerivedV,
          class Recorder>
void simulateCvode(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0,
                   const Eigen::MatrixBase<DerivedV>& qd0, Input&& input,
                   const CvodeOptions& options, Recorder& out, std::vector<double> breaks = {}) {
  detail::DrivenArm<ArmT, std::remove_reference_t<Input>, Plan> model{arm, input};
  detail::integrateCvode(arm, q0, qd0, model, options, out, std::move(breaks));
}

}  // namespace flexlink
