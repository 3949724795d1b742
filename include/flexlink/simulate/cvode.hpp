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
/// CVODE's objects for one problem: the context, the state vector over `state`'s storage (no
/// copies), the memory with `problem`'s callbacks, the tolerances and limits of `options`, and a
/// dense linear solver (with the structured Jacobian if asked for).
template <class Problem>
struct CvodeSession {
  SundialsContext context;
  NVector y;
  CvodeMemory memory;
  DenseMatrix matrix;
  LinearSolver solver;

  CvodeSession(Problem& problem, const CvodeOptions& options, double t0, Eigen::VectorXd& state) {
    detail::requirePositive("cvode.rtol", options.relativeTolerance);
    detail::requirePositive("cvode.atol", options.absoluteTolerance);
    detail::requireNonNegative("cvode.max_step", options.maxStep);
    SUNContext rawContext = nullptr;
    checkSundials(SUNContext_Create(nullptr, &rawContext), "SUNContext_Create");
    context.reset(rawContext);
    const auto size = static_cast<sunindextype>(state.size());
    y.reset(N_VMake_Serial(size, state.data(), context.get()));
    if (!y) throw NumericalFailure("SUNDIALS: N_VMake_Serial failed");
    memory.reset(CVodeCreate(options.method == CvodeOptions::Method::BDF ? CV_BDF : CV_ADAMS,
                             context.get()));
    if (!memory) throw NumericalFailure("SUNDIALS: CVodeCreate failed");
    void* mem = memory.get();
    checkSundials(CVodeSetErrHandlerFn(mem, &Problem::errorCallback, &problem),
                  "CVodeSetErrHandlerFn");
    checkSundials(CVodeInit(mem, &Problem::rhsCallback, t0, y.get()), "CVodeInit");
    checkSundials(CVodeSetUserData(mem, &problem), "CVodeSetUserData");
    checkSundials(CVodeSStolerances(mem, options.relativeTolerance, options.absoluteTolerance),
                  "CVodeSStolerances");
    checkSundials(CVodeSetMaxNumSteps(mem, options.maxSteps), "CVodeSetMaxNumSteps");
    if (options.maxStep > 0.0)
      checkSundials(CVodeSetMaxStep(mem, options.maxStep), "CVodeSetMaxStep");
    if (options.initialStep > 0.0)
      checkSundials(CVodeSetInitStep(mem, options.initialStep), "CVodeSetInitStep");
    matrix.reset(SUNDenseMatrix(size, size, context.get()));
    if (matrix) solver.reset(SUNLinSol_Dense(y.get(), matrix.get(), context.get()));
    if (!matrix || !solver)
      throw NumericalFailure("SUNDIALS: dense matrix or linear solver creation failed");
    checkSundials(CVodeSetLinearSolver(mem, solver.get(), matrix.get()), "CVodeSetLinearSolver");
    if (options.jacobian == CvodeOptions::Jacobian::Structured)
      checkSundials(CVodeSetJacFn(mem, &Problem::jacobianCallback), "CVodeSetJacFn");
  }

  /// Restarts at (t, the current state): past a discontinuity of the input.
  void restart(double t) { checkSundials(CVodeReInit(memory.get(), t, y.get()), "CVodeReInit"); }

  /// Adds CVODE's counters since the last (re)start to `stats` (CVodeReInit resets them).
  void harvest(IntegratorStats& stats) const noexcept {
    void* mem = memory.get();
    using Counter = int (*)(void*, long*);
    const std::pair<Counter, long*> counters[] = {
        {CVodeGetNumSteps, &stats.steps},
        {CVodeGetNumRhsEvals, &stats.rhsEvaluations},
        {CVodeGetNumLinRhsEvals, &stats.rhsEvaluations},  // finite-difference Jacobians
        {CVodeGetNumJacEvals, &stats.jacobianEvaluations},
        {CVodeGetNumErrTestFails, &stats.errorTestFailures},
        {CVodeGetNumNonlinSolvIters, &stats.nonlinearIterations}};
    for (const auto& [get, total] : counters) {
      long value = 0;
      get(mem, &value);
      *total += value;
    }
    realtype last = 0.0;
    CVodeGetLastStep(mem, &last);
    stats.lastStep = last;
  }
};

