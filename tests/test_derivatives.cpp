// Derivatives of inverse and forward dynamics at any state and the linearised RK4 step, against
// sixth-order central differences of the functions themselves (random arms of 1-3 links and
// 1-4 modes, both models, with gravity and damping).
#include <catch2/catch.hpp>

#include "flexlink/arm/derivatives.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "flexlink/simulate/rk4_linearization.hpp"
#include "support.hpp"

using namespace flexlink;

namespace {

// Sixth order: at 1e-4 the fourth-order difference still has truncation errors near 1e-6 of the
// largest entry on stiff 4-mode links (their high modes couple strongly with the angles).
constexpr double kStep = 1e-4;

/// d f / d x_k by the sixth-order central difference (f returns a vector).
template <class Vector, class F>
Eigen::MatrixXd numericJacobian(const Vector& x, F&& f) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (int k = 0; k < x.size(); ++k) {
    const auto difference = [&](double h) {
      Vector p = x, m = x;
      p(k) += h;
      m(k) -= h;
      return Eigen::VectorXd(f(p) - f(m));
    };
    J.col(k) = (45.0 * difference(kStep) - 9.0 * difference(2 * kStep) + difference(3 * kStep)) /
               (60.0 * kStep);
  }
  return J;
}

ArmParameters randomDampedArm(std::mt19937& rng, const std::vector<int>& modes, ArmModel model,
                              bool gravity) {
  ArmParameters p = test::randomArm(rng, modes);
  p.model = model;
  p.damping =
      Damping{std::vector<double>(modes.size(), 0.03), Damping::Structural::SqrtStiffness, 0.05};
  if (gravity) p.gravity = {0.0, -9.81};
  return p;
}

/// Checks every derivative of `arm` at one random state against differences.
template <class ArmT>
void checkDerivatives(const ArmT& arm, std::mt19937& rng, double deflection) {
  using Vector = typename ArmT::Vector;
  using Joint = typename ArmT::JointVector;
  const int n = arm.links(), N = arm.coordinates();
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Vector q = test::randomCoordinates<Vector>(rng, n, N, deflection);
  Vector qd(N), qdd(N);
  Joint u(n);
  for (int k = 0; k < N; ++k) {
    qd(k) = (k < n ? 2.0 : 20.0 * deflection) * unit(rng);
    qdd(k) = (k < n ? 5.0 : 50.0 * deflection) * unit(rng);
  }
  for (int k = 0; k < n; ++k) u(k) = 0.5 * unit(rng);
  INFO("links " << n << ", coordinates " << N << ", q = " << q.transpose());

  typename ArmT::Matrix dTauDq, dTauDqd;
  inverseDynamicsDerivatives(arm, q, qd, qdd, dTauDq, dTauDqd);
  const Eigen::MatrixXd numericDq =
      numericJacobian(q, [&](const Vector& x) { return inverseDynamics(arm, x, qd, qdd); });
  const Eigen::MatrixXd numericDqd =
      numericJacobian(qd, [&](const Vector& x) { return inverseDynamics(arm, q, x, qdd); });
  CHECK(test::relativeError(Eigen::MatrixXd(dTauDq), numericDq) < 1e-7);
  CHECK(test::relativeError(Eigen::MatrixXd(dTauDqd), numericDqd) < 1e-7);

  ForwardDynamicsDerivatives<ArmT> fd;
  REQUIRE(forwardDynamicsDerivatives(arm, q, qd, u, fd));
  // the derivatives' qdd is forward dynamics by the same (automatic) plan: the kernel, composite
  // bodies or the coefficient table, whichever forwardDynamics takes
  CHECK(test::relativeError(fd.qdd, forwardDynamics(arm, q, qd, u)) < 1e-13);
  CHECK(test::relativeError(fd.qdd, forwardDynamics(arm, q, qd, u)) < 1e-9);
  const Eigen::MatrixXd numericFq =
      numericJacobian(q, [&](const Vector& x) { return forwardDynamics(arm, x, qd, u); });
  const Eigen::MatrixXd numericFqd =
      numericJacobian(qd, [&](const Vector& x) { return forwardDynamics(arm, q, x, u); });
  const Eigen::MatrixXd numericFu =
      numericJacobian(u, [&](const Joint& x) { return forwardDynamics(arm, q, qd, x); });
  CHECK(test::relativeError(Eigen::MatrixXd(fd.dqddDq), numericFq) < 1e-7);
  CHECK(test::relativeError(Eigen::MatrixXd(fd.dqddDqd), numericFqd) < 1e-7);
  CHECK(test::relativeError(Eigen::MatrixXd(fd.dqddDu), numericFu) < 1e-7);

  // the workspace's dense path gives the same numbers as the pass over the sparse table
  DerivativesData<ArmT> data = createDerivativesData(arm);
  REQUIRE(forwardDynamicsDerivatives(arm, data, q, qd, u));
  inverseDynamicsDerivatives(arm, q, qd, fd.qdd, dTauDq, dTauDqd);
  CHECK(test::relativeError(data.dtauDq, dTauDq) < 1e-12);
  CHECK(test::relativeError(data.dtauDqd, dTauDqd) < 1e-12);
  CHECK(test::relativeError(data.dqddDq, fd.dqddDq) < 1e-12);
  CHECK(test::relativeError(data.dqddDqd, fd.dqddDqd) < 1e-12);
  CHECK(test::relativeError(data.dqddDu, fd.dqddDu) < 1e-12);
  Rk4Linearization<ArmT> a, b;  // (a short step: random stiff links make 1 ms unstable)
  REQUIRE(rk4Linearization(arm, 1e-5, q, qd, u, a));
  REQUIRE(rk4Linearization(arm, data, 1e-5, q, qd, u, b));
  CHECK(test::relativeError(b.A, a.A) < 1e-12);
  CHECK(test::relativeError(b.Bu, a.Bu) < 1e-12);
}

}  // namespace

