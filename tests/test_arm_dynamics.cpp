// The closed-form model B(q) qdd + h(q, qd) + K q + D qd = Q u (eqs. 25-35) for n links.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <limits>

#include "support.hpp"

using namespace flexlink;
using flexlink::test::randomArm;
using flexlink::test::randomCoordinates;
using flexlink::test::relativeError;

namespace {

// h by the Christoffel formula (26) with dB/dq_k from central differences of B.
template <class ArmT>
Eigen::VectorXd finiteDifferenceBias(const ArmT& arm, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, double step = 1e-6) {
  const int N = arm.coordinates();
  Eigen::VectorXd h = Eigen::VectorXd::Zero(N);
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += step;
    qm(k) -= step;
    const Eigen::MatrixXd dB = (inertia(arm, qp) - inertia(arm, qm)) / (2 * step);
    h += dB * qd * qd(k);           // sum_jk dB_ij/dq_k qd_j qd_k
    h(k) -= 0.5 * qd.dot(dB * qd);  // -1/2 sum_jk dB_jk/dq_i qd_j qd_k
  }
  return h;
}

}  // namespace

TEST_CASE("general template equals the paper's explicit two-link model", "[arm][paper]") {
  std::mt19937 rng(7);
  double worstB = 0.0, worstH = 0.0;
  for (int a = 0; a < 6; ++a) {
    const ArmParameters p = a == 0 ? deLucaSiciliano1991Arm() : randomArm(rng, {2, 2});
    const Arm<2, 2> arm(p);
    const TwoLinkExplicitModel paper(arm);
    for (int s = 0; s < (a == 0 ? 1000 : 200); ++s) {
      using V = Arm<2, 2>::Vector;
      const V q = randomCoordinates<V>(rng, 2, 6, 0.1);
      const V qd = randomCoordinates<V>(rng, 2, 6, 2.0);
      const double eB = relativeError(inertia(arm, q), paper.inertia(q));
      const double eH = relativeError(bias(arm, q, qd), paper.bias(q, qd));
      worstB = std::max(worstB, eB);
      worstH = std::max(worstH, eH);
      REQUIRE(eB < 1e-12);
      REQUIRE(eH < 1e-12);
    }
  }
  WARN("general vs explicit: max relative error B " << worstB << ", h " << worstH);
}

TEST_CASE("h equals the Christoffel formula on B by finite differences", "[arm]") {
  std::mt19937 rng(11);
  const std::vector<std::vector<int>> shapes = {{1},       {3},       {2, 2},       {1, 3},
                                                {2, 0, 2}, {2, 2, 2}, {1, 2, 1, 2}, {0, 0, 0, 0}};
  double worst = 0.0;
  for (const auto& modes : shapes) {
    const DynamicArm arm(randomArm(rng, modes));
    for (int s = 0; s < 20; ++s) {
      const int n = arm.links(), N = arm.coordinates();
      const Eigen::VectorXd q = randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.05);
      const Eigen::VectorXd qd = randomCoordinates<Eigen::VectorXd>(rng, n, N, 1.0);
      const Eigen::VectorXd h = bias(arm, q, qd);
      const Eigen::VectorXd reference = finiteDifferenceBias(arm, q, qd);
      const double error =
          (h - reference).cwiseAbs().maxCoeff() / std::max(1.0, reference.cwiseAbs().maxCoeff());
      worst = std::max(worst, error);
      REQUIRE(error < 1e-7);
    }
  }
  WARN("h vs finite-difference Christoffel: max error " << worst);
}