/// The error of a failed CVode call: its flag, what the callbacks saw, and B(q)'s condition at
/// the last accepted state if an evaluation met an indefinite B(q).
template <class ArmT, class Problem>
IntegrationError cvodeFailure(const ArmT& arm, const Problem& problem, int flag,
                              const Eigen::VectorXd& state, double t) {
  std::string what = "CVODE: " + detail::cvodeFlagName(flag);
  if (problem.nonFinite) {
    what += detail::allFinite(state)
                ? " (CVODE tried a non-finite trial state although the last accepted state is "
                  "finite: tolerances too tight or the problem too stiff)"
                : " (the state became non-finite)";
  }
  if (!problem.lastError.empty()) what += " - " + problem.lastError;
  if (problem.indefinite) {
    return IntegrationError(
        "CVODE: B(q) is not positive definite", problem.indefiniteTime,
        detail::indefiniteInertiaReason(arm, state.head(arm.coordinates())) + " (" + what + ")");
  }
  return IntegrationError(what, problem.nonFinite ? problem.nonFiniteTime : t);
}

/// The CVODE driver over any Model with accelerations(t, q, qd, qdd) and record(out, t, q, qd)
/// (see simulateCvode).
template <class ArmT, class Model, class DerivedQ, class DerivedV, class Recorder>
void integrateCvode(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0,
                    const Eigen::MatrixBase<DerivedV>& qd0, Model& model,
                    const CvodeOptions& options, Recorder& out, std::vector<double> breaks) {
  arm.checkCoordinates(q0, "q0");
  arm.checkCoordinates(qd0, "qd0");
  detail::requirePositive("duration", options.duration);
  detail::requirePositive("output_step", options.outputStep);
  const auto wallStart = std::chrono::steady_clock::now();
  using Problem = detail::CvodeProblem<ArmT, Model>;
  Problem problem{arm, model, {}, false, 0.0, 0};
  const int N = arm.coordinates();
  const double t0 = options.startTime, t1 = options.startTime + options.duration;
  Eigen::VectorXd state(2 * N);  // the N_Vector wraps this storage: no copies
  state << q0, qd0;
  detail::CvodeSession<Problem> session(problem, options, t0, state);
  void* mem = session.memory.get();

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
  const auto finish = [&]() {
    session.harvest(out.stats);
    out.stats.rhsEvaluations += problem.jacobianRhs;
    out.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  };
  const auto fail = [&](int flag) {
    finish();
    throw cvodeFailure(arm, problem, flag, state, t);
  };
  for (long k = 1; k <= samples; ++k) {
    const double tout = (k == samples) ? t1 : t0 + k * options.outputStep;
    while (t < tout - 1e-14 * std::max(1.0, std::abs(tout))) {
      const double target = std::min(tout, pieceEnds[piece]);
      const int flag = CVode(mem, target, session.y.get(), &t, CV_NORMAL);
      if (flag < 0) fail(flag);
      if (flag == CV_TSTOP_RETURN || t >= pieceEnds[piece] - 1e-14) {
        t = pieceEnds[piece];
        if (piece + 1 < pieceEnds.size()) {  // restart past the discontinuity
          ++piece;
          session.harvest(out.stats);
          session.restart(t);
          checkSundials(CVodeSetStopTime(mem, pieceEnds[piece]), "CVodeSetStopTime");
        }
      }
    }
    if (!detail::allFinite(state)) fail(CV_RHSFUNC_FAIL);
    model.record(out, tout, q, qd);
  }
  finish();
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

/// Co-simulation by CVODE: advances the arm from communication point to communication point
/// with the input held over each step (FMI's Co-Simulation, a controller's sample period).
/// CVODE keeps its order and step size across steps and restarts only where the input changed,
/// so a run whose input changes at the points is the run of simulateCvode with those breaks.
/// Setup path: the constructor allocates; step() throws IntegrationError as simulateCvode does
/// (the state is then the last accepted one). Not copyable (CVODE holds its address).
template <class ArmT, class Plan = plan::Automatic>
class CvodeStepper {
 public:
  using Vector = typename ArmT::Vector;
  using JointVector = typename ArmT::JointVector;

  template <class DerivedQ, class DerivedV>
  CvodeStepper(const ArmT& arm, const CvodeOptions& options, const Eigen::MatrixBase<DerivedQ>& q0,
               const Eigen::MatrixBase<DerivedV>& qd0, double t0 = 0.0)
      : arm_(arm),
        input_{JointVector::Zero(arm.links())},
        model_(arm, input_),
        problem_{arm, model_, {}, false, 0.0, 0},
        state_(initialState(arm, q0, qd0)),
        session_(problem_, options, t0, state_),
        t_(t0) {}
  CvodeStepper(const CvodeStepper&) = delete;
  CvodeStepper& operator=(const CvodeStepper&) = delete;

  /// The input from now on (joint torques [N m]); a change restarts CVODE at the next step.
  template <class DerivedU>
  void setInput(const Eigen::MatrixBase<DerivedU>& u) {
    detail::requireSize("u", static_cast<long>(u.size()), arm_.links());
    if (input_.u == u) return;
    input_.u = u;
    restart_ = true;
  }

  /// Advances to time() + h [s].
  void step(double h) {
    detail::requirePositive("step", h);
    void* mem = session_.memory.get();
    if (restart_) {
      session_.harvest(stats_);
      session_.restart(t_);
      restart_ = false;
    }
    const double target = t_ + h;
    detail::checkSundials(CVodeSetStopTime(mem, target), "CVodeSetStopTime");
    double t = t_;
    while (t < target - 1e-14 * std::max(1.0, std::abs(target))) {
      const int flag = CVode(mem, target, session_.y.get(), &t, CV_NORMAL);
      if (flag < 0) throw detail::cvodeFailure(arm_, problem_, flag, state_, t);
      if (flag == CV_TSTOP_RETURN) break;
    }
    if (!detail::allFinite(state_))
      throw detail::cvodeFailure(arm_, problem_, CV_RHSFUNC_FAIL, state_, t);
    t_ = target;
  }

  double time() const noexcept { return t_; }
  Eigen::Map<const Vector> q() const noexcept { return {state_.data(), arm_.coordinates()}; }
  Eigen::Map<const Vector> qd() const noexcept {
    return {state_.data() + arm_.coordinates(), arm_.coordinates()};
  }
  /// CVODE's counters so far (steps, right-hand sides, Jacobians, ...).
  IntegratorStats stats() const noexcept {
    IntegratorStats s = stats_;
    session_.harvest(s);
    s.rhsEvaluations += problem_.jacobianRhs;
    return s;
  }

 private:
  struct HeldInput {
    JointVector u;
    template <class Q, class V>
    const JointVector& operator()(double, const Q&, const V&) const noexcept {
      return u;
    }
  };
  using Model = detail::DrivenArm<ArmT, HeldInput, Plan>;
  using Problem = detail::CvodeProblem<ArmT, Model>;

  template <class DerivedQ, class DerivedV>
  static Eigen::VectorXd initialState(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0,
                                      const Eigen::MatrixBase<DerivedV>& qd0) {
    arm.checkCoordinates(q0, "q0");
    arm.checkCoordinates(qd0, "qd0");
    Eigen::VectorXd x(2 * arm.coordinates());
    x << q0, qd0;
    return x;
  }

  const ArmT& arm_;
  HeldInput input_;
  Model model_;
  Problem problem_;
  Eigen::VectorXd state_;  // CVODE's N_Vector wraps this storage
  detail::CvodeSession<Problem> session_;
  double t_;
  bool restart_ = false;
  IntegratorStats stats_;
};

}  // namespace flexlink