TEST_CASE("inverse and forward dynamics derivatives equal central differences", "[derivatives]") {
  std::mt19937 rng(1717);
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear, ArmModel::GeometricallyExact}) {
    for (int links = 1; links <= 3; ++links) {
      for (int modes = 1; modes <= 4; ++modes) {
        for (bool gravity : {false, true}) {
          const DynamicArm arm(
              randomDampedArm(rng, std::vector<int>(links, modes), model, gravity));
          INFO(modelName(model) << ", " << modes << " modes, gravity " << gravity);
          // the nonlinear models at deflections where the first-order one no longer applies
          checkDerivatives(arm, rng, model != ArmModel::FirstOrder ? 0.2 : 0.02);
        }
      }
    }
  }
}

TEST_CASE("fixed-size derivatives equal the run-time sizes (generated-kernel arm included)",
          "[derivatives]") {
  std::mt19937 rng(29);
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear, ArmModel::GeometricallyExact}) {
    ArmParameters p = deLucaSiciliano1991Arm();
    p.model = model;
    p.damping = Damping{{0.01, 0.02}, Damping::Structural::SqrtStiffness, 0.1};
    const Arm<2, 2> fixed(p);
    const DynamicArm dynamic(p);
    checkDerivatives(fixed, rng, 0.05);
    using V = Arm<2, 2>::Vector;
    const V q = test::randomCoordinates<V>(rng, 2, 6, 0.05);
    const V qd = V::Constant(0.7);
    const Eigen::Vector2d u(0.2, -0.1);
    ForwardDynamicsDerivatives<Arm<2, 2>> a;
    ForwardDynamicsDerivatives<DynamicArm> b;
    REQUIRE(forwardDynamicsDerivatives(fixed, q, qd, u, a));
    REQUIRE(forwardDynamicsDerivatives(dynamic, Eigen::VectorXd(q), Eigen::VectorXd(qd),
                                       Eigen::VectorXd(u), b));
    CHECK(test::relativeError(Eigen::MatrixXd(a.dqddDq), b.dqddDq) < 1e-11);
    CHECK(test::relativeError(Eigen::MatrixXd(a.dqddDqd), b.dqddDqd) < 1e-11);
    CHECK(test::relativeError(Eigen::MatrixXd(a.dqddDu), b.dqddDu) < 1e-11);
  }
}