TEST_CASE("B is twice the kinetic energy of a brute-force quadrature, to first order", "[arm]") {
  std::mt19937 rng(3);
  const std::vector<std::vector<int>> shapes = {{2}, {2, 2}, {1, 2, 3}};
  double worst0 = 0.0, worst1 = 0.0;
  for (const auto& modes : shapes) {
    const DynamicArm arm(randomArm(rng, modes));
    const int n = arm.links(), N = arm.coordinates();
    // T(q, qd) = sum_i 1/2 int rho |p_dot|^2 + hubs (eq. 9) + payload (eq. 11), by 200-point
    // Gauss-Legendre per link on the exact kinematics of eqs. (1)-(7).
    auto bruteForce = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
      const LinkQuadrature rule(1.0, 10);
      double T = 0.0;
      Eigen::MatrixXd J(2, N);
      for (int i = 0; i < n; ++i) {
        const LinkParameters& L = arm.link(i);
        for (std::size_t k = 0; k < rule.nodes.size(); ++k) {
          const double x = rule.nodes[k] * L.length;
          pointJacobian(arm, i, x, q, J);
          T += 0.5 * L.density * L.length * rule.weights[k] * (J * qd).squaredNorm();
        }
        pointJacobian(arm, i, 0.0, q, J);  // hub i at r_i
        T += 0.5 * L.hubMass * (J * qd).squaredNorm();
        double alpha = qd.head(i + 1).sum();  // eq. (4)
        for (int k = 0; k < i; ++k) {
          alpha += arm.tipSlopes()
                       .segment(arm.offset(k), arm.modes(k))
                       .dot(qd.segment(arm.offset(k), arm.modes(k)));
        }
        T += 0.5 * L.hubInertia * alpha * alpha;
      }
      const Eigen::MatrixXd Jt = tipJacobian(arm, q);
      T += 0.5 * arm.parameters().payload.mass * (Jt * qd).squaredNorm();
      const double alphaTip = qd.head(n).sum() + arm.tipSlopes().dot(qd);
      T += 0.5 * arm.parameters().payload.inertia * alphaTip * alphaTip;
      return T;
    };
    for (int s = 0; s < 10; ++s) {
      Eigen::VectorXd q = randomCoordinates<Eigen::VectorXd>(rng, n, N, 1.0);
      const Eigen::VectorXd qd = randomCoordinates<Eigen::VectorXd>(rng, n, N, 1.0);
      const Eigen::VectorXd delta = q.tail(N - n);
      auto at = [&](double eps) {
        Eigen::VectorXd qe = q;
        qe.tail(N - n) = eps * delta;
        return qe;
      };
      // zeroth order: exact agreement at undeformed configurations
      const double T0 = bruteForce(at(0.0), qd);
      const double e0 = std::abs(kineticEnergy(arm, at(0.0), qd) - T0) / T0;
      // first order: d/deps at eps = 0 of the exact energy equals that of 1/2 qd^T B qd
      const double eps = 1e-4;
      const double d1Exact = (bruteForce(at(eps), qd) - bruteForce(at(-eps), qd)) / (2 * eps);
      const double d1Model =
          (kineticEnergy(arm, at(eps), qd) - kineticEnergy(arm, at(-eps), qd)) / (2 * eps);
      const double e1 = std::abs(d1Exact - d1Model) / T0;
      worst0 = std::max(worst0, e0);
      worst1 = std::max(worst1, e1);
      REQUIRE(e0 < 1e-12);
      REQUIRE(e1 < 1e-7);
      // and the neglected part is of second order: halving delta quarters the gap
      const double gap1 = std::abs(bruteForce(at(0.02), qd) - kineticEnergy(arm, at(0.02), qd));
      const double gap2 = std::abs(bruteForce(at(0.01), qd) - kineticEnergy(arm, at(0.01), qd));
      CHECK(gap2 < 0.3 * gap1);
    }
  }
  WARN("kinetic energy vs quadrature: zeroth order " << worst0 << ", first order " << worst1);
}

TEST_CASE("B is symmetric positive definite; Bdot - 2C is skew-symmetric; C qd = h", "[arm]") {
  std::mt19937 rng(5);
  double worstSkew = 0.0;
  for (const auto& modes : std::vector<std::vector<int>>{{2, 2}, {3, 1, 2}}) {
    const DynamicArm arm(randomArm(rng, modes));
    const int n = arm.links(), N = arm.coordinates();
    for (int s = 0; s < 50; ++s) {
      const Eigen::VectorXd q = randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.05);
      const Eigen::VectorXd qd = randomCoordinates<Eigen::VectorXd>(rng, n, N, 1.0);
      const Eigen::MatrixXd B = inertia(arm, q);
      CHECK((B - B.transpose()).cwiseAbs().maxCoeff() == 0.0);
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(B).eigenvalues().minCoeff() > 0.0);
      const Eigen::MatrixXd C = coriolisMatrix(arm, q, qd);
      const Eigen::MatrixXd Bdot = inertiaRate(arm, q, qd);
      const Eigen::MatrixXd S = Bdot - 2 * C;
      const double skew = (S + S.transpose()).cwiseAbs().maxCoeff();
      worstSkew = std::max(worstSkew, skew);
      CHECK(skew < 1e-10);
      const Eigen::VectorXd Sqd = S * qd;  // (named: GCC 12 misreads the temporary)
      CHECK(std::abs(qd.dot(Sqd)) < 1e-10);
      const Eigen::VectorXd h = bias(arm, q, qd), Cqd = C * qd;
      CHECK(relativeError(Cqd, h) < 1e-12);
      const double dt = 1e-6;
      const Eigen::MatrixXd BdotFd =
          (inertia(arm, q + dt * qd) - inertia(arm, q - dt * qd)) / (2 * dt);
      CHECK(relativeError(Bdot, BdotFd) < 1e-7);
    }
  }
  WARN("max |(Bdot - 2C) + (Bdot - 2C)^T| = " << worstSkew);
}

