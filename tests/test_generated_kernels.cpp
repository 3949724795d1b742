// The generated straight-line kernels (arm/generated_kernel.hpp) against the coefficient table
// they were generated from, on arms whose constants vary in every way the setup allows.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <map>
#include <random>
#include <utility>

#include "support.hpp"

using namespace flexlink;
using flexlink::test::randomArm;
using flexlink::test::randomCoordinates;
using flexlink::test::relativeError;

namespace {

/// Random arms of a size: generic, exact first-moment boundary at a bent reference pose, no
/// payload and no hub inertias, no modes' payload inertia; each must use its kernel.
template <class ArmT>
std::vector<ArmParameters> armVariants(std::mt19937& rng) {
  constexpr int n = ArmT::Traits::links;
  const std::vector<int> modes(n, ArmT::Traits::modesOf(0));
  std::vector<ArmParameters> variants;
  variants.push_back(randomArm(rng, modes));
  ArmParameters exact = randomArm(rng, modes);
  exact.boundary.firstMoment = BoundaryConditions::FirstMoment::ExactAtReference;
  exact.boundary.referenceAngles.assign(n, 0.4);
  variants.push_back(exact);
  ArmParameters bare = randomArm(rng, modes);
  bare.payload = {};
  for (auto& link : bare.links) link.hubInertia = 0.0;
  variants.push_back(bare);
  ArmParameters heavy = randomArm(rng, modes);
  heavy.payload = {2.0, 0.05};
  variants.push_back(heavy);
  return variants;
}

}  // namespace

TEMPLATE_TEST_CASE("generated kernels equal the coefficient table", "[kernel]", (Arm<1, 1>),
                   (Arm<1, 2>), (Arm<1, 3>), (Arm<1, 4>), (Arm<1, 5>), (Arm<2, 1>), (Arm<2, 2>),
                   (Arm<2, 3>), (Arm<2, 4>), (Arm<2, 5>), (Arm<3, 1>), (Arm<3, 2>), (Arm<3, 3>)) {
  using ArmT = TestType;
  using V = typename ArmT::Vector;
  constexpr int n = ArmT::Traits::links, N = ArmT::Traits::coordinates;
  STATIC_REQUIRE(ArmT::Kernel::available);
  STATIC_REQUIRE(ArmT::Kernel::coordinates == N);
  std::mt19937 rng(17 + N);
  double worstB = 0.0, worstH = 0.0, worstF = 0.0, worstC = 0.0;
  for (const ArmParameters& p : armVariants<ArmT>(rng)) {
    const ArmT arm(p);
    REQUIRE(arm.usesGeneratedKernel());  // every coefficient of this arm has a slot
    ArmData<ArmT, plan::Table> table = createData<plan::Table>(arm);
    DerivativesData<ArmT> derivatives = createDerivativesData(arm);
    DerivativesData<ArmT, plan::Table> tableDerivatives = createDerivativesData<plan::Table>(arm);
    for (int s = 0; s < 40; ++s) {
      const V q = randomCoordinates<V>(rng, n, N, 0.1), qd = randomCoordinates<V>(rng, n, N, 2.0);
      const typename ArmT::JointVector u = ArmT::JointVector::Random();
      // (the by-value functions take the automatic plan: the kernel)
      const typename ArmT::Matrix& Bt = inertia(arm, table, q);
      worstB = std::max(worstB, relativeError(inertia(arm, q), Bt));
      worstH =
          std::max(worstH, relativeError(bias(arm, q, qd), nonlinearEffects(arm, table, q, qd)));
      // qdd through B^-1: the difference is bounded by cond(B) times the rounding of B and h
      // (run-time sizes: one eigensolver instantiation for all 13 arm types, compile time)
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(Eigen::MatrixXd(table.B));
      const double condition = eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
      // (at deflections of 0.1 B of some random arms is indefinite: both paths say so)
      const bool definite = forwardDynamics(arm, table, q, qd, u);
      const V qdd = forwardDynamics(arm, q, qd, u);
      CHECK(qdd.allFinite() == definite);
      if (definite) worstF = std::max(worstF, relativeError(qdd, table.qdd) / condition);
      CHECK(relativeError(inverseDynamics(arm, q, qd, qd), inverseDynamics(arm, table, q, qd, qd)) <
            1e-12);
      // C by the kernel (by value and through the derivatives' workspace) against the table's
      // blocks; C qd = h, and Bdot - 2 C skew with Bdot from the table
      const typename ArmT::Matrix C = coriolisMatrix(arm, q, qd);
      const typename ArmT::Matrix& Ct = coriolisMatrix(arm, tableDerivatives, q, qd);
      // (one link: B is constant and C = 0)
      const double scale = std::max(1.0, Ct.cwiseAbs().maxCoeff());
      worstC = std::max(worstC, (C - Ct).cwiseAbs().maxCoeff() / scale);
      worstC = std::max(
          worstC, (coriolisMatrix(arm, derivatives, q, qd) - Ct).cwiseAbs().maxCoeff() / scale);
      const V Cqd = C * qd;
      CHECK(relativeError(Cqd, bias(arm, q, qd)) < 1e-12);
      const typename ArmT::Matrix S = inertiaRate(arm, q, qd) - 2.0 * C;
      CHECK((S + S.transpose()).cwiseAbs().maxCoeff() < 1e-12 * scale);
    }
  }
  INFO("max relative kernel - table: B " << worstB << ", h " << worstH << ", qdd / cond(B) "
                                         << worstF << ", C " << worstC);
  CHECK(worstB < 1e-14);
  CHECK(worstH < 1e-13);
  CHECK(worstF < 1e-14);
  CHECK(worstC < 1e-13);
}