TEST_CASE("the workspace keeps its tables on the heap", "[derivatives]") {
  // (inline, the blocks of a fixed 3x3 arm would be 80 KB, of a 3x5 arm 290 KB; what the
  // derivatives add to ArmData is fixed-size scratch: 13 KB and 29 KB)
  STATIC_REQUIRE(sizeof(DerivativesData<Arm<3, 3>>) - sizeof(ArmData<Arm<3, 3>>) < 16 * 1024);
  STATIC_REQUIRE(sizeof(DerivativesData<Arm<3, 5>>) - sizeof(ArmData<Arm<3, 5>>) < 32 * 1024);
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  const DerivativesData<Arm<2, 2>> data(arm);
  // the constant basis function and the zero blocks are dropped: 5 of 15 kept for this arm
  CHECK(data.active.size() == 5);
  CHECK(data.blocks.cols() == 6 * data.active.size());
  // the setup's decoding of each kept index f = j T + i (T = 3: 1, cos theta_2, sin theta_2)
  for (int k = 0; k < data.active.size(); ++k) {
    const int i = data.activeParts(0, k), j = data.activeParts(1, k);
    CHECK(j * 3 + i == data.active(k));
    CHECK(data.activeParts(2, k) == (i > 0 ? 1 : 0));  // phi_(1,2) = theta_2: columns [1, 2)
    CHECK(data.activeParts(3, k) == (i > 0 ? 2 : 0));
  }
  // the kept blocks give every change of B: B(q) - B(r) = sum_f (f(q) - f(r)) C_f
  using V = Arm<2, 2>::Vector;
  const V q = (V() << 0.3, -1.1, 0.05, -0.02, 0.04, 0.01).finished();
  const V r = (V() << -0.7, 0.4, -0.03, 0.01, 0.02, -0.05).finished();
  const detail::InertiaBasis<Arm<2, 2>> at(arm, q), from(arm, r);
  Eigen::MatrixXd change = Eigen::MatrixXd::Zero(6, 6);
  for (int k = 0; k < data.active.size(); ++k) {
    const int f = data.active(k);
    change += (at.values(f) - from.values(f)) * data.blocks.middleCols(6 * k, 6);
  }
  const Eigen::MatrixXd expected = inertia(arm, q) - inertia(arm, r);
  CHECK(test::relativeError(change, expected) < 1e-13);
}

TEST_CASE("at an equilibrium the derivatives reduce to the linearisation", "[derivatives]") {
  ArmParameters p = deLucaSiciliano1991Arm(3);
  p.damping = Damping{{0.01, 0.02}, Damping::Structural::SqrtStiffness, 0.1};
  const Arm<2, 3> arm(p);
  using V = Arm<2, 3>::Vector;
  V q0 = V::Zero();
  q0(0) = 0.4;
  q0(1) = -1.2;
  const auto lin = linearize(arm, q0);
  ForwardDynamicsDerivatives<Arm<2, 3>> d;
  REQUIRE(forwardDynamicsDerivatives(arm, q0, V::Zero(), Eigen::Vector2d::Zero(), d));
  CHECK(test::relativeError(d.dqddDq, Eigen::MatrixXd(lin.A.bottomLeftCorner(8, 8))) < 1e-12);
  CHECK(test::relativeError(d.dqddDqd, Eigen::MatrixXd(lin.A.bottomRightCorner(8, 8))) < 1e-12);
  CHECK(test::relativeError(d.dqddDu, Eigen::MatrixXd(lin.Bu.bottomRows(8))) < 1e-12);
}

TEST_CASE("forward dynamics derivatives report an indefinite B", "[derivatives]") {
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  // B is affine in the deflections: scaled far enough, one of +d and -d makes it indefinite
  // (at a bent elbow: with both joint angles 0 the deflection terms of the paper's arm vanish)
  using V = Arm<2, 2>::Vector;
  V direction;
  direction << 0, 0, 1.0, -0.4, 0.7, 0.2;
  V q = direction;
  for (double s = 1.0; s < 1e8 && inertiaPositiveDefinite(arm, q); s *= 2.0) {
    q = s * direction;
    if (inertiaPositiveDefinite(arm, q)) q = -s * direction;
    q.head(2).setConstant(1.0);
  }
  REQUIRE_FALSE(inertiaPositiveDefinite(arm, q));
  ForwardDynamicsDerivatives<Arm<2, 2>> d;
  CHECK_FALSE(forwardDynamicsDerivatives(arm, q, q, Eigen::Vector2d::Zero(), d));
  CHECK(d.dqddDq.hasNaN());
  DerivativesData<Arm<2, 2>> data(arm);
  CHECK_FALSE(forwardDynamicsDerivatives(arm, data, q, q, Eigen::Vector2d::Zero()));
  CHECK(data.dqddDu.hasNaN());
}