TEST_CASE("zero modes give the textbook rigid two-link arm", "[arm][limits]") {
  ArmParameters p = deLucaSiciliano1991Arm(0);
  const Arm<2, 0> arm(p);
  CHECK_FALSE(arm.isFlexible(0));
  CHECK_THROWS_WITH(arm.modeSet(1), Catch::Contains("links[1] is rigid"));
  CHECK(Arm<2, 2>(deLucaSiciliano1991Arm()).isFlexible(1));
  const double l1 = 0.5, l2 = 0.5, m2 = 0.1, mh2 = 1.0, mp = 0.1, Jp = 0.0005, Jh = 0.1;
  const double Jo = 0.1 * l1 * l1 / 3.0, d2 = 0.25;
  const double a1 = Jh + Jo + Jh + Jo + (m2 + mh2 + mp) * l1 * l1 + Jp + mp * l2 * l2;
  const double a2 = (m2 * d2 + mp * l2) * l1, a3 = Jh + Jo + Jp + mp * l2 * l2;
  std::mt19937 rng(1);
  for (int s = 0; s < 100; ++s) {
    using V = Arm<2, 0>::Vector;
    const V q = randomCoordinates<V>(rng, 2, 2, 0.0),
            qd = randomCoordinates<V>(rng, 2, 2, 0.0) * 0.7;
    const double c2 = std::cos(q(1)), s2 = std::sin(q(1));
    Eigen::Matrix2d B;
    B << a1 + 2 * a2 * c2, a3 + a2 * c2, a3 + a2 * c2, a3;
    const Eigen::Vector2d h(-a2 * s2 * (2 * qd(0) * qd(1) + qd(1) * qd(1)),
                            a2 * s2 * qd(0) * qd(0));
    Eigen::Matrix2d C;
    C << -a2 * s2 * qd(1), -a2 * s2 * (qd(0) + qd(1)), a2 * s2 * qd(0), 0.0;
    CHECK(relativeError(inertia(arm, q), B) < 1e-14);
    CHECK(relativeError(bias(arm, q, qd), h) < 1e-13);
    CHECK(relativeError(coriolisMatrix(arm, q, qd), C) < 1e-13);
    const Eigen::Vector2d tip(l1 * std::cos(q(0)) + l2 * std::cos(q(0) + q(1)),
                              l1 * std::sin(q(0)) + l2 * std::sin(q(0) + q(1)));
    CHECK(relativeError(tipPosition(arm, q), tip) < 1e-14);
  }
}