TEST_CASE("kernels exist only for the generated sizes; the table is the fallback", "[kernel]") {
  std::mt19937 rng(3);
  STATIC_REQUIRE_FALSE(Arm<2, 2, 1>::Kernel::available);  // per-link counts not generated
  STATIC_REQUIRE_FALSE(Arm<4, 1>::Kernel::available);
  STATIC_REQUIRE_FALSE(DynamicArm::Kernel::available);
  STATIC_REQUIRE(std::is_same_v<Arm<2, 2>::Traits::Sizes, ArmSizes<2, 2, 2>>);
  STATIC_REQUIRE(std::is_same_v<Arm<2, 2, 2>::Kernel, Arm<2, 2>::Kernel>);
  const Arm<2, 2, 1> mixed(randomArm(rng, {2, 1}));
  CHECK_FALSE(mixed.usesGeneratedKernel());  // (createData<plan::Kernel>(mixed): compile error)
  const DynamicArm dynamic(randomArm(rng, {1, 1, 1, 1}));  // 4 links: no kernel generated
  CHECK(dynamic.runTimeKernelIndex() == -1);
  CHECK_FALSE(dynamic.usesGeneratedKernel());
  CHECK_THROWS_WITH(createData<plan::Kernel>(dynamic),
                    Catch::Contains("plan Kernel") && Catch::Contains("no generated kernel"));
  const DynamicArm dynamicMixed(randomArm(rng, {2, 1}));
  CHECK(dynamicMixed.runTimeKernelIndex() == -1);
  // The paper's arm: per-link spelling Arm<2, 2, 2> uses the same kernel as Arm<2, 2>.
  const Arm<2, 2, 2> perLink(deLucaSiciliano1991Arm());
  const Arm<2, 2> uniform(deLucaSiciliano1991Arm());
  CHECK(perLink.usesGeneratedKernel());
  const Arm<2, 2>::Vector q = Arm<2, 2>::Vector::Constant(0.1);
  CHECK(relativeError(inertia(perLink, q), inertia(uniform, q)) == 0.0);
}

TEST_CASE("kernel coefficients are the table's, slot by slot", "[kernel]") {
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  using Kernel = Arm<2, 2>::Kernel;
  STATIC_REQUIRE_FALSE(Arm<2, 2>::Traits::denseTable);  // (a kernel's sizes keep the CSR only)
  const auto& k = arm.kernelCoefficients();
  const InertiaTable& table = arm.inertiaTable();
  std::map<std::pair<int, int>, double> sum;  // (upper entry, basis) -> the table's coefficient
  for (int e = 0; e < table.entries(); ++e) {
    for (int t = table.entryStart[static_cast<std::size_t>(e)];
         t < table.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
      sum[{table.upperIndexOf(e), table.basisIndex[static_cast<std::size_t>(t)]}] +=
          table.coefficient[static_cast<std::size_t>(t)];
    }
  }
  double total = 0.0;
  for (const auto& entry : sum) total += std::abs(entry.second);
  double covered = 0.0;
  for (int t = 0; t < Kernel::terms; ++t) {
    const auto slot = static_cast<std::size_t>(t);
    CHECK(k[slot] == sum[{Kernel::upper[slot], Kernel::basis[slot]}]);
    covered += std::abs(k[slot]);
  }
  CHECK(covered == Approx(total).epsilon(1e-15));  // nothing outside the pattern
}

namespace {
template <int Links, int... Modes>
std::vector<int> modesOf(ArmSizes<Links, Modes...>) {
  return {Modes...};
}
template <class... Sizes>
std::vector<std::vector<int>> generatedSizes(ArmSizeList<Sizes...>) {
  return {modesOf(Sizes{})...};
}
}  // namespace