TEST_CASE("the linearised RK4 step equals differences of rk4Step, both models", "[derivatives]") {
  std::mt19937 rng(5);
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear, ArmModel::GeometricallyExact}) {
    for (int links = 1; links <= 3; ++links) {
      const DynamicArm arm(randomDampedArm(rng, std::vector<int>(links, 2), model, links == 2));
      const int n = links, N = arm.coordinates();
      Eigen::VectorXd x(2 * N), u = Eigen::VectorXd::Constant(n, 0.3);
      x.head(N) = test::randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.05);
      x.tail(N) = Eigen::VectorXd::Constant(N, 0.5);
      const double dt = 2e-3;
      const auto step = [&](const Eigen::VectorXd& state, const Eigen::VectorXd& input) {
        Eigen::VectorXd q = state.head(N), qd = state.tail(N);
        auto constant = [&](double, const Eigen::VectorXd&, const Eigen::VectorXd&) {
          return input;
        };
        Rk4Data<DynamicArm> data(arm);
        rk4Step(arm, data, constant, 0.0, dt, q, qd);
        Eigen::VectorXd next(2 * N);
        next << q, qd;
        return next;
      };
      Rk4Linearization<DynamicArm> lin;
      REQUIRE(rk4Linearization(arm, dt, x.head(N), x.tail(N), u, lin));
      Eigen::VectorXd next(2 * N);
      next << lin.q, lin.qd;
      INFO("links " << links);
      CHECK(test::relativeError(next, step(x, u)) < 1e-15);
      const Eigen::MatrixXd A =
          numericJacobian(x, [&](const Eigen::VectorXd& s) { return step(s, u); });
      const Eigen::MatrixXd Bu =
          numericJacobian(u, [&](const Eigen::VectorXd& v) { return step(x, v); });
      CHECK(test::relativeError(lin.A, A) < 1e-7);
      CHECK(test::relativeError(lin.Bu, Bu) < 1e-7);
    }
  }
}

namespace {
/// InertiaFactor against Eigen's LLT of the same B: one and many right-hand sides, both
/// layouts, and the inverse.
template <class ArmT>
void checkInertiaFactor(const ArmT& arm, std::mt19937& rng, bool eliminates) {
  using V = typename ArmT::Vector;
  const int n = arm.links(), N = arm.coordinates();
  CHECK(arm.eliminatesLastLink() == eliminates);
  for (int s = 0; s < 20; ++s) {
    // (small deflections: random 3-link arms leave the first-order model's range near 0.05)
    const V q = test::randomCoordinates<V>(rng, n, N, 0.005);
    const typename ArmT::Matrix B = inertia(arm, q);
    const Eigen::LLT<Eigen::MatrixXd> reference{Eigen::MatrixXd(B)};
    InertiaFactor<ArmT> factor;
    REQUIRE(factor.factor(arm, B));
    const Eigen::MatrixXd R = Eigen::MatrixXd::Random(N, 2 * N + n);
    Eigen::MatrixXd X = R, Xt = R.transpose();
    factor.solveInPlace(arm, X);
    factor.solveTransposedInPlace(arm, Xt);
    const Eigen::MatrixXd expected = reference.solve(R);
    const Eigen::MatrixXd Bd(B);
    // backward error at rounding level; the forward error is bounded by cond(B) (up to ~1e5)
    const auto backward = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& r) {
      return (Bd * x - r).norm() / (Bd.norm() * x.norm() + r.norm());
    };
    CHECK(backward(X, R) < 1e-14);
    CHECK(backward(Xt.transpose(), R) < 1e-14);
    CHECK(test::relativeError(X, expected) < 1e-9);
    CHECK(test::relativeError(Eigen::MatrixXd(Xt.transpose()), expected) < 1e-9);
    V b = R.col(0);
    factor.solveInPlace(arm, b);
    CHECK(backward(Eigen::MatrixXd(b), Eigen::MatrixXd(R.col(0))) < 1e-14);
    typename ArmT::Matrix inverse(N, N);
    factor.inverse(arm, inverse);
    CHECK(backward(Eigen::MatrixXd(inverse), Eigen::MatrixXd::Identity(N, N)) < 1e-14);
    CHECK(test::relativeError(Eigen::MatrixXd(inverse),
                              reference.solve(Eigen::MatrixXd::Identity(N, N))) < 1e-9);
  }
  // not positive definite (theta_1 is outside the eliminated block): false, and solves NaN
  typename ArmT::Matrix indefinite = ArmT::Matrix::Identity(N, N);
  indefinite(0, 0) = -1.0;
  InertiaFactor<ArmT> factor;
  if (n > 1) {
    CHECK_FALSE(factor.factor(arm, indefinite));
    V b = V::Ones(N);
    factor.solveInPlace(arm, b);
    CHECK(b.hasNaN());
  }
}
}  // namespace