TEST_CASE("one link: the classical one-link flexible arm", "[arm][limits]") {
  ArmParameters p = deLucaSiciliano1991Arm(3);
  p.links.resize(1);
  const Arm<1, 3> arm(p);
  const auto& set = arm.modeSet(0);
  // boundary conditions: the payload only (eq. 16 with M_L = m_p, J_L = J_p, MD = 0)
  CHECK(arm.boundary(0).mass == 0.1);
  CHECK(arm.boundary(0).inertia == 0.0005);
  using V = Arm<1, 3>::Vector;
  std::mt19937 rng(2);
  const V q0 = V::Zero();
  const auto B0 = inertia(arm, q0);
  CHECK(B0(0, 0) == Approx(0.1 + 0.1 * 0.25 / 3 + 0.1 * 0.25 + 0.0005).epsilon(1e-14));
  for (int j = 0; j < 3; ++j) {
    CHECK(B0(0, 1 + j) ==
          Approx(set.w()(j) + 0.1 * 0.5 * set.tipValue()(j) + 0.0005 * set.tipSlope()(j))
              .epsilon(1e-13));
    for (int k = 0; k < 3; ++k) CHECK(std::abs(B0(1 + j, 1 + k) - (j == k ? 0.1 : 0.0)) < 1e-13);
  }
  for (int s = 0; s < 20; ++s) {  // B is constant and h vanishes to first order
    const V q = randomCoordinates<V>(rng, 1, 4, 0.1), qd = randomCoordinates<V>(rng, 1, 4, 1.0);
    CHECK(relativeError(inertia(arm, q), B0) < 1e-14);
    CHECK(bias(arm, q, qd).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE("structure of the two-link inertia matrix (eq. 32)", "[arm][paper]") {
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  std::mt19937 rng(9);
  using V = Arm<2, 2>::Vector;
  const auto Bref = inertia(arm, V::Zero().eval());
  for (int s = 0; s < 100; ++s) {
    const V q = randomCoordinates<V>(rng, 2, 6, 0.1);
    const auto B = inertia(arm, q);
    CHECK(B(1, 1) == Approx(Bref(1, 1)).epsilon(1e-15));
    CHECK(B(1, 4) == Approx(Bref(1, 4)).epsilon(1e-15));
    CHECK(B(1, 5) == Approx(Bref(1, 5)).epsilon(1e-15));
    CHECK(std::abs(B(4, 4) - 0.1) < 1e-14);
    CHECK(std::abs(B(5, 5) - 0.1) < 1e-14);
    CHECK(std::abs(B(4, 5)) < 1e-14);
    // deflections enter B only multiplied by sin(theta2): at theta2 = 0 they drop out
    V flat = q;
    flat(1) = 0.0;
    V flatUndeformed = flat;
    flatUndeformed.tail<4>().setZero();
    CHECK(relativeError(inertia(arm, flat), inertia(arm, flatUndeformed)) < 1e-14);
  }
  // (MD)_1 = 0 makes the link-1 block m_1 I at the right angle, undeformed (eq. 31, b_341 = 0)
  V right = V::Zero();
  right(1) = M_PI / 2;
  const auto Bright = inertia(arm, right);
  CHECK(std::abs(Bright(2, 2) - 0.1) < 1e-14);
  CHECK(std::abs(Bright(3, 3) - 0.1) < 1e-14);
  CHECK(std::abs(Bright(2, 3)) < 1e-14);
}

TEST_CASE("exact boundary conditions give natural orthogonality at the reference pose", "[arm]") {
  std::mt19937 rng(4);
  ArmParameters p = randomArm(rng, {2, 3, 2});
  p.boundary.firstMoment = BoundaryConditions::FirstMoment::ExactAtReference;
  p.boundary.referenceAngles = {0.0, 0.7, -1.1};
  const DynamicArm arm(p);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(arm.coordinates());
  q.head(3) << 0.3, 0.7, -1.1;
  const Eigen::MatrixXd B = inertia(arm, q);
  for (int i = 0; i < 3; ++i) {
    const int o = arm.offset(i), m = arm.modes(i);
    const Eigen::MatrixXd block = B.block(o, o, m, m);
    CHECK((block - arm.link(i).mass() * Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff() <
          1e-13);
  }
  CHECK(arm.boundary(0).firstMoment != 0.0);
  CHECK(arm.boundary(2).firstMoment == 0.0);
}

TEST_CASE("K, D and Q are those of eq. (25) and (35)", "[arm]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.damping.joint = {0.01, 0.02};
  p.damping.structural = Damping::Structural::SqrtStiffness;
  p.damping.value = 0.1;
  Arm<2, 2> arm(p);
  const auto& K = arm.stiffness();
  CHECK(K(0) == 0.0);
  CHECK(K(1) == 0.0);
  for (int i = 0; i < 2; ++i) {
    const auto& set = arm.modeSet(i);
    for (int j = 0; j < 2; ++j) {
      const int k = arm.offset(i) + j;
      CHECK(K(k) == Approx(set.stiffness()(j, j)).epsilon(1e-10));  // eq. (24g)
      CHECK(K(k) == Approx(std::pow(set.omega()(j), 2) * 0.1).epsilon(1e-14));
      CHECK(arm.damping()(k, k) == Approx(0.1 * std::sqrt(K(k))).epsilon(1e-14));
    }
  }
  CHECK(arm.damping()(0, 0) == 0.01);
  CHECK(arm.damping()(1, 1) == 0.02);
  CHECK(arm.inputMatrix() ==
        (Eigen::Matrix<double, 6, 2>() << 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0).finished());
  arm.setDamping(Damping{{}, Damping::Structural::ModalRatio, 0.05});
  const int k = arm.offset(1) + 1;
  CHECK(arm.damping()(k, k) == Approx(2 * 0.05 * arm.modeSet(1).omega()(1) * 0.1).epsilon(1e-14));
  CHECK(arm.damping()(0, 0) == 0.0);
}

TEST_CASE("forward and inverse dynamics are inverse to each other", "[arm]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.damping = Damping{{0.05, 0.05}, Damping::Structural::SqrtStiffness, 0.1};
  const Arm<2, 2> arm(p);
  const TwoLinkExplicitModel paper(arm);
  std::mt19937 rng(8);
  using V = Arm<2, 2>::Vector;
  double worst = 0.0;
  for (int s = 0; s < 100; ++s) {
    const V q = randomCoordinates<V>(rng, 2, 6, 0.1), qd = randomCoordinates<V>(rng, 2, 6, 1.0);
    const Eigen::Vector2d u = Eigen::Vector2d::Random();
    const V qdd = forwardDynamics(arm, q, qd, u);
    V tau = V::Zero();
    tau.head<2>() = u;
    // backward error: relative to the size of the terms that cancel in B qdd + ... = Q u
    const double scale =
        std::max({tau.cwiseAbs().maxCoeff(), (inertia(arm, q) * qdd).cwiseAbs().maxCoeff(),
                  bias(arm, q, qd).cwiseAbs().maxCoeff(),
                  elasticAndDampingForces(arm, q, qd).cwiseAbs().maxCoeff()});
    const double residual = (inverseDynamics(arm, q, qd, qdd) - tau).cwiseAbs().maxCoeff();
    worst = std::max(worst, residual / scale);
    CHECK(residual < 1e-12 * scale);  // measured 1.3e-13 (L D L^T), 1.9e-13 (elimination)
    CHECK(relativeError(qdd, paper.forwardDynamics(q, qd, u)) < 1e-10);
  }
  WARN("inverse(forward(u)) - u, relative to the largest term: " << worst);
}

TEST_CASE("fixed-size and dynamic arms give the same numbers; per-link mode counts", "[arm]") {
  std::mt19937 rng(6);
  const ArmParameters p = randomArm(rng, {2, 3});
  const Arm<2, 2, 3> fixed(p);
  const DynamicArm dynamic(p);
  STATIC_REQUIRE(Arm<2, 2, 3>::Traits::coordinates == 7);
  STATIC_REQUIRE(Arm<3, 2>::Traits::coordinates == 9);
  REQUIRE(dynamic.coordinates() == 7);
  for (int s = 0; s < 50; ++s) {
    using V = Arm<2, 2, 3>::Vector;
    const V q = randomCoordinates<V>(rng, 2, 7, 0.1), qd = randomCoordinates<V>(rng, 2, 7, 1.0);
    const Eigen::VectorXd qx = q, qdx = qd;
    const Eigen::Vector2d u(0.3, -0.2);
    CHECK(relativeError(inertia(fixed, q), inertia(dynamic, qx)) < 1e-14);  // dense vs sparse table
    CHECK(relativeError(bias(fixed, q, qd), bias(dynamic, qx, qdx)) < 1e-13);
    // through B^-1: rounding differences of B and h (summation order, alignment-dependent
    // vectorisation of the dynamic path) grow by cond(B), up to ~1e5 for these arms
    CHECK(relativeError(forwardDynamics(fixed, q, qd, u),
                        forwardDynamics(dynamic, qx, qdx, Eigen::VectorXd(u))) < 1e-12);
    CHECK((tipJacobian(fixed, q) - tipJacobian(dynamic, qx)).cwiseAbs().maxCoeff() == 0.0);
  }
  // Map and Ref inputs bind without copies and give the same result
  double raw[7] = {0.1, 0.2, 0.01, -0.02, 0.03, 0.0, 0.01};
  const Eigen::Map<const Eigen::Matrix<double, 7, 1>> mapped(raw);
  const Eigen::Ref<const Eigen::VectorXd> ref(mapped);
  CHECK((inertia(fixed, mapped) - inertia(fixed, ref)).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("bad arm parameters are rejected with a message naming them", "[arm][errors]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.links[1].density = -0.2;
  CHECK_THROWS_WITH((Arm<2, 2>(p)), Catch::Contains("links[1].density") && Catch::Contains("-0.2"));
  p = deLucaSiciliano1991Arm();
  p.links[0].hubInertia = -1;
  CHECK_THROWS_WITH((Arm<2, 2>(p)), Catch::Contains("links[0].hub_inertia"));
  p = deLucaSiciliano1991Arm();
  p.payload.mass = NAN;
  CHECK_THROWS_WITH((Arm<2, 2>(p)), Catch::Contains("payload.mass"));
  p = deLucaSiciliano1991Arm(3);
  CHECK_THROWS_AS((Arm<2, 2>(p)), DimensionMismatch);
  p = deLucaSiciliano1991Arm();
  p.links.push_back(p.links[0]);
  CHECK_THROWS_WITH((Arm<2, 2>(p)), Catch::Contains("links") && Catch::Contains("3"));
  p = deLucaSiciliano1991Arm();
  p.damping.joint = {0.1};
  CHECK_THROWS_WITH((Arm<2, 2>(p)), Catch::Contains("damping.joint"));
  p = deLucaSiciliano1991Arm();
  p.links.clear();
  CHECK_THROWS_AS(DynamicArm(p), InvalidParameter);
  const DynamicArm arm(deLucaSiciliano1991Arm());
  CHECK_THROWS_AS(arm.checkCoordinates(Eigen::VectorXd::Zero(5)), DimensionMismatch);
}

namespace {
template <int N>
void checkCholesky() {
  using M = Eigen::Matrix<double, N, N>;
  using V = Eigen::Matrix<double, N, 1>;
  for (int trial = 0; trial < 50; ++trial) {
    const M R = M::Random();
    // condition number up to ~1e6, like B of the flexible arm
    M A = R * R.transpose() + 1e-6 * M::Identity();
    const V b = V::Random();
    M scratch = A;
    V x = b;
    REQUIRE(choleskySolveInPlace(scratch, x));
    const V reference = Eigen::LLT<M>(A).solve(b);
    CHECK(test::relativeError(x, reference) < 1e-7);
    CHECK((A * x - b).norm() < 1e-8 * (A.norm() * x.norm() + b.norm()));
  }
  M indefinite = M::Identity();
  indefinite(N - 1, N - 1) = -1.0;
  V x = V::Ones();
  CHECK_FALSE(choleskySolveInPlace(indefinite, x));
  CHECK(x.hasNaN());
}
}  // namespace

TEST_CASE("the fixed-size Cholesky solver equals Eigen's LLT and flags indefinite matrices",
          "[dynamics][solver]") {
  checkCholesky<1>();
  checkCholesky<2>();  // cofactors
  checkCholesky<3>();  // cofactors
  checkCholesky<4>();  // L D L^T from here
  checkCholesky<6>();
  checkCholesky<9>();
  checkCholesky<12>();
  checkCholesky<13>();  // Eigen::LLT path
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(7, 7);
  A = A * A.transpose() + Eigen::MatrixXd::Identity(7, 7);
  Eigen::VectorXd b = Eigen::VectorXd::Random(7), x = b;
  Eigen::MatrixXd scratch = A;
  REQUIRE(choleskySolveInPlace(scratch, x));
  CHECK((A * x - b).norm() < 1e-12);
}

TEST_CASE("the run-time-size solver: unrolled L D L^T up to 12, Eigen's LLT above, same results",
          "[dynamics][solver]") {
  using Matrix = Eigen::MatrixXd;
  std::srand(5);
  for (int n = 1; n <= 14; ++n) {  // 13 and 14: the Eigen::LLT path
    INFO("size " << n);
    SpdFactor<Eigen::Dynamic> factor(n), unsized;  // unsized: always Eigen::LLT
    for (int trial = 0; trial < 20; ++trial) {
      const Matrix R = Matrix::Random(n, n);
      const Matrix A = R * R.transpose() + 1e-6 * Matrix::Identity(n, n);
      const Eigen::LLT<Matrix> reference(A);
      REQUIRE(factor.factor(A));
      REQUIRE(unsized.factor(A));
      Eigen::VectorXd x = Eigen::VectorXd::Random(n), y = x;
      const Eigen::VectorXd expected = reference.solve(x);
      factor.solveInPlace(x);
      unsized.solveInPlace(y);
      CHECK(test::relativeError(x, expected) < 1e-7);
      CHECK(test::relativeError(y, expected) < 1e-7);
      Matrix X = Matrix::Random(n, 3);
      const Matrix expectedX = reference.solve(X);
      factor.solveInPlace(X);
      CHECK(test::relativeError(X, expectedX) < 1e-7);
      Matrix Rt = Matrix::Random(3, n);  // right-hand sides as columns of R = Rt^T
      const Matrix expectedT = reference.solve(Matrix(Rt.transpose())).transpose();
      factor.solveTransposedInPlace(Rt);
      CHECK(test::relativeError(Rt, expectedT) < 1e-7);
    }
    Matrix indefinite = Matrix::Identity(n, n);
    indefinite(n - 1, n - 1) = -1.0;
    CHECK_FALSE(factor.factor(indefinite));
    Eigen::VectorXd x = Eigen::VectorXd::Ones(n);
    factor.solveInPlace(x);
    CHECK(x.hasNaN());
    // a NaN in the lower triangle (Eigen::LLT's own pivot test lets it through)
    Matrix poisoned = Matrix::Identity(n, n);
    poisoned(n - 1, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(factor.factor(poisoned));
    CHECK_FALSE(unsized.factor(poisoned));
  }
}

namespace {
// SpdFactor<N> of one fixed size against Eigen::LLT: solves, many right-hand sides, and the
// refusals (indefinite, NaN).
template <int N>
void checkFixedSpdFactor() {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  INFO("size " << N);
  for (int trial = 0; trial < 10; ++trial) {
    const Matrix R = Matrix::Random();
    const Matrix A = R * R.transpose() + 1e-3 * Matrix::Identity();
    const Eigen::LLT<Matrix> reference(A);
    SpdFactor<N> factor;
    REQUIRE(factor.factor(A));
    Vector x = Vector::Random();
    const Vector expected = reference.solve(x);
    factor.solveInPlace(x);
    CHECK(test::relativeError(x, expected) < 1e-9);
    Eigen::Matrix<double, N, 3> X = Eigen::Matrix<double, N, 3>::Random();
    const Eigen::Matrix<double, N, 3> expectedX = reference.solve(X);
    factor.solveInPlace(X);
    CHECK(test::relativeError(X, expectedX) < 1e-9);
  }
  SpdFactor<N> factor;
  Matrix indefinite = Matrix::Identity();
  indefinite(N - 1, N - 1) = -1.0;
  CHECK_FALSE(factor.factor(indefinite));
  Matrix poisoned = Matrix::Identity();
  poisoned(N - 1, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(factor.factor(poisoned));
  Vector x = Vector::Ones();
  factor.solveInPlace(x);
  CHECK(x.hasNaN());
  if constexpr (N > 1) {  // (a NaN in an early column reaches the padding rows of the next)
    Matrix early = Matrix::Identity();
    early(1, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(factor.factor(early));
  }
  // the same factor reused after the refusals: nothing of them stays in its storage
  const Matrix R = Matrix::Random();
  const Matrix A = R * R.transpose() + 1e-3 * Matrix::Identity();
  REQUIRE(factor.factor(A));
  Vector y = Vector::Random();
  const Vector expected = Eigen::LLT<Matrix>(A).solve(y);
  factor.solveInPlace(y);
  CHECK(test::relativeError(y, expected) < 1e-9);
}
}  // namespace

TEST_CASE("the fixed-size solver: L D L^T up to 32, Eigen's LLT above, same results",
          "[dynamics][solver]") {
  static_assert(SpdFactor<4>::byLdlt && SpdFactor<32>::byLdlt && !SpdFactor<33>::byLdlt);
  checkFixedSpdFactor<4>();
  checkFixedSpdFactor<12>();
  checkFixedSpdFactor<13>();
  checkFixedSpdFactor<18>();
  checkFixedSpdFactor<25>();  // (padded to 28 rows: substitutions by whole columns)
  checkFixedSpdFactor<30>();
  checkFixedSpdFactor<33>();  // (Eigen::LLT)
}

namespace {
template <class ArmT>
void checkLastLinkElimination(const ArmParameters& p, std::mt19937& rng) {
  using V = typename ArmT::Vector;
  using M = typename ArmT::Matrix;
  constexpr int n = ArmT::Traits::links, N = ArmT::Traits::coordinates;
  constexpr int S = ArmT::Traits::lastLinkBlock;
  const ArmT arm(p);
  REQUIRE(arm.eliminatesLastLink());
  // the block of (theta_n, delta_n*) is the same at every state, and its stored inverse is it
  std::vector<int> block{n - 1};
  for (int k = N - (S - 1); k < N; ++k) block.push_back(k);
  double worstBackward = 0.0;
  for (int s = 0; s < 100; ++s) {
    const V q = randomCoordinates<V>(rng, n, N, 0.1), qd = randomCoordinates<V>(rng, n, N, 1.0);
    const M B = inertia(arm, q);
    typename ArmT::Traits::LastLinkBlock A;
    for (int i = 0; i < S; ++i) {
      for (int j = 0; j < S; ++j) A(i, j) = B(block[i], block[j]);
    }
    CHECK(relativeError(A * arm.lastLinkBlockInverse(), ArmT::Traits::LastLinkBlock::Identity()) <
          1e-12);
    // forward dynamics solves B qdd = rhs with a backward error at rounding level
    const typename ArmT::JointVector u = ArmT::JointVector::Random();
    const V qdd = forwardDynamics(arm, q, qd, u);
    V rhs = -bias(arm, q, qd) - elasticAndDampingForces(arm, q, qd);
    rhs.head(n) += u;
    worstBackward =
        std::max(worstBackward, (B * qdd - rhs).norm() / (B.norm() * qdd.norm() + rhs.norm()));
  }
  INFO("largest backward error of B qdd = rhs: " << worstBackward);
  CHECK(worstBackward < 3e-14);
  // far outside the model's range B is indefinite: NaN, as with the plain factorisation. B is
  // affine in the deflections, B0 + s B1(d): for large s, one of +d and -d makes it indefinite
  // (at bent joints: with all joint angles 0 the deflection terms of the paper's arm vanish).
  if (N > n) {
    V d = V::Zero();
    d.tail(N - n).setRandom();
    d.head(n).setConstant(1.0);
    bool indefinite = false;
    V q = V::Zero();
    for (double s = 1.0; s < 1e8 && !indefinite; s *= 4.0) {
      for (const double sign : {1.0, -1.0}) {
        if (indefinite) break;
        q = sign * s * d;
        q.head(n) = d.head(n);
        indefinite =
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(inertia(arm, q)))
                .eigenvalues()
                .minCoeff() < 0;
      }
    }
    REQUIRE(indefinite);
    CHECK(forwardDynamics(arm, q, V::Zero(), ArmT::JointVector::Zero().eval()).hasNaN());
  }
}
}  // namespace

TEST_CASE("forward dynamics eliminates the last link's constant block of B", "[dynamics][solver]") {
  std::mt19937 rng(12);
  checkLastLinkElimination<Arm<2, 2>>(deLucaSiciliano1991Arm(), rng);
  checkLastLinkElimination<Arm<2, 2>>(test::randomArm(rng, {2, 2}), rng);
  checkLastLinkElimination<Arm<3, 2, 1, 3>>(test::randomArm(rng, {2, 1, 3}), rng);
  checkLastLinkElimination<Arm<2, 3, 0>>(test::randomArm(rng, {3, 0}), rng);  // rigid last link
  checkLastLinkElimination<Arm<3, 3>>(test::randomArm(rng, {3, 3, 3}), rng);
  STATIC_REQUIRE(Arm<2, 2>::Traits::lastLinkBlock == 3);
  STATIC_REQUIRE(DynamicArm::Traits::lastLinkBlock == Eigen::Dynamic);
}