TEST_CASE("arms with run-time sizes find the kernel of their sizes at setup", "[kernel]") {
  const std::vector<std::vector<int>> sizes = generatedSizes(GeneratedKernelSizes{});
  REQUIRE(sizes.size() == 13);
  std::mt19937 rng(29);
  double worstB = 0.0, worstH = 0.0, worstF = 0.0, worstC = 0.0;
  for (std::size_t index = 0; index < sizes.size(); ++index) {
    const ArmParameters p = randomArm(rng, sizes[index]);
    const DynamicArm arm(p);
    INFO("links " << p.links.size() << ", modes " << sizes[index][0]);
    CHECK(generatedKernelIndex(sizes[index]) == static_cast<int>(index));
    REQUIRE(arm.runTimeKernelIndex() == static_cast<int>(index));
    REQUIRE(arm.usesGeneratedKernel());
    CHECK(arm.eliminatesLastLink());  // (InertiaFactor: the fixed-size elimination of the sizes)
    const int n = arm.links(), N = arm.coordinates();
    ArmData<DynamicArm> automatic(arm);
    ArmData<DynamicArm, plan::Kernel> kernel(arm);
    ArmData<DynamicArm, plan::Table> table(arm);
    DerivativesData<DynamicArm> derivatives(arm);
    DerivativesData<DynamicArm, plan::Table> tableDerivatives(arm);
    for (int s = 0; s < 20; ++s) {
      // (deflections of realistic size: larger ones make B of some random arms indefinite)
      const Eigen::VectorXd q = randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.01),
                            qd = randomCoordinates<Eigen::VectorXd>(rng, n, N, 2.0),
                            u = Eigen::VectorXd::Random(n);
      worstB = std::max(worstB, relativeError(inertia(arm, q), inertia(arm, table, q)));
      worstH =
          std::max(worstH, relativeError(bias(arm, q, qd), nonlinearEffects(arm, table, q, qd)));
      REQUIRE(forwardDynamics(arm, automatic, q, qd, u));
      REQUIRE(forwardDynamics(arm, kernel, q, qd, u));
      REQUIRE(forwardDynamics(arm, table, q, qd, u));
      CHECK(relativeError(automatic.qdd, kernel.qdd) < 1e-15);  // the automatic plan: the kernel
      CHECK(relativeError(kernel.B, table.B) < 1e-13);
      CHECK(relativeError(kernel.h, table.h) < 1e-12);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(table.B);
      const double condition = eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
      worstF = std::max(worstF, relativeError(kernel.qdd, table.qdd) / condition);
      const Eigen::MatrixXd& Ct = coriolisMatrix(arm, tableDerivatives, q, qd);
      const double scale = std::max(1.0, Ct.cwiseAbs().maxCoeff());
      worstC = std::max(
          worstC, (coriolisMatrix(arm, derivatives, q, qd) - Ct).cwiseAbs().maxCoeff() / scale);
      worstC = std::max(worstC, (coriolisMatrix(arm, q, qd) - Ct).cwiseAbs().maxCoeff() / scale);
    }
  }
  INFO("max relative run-time kernel - table: B "
       << worstB << ", h " << worstH << ", qdd / cond(B) " << worstF << ", C " << worstC);
  CHECK(worstB < 1e-14);
  CHECK(worstH < 1e-12);
  CHECK(worstF < 1e-14);
  CHECK(worstC < 1e-13);
  // The same coefficients as the fixed-size arm's kernel, slot by slot.
  const Arm<2, 2> fixed(deLucaSiciliano1991Arm());
  const DynamicArm dynamic(deLucaSiciliano1991Arm());
  REQUIRE(dynamic.runTimeKernelCoefficients().size() == fixed.kernelCoefficients().size());
  for (std::size_t t = 0; t < fixed.kernelCoefficients().size(); ++t) {
    CHECK(dynamic.runTimeKernelCoefficients()[t] == fixed.kernelCoefficients()[t]);
  }
  // and the same forward dynamics: kernel and elimination of the last link's block (whose
  // inverse the two arms form by different factorisations: equal to rounding)
  CHECK(relativeError(Eigen::MatrixXd(fixed.lastLinkBlockInverse()),
                      dynamic.lastLinkBlockInverse()) < 1e-14);
  for (int s = 0; s < 20; ++s) {
    const Arm<2, 2>::Vector q = randomCoordinates<Arm<2, 2>::Vector>(rng, 2, 6, 0.05),
                            qd = randomCoordinates<Arm<2, 2>::Vector>(rng, 2, 6, 2.0);
    const Eigen::Vector2d u = Eigen::Vector2d::Random();
    const Eigen::VectorXd qdd =
        forwardDynamics(dynamic, Eigen::VectorXd(q), Eigen::VectorXd(qd), Eigen::VectorXd(u));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(Eigen::MatrixXd(inertia(fixed, q)));
    const double condition = eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
    CHECK(relativeError(qdd, Eigen::VectorXd(forwardDynamics(fixed, q, qd, u))) / condition <
          1e-14);
  }
}