TEST_CASE("one factorisation of B serves every solve", "[derivatives][solver]") {
  std::mt19937 rng(31);
  checkInertiaFactor(Arm<2, 2>(deLucaSiciliano1991Arm()), rng, true);  // Schur 3x3, cofactors
  checkInertiaFactor(Arm<3, 3>(test::randomArm(rng, {3, 3, 3})), rng, true);  // Schur 8x8, LDL^T
  checkInertiaFactor(Arm<1, 3>(test::randomArm(rng, {3})), rng, true);        // B constant
  // run-time sizes: the fixed-size elimination of their sizes where GeneratedKernelSizes has
  // them, else L D L^T of all of B
  checkInertiaFactor(DynamicArm(deLucaSiciliano1991Arm()), rng, true);
  checkInertiaFactor(DynamicArm(test::randomArm(rng, {3, 3, 3})), rng, true);
  checkInertiaFactor(DynamicArm(test::randomArm(rng, {2, 1, 3})), rng, false);
  checkInertiaFactor(DynamicArm(test::randomArm(rng, {1, 1, 1, 1})), rng, false);
  ArmParameters nonlinear = deLucaSiciliano1991Arm();
  nonlinear.model = ArmModel::Nonlinear;
  checkInertiaFactor(Arm<2, 2>(nonlinear), rng, false);  // L D L^T of all of B
  checkInertiaFactor(DynamicArm(nonlinear), rng, false);
  nonlinear.model = ArmModel::GeometricallyExact;
  checkInertiaFactor(Arm<2, 2>(nonlinear), rng, false);
  checkInertiaFactor(DynamicArm(nonlinear), rng, false);
  // one factor object for arms of different run-time sizes in turn (each call chooses)
  const DynamicArm paper(deLucaSiciliano1991Arm()), three(test::randomArm(rng, {3, 2, 2})),
      other(test::randomArm(rng, {2, 1, 3}));
  InertiaFactor<DynamicArm> factor;
  for (const DynamicArm* arm : {&paper, &three, &other, &paper}) {
    const int N = arm->coordinates();
    const Eigen::VectorXd q = test::randomCoordinates<Eigen::VectorXd>(rng, arm->links(), N, 0.005);
    const Eigen::MatrixXd B = inertia(*arm, q);
    REQUIRE(factor.factor(*arm, B));
    const Eigen::VectorXd b = Eigen::VectorXd::Random(N);
    Eigen::VectorXd x = b;
    factor.solveInPlace(*arm, x);
    CHECK((B * x - b).norm() / (B.norm() * x.norm() + b.norm()) < 1e-14);
    Eigen::MatrixXd inverse;  // (unsized: inverse() sizes it)
    factor.inverse(*arm, inverse);
    REQUIRE(inverse.rows() == N);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(N, N);
    CHECK((B * inverse - I).norm() / (B.norm() * inverse.norm() + I.norm()) < 1e-14);
  }
}

TEST_CASE("the workspace's Coriolis matrix is coriolisMatrix's", "[derivatives][coriolis]") {
  std::mt19937 rng(41);
  const auto check = [&](const auto& arm) {
    using ArmT = std::decay_t<decltype(arm)>;
    using V = typename ArmT::Vector;
    DerivativesData<ArmT> data = createDerivativesData(arm);
    for (int s = 0; s < 10; ++s) {
      const V q = test::randomCoordinates<V>(rng, arm.links(), arm.coordinates(), 0.01);
      const V qd = test::randomCoordinates<V>(rng, arm.links(), arm.coordinates(), 1.0);
      const typename ArmT::Matrix& C = coriolisMatrix(arm, data, q, qd);
      CHECK(test::relativeError(Eigen::MatrixXd(C), Eigen::MatrixXd(coriolisMatrix(arm, q, qd))) <
            1e-12);
      CHECK(test::relativeError(Eigen::VectorXd(C * qd), Eigen::VectorXd(bias(arm, q, qd))) <
            1e-12);
    }
  };
  check(Arm<2, 2>(deLucaSiciliano1991Arm()));
  check(Arm<3, 2, 1, 3>(test::randomArm(rng, {2, 1, 3})));
  check(DynamicArm(test::randomArm(rng, {3, 2})));
  ArmParameters nonlinear = deLucaSiciliano1991Arm();
  nonlinear.model = ArmModel::Nonlinear;
  check(Arm<2, 2>(nonlinear));
  nonlinear.model = ArmModel::GeometricallyExact;
  check(Arm<2, 2>(nonlinear));
  check(DynamicArm(nonlinear));
}
